"""``fishbot-zoo reproduce``: re-run the benchmark for zoo entries, and set each card's rate beside it.

For every entry asked for (default: all) and every suite asked for that the entry has a score on,
it runs the benchmark in this process (:func:`fishbot.cli.benchmark.run`, resumable, into
``<output_dir>/<suite>-<mode>``) and prints card and measured counts side by side, with whether the
measured rate lies in the card's 95 % interval::

    fishbot-zoo reproduce                                    # the paper suite, every entry
    fishbot-zoo reproduce --suites paper heldout --entries cmvae@0.2.0
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from fishbot.zoo.registry import Registry, ZooEntry, ZooError


def reproduce(
    registry: Registry,
    entries: list[ZooEntry],
    suite_names: list[str],
    motion_mode: str,
    output_dir: Path,
    cache_dir: Path | None = None,
    log: Any = print,
) -> tuple[list[str], bool]:
    """Benchmark ``entries`` on ``suite_names`` and compare with their cards.

    Every run is planned (suite, checkpoints, output folder checked) before the first one starts.

    Returns:
        The Markdown table's lines, and whether every measured rate lies in its card's interval.

    Raises:
        ZooError: an entry that is not on this machine; ValueError: a bad suite or motion mode.
    """
    from fishbot.cli.benchmark import BenchmarkConfig, plan, run

    configs: list[tuple[str, list[ZooEntry], BenchmarkConfig]] = []
    for suite in suite_names:
        mine = [e for e in entries if e.score(suite, motion_mode)]
        if not mine:
            continue
        folders = [registry.require_local(e, cache_dir) for e in mine]
        cfg = BenchmarkConfig(
            suite=suite,
            policy_paths=[str(f) for f in folders],
            labels=[e.ref for e in mine],
            motion_mode=motion_mode,
            output_dir=str(output_dir / f"{suite}-{motion_mode}"),
            video=False,
            time_env=False,
        )
        plan(cfg)  # every input checked before anything runs
        configs.append((suite, mine, cfg))
    rows = ["| entry | suite | card (95 % interval) | measured now | inside |", "|---|---|---|---|---|"]
    ok = True
    for suite, mine, cfg in configs:
        log(f"+ fishbot-benchmark --suite={suite} --motion_mode={motion_mode} --output_dir={cfg.output_dir}")
        results = run(cfg)
        if results is None:
            raise ZooError(f"the {suite} run in {cfg.output_dir} did not finish; run it again to resume")
        for e in mine:
            card = e.score(suite, motion_mode)
            assert card is not None
            m = results["summary"][e.ref]["all"]
            inside = card.ci95[0] <= m["rate"] <= card.ci95[1]
            ok &= inside
            rows.append(
                f"| {e.ref} | {suite} | {card.gates_passed}/{card.gates_total} "
                f"({100 * card.ci95[0]:.1f}–{100 * card.ci95[1]:.1f} %) | "
                f"{m['gates_passed']}/{m['gates_total']} | {'yes' if inside else 'NO'} |"
            )
    return rows, ok
