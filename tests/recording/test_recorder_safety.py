"""Nothing lost: the recorder never deletes or replaces what it did not write, one recorder per root,
workers die with the recorder, and two runs of a recipe write the same bytes."""

import fcntl
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fishbot.cli.record import main

RECORD = str(Path(sys.executable).with_name("fishbot-record"))
ENV = {**os.environ, "HF_HUB_OFFLINE": "1", "MUJOCO_GL": "egl"}


def snapshot(folder: Path) -> dict[str, bytes | None]:
    """Every path under ``folder`` with its bytes (None for a folder)."""
    return {
        str(p.relative_to(folder)): None if p.is_dir() else p.read_bytes() for p in sorted(folder.rglob("*"))
    }


def record(capsys: pytest.CaptureFixture[str], root: Path, *extra: str) -> tuple[int, list[str]]:
    """``fishbot-record --recipe=fishbot_smoke --root=<root> <extra>`` in-process: exit code, stderr lines."""
    capsys.readouterr()
    code = main(["--recipe=fishbot_smoke", f"--root={root}", *extra])
    return code, capsys.readouterr().err.strip().splitlines()


def refused(code: int, err: list[str], *phrases: str) -> None:
    assert code == 2, err
    assert len(err) == 1 and err[0].startswith("fishbot-record: error: "), err
    assert all(p in err[0] for p in phrases), err[0]


def test_resume_refuses_a_folder_that_is_not_a_recording(tmp_path, capsys):
    thesis = tmp_path / "thesis"
    thesis.mkdir()
    (thesis / "thesis.txt").write_text("x\n")
    before = snapshot(tmp_path)
    code, err = record(capsys, thesis, "--resume=true")
    refused(code, err, "is not a fishbot recording", "thesis.txt", "choose another --root")
    assert snapshot(tmp_path) == before  # thesis.txt kept; no lock file, parts or staging left behind


def test_resume_refuses_another_recipes_recording_without_parts(tmp_path, capsys):
    root = tmp_path / "ds"
    assert record(capsys, root, "--keep_parts=false")[0] == 0
    assert not (tmp_path / "ds.parts").exists()
    before = snapshot(tmp_path)
    code, err = record(capsys, root, "--seed=99", "--tracks=[straight]", "--resume=true")
    refused(code, err, "was recorded with another recipe", "seed differs")
    assert snapshot(tmp_path) == before
    # The same recipe may resume it: every scene is recorded again, to the same bytes (the stored
    # recipe and the card it is shown in say --resume=true now).
    assert record(capsys, root, "--keep_parts=false", "--resume=true")[0] == 0
    after = snapshot(tmp_path)
    assert after.keys() == before.keys()
    assert {k for k in after if after[k] != before[k]} == {"ds/meta/fishbot.json", "ds/README.md"}
    old, new = (json.loads(snap["ds/meta/fishbot.json"] or b"") for snap in (before, after))
    assert new["episodes"] == old["episodes"] and new["complete"]
    assert {k for k in new["recipe"] if new["recipe"][k] != old["recipe"][k]} == {"resume"}


def test_resume_of_the_same_recipe_extends_it_and_refuses_foreign_files(tmp_path, capsys):
    root, parts = tmp_path / "ds", tmp_path / "ds.parts"
    assert record(capsys, root, "--scenes_per_track=1")[0] == 0
    assert record(capsys, root, "--resume=true")[0] == 0  # the recipe's 2 scenes: one more
    meta = json.loads((root / "meta" / "fishbot.json").read_text())
    assert meta["complete"] and [e["scene"] for e in meta["episodes"]] == [0, 0, 1, 1]
    for folder, name in ((parts, "notes.txt"), (root, "notes.txt")):
        (folder / name).write_text("mine\n")
        before = snapshot(tmp_path)
        code, err = record(capsys, root, "--resume=true")
        refused(code, err, "holds files a recording does not write (notes.txt)", str(folder))
        assert snapshot(tmp_path) == before
        (folder / name).unlink()
    # A finished scene of another plan (here: another n_fish) is refused too.
    before = snapshot(tmp_path)
    code, err = record(capsys, root, "--resume=true", "--n_fish=3")
    refused(code, err, "was recorded with another recipe", "n_fish differs")
    assert snapshot(tmp_path) == before
    marker = json.loads((parts / "recording.json").read_text())  # whose parts these are
    assert marker["recipe"]["seed"] == 3 and marker["scenes"].keys() == {"scene-00000", "scene-00001"}


def test_a_second_recorder_into_a_locked_root_is_refused(tmp_path, capsys):
    root, lock = tmp_path / "ds", tmp_path / "ds.lock"
    lock.write_text("mine\n")  # a file of the lock's name that the recorder did not make
    with lock.open() as held:
        fcntl.flock(held, fcntl.LOCK_EX)  # as a running recorder holds it
        code, err = record(capsys, root, "--scenes_per_track=1")
    refused(code, err, "is being recorded by another fishbot-record right now", str(lock))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ds.lock"]
    # Once released, a recording goes ahead, and the user's file of that name is left as it was.
    assert record(capsys, root, "--scenes_per_track=1")[0] == 0
    assert lock.read_text() == "mine\n"


def _stat(pid: int) -> tuple[str, int] | None:
    """A process's state letter and parent pid from ``/proc`` (None once it is gone)."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    return fields[0], int(fields[1])


def _descendants(pid: int) -> list[int]:
    parents = {int(p.name): _stat(int(p.name)) for p in Path("/proc").iterdir() if p.name.isdigit()}
    found, todo = [], [pid]
    while todo:
        parent = todo.pop()
        children = [c for c, st in parents.items() if st is not None and st[1] == parent]
        found += children
        todo += children
    return found


def _alive(pid: int) -> bool:
    st = _stat(pid)
    return st is not None and st[0] not in "ZX"  # a killed orphan may stay a zombie until reaped


def _can_lock(path: Path) -> bool:
    with path.open() as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            return False
        return True


def test_workers_die_with_a_killed_recorder(tmp_path):
    root, parts, lock = tmp_path / "ds", tmp_path / "ds.parts", tmp_path / "ds.lock"
    args = ["--recipe=fishbot_smoke", f"--root={root}", "--workers=2", "--scenes_per_track=6"]
    proc = subprocess.Popen([RECORD, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=ENV)
    children: list[int] = []
    try:
        deadline = time.time() + 300
        while not list(parts.glob("scene-*.tmp")):  # a worker is writing a scene
            assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
            assert time.time() < deadline
            time.sleep(0.05)
        children = _descendants(proc.pid)
        assert len(children) >= 2
        locked = lock.exists() and not _can_lock(lock)  # the running recorder holds its root's lock
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=60)
        at_kill = snapshot(tmp_path)
        deadline = time.time() + 5  # orphaned workers used to finish their scenes, or all (~16 s)
        while any(map(_alive, children)) and time.time() < deadline:
            time.sleep(0.1)
        alive = [c for c in children if _alive(c)]
        assert not alive, f"{len(alive)} worker(s) outlived the recorder"
        time.sleep(3)
        later = snapshot(tmp_path)
        assert sorted(later) == sorted(at_kill)  # no scene finished or started after the kill
        assert later == at_kill  # nobody wrote on
        assert locked
    finally:
        for child in children:  # on a failure, end the orphans this test started
            if _alive(child):
                os.kill(child, signal.SIGKILL)
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_two_runs_of_a_recipe_write_the_same_bytes(tmp_path):
    """Every file of the dataset and its parts, ``meta/stats.json`` included, whatever the hash seed."""
    root = tmp_path / "ds"
    runs = []
    for hash_seed in ("1", "2"):
        done = subprocess.run(
            [RECORD, "--recipe=fishbot_smoke", f"--root={root}"],
            capture_output=True,
            text=True,
            env={**ENV, "PYTHONHASHSEED": hash_seed},
            timeout=600,
        )
        assert done.returncode == 0, done.stderr[-2000:]
        runs.append((snapshot(root), snapshot(tmp_path / "ds.parts")))
        (tmp_path / "ds").rename(tmp_path / f"ds-{hash_seed}")
        (tmp_path / "ds.parts").rename(tmp_path / f"ds-{hash_seed}.parts")
    (first_root, first_parts), (second_root, second_parts) = runs
    assert "meta/stats.json" in first_root and first_root.keys() == second_root.keys()
    assert [k for k in first_root if first_root[k] != second_root[k]] == []
    assert first_parts.keys() == second_parts.keys()
    assert [k for k in first_parts if first_parts[k] != second_parts[k]] == []
