"""The README and docs/ stay true: line budget, a quick start that runs, tables that name their command,
links that resolve, and no pointers to files outside the repository."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
DOCS = sorted([*(REPO / "docs").glob("*.md"), *(REPO / "docs" / "experiments").glob("*.md")])
GENERATED = re.compile(r"<!-- generated-by: (.+?) -->(.*?)<!-- end -->", re.S)


def tracked_text_files() -> list[Path]:
    out = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout
    suffixes = {".py", ".md", ".toml", ".yaml", ".yml", ".txt", ".cfg", ""}
    return [REPO / f for f in out.split() if Path(f).suffix in suffixes and (REPO / f).is_file()]


def test_readme_is_a_short_user_document():
    lines = README.read_text().splitlines()
    assert len(lines) <= 150, f"README.md has {len(lines)} lines; measured tables belong in docs/"
    assert "make demo" in README.read_text() and "make test" in README.read_text()


def test_readme_quick_start_runs(tmp_path):
    (code,) = re.findall(r"## Quick start\n\n```python\n(.*?)```", README.read_text(), re.S)
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, env=env, timeout=300
    )
    assert out.returncode == 0, out.stderr[-2000:]
    last = out.stdout.strip().splitlines()[-1]
    passed = [int(x) for x in re.findall(r"\d+", last.split("]")[0])]
    assert passed == [15, 15, 15], last  # the expert passes every gate of the default track


@pytest.mark.parametrize("page", DOCS, ids=lambda p: p.name)
def test_measured_tables_name_a_command_of_this_repo(page):
    text = page.read_text()
    assert text.count("<!-- generated-by:") == len(GENERATED.findall(text)), "an unclosed generated block"
    console = set(re.findall(r"^(fishbot-[\w-]+) = ", (REPO / "pyproject.toml").read_text(), re.M))
    for command, body in GENERATED.findall(text):
        script = re.search(r"((?:scripts|experiments)/\S+\.py)", command)
        tool = re.match(r"(fishbot-[\w-]+)", command)
        named = (script and (REPO / script.group(1)).is_file()) or (tool and tool.group(1) in console)
        assert named, f"{page.name}: {command!r} is neither a repo script nor a fishbot console script"
        assert "|" in body or "```" in body, f"{page.name}: empty block for {command!r}"


CARDS = [*sorted((REPO / "datasets").glob("**/*.md")), *sorted((REPO / "policies").glob("**/*.md"))]


@pytest.mark.parametrize("page", [README, *DOCS, *CARDS], ids=str)
def test_relative_links_resolve(page):
    for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", page.read_text()):
        if "://" in target:
            continue
        assert (page.parent / target).exists(), f"{page.relative_to(REPO)} links to missing {target}"


def test_nothing_points_outside_the_repository():
    pattern = re.compile(r"ANCHORS\.md|LEROBOT_NOTES|\.\./shared|STYLE\.md|DESIGN\.md")
    offenders = [
        f"{p.relative_to(REPO)}:{i}"
        for p in tracked_text_files()
        if p != Path(__file__).resolve()
        for i, line in enumerate(p.read_text(errors="ignore").splitlines(), 1)
        if pattern.search(line)
    ]
    assert not offenders, f"references to files a user of the repo does not have: {offenders}"
