"""README's Performance table and drawing paragraph are rendered from their committed records
(bench/results.json, bench/drawing_real.json): the text in the README is what the records give,
and a changed figure in a record changes the text (so a stale README is caught)."""
import copy
import importlib.util
import json
from pathlib import Path

import pytest

from fivebar.runtime.docblock import splice, wrapped
from fivebar.runtime.drawing import recorddoc

ROOT = Path(__file__).resolve().parents[1]


def _results_table():
    spec = importlib.util.spec_from_file_location("results_table", ROOT / "bench" / "results_table.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_the_performance_table_is_what_the_record_renders_and_follows_it():
    table = _results_table()
    record = json.loads(table.RECORD.read_text(encoding="utf-8"))
    block = table.render(record)
    assert block in table.README.read_text(encoding="utf-8")
    changed = copy.deepcopy(record)
    changed["results"]["thesis_loop_hil"]["real_time_factor"] = 1.5
    changed["results"]["thesis_loop_hil"]["ok"] = False
    other = table.render(changed)
    assert other != block and "| 1.5× / " in other and "(missed)" in other


def test_the_drawing_paragraph_is_what_the_records_render_and_follows_them():
    assert recorddoc.check() == []
    real, bench = recorddoc._records()
    text = recorddoc.render(real, bench)
    worse = copy.deepcopy(real)
    worse["summary"]["worst_max_tracking_error_mm"] = 1.23
    assert "1.23 mm" in recorddoc.render(worse, bench) and "1.23 mm" not in text


def test_a_missing_marker_is_named():
    with pytest.raises(ValueError, match="README.md: the markers"):
        splice("no markers here", "<!-- a -->", "<!-- b -->", wrapped("<!-- a -->", "x", "<!-- b -->"), "README.md")
    assert splice("x <!-- a -->old<!-- b --> y", "<!-- a -->", "<!-- b -->", "NEW", "f") == "x NEW y"
