"""Policy-driven against env-only stepping of a benchmark chunk, side by side in one run.

Usage: ``python scripts/speed_benchmark.py [--policy.path policies/cmvae/0.4.0] [--suite paper]
[--max_steps 400] [--rounds 2] [--stock_maxpool]``.

It runs trial 0's chunk of the suite's first condition (``--batch_trials`` trials, 30 fish on the paper
suite) as ``fishbot-benchmark`` runs it, with the env-only copy of ``--time_env`` beside it, both ways
the benchmark has: the copy stepped in line (``--workers=1``) and in a process of its own
(``--workers`` >= 2). Rounds alternate the two. Each row is one round; ratio = env-only time /
policy-driven time of the same steps (goal >= 0.85). A last in-line run, timed per call, splits the
policy-driven step into env step, ``PolicyActor.act`` and its ``select_action``.
``--stock_maxpool`` runs the encoder's max pool with torch's own kernel (the speed before
``fishbot.policies.common.modules.max_pool_2x2``; the actions are the same bit for bit).
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import torch

from fishbot.benchmark import batch
from fishbot.benchmark.runner import TrialRunner, make_strategies
from fishbot.benchmark.suites import get_suite
from fishbot.policies.common import modules
from fishbot.rollout import PolicyActor


class Timer:
    """Seconds and calls accumulated by a wrapped function."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self.calls = 0

    def wrap(self, fn: Callable[..., Any]) -> Callable[..., Any]:
        """``fn``, timed into this timer."""

        def timed(*args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds += time.perf_counter() - t0
                self.calls += 1

        return timed

    def ms(self) -> float:
        """Milliseconds per call."""
        return 1e3 * self.seconds / max(self.calls, 1)


def main() -> None:
    """Print the table (see the module docstring)."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--policy.path", dest="policy_path", default="policies/cmvae/0.4.0")
    parser.add_argument("--suite", default="paper")
    parser.add_argument("--motion_mode", default="kinematic")
    parser.add_argument("--batch_trials", type=int, default=10)
    parser.add_argument("--max_steps", type=int, default=400, help="steps per run (0: the whole episode)")
    parser.add_argument("--rounds", type=int, default=2, help="rounds of (in line, in a process)")
    parser.add_argument("--stock_maxpool", action="store_true", help="torch's max pool kernel (before)")
    args = parser.parse_args()
    torch.set_num_threads(1)  # as fishbot-benchmark's default --torch_threads
    if args.stock_maxpool:
        modules.max_pool_2x2 = lambda x: torch.nn.functional.max_pool2d(x, 2)
    suite = get_suite(args.suite)
    condition = suite.conditions[0]
    [strategy] = make_strategies([args.policy_path], [], False, 64, 64)
    trials = tuple(range(min(args.batch_trials, condition.trials)))
    max_steps = args.max_steps or None

    def runner(twin_process: bool) -> TrialRunner:
        return TrialRunner(
            motion_mode=args.motion_mode,
            fpv_width=64,
            fpv_height=64,
            device="cpu",
            time_env=True,
            twin_process=twin_process,
        )

    runner(False).run(strategy, condition, trials, max_steps=20)  # warm-up: load, first conv calls
    print(f"{strategy.path} on {suite.name}/{condition.name}, trials {trials[0]}-{trials[-1]}")
    print("| env-only copy | fish | steps | policy-driven steps/s | env-only steps/s | ratio |")
    print("|---|---:|---:|---:|---:|---:|")
    for _ in range(args.rounds):
        for twin_process in (False, True):
            t = runner(twin_process).run(strategy, condition, trials, max_steps=max_steps)[0]["timing"]
            where = "own process (--workers>=2)" if twin_process else "in line (--workers=1)"
            print(
                f"| {where} | {t['fish']} | {t['steps']} | {t['policy_steps_per_s']:.1f} | "
                f"{t['env_only_steps_per_s']:.1f} | {t['ratio']:.3f} |"
            )

    # one more in-line run, every call timed (the timers add a few µs per call)
    act, select, step = Timer(), Timer(), Timer()
    actor = runner(False).load(strategy)
    assert isinstance(actor, PolicyActor)
    actor.act = act.wrap(actor.act)  # type: ignore[method-assign]
    actor.policy.select_action = select.wrap(actor.policy.select_action)
    orig_step = batch.SchoolBatch.step
    batch.SchoolBatch.step = step.wrap(orig_step)  # type: ignore[method-assign]
    try:
        runner(False).run(strategy, condition, trials, max_steps=max_steps)
    finally:
        batch.SchoolBatch.step = orig_step  # type: ignore[method-assign]
        del actor.act, actor.policy.select_action
    print(
        f"\nper policy-driven step ({len(trials)} schools, in line; both copies' env steps counted): "
        f"env step {step.ms():.1f} ms, PolicyActor.act {act.ms():.1f} ms "
        f"(select_action {select.ms():.1f} ms, processors and conversions {act.ms() - select.ms():.1f} ms)"
    )
    print(f"(torch {torch.__version__}, 1 thread; goal: ratio >= 0.85)")


if __name__ == "__main__":
    main()
