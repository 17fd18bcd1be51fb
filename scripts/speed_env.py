"""Env overhead benchmark: ``FishGates-v0`` step rate against a raw MuJoCo loop on the same model.

What is measured, per motion mode (``kinematic``, ``dynamic``) and fish count (1: ``FishGatesEnv``,
N > 1: ``FishSchoolVectorEnv``), with FPV observations on (64 × 64 by default):

* **env**: ``env.step(action)`` — the full gymnasium call: action validation, the motion model
  (kinematic integration or the dynamic mode's motion controller), the MuJoCo work, gate tracking,
  contacts, rewards, ``info`` and one FPV render per fish.
* **raw**: the MuJoCo work alone, on a fresh ``MjData`` of the *same* compiled ``MjModel`` object
  (``env.school.physics.model``) and a ``mujoco.Renderer`` of the same size with the fog flag on:
  kinematic mode writes ``qpos``/``qvel`` and calls ``mj_fwdPosition``; dynamic mode writes ``ctrl``
  and calls ``mj_step(model, data, substeps)``; then one ``update_scene`` + ``render`` per fish
  camera ``fish{i}_fpv``.

Why the raw loop is a fair baseline: it replays the very states the env produced. A recording pass
runs the privileged expert through the env once and stores, after every step, ``qpos``/``qvel``
(kinematic) or ``ctrl`` (dynamic), cut at the first step where any fish's episode ends (so every
timed step renders every fish in both loops: the env skips renders of finished fish). The env is
then driven with the recorded actions from the same reset (MuJoCo is deterministic, so it retraces
the recording) and the raw loop with the recorded ``qpos`` or ``ctrl``: same model, same contacts,
same camera views, same number of substeps and renders. Everything the raw loop leaves out is
the env's own Python overhead, so ``env/raw`` is the fraction of MuJoCo-bound speed the env keeps.
(That overhead includes indirect costs: interleaved with renders, the env's Python work measured
slower than timed alone, likely from colder caches.) The envs are constructed
directly, not through ``gym.make``, so gymnasium's checker/order wrappers are not counted.

Timing: ``time.perf_counter``. Each of ``--rounds`` rounds times ``--steps`` steps of each loop,
alternating env and raw every ``--chunk`` steps (who goes first alternates too), so machine noise
hits both; rates are the median round, ``env/raw`` the median of the per-round (paired) ratios.
When the recorded segment is used up both loops restart it; these resets (``env.reset`` / ``mj_resetData``)
are *excluded* from the timed region. Action generation is not timed (actions are precomputed).

Run: ``MUJOCO_GL=egl .venv/bin/python scripts/speed_env.py [--steps 400 --rounds 5 --fish 1,3]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import shlex
import statistics
import sys
import time
from dataclasses import dataclass

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np

from fishbot import schema
from fishbot.envs.fish_gates_v0 import FishGatesEnv, FishSchoolVectorEnv
from fishbot.envs.school import FishSchool
from fishbot.expert.gate_expert import GateExpert
from fishbot.sim import scene as sc
from fishbot.tracks import DEFAULT_TRACK

TASK = DEFAULT_TRACK
MAX_RECORD_STEPS = 5000
GOAL_RATIO = 0.8


@dataclass
class Recording:
    """One expert segment: actions fed to the env and the MuJoCo inputs the raw loop replays."""

    qpos0: np.ndarray
    """``qpos`` right after ``env.reset`` (the raw loop's start state)."""
    actions: np.ndarray
    """(T, N, 4) float32 expert commands (squeezed to (T, 4) for one fish when fed)."""
    qpos: np.ndarray
    """(T, nq) ``qpos`` after each env step."""
    qvel: np.ndarray
    """(T, nv) ``qvel`` after each env step."""
    ctrl: np.ndarray
    """(T, nu) ``ctrl`` after each env step."""


@dataclass
class Result:
    """Per-round step rates of one configuration (medians and ratios derived)."""

    mode: str
    n_fish: int
    segment: int
    env_rates: list[float]
    raw_rates: list[float]

    @property
    def env_sps(self) -> float:
        """Env steps per second over the measured rounds."""
        return statistics.median(self.env_rates)

    @property
    def raw_sps(self) -> float:
        """Raw-MuJoCo steps per second over the measured rounds."""
        return statistics.median(self.raw_rates)

    @property
    def ratio(self) -> float:
        """Median over rounds of the round's env/raw rate ratio (paired: both ran in the same round)."""
        return statistics.median(e / r for e, r in zip(self.env_rates, self.raw_rates, strict=True))

    @property
    def overhead_us(self) -> float:
        """The env's extra time per step over the raw loop (µs): median over rounds (paired)."""
        return statistics.median(
            1e6 / e - 1e6 / r for e, r in zip(self.env_rates, self.raw_rates, strict=True)
        )


def make_env(mode: str, n_fish: int, fpv: tuple[int, int]) -> FishGatesEnv | FishSchoolVectorEnv:
    """The env under test: the single-fish ``gym.Env`` for one fish, the school vector env otherwise."""
    kwargs = {
        "task": TASK,
        "motion_mode": mode,
        "observe_fpv": True,
        "fpv_width": fpv[0],
        "fpv_height": fpv[1],
    }
    if n_fish == 1:
        return FishGatesEnv(**kwargs)
    return FishSchoolVectorEnv(n_fish=n_fish, **kwargs)


def school_of(env: FishGatesEnv | FishSchoolVectorEnv) -> FishSchool:
    """The simulation behind either env."""
    return env.unwrapped.school if isinstance(env, FishGatesEnv) else env.school


def record(env: FishGatesEnv | FishSchoolVectorEnv, seed: int) -> Recording:
    """Run the expert once; keep the steps before the first fish finishes."""
    data = school_of(env).physics.data
    single = isinstance(env, FishGatesEnv)
    expert = GateExpert.for_env(env)
    expert.reset()
    _, info = env.reset(seed=seed)
    qpos0 = data.qpos.copy()
    actions, qpos, qvel, ctrl = [], [], [], []
    for _ in range(MAX_RECORD_STEPS):
        pose = np.asarray(info["fish_pose"], dtype=np.float64).reshape(-1, 6)
        target = np.asarray(info["target_gate"]).reshape(-1)
        a = expert.act(pose, target)
        _, _, term, trunc, info = env.step(a[0] if single else a)
        if np.any(term) or np.any(trunc):
            break  # a fish finished: the env skips its renders from here on, so stop before this step
        actions.append(a)
        qpos.append(data.qpos.copy())
        qvel.append(data.qvel.copy())
        ctrl.append(data.ctrl.copy())
    if len(actions) < 10:
        raise RuntimeError(f"expert segment too short ({len(actions)} steps) to benchmark")
    return Recording(qpos0, np.asarray(actions), np.asarray(qpos), np.asarray(qvel), np.asarray(ctrl))


class EnvLoop:
    """Steps the env through the recorded actions, restarting (untimed) when the segment ends."""

    def __init__(self, env: FishGatesEnv | FishSchoolVectorEnv, rec: Recording, seed: int):
        self.env, self.seed = env, seed
        single = isinstance(env, FishGatesEnv)
        self.actions = [a[0] if single else a for a in rec.actions]
        self.k = len(self.actions)  # forces a reset on the first call

    def run(self, n: int) -> float:
        """Seconds spent in ``env.step`` over ``n`` steps (resets excluded)."""
        step, actions, total, done = self.env.step, self.actions, 0.0, 0
        while done < n:
            if self.k >= len(actions):
                self.env.reset(seed=self.seed)
                self.k = 0
            chunk = min(n - done, len(actions) - self.k)
            k0 = self.k
            t0 = time.perf_counter()
            for j in range(k0, k0 + chunk):
                step(actions[j])
            total += time.perf_counter() - t0
            self.k, done = k0 + chunk, done + chunk
        return total


class RawLoop:
    """The same MuJoCo work on a fresh ``MjData`` of the env's model, replaying the recording."""

    def __init__(
        self,
        model: mujoco.MjModel,
        mode: str,
        n_fish: int,
        substeps: int,
        rec: Recording,
        size: tuple[int, int],
    ):
        self.model, self.mode, self.substeps, self.rec = model, mode, substeps, rec
        self.data = mujoco.MjData(model)
        self.renderer = mujoco.Renderer(model, size[1], size[0])
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_FOG] = 1
        self.cams = [model.camera(sc.fish_camera(i)).id for i in range(n_fish)]
        self.k = len(rec.actions)

    def reset(self) -> None:
        """Reset the raw loop to the replayed trajectory's start."""
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = self.rec.qpos0
        mujoco.mj_forward(self.model, self.data)
        self.k = 0

    def _steps(self, k0: int, k1: int) -> None:
        m, d, r, cams, rec = self.model, self.data, self.renderer, self.cams, self.rec
        if self.mode == "kinematic":
            for j in range(k0, k1):
                d.qpos[:] = rec.qpos[j]
                d.qvel[:] = rec.qvel[j]
                mujoco.mj_fwdPosition(m, d)
                for cam in cams:
                    r.update_scene(d, camera=cam)
                    r.render()
        else:
            substeps = self.substeps
            for j in range(k0, k1):
                d.ctrl[:] = rec.ctrl[j]
                mujoco.mj_step(m, d, substeps)
                for cam in cams:
                    r.update_scene(d, camera=cam)
                    r.render()

    def run(self, n: int) -> float:
        """Seconds spent in the raw loop over ``n`` steps (resets excluded)."""
        total, done, T = 0.0, 0, len(self.rec.actions)
        while done < n:
            if self.k >= T:
                self.reset()
            chunk = min(n - done, T - self.k)
            k0 = self.k
            t0 = time.perf_counter()
            self._steps(k0, k0 + chunk)
            total += time.perf_counter() - t0
            self.k, done = k0 + chunk, done + chunk
        return total

    def close(self) -> None:
        """Free the raw loop's renderer."""
        self.renderer.close()


def check_replay(env: FishGatesEnv | FishSchoolVectorEnv, raw: RawLoop, seed: int, n: int = 50) -> float:
    """Max |qpos| difference between env and raw after ``n`` steps (both restarted; sanity check)."""
    data = school_of(env).physics.data
    loop = EnvLoop(env, raw.rec, seed)
    n = min(n, len(raw.rec.actions))
    loop.run(n)
    raw.reset()
    raw.run(n)
    return float(np.abs(data.qpos - raw.data.qpos).max())


def bench(
    mode: str, n_fish: int, steps: int, rounds: int, chunk: int, fpv: tuple[int, int], seed: int
) -> Result:
    """Record, check the replay, warm up, then time ``rounds`` rounds of interleaved env/raw chunks."""
    env = make_env(mode, n_fish, fpv)
    school = school_of(env)
    rec = record(env, seed)
    raw = RawLoop(school.physics.model, mode, n_fish, school.substeps, rec, fpv)
    drift = check_replay(env, raw, seed)
    if drift > 1e-6:
        print(f"  warning: raw replay drifts from the env by {drift:.2e} in qpos", file=sys.stderr)
    env_loop = EnvLoop(env, rec, seed)
    raw.k = len(rec.actions)
    warm = min(20, steps)
    env_loop.run(warm)
    raw.run(warm)
    env_rates: list[float] = []
    raw_rates: list[float] = []
    for _ in range(rounds):
        # Within a round, env and raw alternate in chunks (and who goes first alternates), so a burst
        # of machine load hits both loops of the round about equally.
        t_env = t_raw = 0.0
        done, flip = 0, False
        while done < steps:
            n = min(chunk, steps - done)
            if flip:
                t_raw += raw.run(n)
                t_env += env_loop.run(n)
            else:
                t_env += env_loop.run(n)
                t_raw += raw.run(n)
            done, flip = done + n, not flip
        env_rates.append(steps / t_env)
        raw_rates.append(steps / t_raw)
    raw.close()
    env.close()
    res = Result(mode, n_fish, len(rec.actions), env_rates, raw_rates)
    print(
        f"  {mode:9s} fish={n_fish}: env {res.env_sps:7.1f} steps/s, raw {res.raw_sps:7.1f} steps/s, "
        f"env/raw {res.ratio:.2f}  (segment {res.segment} steps, replay drift {drift:.1e}; "
        f"rounds env {[round(x) for x in env_rates]}, raw {[round(x) for x in raw_rates]})",
        flush=True,
    )
    return res


def cpu_name() -> str:
    """The CPU model from /proc/cpuinfo (Linux), else what ``platform`` knows."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def gl_renderer() -> str:
    """The OpenGL renderer string (e.g. llvmpipe = software rendering), if PyOpenGL can read it."""
    try:
        ctx = mujoco.GLContext(64, 64)
        ctx.make_current()
        from OpenGL import GL

        name = GL.glGetString(GL.GL_RENDERER)
        ctx.free()
        return name.decode() if isinstance(name, bytes) else str(name)
    except Exception:  # best effort: only a label in the table
        return "unknown"


def markdown(results: list[Result], args: argparse.Namespace, argv: list[str]) -> str:
    """The summary table, headed by the command line and the machine."""
    gl = os.environ.get("MUJOCO_GL", "")
    cmd = f"MUJOCO_GL={gl} python " + shlex.join(["scripts/speed_env.py", *argv])
    lines = [
        f"Command: `{cmd}`",
        "",
        f"Task `{TASK}`, FPV {args.fpv_width}×{args.fpv_height}, {args.steps} steps × {args.rounds} rounds "
        f"(median round; env/raw alternate every {args.chunk} steps; ratio = median of paired round ratios), "
        "env resets excluded from timing.",
        f"Machine: {cpu_name()}, {os.cpu_count()} CPUs; MuJoCo {mujoco.__version__}, MUJOCO_GL={gl}, "
        f"GL renderer: {gl_renderer()}.",
        "",
        "| motion mode | fish | env steps/s | raw MuJoCo steps/s | env/raw | env − raw (µs/step) |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for r in results:
        flag = "" if round(r.ratio, 2) >= GOAL_RATIO else f" (< {GOAL_RATIO})"
        cells = [r.mode, str(r.n_fish), f"{r.env_sps:.0f}", f"{r.raw_sps:.0f}", f"{r.ratio:.2f}{flag}"]
        lines.append("| " + " | ".join([*cells, f"{r.overhead_us:.0f}"]) + " |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run every mode and school size; print the table; returns the exit code."""
    argv = sys.argv[1:] if argv is None else argv
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=400, help="timed steps per round and loop")
    p.add_argument("--rounds", type=int, default=5, help="timed rounds (medians reported)")
    p.add_argument("--chunk", type=int, default=50, help="steps per env/raw alternation inside a round")
    p.add_argument("--modes", default="kinematic,dynamic", help="comma-separated motion modes")
    p.add_argument("--fish", default="1,3", help="comma-separated fish counts (1 = FishGatesEnv)")
    p.add_argument("--fpv-width", type=int, default=schema.FPV_WIDTH)
    p.add_argument("--fpv-height", type=int, default=schema.FPV_HEIGHT)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    modes = [m.strip() for m in args.modes.split(",") if m.strip()]
    fish = [int(f) for f in args.fish.split(",") if f.strip()]
    if min(args.steps, args.rounds, args.chunk) < 1 or not fish or min(fish) < 1:
        p.error("--steps, --rounds, --chunk and every --fish count must be >= 1")
    if unknown := set(modes) - {"kinematic", "dynamic"}:
        p.error(f"unknown motion mode(s) {sorted(unknown)}; use kinematic and/or dynamic")
    fpv = (args.fpv_width, args.fpv_height)
    results = [bench(m, n, args.steps, args.rounds, args.chunk, fpv, args.seed) for m in modes for n in fish]
    print()
    print(markdown(results, args, argv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
