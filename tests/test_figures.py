"""The thesis's figures as matplotlib Figures (content, not pixels), and docs/rig.md generated."""
import json
from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")  # the tests pick the backend; fivebar.runtime.plots never does

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from fivebar.runtime import plots  # noqa: E402
from fivebar.runtime.demo import TABLE7, _kinematics, is_thesis_robot  # noqa: E402
from fivebar.runtime.units import mm_to_m  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _labels(ax):
    return [t.get_text() for t in ax.get_legend().get_texts()]


def test_plots_module_leaves_the_backend_alone():
    src = (ROOT / "runtime" / "plots.py").read_text()
    assert "matplotlib.use" not in src and "savefig" in src  # saving only in save()
    assert "plt.close" not in src


def test_configurations_draws_every_joint_and_is_not_clipped(robot):
    qts = [robot.inverse_kinematics(mm_to_m([x, y]), full=True) for x, y, *_ in TABLE7]
    fig = plots.configurations(robot, qts, [f"({x}, {y})" for x, y, *_ in TABLE7])
    assert isinstance(fig, Figure)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    assert len(axes) == 4
    for ax, (x, y, *_rest) in zip(axes, TABLE7):
        texts = " ".join(t.get_text() for t in ax.texts)
        for sym in ("psi_{11}", "psi_{21}", "psi_{12}", "psi_{22}"):
            assert sym in texts
        assert ax.get_xlabel() == "x (mm)" and ax.get_ylabel() == "y (mm)"
        # the tool point is drawn where Table 7 puts it, inside the axes
        star = [ln for ln in ax.lines if ln.get_marker() == "*"][0]
        assert star.get_xdata()[0] == pytest.approx(x, abs=0.01)
        assert star.get_ydata()[0] == pytest.approx(y, abs=0.01)
        x0, x1 = ax.get_xlim()
        y0, y1 = ax.get_ylim()
        for ln in ax.lines:
            assert np.all((ln.get_xdata() >= x0) & (ln.get_xdata() <= x1))
            assert np.all((ln.get_ydata() >= y0) & (ln.get_ydata() <= y1))
    assert "Fig. 39" in fig._suptitle.get_text()


def test_configurations_fit_a_bigger_robot(robot):
    import dataclasses
    from fivebar.runtime import Robot
    big = Robot(dataclasses.replace(robot.parameters, a12=0.2, a13=0.25, a22=0.16, a23=0.23), backend="numpy")
    assert not is_thesis_robot(big.parameters) and is_thesis_robot(robot.parameters)
    qt = big.full_coordinates(np.radians([120.0, 60.0]))
    fig = plots.configurations(big, [qt], ["big"])
    ax = fig.axes[0]
    tool = [ln for ln in ax.lines if ln.get_marker() == "*"][0]
    assert ax.get_ylim()[1] > tool.get_ydata()[0] > 300  # a 0.45 m arm, never clipped at 260 mm


def test_joint_responses_one_panel_per_joint():
    t = np.linspace(0, 1, 101)
    q = np.stack([np.radians(150 - 16.6 * (1 - np.exp(-10 * t))), np.radians(30 + 11.7 * (1 - np.exp(-10 * t)))], -1)
    fig = plots.joint_responses(t, q, np.radians([133.4, 41.7]), ["Table 13"], "Fig. 44: test")
    ax1, ax2 = fig.axes
    assert ax1.get_ylabel() == r"$\psi_{11}$ (°)" and ax2.get_ylabel() == r"$\psi_{21}$ (°)"
    assert ax1.get_xlabel() == "t (s)"
    assert _labels(ax1) == ["Table 13", "set-point 133.4°"]
    assert ax1.get_lines()[0].get_ydata()[0] == pytest.approx(150)
    # each joint on its own scale
    assert ax1.get_ylim() != ax2.get_ylim()


def test_model_vs_rig_overlays_and_shows_the_error():
    t = np.linspace(0, 1.5, 151)
    sp = np.radians([90.0, 90.0])
    model = sp + np.radians([60.0, -60.0]) * np.exp(-10 * t)[:, None]
    rig = sp - np.radians([-0.56, 0.41]) + np.radians([60.0, -60.0]) * np.exp(-8 * t)[:, None]
    fig = plots.model_vs_rig(t, model, t, rig, sp, "Fig. 46: test", thesis_error_deg=(-0.16, 0.54), readout=(1.4, 1.5))
    assert len(fig.axes) == 4
    top, bottom = fig.axes[0], fig.axes[2]
    assert top.get_ylabel() == r"$\psi_{11}$ (°)" and bottom.get_ylabel() == r"error $\psi_{11}$ (°)"
    assert len(top.get_lines()) == 3  # model, rig, set-point
    labels = _labels(bottom)
    assert labels[0] == "model" and labels[1] == "rig (final -0.56°)"
    assert "Table 15" in labels[2] or "thesis" in labels[2]
    lo, hi = bottom.get_ylim()
    assert lo < -0.56 and hi > -0.16 and hi - lo < 5  # zoomed on the steady state, both errors visible
    assert fig._suptitle.get_text() == "Fig. 46: test"


def test_ultimate_gain_runs_names_each_gain():
    t = np.linspace(0, 1, 1001)
    resp = [np.stack([np.sin(2 * np.pi * t / 0.04) * a for a in (0.5, 1, 2)], -1) * 1e-2 for _ in range(2)]
    fig = plots.ultimate_gain_runs(t, resp, [0.0, 0.0], [[1, 2, 3], [1, 2, 3]], [2.0, 2.0], [0.04, 0.04],
                                   thesis=[(1.0, 0.04), (2.15, 0.04)])
    for ax in fig.axes:
        assert len(ax.get_lines()) == 4
        assert "K_{cr}" in ax.get_title() and "thesis" in ax.get_title()
        assert len(_labels(ax)) == 4


def test_save_writes_png_and_svg(tmp_path):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    paths = plots.save(fig, tmp_path / "fig")
    assert [p.suffix for p in paths] == [".png", ".svg"]
    assert all(p.stat().st_size > 1000 for p in paths)
    assert (tmp_path / "fig.svg").read_text().lstrip().startswith("<?xml")


def test_demo_kinematics_stage_writes_fig39(robot, tmp_path):
    written = []
    rows = _kinematics(robot, tmp_path, lambda text: None, True, written)
    assert written == ["fig39_configurations.png", "fig39_configurations.svg"]
    assert len(rows) == 7 + 4


# --- docs/rig.md is generated from docs/rig_summary.json --------------------------------------

def _summary():
    return json.loads((ROOT / "docs" / "rig_summary.json").read_text())


def test_rig_doc_is_what_the_committed_summary_gives():
    pytest.importorskip("jinja2", reason="jinja2 is not installed (pip install -e '.[test]', or make venv)")
    from fivebar.runtime.rigdoc import render_rig_doc
    assert (ROOT / "docs" / "rig.md").read_text() == render_rig_doc(_summary()), \
        "docs/rig.md is stale: run `python -m fivebar.runtime.rigdoc` (after make demo: --from out/demo/summary.json)"


def test_committed_summary_matches_todays_description(robot):
    """The summary the docs quote was made with the description's current rig parameters."""
    s = _summary()
    P = robot.parameters
    d = s["description"]
    assert d["rig.coulomb"]["value"] == list(P.coulomb)
    assert d["rig.stiction"]["value"] == list(P.stiction)
    assert d["rig.viscous"]["value"] == list(P.viscous)
    assert d["rig.rotor_inertia"]["value"] == P.rotor_inertia
    assert d["rig.rotor_inertia"]["assumed"] is True  # nobody measured it
    assert d["drive.gear_ratio"]["assumed"] is False


def test_committed_stability_report_is_todays(robot):
    from fivebar.runtime import Robot
    from fivebar.runtime.stability import spectral_radius
    from fivebar.runtime.tuning import TABLE12_GAINS, TABLE13_GAINS
    s = _summary()
    tuned = s["tuning"]["fine_tuned"]
    gains = {"table13": TABLE13_GAINS, "table12": TABLE12_GAINS, "tuned": (tuned["kp"], tuned["ki"], tuned["kd"])}
    vertical = Robot.default(backend="c", gravity=(0.0, -9.81))
    poses = {(e["mounting"], tuple(e["pose_deg"])) for e in s["stability"]}
    assert ("horizontal", (90.0, 90.0)) in poses and ("vertical", (145.0, 35.0)) in poses
    assert len(s["stability"]) == 3 * len(poses)
    for e in s["stability"]:
        rob = robot if e["mounting"] == "horizontal" else vertical
        rho = spectral_radius(rob, np.radians(e["pose_deg"]), gains[e["gains"]])
        assert e["spectral_radius"] == pytest.approx(rho, abs=1e-4)
        assert e["stable_without_friction"] is (rho < 1)
        # the demo's own frictionless rig run agrees with the verdict
        ptp = max(e["frictionless_rig_tail_peak_to_peak_deg"])
        assert (ptp > 0.05) if rho > 1 else (ptp < 0.005)


def test_demo_kinematics_for_another_robot_has_no_thesis_columns(robot, tmp_path):
    import dataclasses
    from fivebar.runtime import Robot
    other = Robot(dataclasses.replace(robot.parameters, a13=0.130, a23=0.120), backend="numpy")
    written = []
    rows = _kinematics(other, tmp_path, lambda text: None, False, written)
    assert "fig39_configurations.png" in written
    assert rows and all("thesis_deg" not in r and "thesis_mm" not in r for r in rows)
    # each configuration is the inverse kinematics of its own tool point
    for r in rows:
        got = other.tool_position(np.radians(r["fivebar_deg"][:2]))
        assert np.allclose(got * 1e3, r["tool_mm"], atol=1e-3)


def test_the_demo_run_behind_the_docs_wrote_every_figure():
    """docs/rig_summary.json records the files the demo saved: figs 39, 42-44, 46-51, PNG and SVG."""
    stems = ["fig39_configurations", "fig42_ultimate_gain", "fig43_ziegler_nichols", "fig44_fine_tuned",
             "fig46_rig_90_90", "fig47_rig_120_60", "fig48_rig_145_35", "fig49_rig_148_32",
             "fig50_vertical_90_90", "fig51_vertical_145_35"]
    assert _summary()["figures"] == sorted(f"{s}.{ext}" for s in stems for ext in ("png", "svg"))
