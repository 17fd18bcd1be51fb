"""A regular (non-editable) install ships the dataset recipes as package data."""

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_a_wheel_install_finds_the_recipes(tmp_path):
    wheels = tmp_path / "wheels"
    build = f"import sys; from setuptools import build_meta; print(build_meta.build_wheel({str(wheels)!r}))"
    wheels.mkdir()
    src = tmp_path / "src"  # a copy, so the build leaves no build/ or egg-info in the checkout
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, src / name)
    for name in ("fishbot", "lerobot_policy_fishbot"):
        shutil.copytree(REPO / name, src / name, ignore=shutil.ignore_patterns("__pycache__"))
    # setuptools' PEP 517 backend, as pip and uv call it (no network: the venv already has it).
    subprocess.run([sys.executable, "-c", build], check=True, capture_output=True, cwd=src)
    (wheel,) = wheels.glob("lerobot_policy_fishbot-*.whl")
    target = tmp_path / "site"
    with zipfile.ZipFile(wheel) as zf:  # a pure-Python wheel installs by unpacking it
        assert "fishbot/recipes/fishbot_paper_train.yaml" in zf.namelist()
        zf.extractall(target)
    code = (
        "import fishbot.recipes as r, pathlib; "
        "p = r.recipe_path('fishbot_paper_train'); "
        "print(pathlib.Path(r.__file__).parent, p, ','.join(r.recipe_names()))"
    )
    # -I drops the editable checkout from sys.path: the unpacked wheel is the only fishbot there.
    out = subprocess.run(
        [sys.executable, "-I", "-c", f"import sys; sys.path.insert(0, {str(target)!r}); {code}"],
        check=True,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": ""},
        cwd=tmp_path,
    ).stdout.split()
    assert Path(out[0]).is_relative_to(target) and Path(out[1]).is_relative_to(target)
    assert Path(out[1]).read_text().count("repo_id: fishbot/paper_train") == 1
    assert {"fishbot_paper_train", "fishbot_heldout_eval", "fishbot_smoke"} <= set(out[2].split(","))
