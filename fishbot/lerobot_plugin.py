import fishbot.envs  # noqa: F401
