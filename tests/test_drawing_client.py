"""The HIL client: controllers on a small circle near the start pose, and a board failure."""
import types

import numpy as np
import pytest

from fivebar.runtime import Robot, quarc
from fivebar.runtime.drawing.client import stream
from fivebar.runtime.drawing.evaluate import tracking_errors
from fivebar.runtime.drawing.trajectory import plan


@pytest.fixture(scope="module")
def setup():
    robot = Robot.default()
    th = np.linspace(0, 2 * np.pi, 121)
    circle = np.array([0.050, 0.112]) + 0.004 * np.stack([np.cos(th), np.sin(th)], -1)  # r 4 mm, near the start
    return robot, [circle], plan(robot, [circle])


def _errors(robot, strokes, p, trace):
    xy = robot.tool_position(trace.q)
    err, gaps = tracking_errors(strokes, xy, p.pen[:len(xy)], p.stroke[:len(xy)])
    return np.nanmax(err) * 1e3, gaps.max() * 1e3


def test_controllers_follow_the_circle(setup):
    robot, strokes, p = setup
    quarc.configure(robot=robot)
    results = {c: _errors(robot, strokes, p, stream(robot, p, controller=c)) for c in ("pid+ff", "computed-torque", "pid")}
    for c in ("pid+ff", "computed-torque"):
        worst, gap = results[c]
        assert worst <= 1.0 and gap <= 1.0, (c, results[c])
    # Table 13's PID alone lags further behind in the joints' friction than with the feedforward.
    assert results["pid"][0] > results["pid+ff"][0]


def test_board_failure_keeps_the_trace(setup):
    robot, strokes, p = setup
    quarc.configure(robot=robot)

    class FailingHIL(quarc.HIL):
        reads = 0

        def task_read_encoder(self, task, num_samples, buffer):
            FailingHIL.reads += 1
            if FailingHIL.reads > 200:
                raise quarc.HILError(-quarc.ErrorCode.BUFFER_OVERFLOW)  # codes are raised negative
            return super().task_read_encoder(task, num_samples, buffer)

    fake = types.SimpleNamespace(HIL=FailingHIL, HILError=quarc.HILError, Clock=quarc.Clock)
    trace = stream(robot, p, hil_module=fake)
    assert trace.failure and "-111" in trace.failure
    assert len(trace.t) == 201 and np.all(np.isfinite(trace.q))
    # The board was closed again: a new card opens.
    card = quarc.HIL("q4", "0")
    card.close()


def test_progress_reported_while_streaming(setup):
    robot, strokes, p = setup
    quarc.configure(robot=robot)
    n = len(p.t)
    for chunk in (4096, 500, 333):       # chunks ending on a report, and not
        calls = []
        quarc.configure(robot=robot)
        trace = stream(robot, p, progress=lambda k, n: calls.append((k, n)), chunk=chunk)
        assert trace.failure is None and len(trace.t) == n
        assert [k for k, _ in calls] == list(range(500, n + 1, 500)) and all(m == n for _, m in calls), chunk


def test_the_scalar_pid_is_the_generated_law_bit_for_bit():
    # The client runs the generated NumPy law's own code on floats (runtime/drawing/scalar.py):
    # over random inputs and every branch (saturated or not, signs agreeing or not) the
    # results equal the NumPy law's exactly.
    from fivebar.generated import laws
    from fivebar.runtime.drawing.scalar import scalar_law
    f = scalar_law(laws.pid_step)
    rng = np.random.default_rng(5)
    x = rng.normal(size=(4000, 8)) * [1e-3, 1e-3, 1e-3, 1e-1, 3.0, 10.0, 0.05, 0.05]
    x[::7, 0] = 0.0                                   # sign(e) = 0
    limit = np.where(rng.random(4000) < 0.5, 1e-3, 10.0)  # half of them saturated
    ref = laws.pid_step(x[:, 0], x[:, 1], x[:, 2], x[:, 3], x[:, 4], x[:, 5], x[:, 6], x[:, 7], 1e-3, 0.3, limit)
    got = np.array([f(*map(float, row), 1e-3, 0.3, float(lim)) for row, lim in zip(x, limit)])
    np.testing.assert_array_equal(got, np.stack(ref, -1))
    held = ref[1] == x[:, 2]
    assert 0.1 < held.mean() < 0.9                    # both branches of the conditional integration
    # The client's law, the registry's "pid+ff" (both joints at once), the same way.
    from fivebar.generated import controllers as registry
    spec = registry.CONTROLLERS["pid+ff"]
    g = scalar_law(spec["law"])
    names = ("e", "e_prev", "integral", "d", "kp", "ki", "kd", "ff")
    kw = {f"{n}{j}": x[j::2, i][:2000] for i, n in enumerate(names) for j in (0, 1)}
    lim2 = limit[:2000]
    ref2 = spec["law"](**kw, dt=1e-3, alpha=0.3, limit=lim2)
    got2 = np.array([g(**{k: float(v[i]) for k, v in kw.items()}, dt=1e-3, alpha=0.3, limit=float(lim2[i]))
                     for i in range(2000)])
    np.testing.assert_array_equal(got2, np.stack(np.broadcast_arrays(*ref2), -1))


def test_a_scalar_law_fails_at_once_on_numpy_it_lacks():
    from fivebar.runtime.drawing.scalar import scalar_law

    def law(x):
        return np.fft.fft(x)
    with pytest.raises(AttributeError, match="numpy.fft"):
        scalar_law(law)


def test_chunks_and_a_trace_file_change_nothing(setup, tmp_path):
    # Chunk boundaries (feed-forward per chunk, the PID's state carried over) and the trace
    # written to a file chunk by chunk give the trace of one chunk in memory, bit for bit.
    robot, strokes, p = setup
    quarc.configure(robot=robot)
    ref = stream(robot, p)
    quarc.configure(robot=robot)
    got = stream(robot, p, chunk=97, trace_file=tmp_path / "trace.bin")
    assert got.path == tmp_path / "trace.bin" and got.failure is None
    np.testing.assert_array_equal(got.q, ref.q)
    np.testing.assert_array_equal(got.volts, ref.volts)
    np.testing.assert_allclose(got.t, ref.t, atol=1e-12)
    assert (tmp_path / "trace.bin").stat().st_size == len(p.t) * 5 * 8


def test_the_drawing_runs_the_registered_pid_ff(setup):
    """The client's volts are those of control.Registered("pid+ff") (the registry's law through
    NumPy, not the client's float loop) fed the trace's measured angles and the plan's
    feed-forward: the drawing runs the registered controller, sample for sample."""
    from fivebar.runtime.control import Registered
    from fivebar.runtime.drawing.client import DEFAULT_GAINS, _feedforward_motor
    robot, strokes, p = setup
    quarc.configure(robot=robot)
    trace = stream(robot, p)
    P = robot.parameters
    (kp, ki, kd) = DEFAULT_GAINS
    ff = _feedforward_motor(robot, p.q, p.qd, p.qdd)
    reg = Registered("pid+ff", dt=p.dt, feedforward=ff, kp=kp, ki=ki, kd=kd, torque_to_voltage=P.torque_to_voltage,
                     v_limit=P.dac_range, derivative_cutoff=P.derivative_cutoff)
    volts = np.array([reg.volts(p.q[k], trace.q[k]) for k in range(len(trace.t))])
    assert len(trace.t) == len(p.t)
    np.testing.assert_allclose(trace.volts, volts, rtol=0, atol=1e-12)
    assert np.abs(trace.volts).max() > 0.5  # it drove the joints


def test_the_feed_forward_balances_the_kinetic_energy(setup):
    """The plan's model feed-forward u_ff = [(M + N^2 J_m) q_r'' + C q_r' + G + friction] / N
    against a conservation law (no gravity on the drawing's robot): the work of the joint
    torque without its friction part, integrated along the plan, is the change of the kinetic
    energy 1/2 q_r'^T (M + N^2 J_m) q_r' (the C q' term does no work). Without C q' it is not."""
    from fivebar.runtime.drawing.client import _feedforward_motor, friction_compensation
    robot, strokes, p = setup
    P = robot.parameters
    assert np.all(robot.reduced_gravity(p.q) == 0)
    tau = _feedforward_motor(robot, p.q, p.qd, p.qdd) * P.gear_ratio - friction_compensation(P, p.qd)
    M, bias = robot.reduced_terms(p.q, p.qd)
    M = M + P.gear_ratio**2 * P.rotor_inertia * np.eye(2)
    kinetic = 0.5 * np.einsum("ni,nij,nj->n", p.qd, M, p.qd)

    def imbalance(torque):
        power = np.sum(torque * p.qd, axis=-1)
        work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(p.t))])
        return np.abs(work - (kinetic - kinetic[0])).max()

    assert kinetic.max() > 1e-4  # J: the circle is drawn at speed
    assert imbalance(tau) < 0.01 * kinetic.max()         # measured 0.42 % (the trapezoid at 1 kHz)
    assert imbalance(tau - bias) > 0.03 * kinetic.max()  # measured 4.9 %: the C q' term counts
