"""Parameter counts of every learned policy type and ``select_action`` latency for a 3-fish batch on CPU.

Usage: ``python scripts/speed_policies.py [--repeats 500]``. The latency goal is <= 2 ms per call
(one control step of a 3-fish school); measured with torch's default threads and with 1 thread.
"""

from __future__ import annotations

import argparse
import time

import torch
from lerobot.policies.pretrained import PreTrainedPolicy

from fishbot import schema
from fishbot.policies import LEARNED_POLICY_TYPES
from fishbot.policies.reference import build_policy


def latency_ms(policy: PreTrainedPolicy, repeats: int) -> float:
    """Mean ``select_action`` time on a 3-fish batch after a warm-up.

    Args:
        policy: the policy, in eval mode.
        repeats: timed calls.

    Returns:
        Milliseconds per call.
    """
    batch = {schema.KEY_IMAGE: torch.rand(3, 3, 64, 64)}
    with torch.inference_mode():
        for _ in range(20):
            policy.select_action(batch)
        t0 = time.perf_counter()
        for _ in range(repeats):
            policy.select_action(batch)
    return 1e3 * (time.perf_counter() - t0) / repeats


def main() -> None:
    """Print the table (see the module docstring)."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=500)
    args = parser.parse_args()
    default_threads = torch.get_num_threads()
    print(
        "| type | parameters | of which used by select_action | select_action, 3 fish (ms) | 1 thread (ms) |"
    )
    print("|---|---:|---:|---:|---:|")
    for name in LEARNED_POLICY_TYPES:
        policy = build_policy(name, labels=False).eval()
        total = sum(p.numel() for p in policy.parameters())
        acting = sum(
            p.numel() for m in (policy.encoder, getattr(policy, "bc_head", None)) if m for p in m.parameters()
        )
        torch.set_num_threads(default_threads)
        ms = latency_ms(policy, args.repeats)
        torch.set_num_threads(1)
        ms1 = latency_ms(policy, args.repeats)
        print(f"| {name} | {total:,} | {acting:,} | {ms:.2f} | {ms1:.2f} |")
    print(f"\n(torch {torch.__version__}, {default_threads} default threads; goal <= 2 ms)")


if __name__ == "__main__":
    main()
