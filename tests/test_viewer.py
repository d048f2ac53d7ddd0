"""The viewer page as a file: self-contained, small enough, its data what the runs hold.

(The page in a browser: tests/test_viewer_browser.py; its kinematics in Node:
tests/test_viewer_kinematics.py.)
"""
from __future__ import annotations

import base64
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from fivebar.runtime import FivebarError, Robot
from fivebar.runtime.errors import StaleGeneratedCodeError
from fivebar.runtime.simulate import Trajectory
from fivebar.runtime.viewer import RunFormatError, Viewer, load_runs
from fivebar.runtime.viewer.page import DATA_SLOT, KINEMATICS_SLOT


@pytest.fixture(scope="module")
def robot():
    return Robot.default(backend="numpy")


def _log(robot, seconds=3.0, rate=1000.0, batch=1) -> Trajectory:
    t = np.arange(int(round(seconds * rate)) + 1) / rate
    q0 = np.array(robot.parameters.calibration_pose)
    q = q0 + np.outer(np.sin(t), [-0.3, 0.4])
    q = np.repeat(q[:, None, :], batch, axis=1) + 0.01 * np.arange(batch)[None, :, None]
    return Trajectory(t, q if batch > 1 else q[:, 0], np.zeros_like(q if batch > 1 else q[:, 0]),
                      np.zeros_like(q if batch > 1 else q[:, 0]))


def _data(html: str) -> dict:
    m = re.search(r'<script id="fivebar-data" type="application/json">(.*?)</script>', html, re.S)
    return json.loads(m.group(1))


def _f32(b64: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(b64), dtype="<f4")


def test_the_page_is_self_contained(robot, tmp_path):
    log = tmp_path / "run.csv"
    _log(robot).save(log)
    html = robot.view([log]).html
    assert html.startswith("<!DOCTYPE html>")
    assert KINEMATICS_SLOT not in html and DATA_SLOT not in html and "@FIVEBAR_" not in html
    assert "://" not in html, "an external URL (the page must open from disk, offline)"
    assert not re.search(r"<(script|link|img|iframe)[^>]*\b(src|href)\s*=", html, re.I)
    assert "FivebarKinematics" in html and "function inverse_kinematics(" in html  # the generated file, inlined
    assert html.count("</script>") == 3


def test_the_page_inlines_the_kinematics_of_the_robots_variant():
    html = Robot.default(backend="numpy", model="thesis").view().html
    assert 'var VARIANT = "thesis";' in html and 'var VARIANT = "physical";' not in html
    assert '"variant":"thesis"' in html


def test_a_3_s_run_at_the_board_rate_fits_in_2_mb(robot, tmp_path):
    # make demo's rig logs hold a batch of set-points: three 3 s runs at 1 kHz.
    log = tmp_path / "rig_horizontal_thesis.csv"
    _log(robot, 3.0, robot.parameters.sample_rate, batch=3).save(log)
    path = robot.view([log]).save(tmp_path / "view.html")
    size = path.stat().st_size
    assert size <= 2_000_000, f"{size / 1e6:.2f} MB"
    assert len(_data(path.read_text())["runs"]) == 3


def test_run_data_are_the_logged_angles(robot, tmp_path):
    traj = _log(robot, 1.0, 1000.0, batch=2)
    log = tmp_path / "rig.csv"
    traj.save(log)
    data = _data(robot.view([log]).html)
    assert [r["name"] for r in data["runs"]] == ["rig [0]", "rig [1]"]
    for k, run in enumerate(data["runs"]):
        assert run["n"] == 1001 and run["duration"] == pytest.approx(1.0)
        q = _f32(run["q"]).reshape(-1, 2)
        np.testing.assert_allclose(q, traj.q[:, k], rtol=2e-7, atol=0)  # float32, from the CSV's 9 digits
        np.testing.assert_allclose(_f32(run["t"]), traj.t, atol=1e-6)
    R = data["robot"]
    assert R["parameters"] == robot.parameters.vector() and R["assembly"] == robot.assembly
    assert R["working_mode"] == list(robot.working_mode)
    assert R["joint_limits"] == [[0.0, np.pi], [0.0, np.pi]]  # the emulated board's stops: no [limits]


def test_degrees_and_time_columns_of_a_hil_style_log(robot, tmp_path):
    f = tmp_path / "hil_log.csv"
    f.write_text("# angles logged by a HIL client\ntime,psi11_deg,psi21_deg\n0,150,30\n0.001,149.9,30.1\n0.002,149.8,30.2\n")
    (run,) = load_runs(f, robot)
    np.testing.assert_allclose(run.q[-1], np.radians([149.8, 30.2]))
    assert run.duration == pytest.approx(0.002)


def test_a_full_coordinate_log_keeps_its_passive_angles(robot, tmp_path):
    f = tmp_path / "crossing.csv"
    f.write_text("t_s,psi11_rad,psi21_rad,psi12_rad,psi22_rad\n0,2.5,0.6,-1.5,1.4\n0.01,2.4,0.7,-1.4,1.3\n")
    (run,) = load_runs(f, robot)
    np.testing.assert_allclose(run.qt, [[2.5, 0.6, -1.5, 1.4], [2.4, 0.7, -1.4, 1.3]])
    np.testing.assert_allclose(run.q, run.qt[:, :2])
    data = _data(robot.view([f]).html)["runs"][0]
    np.testing.assert_allclose(_f32(data["qt"]).reshape(-1, 4), run.qt, rtol=1e-7)


def test_a_drawing_trace_plays_the_robot_through_its_inverse_kinematics(robot, tmp_path):
    q = robot.parameters.calibration_pose + np.outer(np.linspace(0, 1, 50), [-0.2, 0.3])
    traced = robot.tool_position(q)
    target = traced + [0.0003, -0.0004]
    f = tmp_path / "trace.csv"
    rows = ["t,x_target,y_target,x,y,pen"] + [f"{k * 0.001:.6f},{target[k, 0]:.9f},{target[k, 1]:.9f},"
                                               f"{traced[k, 0]:.9f},{traced[k, 1]:.9f},1" for k in range(50)]
    f.write_text("\n".join(rows) + "\n")
    (run,) = load_runs(f, robot)
    assert run.kind == "drawing"
    np.testing.assert_allclose(run.q, q, atol=1e-8)
    data = _data(robot.view([f]).html)["runs"][0]
    np.testing.assert_allclose(_f32(data["error"]), 0.0005, rtol=1e-5)
    assert data["max_error"] == pytest.approx(0.0005, rel=1e-6)


@pytest.mark.parametrize("text, words", [
    ("a,b\n1,2\n", ["no time column", "a, b"]),
    ("t,psi11_rad\n0,1\n0.1,1\n", ["no run found", "psi21_rad"]),
    ("t,psi11_rad,psi21_rad\n0,1,2\n0.1,x,2\n", ["row 3", "psi11_rad", "not a number"]),
    ("t,psi11_rad,psi21_rad\n0.2,1,2\n0.1,1,2\n", ["time goes backwards"]),
    ("t,psi11_rad,psi21_rad\n0,1,2\n", ["at least two samples"]),
])
def test_a_file_that_is_no_run_is_refused_saying_what_is_accepted(robot, tmp_path, text, words):
    f = tmp_path / "bad.csv"
    f.write_text(text)
    with pytest.raises(RunFormatError) as err:
        load_runs(f, robot)
    assert isinstance(err.value, FivebarError)
    for w in words:
        assert w in str(err.value)


def test_jupyter_display_is_the_page_in_an_iframe(robot):
    page = robot.view()
    assert isinstance(page, Viewer) and page.runs == []
    shown = page._repr_html_()
    assert shown.startswith("<iframe srcdoc=") and "&lt;!DOCTYPE html&gt;" in shown and "<script" not in shown


def test_the_page_is_made_only_from_verified_generated_files(robot, monkeypatch):
    from fivebar.runtime import provenance
    from fivebar.runtime.viewer import page as page_module
    checked = []
    monkeypatch.setattr(page_module, "verify_generated", lambda name: checked.append(name))
    robot.view().html
    assert checked == ["js/viewer.html", "js/physical_kinematics.js"]
    # Made from other sources (a stale checkout): refused, saying what to do.
    monkeypatch.setattr(page_module, "verify_generated",
                        lambda name: provenance.verify_generated(name, current_hash="0" * 64))
    with pytest.raises(StaleGeneratedCodeError, match="make regenerate"):
        robot.view().html


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "fivebar.runtime.cli", *args], capture_output=True, text=True, timeout=300)


def test_cli_writes_the_page_and_refuses_bad_runs_in_one_line(robot, tmp_path):
    _log(robot, 0.5).save(tmp_path / "rig_x.csv")
    res = _cli("view", "--backend", "numpy", "--out", str(tmp_path / "v.html"), "--run", str(tmp_path))
    assert res.returncode == 0, res.stderr
    assert "wrote" in res.stdout and (tmp_path / "v.html").stat().st_size > 50_000
    assert len(_data((tmp_path / "v.html").read_text())["runs"]) == 1
    (tmp_path / "junk.csv").write_text("a,b\n1,2\n")
    res = _cli("view", "--backend", "numpy", "--out", str(tmp_path / "w.html"), "--run", str(tmp_path / "junk.csv"))
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "no time column" in res.stderr
    res = _cli("view", "--out", str(tmp_path / "missing" / "v.html"))
    assert res.returncode == 2 and "does not exist" in res.stderr
    assert not (tmp_path / "w.html").exists()


def test_the_descriptions_joint_limits_replace_the_boards(robot):
    import dataclasses
    limited = Robot(dataclasses.replace(robot.parameters, joint_limits=((0.5, 2.9), (-0.2, 1.6))), backend="numpy")
    R = _data(limited.view().html)["robot"]
    assert R["joint_limits"] == [[0.5, 2.9], [-0.2, 1.6]] and R["joint_limits_source"] == "the description's [limits]"


def test_the_docs_frame_times_are_what_the_committed_record_renders():
    from fivebar.runtime.viewer import benchdoc
    record = json.loads(benchdoc.RECORD.read_text(encoding="utf-8"))
    assert benchdoc.check() == []
    viewer = record["results"]["viewer_frames"]
    # Every kind of interaction is in the record and in the table, with its load.
    assert set(benchdoc.KIND_LABELS) <= set(viewer["kinds"])
    section = benchdoc.render(record)
    for name, label in benchdoc.KIND_LABELS.items():
        kind = viewer["kinds"][name]
        frames = kind["playback_frames"] if name == "playback" else kind["frames"]
        assert f"| {label} | {frames['p95_ms']:.1f} / {frames['max_ms']:.1f} |" in section
    assert viewer["page_bytes_3s_log_only"] <= 2_000_000 and viewer["console_errors"] == 0
    # A changed number is seen as stale.
    viewer["kinds"]["drag"]["frames"]["max_ms"] += 1.0
    assert benchdoc.render(record) not in benchdoc.DOC.read_text(encoding="utf-8")
