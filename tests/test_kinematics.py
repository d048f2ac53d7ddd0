"""Kinematics against the thesis's tables, an independent geometry and round trips."""
import itertools

import numpy as np
import pytest

from fivebar.runtime import ClosureError, Robot, UnreachableError
from fivebar.runtime.units import deg_to_rad, m_to_mm, mm_to_m, rad_to_deg

from reference import ReferenceModel, sample_states

# Table 6 as printed: (psi11 deg, psi21 deg) -> (x mm, y mm).
TABLE6 = [
    (85, 0, 145.33, 119.38), (148, 32, 43.33, 109.67), (145, 35, 43.57, 121.11),
    (120, 60, 48.30, 196.14), (105, 75, 56.73, 222.70), (90, 90, 79.04, 229.32),
    (211, 111, 51.35, 193.87),
]
# Table 7 as printed: (x mm, y mm) -> (psi11, psi21, psi12, psi22) deg. The x and y
# columns are swapped: fig. 39's captions give (x = 50, y = 170) for the first row.
TABLE7 = [
    (170, 50, 127.99, 48.24, -95.92, 83.73), (101, 43, 150.31, 29.94, -132.87, 125.90),
    (146, 74, 121.72, 30.31, -100.94, 98.96), (192, 22, 132.91, 67.38, -89.58, 63.93),
]


@pytest.mark.parametrize("row", TABLE6[:6], ids=lambda r: f"{r[0]}-{r[1]}")
def test_table6_self_consistent_rows_within_0_01_mm(robot, row):
    got = m_to_mm(robot.tool_position(deg_to_rad(row[:2])))
    assert np.abs(got - np.array(row[2:])).max() < 0.01


def test_table6_row7_is_not_reproducible(robot):
    """(211, 111) deg does not give (51.35, 193.87) mm in any assembly mode: that point is
    reached at (119.45, 57.92) deg instead (a misprint of the angles, not of b)."""
    q = deg_to_rad([211, 111])
    target = np.array([51.35, 193.87])
    for assembly in (1, -1):
        r = Robot(robot.parameters, backend="c", assembly=assembly)
        assert np.abs(m_to_mm(r.tool_position(q)) - target).max() > 10
    q_true = robot.inverse_kinematics(mm_to_m(target))
    assert np.allclose(rad_to_deg(q_true), [119.45, 57.92], atol=0.01)


@pytest.mark.parametrize("row", TABLE7[:3], ids=lambda r: f"{r[0]}-{r[1]}")
def test_table7_rows_within_0_01_deg(robot, row):
    x, y = row[1], row[0]  # swapped columns, as fig. 39 shows
    got = rad_to_deg(robot.inverse_kinematics(mm_to_m([x, y]), full=True))
    assert np.abs(got - np.array(row[2:])).max() < 0.01


def test_table7_row4_passive_angles_do_not_close(robot):
    """Row 4's active angles reproduce; its printed passive angles violate the closure."""
    x, y = 22, 192
    row = TABLE7[3]
    got = rad_to_deg(robot.inverse_kinematics(mm_to_m([x, y]), full=True))
    assert np.abs(got[:2] - np.array(row[2:4])).max() < 0.01
    assert np.abs(got[2:] - np.array(row[4:6])).max() > 0.3
    lam = np.asarray(_closure_residual(robot.parameters, deg_to_rad(row[2:])))
    assert np.hypot(*lam) > 1e-4  # more than 0.1 mm apart


def _closure_residual(P, qt):
    e1 = np.array([P.a11 + P.a12 * np.cos(qt[0]) + P.a13 * np.cos(qt[0] + qt[2]),
                   P.a12 * np.sin(qt[0]) + P.a13 * np.sin(qt[0] + qt[2])])
    e2 = np.array([P.a21 + P.a22 * np.cos(qt[1]) + P.a23 * np.cos(qt[1] + qt[3]),
                   P.a22 * np.sin(qt[1]) + P.a23 * np.sin(qt[1] + qt[3])])
    return e1 - e2


@pytest.mark.parametrize("assembly", [1, -1])
def test_passive_angles_match_independent_geometry(robot, rng, assembly):
    r = Robot(robot.parameters, backend="c", assembly=assembly)
    ref = ReferenceModel(r.parameters)
    q, _, _ = sample_states(r, 300, rng, min_sing=1e-3)
    qt = r.full_coordinates(q)
    assert np.allclose(qt[:, :2], q, rtol=0, atol=0)
    expected = np.array([ref.passive_angles(qi, assembly) for qi in q])
    assert np.abs(qt[:, 2:] - expected).max() < 1e-9
    assert np.abs(np.array([_closure_residual(r.parameters, x) for x in qt])).max() < 1e-14
    tools = np.array([ref.tool(qi, assembly) for qi in q])
    assert np.abs(r.tool_position(q) - tools).max() < 1e-12


@pytest.mark.parametrize("working", list(itertools.product((1, -1), (1, -1))))
def test_fk_of_ik_round_trip_on_a_dense_grid(robot, working):
    xs, ys = np.meshgrid(np.linspace(-0.25, 0.25, 401), np.linspace(-0.25, 0.30, 441))
    pts = np.stack([xs.ravel(), ys.ravel()], axis=-1)
    qt, asm = robot.inverse_kinematics_with_assembly(pts, working_mode=working, masked=True)
    ok = ~np.ma.getmaskarray(qt)[:, 0]
    assert ok.sum() > 20000  # the grid covers a real part of the workspace
    for a in (1, -1):
        sel = ok & (np.ma.getdata(asm) == a)
        if not sel.any():
            continue
        Q = np.ma.getdata(qt)[sel]
        r = Robot(robot.parameters, backend="c", assembly=a)
        back = r.tool_position(Q[:, :2])
        assert np.abs(back - pts[sel]).max() < 1e-9
        # The passive angles from IK are the forward closure's too.
        assert np.abs(r.full_coordinates(Q[:, :2]) - Q).max() < 1e-7
    # Unreachable points are refused, one by one, with the point in the error.
    bad = pts[~ok][0]
    with pytest.raises(UnreachableError) as info:
        robot.inverse_kinematics(bad, working_mode=working)
    assert np.allclose(info.value.configuration, bad)


def test_ik_batch_raises_unreachable_with_configuration(robot):
    pts = np.array([[0.05, 0.17], [0.5, 0.5], [0.043, 0.101]])
    with pytest.raises(UnreachableError) as info:
        robot.inverse_kinematics(pts)
    assert info.value.index == (1,)
    assert np.allclose(info.value.configuration, [0.5, 0.5])


def test_outside_workspace_raises_closure_error_not_nan(robot):
    # Elbows pointing apart: the distal links cannot bridge the gap.
    q = np.array([[np.pi / 2, np.pi / 2], [np.pi, 0.0]])
    with pytest.raises(ClosureError) as info:
        robot.tool_position(q)
    assert info.value.index == (1,) and np.allclose(info.value.configuration, [np.pi, 0.0])


@pytest.mark.parametrize("bad, message", [
    ([1.0], r"shape \(\.\.\., 2\)"),
    ([[1.0, 2.0, 3.0]], r"shape \(\.\.\., 2\)"),
    ([np.nan, 1.0], "must be finite"),
    ("abc", "must be an array of numbers"),
])
def test_bad_inputs_are_named(robot, bad, message):
    with pytest.raises(ValueError, match=message):
        robot.tool_position(bad)


def test_modes_are_validated(robot):
    with pytest.raises(ValueError, match="assembly must be"):
        Robot(robot.parameters, backend="numpy", assembly=0)
    with pytest.raises(ValueError, match="working_mode"):
        robot.inverse_kinematics([0.05, 0.17], working_mode=(1, 2))


def test_dh_product_is_eq_4_9():
    import sympy as sp
    from fivebar.derive import kinematics as k
    for i in (1, 2):
        assert sp.simplify(k.chain_end(i) - k._chain_end_direct(i)) == sp.zeros(2, 1)
    # eta's Jacobian has the k_ij of eq 5.55 in its first two rows and [I 0] below.
    J = k.eta_jacobian()
    assert J[2:, :] == sp.Matrix([[1, 0, 0, 0], [0, 1, 0, 0]])


def test_cli_speaks_degrees_and_millimetres(capsys):
    from fivebar.runtime.cli import main
    assert main(["fk", "90", "90", "--backend", "numpy"]) == 0
    assert "x = 79.043 mm, y = 229.317 mm" in capsys.readouterr().out
    assert main(["ik", "50", "170", "--backend", "numpy"]) == 0
    assert "psi11 = 127.991 deg" in capsys.readouterr().out
    assert main(["ik", "500", "0", "--backend", "numpy"]) == 2
    assert "(500, 0) mm: tool point unreachable" in capsys.readouterr().err
