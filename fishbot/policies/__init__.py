"""fishbot's LeRobot policy types, one folder each.

``fishbot/policies/<type>/`` holds ``configuration_<type>.py`` (``<Type>Config``, registered as
``<type>``), ``modeling_<type>.py`` (``<Type>Policy``) and ``processor_<type>.py``
(``make_<type>_pre_post_processors``). LeRobot's factory finds the last two by rewriting the config's
module path, so only the configurations are imported here (cheap). The model pieces the image policies
share are in ``common/``.

Importing this package registers every type below. A new type is its folder plus one line here.
"""

import importlib

LEARNED_POLICY_TYPES: tuple[str, ...] = (
    "cmvae",  # BC_unc (and BC_con with --policy.constrained=true)
    "bc_img",  # BC_img
    "bc_reg",  # BC_reg
    "bc_full",  # BC_full
)
"""Image policies trained with ``lerobot-train`` (the paper's strategies), each with committed
regression artifacts in ``tests/policies/artifacts/``."""

SCRIPTED_POLICY_TYPES: tuple[str, ...] = ("gate_expert",)
"""Policies without weights to train (the privileged expert, for ``lerobot-eval``)."""

POLICY_TYPES: tuple[str, ...] = LEARNED_POLICY_TYPES + SCRIPTED_POLICY_TYPES
"""Every ``--policy.type`` fishbot registers."""


def register_policy_types() -> None:
    """Register every type in :data:`POLICY_TYPES` with LeRobot (imports its configuration module)."""
    for name in POLICY_TYPES:
        importlib.import_module(f"{__name__}.{name}.configuration_{name}")


register_policy_types()
