"""The paper's strategy names: the one mapping from a policy type (and its options) to them.

A checkpoint's *kind* is its ``--policy.type``, except that a ``cmvae`` with ``constrained=true`` is
``bc_con``; the benchmark's trial files, the zoo registry's ``strategy`` field and every table use the
kind's strategy name from :data:`STRATEGY_NAMES` (BC_unc, BC_con, BC_reg, BC_img, BC_full, as in the
paper's Table 1, plus LeRobot's ACT and Diffusion and the privileged expert).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

EXPERT = "expert"
"""The privileged gate expert's kind (it has no checkpoint)."""

STRATEGY_NAMES: dict[str, str] = {
    "cmvae": "BC_unc",
    "bc_con": "BC_con",
    "bc_reg": "BC_reg",
    "bc_img": "BC_img",
    "bc_full": "BC_full",
    "act": "ACT",
    "diffusion": "Diffusion",
    EXPERT: "Expert",
}
"""Kind → the paper's name of the strategy."""


def policy_kind(config: Mapping[str, Any]) -> str:
    """A checkpoint's kind from its ``config.json``: its type, ``bc_con`` for a constrained cmvae.

    Raises:
        KeyError: the mapping has no ``type``.
    """
    kind = str(config["type"])
    return "bc_con" if kind == "cmvae" and config.get("constrained") else kind


def strategy_name(kind: str) -> str:
    """The paper's name of ``kind`` (the kind itself for a type the paper does not name)."""
    return STRATEGY_NAMES.get(kind, kind)
