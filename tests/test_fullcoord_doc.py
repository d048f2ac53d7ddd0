"""docs/singularity.md is what its record gives (make check-singularity-doc), and the
README's numbers of the crossing are the record's."""
import json
import re
from pathlib import Path

from fivebar.runtime.crossing.doc import DOC, RECORD, render, render_readme

ROOT = Path(__file__).resolve().parents[1]


def test_the_page_is_what_the_record_gives():
    assert DOC.read_text(encoding="utf-8") == render(json.loads(RECORD.read_text(encoding="utf-8")))


def test_the_record_meets_the_issue_goals():
    rec = json.loads(RECORD.read_text(encoding="utf-8"))
    fine = rec["per_step"][-1]
    assert fine["dt_s"] == 1e-5
    assert fine["closure_position_max_m"] <= 1e-12 and fine["energy_drift_max_J"] <= 1e-10
    assert abs(rec["case"]["mode_change_s"] - 0.1519) < 2e-4
    if "skipped" not in rec["pinocchio"]:
        assert rec["pinocchio"]["max_difference_rad"] <= 1e-8


def test_readme_quotes_the_record():
    rec = json.loads(RECORD.read_text(encoding="utf-8"))
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme[readme.index("## Through the parallel singularity"):]
    section = section[:section.index("\n## ", 5)]
    fine = rec["per_step"][-1]
    assert f"closure {fine['closure_position_max_m']:.1e} m" in section
    assert f"energy balance {fine['energy_drift_max_J']:.1e} J" in section
    assert f"{rec['speed']['real_time_per_run_1']:.0f}x real time" in section
    assert re.search(r"within \d\.\de-\d+ rad", section)
    assert render_readme(rec) in section  # the block make singularity-doc renders
    rig = rec["planner"]["mountings"]["vertical"]["rig"]
    assert len(rig["mode_changes_s"]) == 1 and rig["max_volts_V"] < rig["dac_range_V"]


def test_the_record_shows_the_crossing_on_the_rig_and_the_speed():
    rec = json.loads(RECORD.read_text(encoding="utf-8"))
    for name, m in rec["planner"]["mountings"].items():
        rig = m["rig"]
        assert len(rig["mode_changes_s"]) == 1 and abs(rig["mode_changes_s"][0] - rig["t_singular_s"]) < 1e-3, name
        assert rig["saturated_samples"] == 0 and rig["certificates"]["closure_position_max_m"] <= 1e-12
        assert m["quintic"]["refused"]
    assert rec["speed"]["lanes"] > 1 and rec["speed"]["real_time_per_run_64"] > rec["speed"]["real_time_per_run_64_serial"]
