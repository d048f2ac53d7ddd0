"""`make bench` reports and exits 0 when a target is missed (a busy machine is not an error);
`make bench-check` (``--check``) exits 1. Only the logic and the cheapest entry run here."""
import importlib.util
import json
from pathlib import Path

import pytest

RUN = Path(__file__).resolve().parents[1] / "bench" / "run.py"


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("fivebar_bench_run", RUN)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


MISSED = {"single_call": {"us_per_call": 9.1, "ok": False, "load_average_at_start": 7.5},
          "drawing": {"meets_target": False, "load_average_at_start": 7.1},
          "operations": {"ok": True, "load_average_at_start": 7.0}}


def test_a_miss_is_reported_and_exits_0_without_check(bench, capsys):
    assert bench.missed_targets(MISSED) == ["single_call", "drawing"]
    assert bench.report_targets(MISSED, check=False) == 0
    err = capsys.readouterr().err
    assert "target missed: single_call at load 7.5, drawing at load 7.1" in err and "make bench-check" in err


def test_a_miss_fails_with_check(bench, capsys):
    assert bench.report_targets(MISSED, check=True) == 1
    assert bench.report_targets({"operations": MISSED["operations"]}, check=True) == 0
    assert "every target met" in capsys.readouterr().err


def test_one_entry_writes_its_record(bench, tmp_path):
    out = tmp_path / "results.json"
    assert bench.main(["--only", "operations", "--out", str(out)]) == 0
    record = json.loads(out.read_text())
    assert record["results"]["operations"]["forward_dynamics_after_cse"] > 0
    assert record["machine"]["cores"] >= 1
