"""``fishbot-train``: train a fishbot policy with the stock ``lerobot-train``, resumably.

Examples::

    fishbot-train --policy.type=cmvae --dataset.root=outputs/datasets/fishbot/paper_train
    fishbot-train --policy.type=cmvae --schedule=joint --steps=6000 --dataset.root=... -- --policy.device=cpu
    fishbot-train --dataset.root=... --dagger_from=cmvae@0.2.0 --dagger_rounds=1 --dagger_lr=1e-4
    fishbot-train --policy.path=cmvae@0.4.0 --steps=1500 --dataset.root=outputs/datasets/fishbot/sharp_train

Rerunning the same command resumes (finished runs and rounds are skipped, an interrupted run
continues from its last checkpoint). Arguments after ``--`` go to every ``lerobot-train`` call.
Bad input prints one line, ``fishbot-train: error: ...``, and exits with status 2 before anything is
written; a failed ``lerobot-train`` or ``fishbot-record`` exits with 1. See docs/training.md.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from fishbot.cli.common import parse_config, run_main
from fishbot.training.configuration import TrainConfig

PROG = "fishbot-train"


def parse_args(argv: list[str]) -> tuple[TrainConfig, list[str]]:
    """The parsed flags (before ``--``) and the ``lerobot-train`` pass-through arguments (after it).

    Raises:
        UsageError: a flag draccus cannot parse.
    """
    from fishbot.training.schedules import split_passthrough

    own, extra = split_passthrough(argv)
    return parse_config(TrainConfig, own), extra


def main(argv: list[str] | None = None) -> int:
    """Console entry point ``fishbot-train``; returns the exit status."""
    from fishbot.logs import quiet_third_party_logs
    from fishbot.training.recipe import TrainPlan, plan, run

    quiet_third_party_logs()
    planned: list[TrainPlan] = []

    def check() -> None:
        config, extra = parse_args(sys.argv[1:] if argv is None else argv)
        planned.append(plan(config, extra))

    code = run_main(PROG, check)
    if code:
        return code
    try:
        final = run(planned[0])
    except subprocess.CalledProcessError as e:
        tool = Path(str(e.cmd[0])).name if e.cmd else "a subprocess"
        print(
            f"{PROG}: {tool} exited with status {e.returncode}; fix the cause and rerun the same command "
            "to resume",
            file=sys.stderr,
        )
        return 1
    print(f"checkpoint: {final}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
