"""Identification end to end on the emulated rig (fivebar.runtime.identification).

The targets scenario (runtime/identification/targets.py: a 'real' robot 10-50 % off the
nominal in masses, I23, rotor inertia and friction; 20 s at 1 kHz through the emulated Q4
with the rig's DAC and encoder quantisation) is run once; the identified values are
compared with the true ones, a held-out trajectory is replayed on the identified
description, and bad logs are refused with LogError.
"""
from __future__ import annotations

import csv
import json
import shutil

import numpy as np
import pytest

from fivebar.runtime import FivebarError, Robot
from fivebar.runtime.identification import LogError, read_log
from fivebar.runtime.identification.targets import measure


@pytest.fixture(scope="module")
def record():
    return measure(iterations=150, ideal=False, vertical=False, coverage=False, rotor=True)


def test_condition_number_of_the_excitation(record):
    assert record["condition_number_design"] <= 100
    assert record["condition_number_fit"] <= 100


def test_well_excited_base_parameters_within_2_percent(record):
    q = record["quantised"]
    well = [n for n, v in q.items() if v["truth"] != 0 and v["std"] <= 0.01 * abs(v["truth"])
            and not n.startswith(("viscous", "coulomb"))]
    assert {"zz12R+rotor", "mx13R", "zz13R", "zz22R+rotor"} <= set(well)
    for n in well:
        assert abs(q[n]["relative_error"]) <= 0.02, (n, q[n])


def test_friction_within_5_percent_and_the_intervals(record):
    q = record["quantised"]
    for n in ("viscous_1", "viscous_2", "coulomb_1", "coulomb_2"):
        assert abs(q[n]["relative_error"]) <= 0.05, (n, q[n])
    # The stated intervals (statistical sigma plus the processing's systematic term) hold
    # the truth: every true value within 3 sigma.
    z = np.array([abs(v["z"]) for v in q.values()])
    assert z.max() <= 3.0, q


def test_intervals_cover_the_truth_for_another_robot_mounted_vertically():
    """Coverage off the record's scenario: the other 'real' robot of TRUTHS, gravity in the
    plane (eleven base parameters), another excitation, the true rig's start pose a fraction
    of a count off. The intervals must hold the truth -- and stay narrow enough to mean
    something (well-excited ones at most 1 %)."""
    from fivebar.runtime.identify import VERTICAL_GRAVITY
    from fivebar.runtime.identification.targets import _scenario, nominal_and_truth
    nominal, truth = nominal_and_truth(variant=1, gravity=VERTICAL_GRAVITY)
    # (Seeds 0 and 1 of this robot, vertical, take it to a stop: docs/identification.md.)
    run = _scenario(nominal, truth, seed=2, iterations=150, q0_offset_counts=(0.3, -0.4), holdout_run=False)
    p = run["parameters"]
    assert {"mx12R", "mx22R", "my12", "my22"} <= set(p) and len(p) == 15
    z = np.array([abs(v["z"]) for v in p.values()])
    assert z.max() <= 3.0, p
    for n in ("zz12R+rotor", "mx13R", "mx12R"):
        assert p[n]["std"] <= 0.01 * abs(p[n]["truth"]), (n, p[n])
    for n, v in p.items():
        if v["truth"] and v["std"] <= 0.01 * abs(v["truth"]):
            assert abs(v["relative_error"]) <= 0.02, (n, v)
    for n in ("viscous_1", "viscous_2", "coulomb_1", "coulomb_2"):
        assert abs(p[n]["relative_error"]) <= 0.05, (n, p[n])


def test_identified_description_reproduces_a_held_out_trajectory(record):
    assert record["holdout_trajectory_counts_rms"]["identified"] <= 2.0
    # ... and it means something: the nominal description does not.
    assert record["holdout_trajectory_counts_rms"]["nominal"] > 2 * record["holdout_trajectory_counts_rms"]["identified"]


def test_the_rotor_inertia_from_a_run_with_the_links_detached(record):
    """The lab's protocol for what the assembled robot cannot separate: the drives excited
    with the links off give N^2 J_m per joint; taken out of the assembled fit, they leave
    the proximal links' zz12R and zz22R alone, and the description carries the rotor."""
    r = record["rotor_protocol"]
    assert r["condition_number_design"] <= 100
    for n, v in r["detached"].items():
        assert abs(v["relative_error"]) <= 0.05 and abs(v["z"]) <= 3.0, (n, v)
    ri = r["rotor_inertia"]
    assert abs(ri["relative_error"]) <= 0.05 and ri["in_description"] == ri["identified"]
    assert abs(ri["nominal"] / ri["truth"] - 1) > 0.2  # the nominal's was 30 % off
    sep = r["separated"]
    assert "zz12R+rotor" not in sep and "zz22R+rotor" not in sep
    for n in ("zz12R", "zz22R"):
        assert abs(sep[n]["relative_error"]) <= 0.02 and abs(sep[n]["z"]) <= 3.0, (n, sep[n])


def test_rotor_inertia_shares_the_proximal_links_column():
    """Why the rotor inertia is identified grouped: its column is zz12R's (and zz22R's)."""
    from fivebar.runtime.identification.excitation import identification_columns
    robot = Robot.default(backend="numpy")
    q = np.array([[2.4, 0.7], [2.0, 1.1], [1.8, 0.5]])
    qd, qdd = np.array([[0.3, -0.2]] * 3), np.array([[1.5, 2.5], [-3.0, 1.0], [0.5, -0.7]])
    W = identification_columns(robot, q, qd, qdd)
    k1, k2 = robot.base_parameter_names.index("zz12R"), robot.base_parameter_names.index("zz22R")
    rotor1 = np.zeros((3, 2)); rotor1[:, 0] = qdd[:, 0]
    rotor2 = np.zeros((3, 2)); rotor2[:, 1] = qdd[:, 1]
    np.testing.assert_allclose(W[..., k1], rotor1, rtol=1e-14)
    np.testing.assert_allclose(W[..., k2], rotor2, rtol=1e-14)


# --- the CLI and bad logs ---------------------------------------------------------------------

@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    """fivebar excite (10 s) and fivebar identify, on the embedded description's emulated rig."""
    from fivebar.runtime.cli import main
    from fivebar.runtime.identification import description_toml
    from fivebar.runtime.identification.targets import nominal_and_truth
    tmp = tmp_path_factory.mktemp("ident")
    nominal, truth = nominal_and_truth()
    (tmp / "nominal.toml").write_text(description_toml(nominal, {}, nominal))
    (tmp / "truth.toml").write_text(description_toml(truth, {}, nominal))
    log = tmp / "run.csv"
    assert main(["excite", "--robot", str(tmp / "nominal.toml"), "--emulate", str(tmp / "truth.toml"),
                 "--out", str(log), "--duration", "10", "--board", "q8_usb"]) == 0
    assert main(["identify", str(log), "--robot", str(tmp / "nominal.toml"), "--out", str(tmp / "out")]) == 0
    return tmp


def test_cli_writes_a_loadable_description_and_the_report(cli_run):
    out = cli_run / "out"
    data = json.loads((out / "identified.json").read_text())
    assert {"zz12R+rotor", "viscous_1", "coulomb_2"} <= set(data["quantities"])
    for q in data["quantities"].values():
        assert np.isfinite(q["value"]) and np.isfinite(q["std"]) and q["unit"]
    assert np.isfinite(data["holdout_rms_nm"]).all() and data["condition_number"] > 1
    # The rotor inertia is marked grouped, and the description's split says it assumes.
    assert data["quantities"]["zz12R+rotor"]["grouped"]["of"] == ["zz12R", "gear_ratio**2*rotor_inertia"]
    assert "grouped" not in data["quantities"]["zz13R"]
    assert "an assumption, not a measurement" in (out / "identified.toml").read_text().splitlines()[1]
    assert set(data["settings"]) >= {"statistical_std", "processing_std"}
    robot = Robot.from_file(out / "identified.toml", backend="numpy")
    beta = dict(zip(robot.base_parameter_names, robot.base_parameters()))
    n2j = robot.parameters.gear_ratio**2 * robot.parameters.rotor_inertia
    assert beta["zz12R"] + n2j == pytest.approx(data["quantities"]["zz12R+rotor"]["value"], rel=1e-5)
    assert beta["zz13R"] == pytest.approx(data["quantities"]["zz13R"]["value"], rel=1e-5)
    assert robot.parameters.coulomb[0] == data["quantities"]["coulomb_1"]["value"]
    assert (out / "torque.png").stat().st_size > 1000 and (out / "report.md").exists()
    side = json.loads((cli_run / "run.json").read_text())
    assert side["board"] == "q8_usb" and side["counts_per_rev"] == 4096 and side["description"]["toml"]


def _rewrite(src, dst, fn):
    rows = list(csv.reader(open(src)))
    rows = fn(rows)
    with open(dst, "w", newline="") as fh:
        csv.writer(fh).writerows(rows)
    shutil.copy(src.with_suffix(".json"), dst.with_suffix(".json"))
    return dst


@pytest.mark.parametrize("name, edit, fragment", [
    ("columns", lambda r: [["t", "v1", "v2", "c1", "c2"]] + r[1:], "columns must be t, volts_1"),
    ("short", lambda r: r[:500], "too short"),
    ("nan", lambda r: r[:100] + [[r[100][0], "nan", *r[100][2:]]] + r[101:], "must be finite"),
    ("constant", lambda r: [r[0]] + [[x[0], x[1], x[2], "7", x[4]] for x in r[1:]], r"counts_1 is \(nearly\) constant"),
    ("fraction", lambda r: r[:10] + [[r[10][0], r[10][1], r[10][2], "3.5", r[10][4]]] + r[11:], "whole number"),
    ("time", lambda r: r[:50] + r[51:], "not uniform"),
])
def test_bad_logs_are_refused_with_a_clear_error(cli_run, tmp_path, name, edit, fragment):
    bad = _rewrite(cli_run / "run.csv", tmp_path / f"{name}.csv", edit)
    with pytest.raises(LogError, match=fragment):
        read_log(bad)


def test_a_log_of_another_resolution_and_a_missing_sidecar(cli_run, tmp_path):
    from fivebar.runtime.identification import identify_log
    bad = tmp_path / "other.csv"
    shutil.copy(cli_run / "run.csv", bad)
    side = json.loads((cli_run / "run.json").read_text())
    side["counts_per_rev"] = 1024
    bad.with_suffix(".json").write_text(json.dumps(side))
    with pytest.raises(LogError, match="1024 counts per revolution"):
        identify_log(bad, tmp_path / "o", Robot.from_file(cli_run / "nominal.toml", backend="numpy"))
    lone = tmp_path / "lone.csv"
    shutil.copy(cli_run / "run.csv", lone)
    with pytest.raises(LogError, match="sidecar"):
        read_log(lone)


def test_cli_bad_log_is_one_line(cli_run, tmp_path, capsys):
    from fivebar.runtime.cli import main
    bad = _rewrite(cli_run / "run.csv", tmp_path / "short.csv", lambda r: r[:300])
    assert main(["identify", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "too short" in err[0]
    assert issubclass(LogError, FivebarError)
