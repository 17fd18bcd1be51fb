"""The standard dataset recipes, shipped as package data: ``<name>.yaml`` files of ``fishbot-record`` configs.

Each recipe's dataset card lives in the repository's ``datasets/<name>/README.md``. A recipe is found by
name from any install (editable or not) through :mod:`importlib.resources`, or given as a path.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

SUFFIX = ".yaml"


def recipe_names() -> list[str]:
    """Names of the recipes shipped with fishbot, sorted."""
    return sorted(
        p.name.removesuffix(SUFFIX)
        for p in resources.files(__name__).iterdir()
        if p.is_file() and p.name.endswith(SUFFIX)
    )


def recipe_path(recipe: str) -> Path:
    """The recipe file for a shipped recipe's name or for a path.

    Args:
        recipe: a shipped recipe's name (``fishbot_smoke``), a ``.yaml`` file, or a folder holding a
            ``recipe.yaml``.

    Raises:
        ValueError: neither a shipped name nor an existing file; the message lists the shipped names.
    """
    if recipe in recipe_names():
        shipped = resources.files(__name__) / f"{recipe}{SUFFIX}"
        # Installed packages (wheel or editable) are plain directories, so this is a real file.
        return Path(str(shipped))
    p = Path(recipe)
    for candidate in (p, p / "recipe.yaml"):
        if candidate.is_file():
            return candidate
    raise ValueError(
        f"no recipe {recipe!r}: give a shipped recipe's name ({', '.join(recipe_names())}) "
        "or the path of a fishbot-record config (.yaml)"
    )
