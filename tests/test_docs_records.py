"""Measured numbers in docs/ and the README come from committed records (issue 20), and a
rerun of the same computation leaves the tree clean."""
import json
from pathlib import Path

import pytest

from fivebar.runtime import docrecords, rigdoc

ROOT = Path(__file__).resolve().parents[1]


def test_every_text_is_what_its_record_renders():
    assert docrecords.check() == []


def test_the_rig_record_has_no_wall_clock_field_and_a_rerun_leaves_it_unchanged():
    text = rigdoc.SUMMARY.read_text(encoding="utf-8")
    summary = json.loads(text)
    assert rigdoc.record_text(summary) == text
    rerun = json.loads(text)
    rerun["tuning"]["fine_tuned"]["seconds"] = 12.3  # what a demo run writes: its wall time
    assert rigdoc.record_text(rerun) == text


def test_the_house_record_has_no_wall_clock_field():
    house = json.loads(docrecords.HOUSE_RECORD.read_text(encoding="utf-8"))
    assert "wall_time_s" not in house and house["source"].endswith("house.dxf")
    assert house["transform"]["scale"] == pytest.approx(1e-3)  # make demo draws it --true-size (mm)


def test_the_python_control_record_is_todays():
    pytest.importorskip("control", reason="python-control is not installed (pip install control, or make venv)")
    committed = json.loads(docrecords.PYTHON_CONTROL_RECORD.read_text(encoding="utf-8"))
    now = docrecords.python_control_record()
    assert now["pose_deg"] == committed["pose_deg"] and now["viscous"] == committed["viscous"]
    for joint, values in committed["joints"].items():
        for key, value in values.items():
            assert now["joints"][joint][key] == pytest.approx(value, rel=1e-4), (joint, key)
    assert committed["joints"]["21"]["kcr_control"] == pytest.approx(4.073, abs=5e-4)  # issue 20: not 1.048


def test_the_spectral_radius_is_printed_with_enough_digits():
    """0.99996 (stable) must not read 1.0 beside "stable" (issue 20)."""
    summary = json.loads(rigdoc.SUMMARY.read_text(encoding="utf-8"))
    stable = [e["spectral_radius"] for e in summary["stability"] if e["stable_without_friction"]]
    assert stable and all(r < 1.0 for r in stable)
    doc = (ROOT / "docs" / "rig.md").read_text(encoding="utf-8")
    assert "| 0.999956 |" in doc
