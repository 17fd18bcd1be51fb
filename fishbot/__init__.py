"""fishbot: simulator, datasets and model zoo for vision-based navigation of robotic fish."""

__version__ = "0.1.0"
