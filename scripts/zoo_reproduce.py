"""Re-run the benchmark for zoo entries and print each card's gate rate next to the new run's.

For every entry (default: all) and every suite asked for that the entry has a score on, it runs
``fishbot-benchmark --suite=<suite> --policy.path=$(fishbot-zoo path <entry>)`` (resumable, into
``<output_dir>/<suite>-<mode>``) and prints card and measured counts side by side, with whether
the measured rate lies in the card's 95 % interval. Exits with 1 if one does not.

    python scripts/zoo_reproduce.py                          # the paper suite, every entry
    python scripts/zoo_reproduce.py --suites paper heldout --entries cmvae@0.2.0
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

from fishbot.zoo.registry import Registry, ZooError


def main() -> None:
    """Benchmark, then print the side-by-side table."""
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--entries", nargs="*", default=None, help="NAME@VERSION (default: every entry)")
    p.add_argument("--suites", nargs="*", default=["paper"])
    p.add_argument("--motion_mode", default="kinematic")
    p.add_argument("--output_dir", type=Path, default=Path("outputs/zoo_reproduce"))
    a = p.parse_args()
    try:
        registry = Registry.load()
        entries = [registry.resolve(r) for r in a.entries] if a.entries else list(registry.entries)
    except ZooError as err:
        raise SystemExit(f"zoo_reproduce.py: {err}") from None
    exe = str(Path(sys.executable).with_name("fishbot-benchmark"))
    rows, ok = [], True
    for suite in a.suites:
        mine = [e for e in entries if e.score(suite, a.motion_mode)]
        if not mine:
            continue
        try:
            folders = [registry.require_local(e) for e in mine]
        except ZooError as err:
            raise SystemExit(f"zoo_reproduce.py: {err}") from None
        out = a.output_dir / f"{suite}-{a.motion_mode}"
        cmd = [f"--suite={suite}", f"--motion_mode={a.motion_mode}", f"--output_dir={out}", "--video=false"]
        cmd += ["--time_env=false", *(f"--policy.path={f}" for f in folders)]
        cmd.append("--labels=[" + ",".join(e.ref for e in mine) + "]")
        print("+ fishbot-benchmark " + " ".join(cmd), flush=True)
        subprocess.run([exe, *cmd], check=True, env={**os.environ, "HF_HUB_OFFLINE": "1"})
        summary = json.loads((out / "results.json").read_text())["summary"]
        for e in mine:
            card = e.score(suite, a.motion_mode)
            assert card is not None
            m = summary[e.ref]["all"]
            inside = card.ci95[0] <= m["rate"] <= card.ci95[1]
            ok &= inside
            rows.append(
                f"| {e.ref} | {suite} | {card.gates_passed}/{card.gates_total} "
                f"({100 * card.ci95[0]:.1f}–{100 * card.ci95[1]:.1f} %) | "
                f"{m['gates_passed']}/{m['gates_total']} | {'yes' if inside else 'NO'} |"
            )
    print("| entry | suite | card (95 % interval) | measured now | inside |")
    print("|---|---|---|---|---|")
    print("\n".join(rows))
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
