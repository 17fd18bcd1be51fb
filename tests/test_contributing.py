"""The counts docs/CONTRIBUTING.md gives hold: a new track kind touches fishbot/tracks.py only.

(The other counts have their own tests: a new track, tests/test_tracks.py; a new env option,
tests/envs/test_arguments.py; a new benchmark suite, tests/zoo/test_update.py.)
"""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "fishbot"


def test_a_track_kind_is_read_only_in_tracks_py():
    readers = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path == PACKAGE / "tracks.py":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Attribute) and node.attr == "kind":
                owner = ast.unparse(node.value)
                if "spec" in owner or "track" in owner:
                    readers.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno} {owner}.kind")
    assert readers == [], f"track kinds must stay in fishbot/tracks.py: {readers}"


def test_the_kind_check_sees_a_reader():
    tree = ast.parse("def f(spec):\n    return spec.kind == 'circle'\n")
    kinds = [n for n in ast.walk(tree) if isinstance(n, ast.Attribute) and n.attr == "kind"]
    assert [ast.unparse(n.value) for n in kinds] == ["spec"]
