"""The env-only copy that times a benchmark chunk's env stepping, in line or in a process of its own.

The benchmark times trial 0's chunk of each condition against a copy of its env stepped with the same
actions. :class:`EnvOnlyTwin` steps the copy in the same process right after each policy-driven step
(``--workers=1``: one core, both runs under the same load, step by step). :class:`TwinProcess` steps
it in a child process on another core while the policy-driven run goes on (``--workers`` >= 2): the
two runs then overlap instead of adding up, still under the same machine load, and the chunk's wall
time is the policy-driven run's own.

The child is ``python -m fishbot.benchmark.twin``: it imports the env only (no torch, no LeRobot), so
it starts in about a second. It reads one JSON header line (condition, trials, :class:`EnvBuild`,
reset options) and then the actions of each step as raw float32 bytes on stdin, and
answers one JSON line with the seconds spent in its reset and steps when stdin closes.
"""

from __future__ import annotations

import json
import queue
import subprocess
import sys
import threading
import time
from dataclasses import asdict, dataclass
from typing import IO, Any

import gymnasium as gym
import numpy as np

from fishbot.benchmark.batch import SchoolBatch
from fishbot.benchmark.suites import Condition
from fishbot.envs.fish_gates_v0 import FishSchoolVectorEnv


@dataclass(frozen=True)
class EnvBuild:
    """How a chunk's envs are built: the policy-driven run's, and its env-only copy's (in either process)."""

    motion_mode: str
    """``kinematic`` or ``dynamic``."""
    fpv_width: int
    """FPV width (pixels)."""
    fpv_height: int
    """FPV height (pixels)."""
    pixels: bool
    """Render the FPV images (vision policies, videos)."""
    gate_pose: bool = False
    """Also observe the gate-pose label (diagnostics; no policy reads it)."""


def trial_env(condition: Condition, trial: int, build: EnvBuild) -> FishSchoolVectorEnv:
    """The env of one trial.

    Args:
        condition: the condition.
        trial: the trial number.
        build: how it is built.

    Returns:
        The school env.
    """
    return FishSchoolVectorEnv(
        config=condition.trial_config(trial).replace(
            motion_mode=build.motion_mode,
            fpv_width=build.fpv_width,
            fpv_height=build.fpv_height,
            observe_fpv=build.pixels,
            observe_gate_pose=build.gate_pose,
        )
    )


def build_env(
    condition: Condition, trials: tuple[int, ...], build: EnvBuild
) -> tuple[gym.vector.VectorEnv, list[FishSchoolVectorEnv], list[int]]:
    """The env of a chunk's trials: one school, or their schools stepped in lockstep.

    Args:
        condition: the condition.
        trials: the trial numbers.
        build: how their envs are built.

    Returns:
        The vector env, its schools and their reset seeds.
    """
    schools = [trial_env(condition, k, build) for k in trials]
    seeds = [condition.trial_seed(k) for k in trials]
    env: gym.vector.VectorEnv = schools[0] if len(schools) == 1 else SchoolBatch(schools, seeds)
    return env, schools, seeds


class EnvOnlyTwin:
    """An env-only copy of a trial's env, stepped with the trial's actions right after each of its steps.

    It times the env's own cost step by step, under the same machine load as the policy-driven run.

    Args:
        env: the copy (same condition, trials and seeds).
        seed: the reset seed.
        reset_options: the reset options of the run it shadows.
    """

    in_line = True
    """Its time is spent inside the policy-driven run's loop (subtract it from that run's wall time)."""

    def __init__(self, env: gym.vector.VectorEnv, seed: int, reset_options: dict[str, Any] | None):
        self.env = env
        self.seed = seed
        self.reset_options = reset_options
        self.seconds = 0.0
        """Time spent in the copy's reset and steps."""

    def on_reset(self, obs: dict[str, Any], info: dict[str, Any]) -> None:
        """Reset the copy (``rollout``'s ``on_reset``)."""
        t0 = time.perf_counter()
        self.env.reset(seed=self.seed, options=self.reset_options)
        self.seconds += time.perf_counter() - t0

    def step(self, action: np.ndarray) -> None:
        """Step the copy with the action just applied."""
        t0 = time.perf_counter()
        self.env.step(action)
        self.seconds += time.perf_counter() - t0

    def finish(self) -> float:
        """The seconds spent in the copy's reset and steps."""
        return self.seconds


class TwinProcess:
    """The env-only copy in a child process, fed the trial's actions as they are applied.

    The child builds the chunk's env itself, so nothing but the header and the actions crosses the
    pipe. A reader thread in the child drains stdin, so a lagging copy never blocks the run it times.

    Args:
        condition: the chunk's condition.
        trials: its trial numbers.
        build: how its env is built (as the run it times builds its own).
        reset_options: the reset options of the run it shadows (JSON-serialisable).
    """

    in_line = False
    """Its time is spent in another process (the policy-driven run's wall time is its own)."""

    def __init__(
        self,
        condition: Condition,
        trials: tuple[int, ...],
        build: EnvBuild,
        reset_options: dict[str, Any] | None,
    ):
        header = {
            "condition": asdict(condition),
            "trials": list(trials),
            "build": asdict(build),
            "reset_options": reset_options,
        }
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "fishbot.benchmark.twin"], stdin=subprocess.PIPE, stdout=subprocess.PIPE
        )
        assert self.proc.stdin is not None
        self.stdin: IO[bytes] = self.proc.stdin
        self.stdin.write(json.dumps(header).encode() + b"\n")
        self.stdin.flush()

    def on_reset(self, obs: dict[str, Any], info: dict[str, Any]) -> None:
        """Nothing to do: the child resets its copy as soon as it is built."""

    def step(self, action: np.ndarray) -> None:
        """Send the action just applied (the child steps its copy with it)."""
        self.stdin.write(np.ascontiguousarray(action, dtype=np.float32).tobytes())
        self.stdin.flush()

    def finish(self) -> float:
        """Close the action stream, wait for the child, and return its seconds in reset and steps.

        Raises:
            RuntimeError: the child failed (its error is on stderr).
        """
        out, _ = self.proc.communicate()  # closes stdin: the child's end of the stream
        if self.proc.returncode != 0:
            raise RuntimeError(f"the env-only timing process failed (exit status {self.proc.returncode})")
        return float(json.loads(out.decode().strip().splitlines()[-1])["seconds"])

    def kill(self) -> None:
        """Stop the child (a run that failed before ``finish``)."""
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def _child(stdin: IO[bytes], stdout: IO[bytes]) -> None:
    """The child's side of :class:`TwinProcess`: build, reset, step with every action read, report."""
    header = json.loads(stdin.readline())
    env, _, seeds = build_env(
        Condition(**header["condition"]), tuple(header["trials"]), EnvBuild(**header["build"])
    )
    n = env.num_envs
    size = n * 4 * np.dtype(np.float32).itemsize
    actions: queue.Queue[bytes | None] = queue.Queue()

    def read() -> None:
        while True:
            chunk = stdin.read(size)
            if len(chunk) < size:
                actions.put(None)
                return
            actions.put(chunk)

    threading.Thread(target=read, daemon=True).start()
    twin = EnvOnlyTwin(env, seeds[0], header["reset_options"])
    twin.on_reset({}, {})
    steps = 0
    while (data := actions.get()) is not None:
        twin.step(np.frombuffer(data, dtype=np.float32).reshape(n, 4))
        steps += 1
    env.close()
    stdout.write(json.dumps({"seconds": twin.seconds, "steps": steps}).encode() + b"\n")
    stdout.flush()


if __name__ == "__main__":
    _child(sys.stdin.buffer, sys.stdout.buffer)
