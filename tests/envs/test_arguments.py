"""One env configuration: every option is a ``SchoolConfig`` field, taken the same way by every constructor.

A new option is one field of :class:`~fishbot.envs.school.SchoolConfig` (read by ``FishSchool``); these
tests take the field list from the dataclass, so they cover it without an edit.
"""

import dataclasses
import inspect
import re

import gymnasium as gym
import pytest

import fishbot.envs  # noqa: F401  (registers the gym id)
from fishbot.envs.configs import FishbotEnv
from fishbot.envs.fish_gates_v0 import FishGatesEnv, FishSchoolVectorEnv
from fishbot.envs.neighbours import NeighbourSensor
from fishbot.envs.randomization import Randomization
from fishbot.envs.school import FishSchool, SchoolConfig
from fishbot.envs.task import TaskParams
from fishbot.sim.scene import SceneConfig

FIELDS = [f.name for f in dataclasses.fields(SchoolConfig)]
WRAPPER_OWN = ["config", "render_mode", "render_camera"]

# Every field away from its default, so a constructor that dropped one would show it.
CUSTOM = SchoolConfig(
    task="short",
    n_fish=1,
    motion_mode="dynamic",
    fpv_width=32,
    fpv_height=24,
    observe_fpv=False,
    observe_gate_pose=True,
    observe_school=False,
    neighbour_sensor=NeighbourSensor(range=2.0),
    randomize=True,
    randomization=Randomization(),
    gate_width=1.5,
    gate_height=1.1,
    control_dt=0.2,
    substeps=5,
    max_episode_steps=17,
    task_params=TaskParams(),
    scene=SceneConfig(),
)


def section(doc: str, heading: str) -> str:
    """The text of a ``## heading`` section of a gymnasium-style class docstring."""
    match = re.search(rf"^\s*## {heading}\n(.*?)(?=^\s*## |\Z)", doc, re.S | re.M)
    assert match, f"no '## {heading}' section"
    return match.group(1)


def bullet_names(text: str) -> list[str]:
    """Argument names of the bullets: the ``names`` before each bullet's first colon."""
    names = []
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("* "):
            names += re.findall(r"``(\w+)``", line.split(":", 1)[0])
    return names


def test_custom_config_differs_from_the_defaults_in_every_field():
    default = SchoolConfig()
    same = [f for f in FIELDS if getattr(CUSTOM, f) == getattr(default, f) and f != "n_fish"]
    assert same == [], f"give {same} a non-default value in CUSTOM"


def test_the_single_env_documents_every_option_and_its_own_arguments():
    documented = bullet_names(section(FishGatesEnv.__doc__, "Arguments"))
    assert sorted(documented) == sorted({*FIELDS, "render_mode", "render_camera"})


def test_wrappers_take_a_config_their_own_arguments_and_the_options_as_keywords():
    for cls, own in ((FishGatesEnv, WRAPPER_OWN), (FishSchoolVectorEnv, [*WRAPPER_OWN, "num_envs"])):
        ps = list(inspect.signature(cls.__init__).parameters.values())[1:]
        assert [p.name for p in ps if p.kind is inspect.Parameter.KEYWORD_ONLY] == own
        assert ps[-1].kind is inspect.Parameter.VAR_KEYWORD  # the SchoolConfig fields


def test_every_option_reaches_the_simulation_by_keyword_config_and_gym_make():
    kwargs = {f: getattr(CUSTOM, f) for f in FIELDS}
    for env in (FishGatesEnv(**kwargs), FishGatesEnv(config=CUSTOM)):
        assert env.school.config == CUSTOM
        env.close()
    # gym.make keeps max_episode_steps for its own TimeLimit wrapper; every other option reaches the env.
    del kwargs["max_episode_steps"]
    env = gym.make("fishbot/FishGates-v0", disable_env_checker=True, **kwargs)
    assert env.unwrapped.school.config == dataclasses.replace(CUSTOM, max_episode_steps=None)
    env.close()
    school = FishSchoolVectorEnv(config=CUSTOM, n_fish=2)
    assert school.school.config == dataclasses.replace(CUSTOM, n_fish=2) and school.num_envs == 2
    school.close()
    assert FishSchool(CUSTOM).config == CUSTOM


def test_a_vector_env_counts_its_fish_from_n_fish_config_or_num_envs():
    for env, n in (
        (FishSchoolVectorEnv(task="short", observe_fpv=False), 3),
        (FishSchoolVectorEnv(task="short", observe_fpv=False, num_envs=2), 2),
        (FishSchoolVectorEnv(config=SchoolConfig(task="short", n_fish=4, observe_fpv=False)), 4),
    ):
        assert env.num_envs == n
        env.close()


def test_an_unknown_option_names_the_options():
    with pytest.raises(TypeError, match=r"unknown env option\(s\) \['colour'\]; the options are"):
        FishGatesEnv(colour="red")
    with pytest.raises(ValueError, match="FishGatesEnv is single-fish"):
        FishGatesEnv(n_fish=2)


def test_lerobot_env_flags_select_the_same_options():
    env_cfg = FishbotEnv(task="circle", n_fish=3, motion_mode="dynamic", fps=5, episode_length=40)
    cfg = env_cfg.school_config()
    assert (cfg.task, cfg.n_fish, cfg.motion_mode, cfg.control_dt, cfg.max_episode_steps) == (
        "circle",
        3,
        "dynamic",
        0.2,
        40,
    )
    assert env_cfg.env_kwargs["config"] == cfg
