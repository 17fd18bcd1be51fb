"""Every committed benchmark report regenerates from its own trials: its summary, and its table when its
suite is still defined as it was run (an older definition is kept as a record, and says so)."""

import json
from pathlib import Path

import pytest

from fishbot.benchmark import report
from fishbot.benchmark.suites import get_suite
from fishbot.zoo.update import on_current_suite

REPORTS = sorted(
    p.parent for p in (Path(__file__).resolve().parents[2] / "docs" / "results").glob("*/results.json")
)


def test_there_are_reports():
    assert len(REPORTS) >= 10


@pytest.mark.parametrize("folder", REPORTS, ids=lambda p: p.name)
def test_a_report_regenerates_from_its_trials(folder):
    results = json.loads((folder / "results.json").read_text())
    suite = get_suite(results["suite"])
    rebuilt = report.build_results(suite, results["strategies"], results["trials"])
    assert json.loads(json.dumps(rebuilt))["summary"] == results["summary"]
    table = report.format_table(results, suite)
    if on_current_suite(results):
        assert table == (folder / "table.md").read_text()
    else:  # run on an earlier definition of its suite: the table printed then has other conditions
        assert table != (folder / "table.md").read_text()
