"""The model zoo's registry: ``policies/registry.yaml``, one entry per (name, version).

An entry names a LeRobot ``pretrained_model`` folder, ``policies/<name>/<version>/`` in a clone or
``<cache>/<name>/<version>/`` once pulled from the Hub, and records what it is: policy type, training
dataset recipe (and the recipe file's sha256), training commands, benchmark scores with their 95 %
intervals, the sha256 of every file in the folder, and the actions it gives on the zoo's reference
frames (the strict-load regression check). ``scripts/update_zoo.py`` fills in the measured fields;
people write the rest.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

REGISTRY_FILE = "registry.yaml"
REFERENCE_FRAMES_FILE = "reference_frames.png"
"""Eight 64×64 FPV frames side by side (a 64×512 PNG); every entry stores its actions on them."""
CARD_FILE = "README.md"


class ZooError(ValueError):
    """A zoo request that cannot be served; the message is one sentence saying what to do."""


def default_zoo_dir() -> Path:
    """The zoo folder: ``$FISHBOT_ZOO_DIR``, else the clone's ``policies/`` next to the package."""
    env = os.environ.get("FISHBOT_ZOO_DIR")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "policies"


def default_cache_dir() -> Path:
    """Where pulled entries go: ``$FISHBOT_ZOO_CACHE``, else ``$HF_HOME/fishbot/zoo``.

    ``HF_HOME`` defaults to ``~/.cache/huggingface``, as in ``huggingface_hub``.
    """
    env = os.environ.get("FISHBOT_ZOO_CACHE")
    if env:
        return Path(env)
    hf_home = Path(os.environ.get("HF_HOME", Path.home() / ".cache" / "huggingface"))
    return hf_home / "fishbot" / "zoo"


def sha256_file(path: Path) -> str:
    """sha256 of one file's bytes."""
    h = hashlib.sha256()
    with path.open("rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def folder_hashes(folder: Path) -> dict[str, str]:
    """sha256 of every file directly in ``folder`` (a ``pretrained_model`` folder is flat), by name."""
    return {p.name: sha256_file(p) for p in sorted(folder.iterdir()) if p.is_file()}


def _version_key(version: str) -> tuple[int, ...]:
    return tuple(int(x) for x in version.split("."))


@dataclass(frozen=True)
class Score:
    """One benchmark result of an entry: a suite in one motion mode, over all its conditions."""

    suite: str
    motion_mode: str
    gates_passed: int
    gates_total: int
    rate: float
    ci95: tuple[float, float]
    full_track_successes: int
    fish: int
    collisions: int
    source: str
    """The ``results.json`` (in the repository) the numbers come from."""
    conditions: dict[str, dict[str, Any]] = field(default_factory=dict)
    """Per condition of a multi-condition suite: ``gates_passed``, ``gates_total``, ``rate``, ``ci95``."""


@dataclass(frozen=True)
class ZooEntry:
    """One versioned zoo policy (a row of the registry)."""

    name: str
    version: str
    policy_type: str
    strategy: str
    """The paper's name for it (BC_unc, BC_con, BC_reg, BC_img, BC_full)."""
    summary: str
    dataset: dict[str, Any]
    """``recipe`` (a shipped recipe's name), ``recipe_sha256``, ``repo_id``, ``frames``, ``scenes``,
    ``commands`` and optionally ``description`` (how the training set was made from the recipe, e.g. a
    merge)."""
    training: dict[str, Any]
    """``commands`` (list of shell lines), ``steps``, ``wall_time_s``, ``notes``."""
    limits: list[str]
    hub_repo: str
    """Hugging Face model repo of this name; every version is a tag ``v<version>`` there."""
    license: str = "apache-2.0"
    scores: list[Score] = field(default_factory=list)
    files: dict[str, str] = field(default_factory=dict)
    """sha256 of every file of the folder (``README.md``, the card, included)."""
    reference_actions: list[list[float]] = field(default_factory=list)
    """Actions (after the checkpoint's own post-processing) on the reference frames, one row each."""
    finetuning: dict[str, Any] | None = None
    """For an entry made by fine-tuning: the experiment's numbers (before, after, from scratch)."""

    @property
    def ref(self) -> str:
        """``name@version``."""
        return f"{self.name}@{self.version}"

    @property
    def tag(self) -> str:
        """The Hub tag of this version."""
        return f"v{self.version}"

    def score(self, suite: str, motion_mode: str = "kinematic") -> Score | None:
        """The entry's result on ``suite`` in ``motion_mode``, if measured."""
        for s in self.scores:
            if s.suite == suite and s.motion_mode == motion_mode:
                return s
        return None


_REQUIRED = (
    "name",
    "version",
    "policy_type",
    "strategy",
    "summary",
    "dataset",
    "training",
    "limits",
    "hub_repo",
)


def entry_from_dict(raw: dict[str, Any], where: str) -> ZooEntry:
    """One registry entry from its YAML mapping (``where`` names the file in errors)."""
    missing = [k for k in _REQUIRED if k not in raw]
    if missing:
        raise ZooError(f"{where}: entry {raw.get('name', '?')} lacks {', '.join(missing)}; add them")
    version = str(raw["version"])
    try:
        _version_key(version)
    except ValueError:
        raise ZooError(f"{where}: {raw['name']} has version {version!r}; use MAJOR.MINOR.PATCH") from None
    scores = [
        Score(**{**s, "ci95": tuple(s["ci95"]), "conditions": s.get("conditions") or {}})
        for s in raw.get("scores") or []
    ]
    known = set(ZooEntry.__dataclass_fields__)
    extra = set(raw) - known
    if extra:
        raise ZooError(f"{where}: entry {raw['name']} has unknown fields {sorted(extra)}")
    return ZooEntry(**{**raw, "version": version, "scores": scores})


@dataclass(frozen=True)
class Registry:
    """Every zoo entry, and where the zoo's folders are."""

    entries: tuple[ZooEntry, ...]
    zoo_dir: Path
    """The folder holding ``registry.yaml`` and the committed ``<name>/<version>/`` folders."""

    @classmethod
    def load(cls, zoo_dir: Path | None = None) -> Registry:
        """Read ``<zoo_dir>/registry.yaml`` (default :func:`default_zoo_dir`).

        Raises:
            ZooError: no registry there, or a malformed or duplicated entry.
        """
        zoo_dir = Path(zoo_dir) if zoo_dir is not None else default_zoo_dir()
        path = zoo_dir / REGISTRY_FILE
        if not path.is_file():
            raise ZooError(
                f"no zoo registry at {path}; run from a fishbot clone or set FISHBOT_ZOO_DIR "
                "to its policies/ folder"
            )
        raw = yaml.safe_load(path.read_text()) or {}
        entries = tuple(entry_from_dict(e, str(path)) for e in raw.get("entries") or [])
        seen: set[str] = set()
        for e in entries:
            if e.ref in seen:
                raise ZooError(f"{path}: {e.ref} is listed twice; keep one")
            seen.add(e.ref)
        return cls(entries, zoo_dir)

    def names(self) -> list[str]:
        """Entry names, sorted."""
        return sorted({e.name for e in self.entries})

    def versions(self, name: str) -> list[str]:
        """Versions of ``name``, oldest first."""
        return sorted((e.version for e in self.entries if e.name == name), key=_version_key)

    def resolve(self, ref: str) -> ZooEntry:
        """The entry for ``NAME`` (its newest version) or ``NAME@VERSION``.

        Raises:
            ZooError: unknown name or version; the message lists the known ones.
        """
        name, _, version = ref.partition("@")
        versions = self.versions(name)
        if not versions:
            raise ZooError(
                f"no zoo entry named {name!r}; known: {', '.join(self.names())} (fishbot-zoo list)"
            )
        version = version.removeprefix("v") or versions[-1]
        for e in self.entries:
            if e.name == name and e.version == version:
                return e
        raise ZooError(f"{name} has no version {version}; versions: {', '.join(versions)}")

    def sorted_entries(self) -> list[ZooEntry]:
        """Every entry, by name, then version (oldest first)."""
        return sorted(self.entries, key=lambda e: (e.name, _version_key(e.version)))

    def folder(self, entry: ZooEntry) -> Path:
        """The entry's committed folder in the clone (it may be absent outside a clone)."""
        return self.zoo_dir / entry.name / entry.version

    def local_path(self, entry: ZooEntry, cache_dir: Path | None = None) -> Path | None:
        """The entry's folder on this machine: the clone's, else a pulled copy; None if neither."""
        for folder in (self.folder(entry), cached_folder(entry, cache_dir)):
            if (folder / "config.json").is_file():
                return folder
        return None

    def require_local(self, entry: ZooEntry, cache_dir: Path | None = None, *, check: bool = True) -> Path:
        """:meth:`local_path`, or a :class:`ZooError` saying to pull it; ``check``: hashes checked too.

        Raises:
            ZooError: the entry is not on this machine, or (``check``) a file does not match.
        """
        folder = self.local_path(entry, cache_dir)
        if folder is None:
            raise ZooError(f"{entry.ref} is not on this machine; run fishbot-zoo pull {entry.ref}")
        if check:
            check_files(entry, folder)
        return folder


def cached_folder(entry: ZooEntry, cache_dir: Path | None = None) -> Path:
    """Where ``fishbot-zoo pull`` puts ``entry``."""
    return (Path(cache_dir) if cache_dir is not None else default_cache_dir()) / entry.name / entry.version


def check_files(entry: ZooEntry, folder: Path, *, allow_extra: bool = False) -> None:
    """Check that ``folder`` holds exactly the entry's files with the registered hashes.

    Args:
        entry: the entry.
        folder: the folder to check.
        allow_extra: accept files the registry does not list (a Hub download: a repo keeps the files
            of other versions); only the listed ones are checked and used.

    Raises:
        ZooError: a missing, unexpected or changed file (the first one found), before anything loads.
    """
    if not entry.files:
        raise ZooError(f"{entry.ref} has no file hashes in the registry; run scripts/update_zoo.py")
    if not folder.is_dir():
        raise ZooError(f"{entry.ref}: {folder} does not exist; fetch it with fishbot-zoo pull {entry.ref}")
    present = {p.name for p in folder.iterdir() if p.is_file()}
    missing = sorted(set(entry.files) - present)
    if missing:
        raise ZooError(
            f"{entry.ref}: {folder} lacks {', '.join(missing)}; "
            "restore it (git checkout, or fishbot-zoo pull)"
        )
    extra = sorted(present - set(entry.files))
    if extra and not allow_extra:
        raise ZooError(f"{entry.ref}: {folder} has files the registry does not list: {', '.join(extra)}")
    for name, expected in entry.files.items():
        got = sha256_file(folder / name)
        if got != expected:
            raise ZooError(
                f"{entry.ref}: {name} in {folder} has sha256 {got[:12]}…, "
                f"the registry says {expected[:12]}…; "
                "the file is corrupt or was changed: restore it (git checkout, or fishbot-zoo pull)"
            )
