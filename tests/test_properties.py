"""Property-based tests (hypothesis) of the kinematics: FK(IK(p)) = p and IK(FK(q)) = q over
the workspace, in every assembly and working mode; IK never returns another mode."""
import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis", reason="hypothesis is not installed (pip install -e '.[test]', or make venv)")
from hypothesis import HealthCheck, assume, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from fivebar.runtime import ClosureError, Robot, SingularityError, UnreachableError  # noqa: E402

MODES = [(a, (w1, w2)) for a in (1, -1) for w1 in (1, -1) for w2 in (1, -1)]
_ROBOTS = {}


def robot_for(assembly, working):
    key = (assembly, working)
    if key not in _ROBOTS:
        _ROBOTS[key] = Robot.default(backend="c", assembly=assembly, working_mode=working)
    return _ROBOTS[key]


def sing(robot, q):
    qt = robot.full_coordinates(q)
    return float(np.sin(qt[1] + qt[3] - qt[0] - qt[2]))


angles = st.floats(min_value=-np.pi, max_value=np.pi, allow_nan=False, allow_infinity=False)
coords = st.floats(min_value=-0.30, max_value=0.30, allow_nan=False, allow_infinity=False)
modes = st.sampled_from(MODES)
common = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])


@common
@given(modes, coords, coords)
def test_fk_of_ik_is_the_point_in_the_robots_modes(mode, x, y):
    assembly, working = mode
    robot = robot_for(assembly, working)
    p = np.array([x, y])
    try:
        qt = robot.inverse_kinematics(p, full=True)
    except UnreachableError as exc:
        assert np.allclose(exc.configuration, p)
        return
    # The solution is in the robot's assembly mode and maps back onto the point.
    assert np.allclose(robot.tool_position(qt[:2]), p, atol=1e-9)
    assert np.allclose(robot.full_coordinates(qt[:2]), qt, atol=1e-7)
    _, asm = robot.inverse_kinematics_with_assembly(p)
    assert int(asm) == assembly


@common
@given(modes, angles, angles)
def test_ik_of_fk_gives_the_angles_back_in_their_working_mode(mode, q11, q21):
    assembly, _ = mode
    base = robot_for(assembly, (1, 1))
    q = np.array([q11, q21])
    try:
        p = base.tool_position(q)
        s = sing(base, q)
    except (ClosureError, SingularityError):
        return
    assume(abs(s) > 1e-3)
    qt = base.full_coordinates(q)
    # The working mode of each chain at this configuration: the side of its elbow.
    hits = 0
    for w in ((1, 1), (1, -1), (-1, 1), (-1, -1)):
        robot = robot_for(assembly, w)
        try:
            back = robot.inverse_kinematics(p, full=True)
        except UnreachableError:
            continue
        assert np.allclose(robot.tool_position(back[:2]), p, atol=1e-9)
        d = np.angle(np.exp(1j * (back - qt)))
        if np.abs(d).max() < 1e-6:
            hits += 1
    assert hits == 1  # exactly one working mode gives these angles back
