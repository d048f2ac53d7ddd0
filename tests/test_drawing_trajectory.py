"""Time law, joint set-points and the drive check of a drawing plan."""
import numpy as np
import pytest

from fivebar.runtime import Robot
from fivebar.runtime.drawing.dxf import DrawingError
from fivebar.runtime.drawing.fit import fit_drawing
from fivebar.runtime.drawing.trajectory import Limits, plan


@pytest.fixture(scope="module")
def robot():
    return Robot.default()


@pytest.fixture(scope="module")
def square(robot):
    sq = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]], float)
    tr, _ = fit_drawing(robot, sq, scale=0.02)
    return tr.apply(sq)


def _dist_to_polyline(p, poly):
    a, b = poly[:-1], poly[1:]
    ab = b - a
    t = np.clip(np.einsum("kij,ij->ki", p[:, None] - a, ab) / np.einsum("ij,ij->i", ab, ab), 0, 1)
    d = np.linalg.norm(p[:, None] - (a + t[..., None] * ab), axis=2)
    return d.min(axis=1)


def test_limits_respected_and_path_followed(robot, square):
    lim = Limits(speed=0.02, accel=0.2)
    p = plan(robot, [square], lim)
    dt = p.dt
    v = np.diff(p.xy, axis=0) / dt
    speed = np.hypot(*v.T)
    assert speed.max() <= lim.speed * (1 + 1e-6)
    drawing = p.pen[1:] == 1
    # Tangential acceleration along the strokes (speed changes) within the limit, one-sample corners aside.
    dv = np.diff(speed) / dt
    assert np.quantile(np.abs(dv[drawing[1:]]), 0.99) <= lim.accel * 1.01
    # Every pen-down sample lies on the square; the drawing starts and ends at rest at its corners.
    on = p.xy[p.pen == 1]
    assert _dist_to_polyline(on, square).max() < 1e-9
    first = np.argmax(p.pen == 1)
    np.testing.assert_allclose(p.xy[first - 1], square[0], atol=1e-12)
    assert speed[first - 1] < 1e-9 or speed[first - 2] < lim.speed * 0.1
    # The corners are nearly stopped at (junction rule): the speed dips at each of the four corners.
    k_corner = [np.argmin(np.linalg.norm(p.xy - c, axis=1)) for c in square[1:4]]
    assert all(speed[k] < 0.2 * lim.speed for k in k_corner)
    # Joint set-points: the forward kinematics gives back the targets; starts at the calibration pose.
    np.testing.assert_allclose(robot.tool_position(p.q), p.xy, atol=1e-9)
    np.testing.assert_allclose(p.q[0], robot.parameters.calibration_pose)
    assert np.all(np.abs(np.diff(p.q, axis=0)) < 0.01)  # continuous (unwrapped)


def test_drive_check_slows_down_then_refuses(robot, square):
    fast = plan(robot, [square], Limits(speed=2.0, accel=200.0))
    assert fast.slowdown < 1 and fast.notes and "slowed down" in fast.notes[0]
    assert np.abs(fast.volts_ff).max() <= fast.limits.headroom * robot.parameters.dac_range
    # 1 V of feedforward is below what Coulomb friction alone needs (1.8 V, 2.4 V): refused, saying why.
    with pytest.raises(DrawingError, match="Coulomb"):
        plan(robot, [square], Limits(headroom=0.1))


def test_continuous_torque_rating_checked(robot, square):
    import dataclasses
    from fivebar.runtime import Robot as _Robot
    P = robot.parameters
    weak = _Robot(dataclasses.replace(P, motor_nominal_torque=0.02))   # below Coulomb's 0.024 N m on psi21
    with pytest.raises(DrawingError, match="nominal"):
        plan(weak, [square])
    ok = plan(robot, [square])
    assert np.all(ok.rms_motor_torque <= P.motor_nominal_torque)


def test_bad_limits_refused():
    with pytest.raises(ValueError, match="speed"):
        Limits(speed=-1)
    with pytest.raises(ValueError, match="headroom"):
        Limits(headroom=2)


def test_travel_goes_around_the_base(robot):
    # Without joint ranges (not even the board's assumed stops) the workspace is a ring about the base.
    import dataclasses
    robot = Robot(dataclasses.replace(robot.parameters, joint_limits=((-7.0, 7.0), (-7.0, 7.0))), backend=robot.backend)
    """A stroke on the far side of the ring-shaped workspace: the approach is routed through it."""
    from fivebar.runtime.drawing.fit import usable
    stroke = np.array([[-0.12, -0.10], [-0.11, -0.10]])
    assert usable(robot, stroke)[0].all()
    p = plan(robot, [stroke])
    ok, qt, _ = usable(robot, p.xy)
    assert ok.all()                                          # every sample usable, the travel included
    assert np.all(np.abs(np.diff(p.q, axis=0)) < 0.01)       # continuous in the joints
    np.testing.assert_allclose(p.xy[p.pen == 1][-1], stroke[-1], atol=1e-12)
    # The straight tool line would have crossed the unusable region about the base.
    direct = np.linspace(p.xy[0], stroke[0], 200)
    assert not usable(robot, direct)[0].all()


def test_drive_torque_inverts_the_forward_dynamics(robot):
    """tau from drive_torque (inverse dynamics), fed to Robot.forward_dynamics, gives back q''."""
    from fivebar.runtime.drawing.trajectory import drive_torque
    P = robot.parameters
    rng = np.random.default_rng(1)
    xy = np.array([0.06, 0.13]) + rng.uniform(-0.01, 0.01, (50, 2))
    q = robot.inverse_kinematics(xy)
    qd, qdd = rng.normal(0, 1, (50, 2)), rng.normal(0, 20, (50, 2))
    tau = drive_torque(robot, q, qd, qdd, friction=False)
    tau_mech = tau - P.gear_ratio**2 * P.rotor_inertia * qdd      # the rotor's share stays in the drive
    np.testing.assert_allclose(robot.forward_dynamics(q, qd, tau_mech), qdd, rtol=1e-8, atol=1e-8)


def test_a_plan_too_long_for_memory_is_refused_at_once():
    import time as _time
    from fivebar.runtime import Robot
    from fivebar.runtime.drawing.dxf import DrawingError
    from fivebar.runtime.drawing.trajectory import plan as make_plan
    zigzag = np.tile([[0.050, 0.112], [0.060, 0.112]], (15000, 1))     # 300 m of path: over 3 h at 25 mm/s
    t0 = _time.perf_counter()
    with pytest.raises(DrawingError, match="too long to plan.*GB"):
        make_plan(Robot.default(), [zigzag])
    assert _time.perf_counter() - t0 < 30


def test_a_streamed_plan_is_the_plan_chunk_by_chunk():
    # The streamed plan holds the time law, not the samples: computed in chunks (with their
    # halo of overlap), its set-points are the whole plan's bit for bit, and the drive
    # check over the chunks finds the same worst volts and rms torque; streamed through
    # the board it draws the same trace.
    from fivebar.runtime import quarc
    from fivebar.runtime.drawing.client import stream
    from fivebar.runtime.drawing.trajectory import StreamedPlan
    robot = Robot.default()
    rng = np.random.default_rng(1)
    strokes = [np.array([0.05, 0.11]) + np.cumsum(rng.normal(0, 0.002, (int(rng.integers(2, 30)), 2)), 0)
               for _ in range(6)]
    full = plan(robot, strokes, pen_delay=0.05)
    sp = plan(robot, strokes, pen_delay=0.05, streamed=True, chunk=1000)
    assert isinstance(sp, StreamedPlan) and len(sp) == len(full) and sp.duration == pytest.approx(full.duration)
    parts = list(sp.samples(777))
    assert [p[0] for p in parts] == list(range(0, len(full), 777))
    for i, ref in enumerate((full.xy, full.pen, full.stroke, full.q, full.qd, full.qdd), start=1):
        np.testing.assert_array_equal(np.concatenate([p[i] for p in parts]), ref)
    assert sp.max_feedforward_volts == np.abs(full.volts_ff).max()
    np.testing.assert_allclose(sp.rms_motor_torque, full.rms_motor_torque, rtol=1e-12)
    quarc.configure(robot=robot, timing="lockstep")
    a = stream(robot, full)
    quarc.configure(robot=robot, timing="lockstep")
    b = stream(robot, sp, chunk=500)
    np.testing.assert_array_equal(a.q, b.q)
    np.testing.assert_array_equal(a.volts, b.volts)
