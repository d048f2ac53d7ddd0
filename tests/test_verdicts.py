"""The misreadings tried before a table row is called "not reproduced" (derive/appendix/verdicts.py)."""
import numpy as np
import pytest

pytest.importorskip("sympy", reason="sympy is not installed (pip install -e '.[test]', or make venv)")

from fivebar.derive.appendix.verdicts import table6_hypotheses, table7_hypotheses  # noqa: E402
from fivebar.runtime.units import m_to_mm, mm_to_m  # noqa: E402


def test_a_good_row_is_reproduced_as_printed(robot):
    h = table6_hypotheses(robot.parameters, (90, 90), (79.04, 229.32))
    assert h["best"][0]["reading"] == "as printed"
    assert h["best"][0]["distance_mm"] < 0.01
    assert h["tried"] > 100


def test_swapped_angles_are_found(robot):
    """A row printed with its angles swapped: the search names the swap."""
    x, y = m_to_mm(robot.tool_position(np.radians([120.0, 60.0])))
    h = table6_hypotheses(robot.parameters, (60, 120), (x, y))
    assert any(r["reading"] == "angles swapped" for r in h["reproduced_by"])


def test_mirrored_point_and_digit_typo_are_found(robot):
    x, y = m_to_mm(robot.tool_position(np.radians([105.0, 75.0])))
    assert any("printed as (y, x)" in r["reading"] for r in table6_hypotheses(robot.parameters, (105, 75), (y, x))["reproduced_by"])
    typo = table6_hypotheses(robot.parameters, (150, 75), (x, y))  # 105 misprinted as 150
    assert any(r["reading"] == "typo psi11 150 -> 105" for r in typo["reproduced_by"])


def test_table6_row7_is_reproduced_by_no_reading(robot):
    h = table6_hypotheses(robot.parameters, (211, 111), (51.35, 193.87))
    assert not h["reproduced_by"]
    assert h["best"][0]["distance_mm"] > 1.0


def test_table7_closure_gap(robot):
    good = table7_hypotheses(robot.parameters, (50, 170), (127.99, 48.24, -95.92, 83.73))
    assert np.abs(good["closure_gap_mm"]).max() < 0.03  # the table's rounding
    assert good["reproduced_by"]
    bad = table7_hypotheses(robot.parameters, (22, 192), (132.91, 67.38, -89.58, 63.93))
    assert np.abs(bad["closure_gap_mm"]).max() > 1.0
    assert not bad["reproduced_by"]
    # a consistent configuration printed for the other working mode is found
    qt = np.degrees(robot.inverse_kinematics(mm_to_m([50.0, 170.0]), working_mode=(1, 1), full=True))
    other = table7_hypotheses(robot.parameters, (50, 170), qt.round(4))
    assert any(r["reading"].startswith("working mode (+1, +1)") for r in other["reproduced_by"])
