"""fishbot's LeRobot policy types. Only configuration modules are imported here (cheap); LeRobot's
factory finds ``modeling_X``/``processor_X`` next to each ``configuration_X`` by name."""

from fishbot.policies.cmvae.configuration_cmvae import BCFullConfig, BCImgConfig, BCRegConfig, CMVAEConfig
from fishbot.policies.gate_expert.configuration_gate_expert import GateExpertConfig

__all__ = ["BCFullConfig", "BCImgConfig", "BCRegConfig", "CMVAEConfig", "GateExpertConfig"]
