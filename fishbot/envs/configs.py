"""LeRobot env plugin: ``--env.type=fishbot`` (registered when LeRobot imports the distribution)."""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
from lerobot.configs import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig

from fishbot import schema
from fishbot.envs.fish_gates_v0 import ENV_ID, FishSchoolVectorEnv
from fishbot.envs.school import SchoolConfig
from fishbot.tracks import DEFAULT_TRACK


def _default_features() -> dict[str, PolicyFeature]:
    return {
        schema.KEY_ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(len(schema.ACTION_NAMES),)),
        schema.ENV_KEY_IMAGE: PolicyFeature(
            type=FeatureType.VISUAL, shape=(schema.FPV_HEIGHT, schema.FPV_WIDTH, 3)
        ),
        schema.ENV_KEY_STATE: PolicyFeature(type=FeatureType.STATE, shape=(len(schema.STATE_NAMES),)),
        schema.ENV_KEY_ENV_STATE: PolicyFeature(type=FeatureType.ENV, shape=(len(schema.ENV_STATE_NAMES),)),
    }


def _default_features_map() -> dict[str, str]:
    return {
        schema.KEY_ACTION: schema.KEY_ACTION,
        schema.ENV_KEY_IMAGE: schema.KEY_IMAGE,
        schema.ENV_KEY_STATE: schema.KEY_STATE,
        schema.ENV_KEY_ENV_STATE: schema.KEY_ENV_STATE,
        schema.ENV_KEY_GATE_POSE: schema.KEY_GATE_POSE,
        schema.ENV_KEY_GATE_POSE_NEXT: schema.KEY_GATE_POSE_NEXT,
        schema.ENV_KEY_GATE_POSE_NEXT_VALID: schema.KEY_GATE_POSE_NEXT_VALID,
    }


@EnvConfig.register_subclass("fishbot")
@dataclass
class FishbotEnv(EnvConfig):
    """Robotic fish through gate frames (``fishbot/FishGates-v0``), for ``lerobot-eval``/``lerobot-train``.

    With ``n_fish > 1`` :meth:`create_envs` returns one shared-simulation school whose ``num_envs`` is
    the number of fish (``--eval.batch_size`` is ignored then); set ``--eval.n_episodes`` to a
    multiple of ``n_fish``. ``avg_sum_reward`` in ``eval_info.json`` is the fraction of gates passed
    and ``pc_success`` the share of fish that passed all of them. Every fish observes
    ``observation.environment_state`` (``FeatureType.ENV``: its lane slot and its nearest neighbour's
    range and bearing, the env's default neighbour sensor) beside its image and state.
    """

    task: str | None = DEFAULT_TRACK
    """Track name (fishbot.tracks.TRACKS): straight, s_curve, circle, noisy_s_curve, short."""
    fps: int = 10
    """Control rate (Hz); the env steps 1/fps seconds."""
    n_fish: int = 1
    """Number of fish in the scene (>= 1)."""
    motion_mode: str = "kinematic"
    """``kinematic`` (paper's Eq. 1-5) or ``dynamic`` (MuJoCo rigid body + motion controller)."""
    fpv_width: int = schema.FPV_WIDTH
    """FPV image width (pixels)."""
    fpv_height: int = schema.FPV_HEIGHT
    """FPV image height (pixels)."""
    randomize: bool = False
    """Domain randomisation (water colour, fog, light, gate colour, start pose) at every reset."""
    observe_gate_pose: bool = False
    """Also emit the privileged gate-pose label (``observation.gate_pose``), and the next gate's
    (``observation.gate_pose_next`` and its flag ``observation.gate_pose_next_valid``); for scripted
    experts."""
    episode_length: int | None = None
    """Time limit in steps; default: the track's path length at 0.4 m/s plus 20 s."""
    render_camera: str = "chase"
    """Camera of the eval videos: ``chase`` (behind each fish) or ``overview`` (top-down)."""
    features: dict[str, PolicyFeature] = field(default_factory=_default_features)
    features_map: dict[str, str] = field(default_factory=_default_features_map)

    def __post_init__(self) -> None:
        if self.n_fish < 1:
            raise ValueError(f"env.n_fish must be >= 1, got {self.n_fish}")
        self.features[schema.ENV_KEY_IMAGE] = PolicyFeature(
            type=FeatureType.VISUAL, shape=(self.fpv_height, self.fpv_width, 3)
        )
        if self.observe_gate_pose:
            for key in (schema.ENV_KEY_GATE_POSE, schema.ENV_KEY_GATE_POSE_NEXT):
                self.features[key] = PolicyFeature(
                    type=FeatureType.STATE, shape=(len(schema.GATE_POSE_NAMES),)
                )
            self.features[schema.ENV_KEY_GATE_POSE_NEXT_VALID] = PolicyFeature(
                type=FeatureType.STATE, shape=(1,)
            )

    @property
    def package_name(self) -> str:
        """The module LeRobot imports to register the gym id."""
        return "fishbot.envs"

    @property
    def gym_id(self) -> str:
        """The gymnasium id LeRobot makes (``fishbot/FishGates-v0``)."""
        return ENV_ID

    def school_config(self) -> SchoolConfig:
        """The env options these flags select (``fps`` is the control rate, ``episode_length`` the limit)."""
        return SchoolConfig(
            task=self.task or DEFAULT_TRACK,
            n_fish=self.n_fish,
            motion_mode=self.motion_mode,
            fpv_width=self.fpv_width,
            fpv_height=self.fpv_height,
            randomize=self.randomize,
            observe_gate_pose=self.observe_gate_pose,
            control_dt=1.0 / self.fps,
            max_episode_steps=self.episode_length,
        )

    @property
    def env_kwargs(self) -> dict:
        """Arguments of FishGatesEnv / FishSchoolVectorEnv: the options and the eval videos' camera."""
        camera = self.render_camera
        return {"config": self.school_config(), "render_mode": "rgb_array", "render_camera": camera}

    @property
    def gym_kwargs(self) -> dict:
        """Keyword arguments LeRobot passes to ``gym.make`` (the same as :attr:`env_kwargs`)."""
        return self.env_kwargs

    def create_envs(
        self, n_envs: int, use_async_envs: bool = False
    ) -> dict[str, dict[int, gym.vector.VectorEnv]]:
        """One shared-simulation school for ``n_fish > 1``; LeRobot's vector env of single fish otherwise."""
        if self.n_fish > 1:
            return {self.type: {0: FishSchoolVectorEnv(**self.env_kwargs)}}
        return super().create_envs(n_envs, use_async_envs)
