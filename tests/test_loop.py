"""The generated closed loop against the NumPy reference, and the simulators' failure rules."""
import numpy as np
import pytest

from fivebar.runtime import ClosureError, NonFiniteError, Robot, SingularityError, UnreachableError
from fivebar.runtime.control import PID, ModelBased
from fivebar.runtime.experiment import ideal_pid, run_on_rig, step_metrics
from fivebar.runtime.rig import Rig
from fivebar.runtime.simulate import SimulationError, StepRejectedError, Trajectory, rk4
from fivebar.runtime.tuning import TABLE12_GAINS, TABLE13_GAINS

CAL = np.radians([150.0, 30.0])
T10 = np.radians([133.4, 41.7])
TABLE15_SP = np.radians([[90, 90], [120, 60], [145, 35], [148, 32]])


def test_rig_loop_in_c_matches_the_reference_with_sticking(robot):
    """The thesis's loop: 3 s, PID at 1 kHz, RK4 at 0.1 ms, friction with sticking (<= 1e-6 rad)."""
    runs = {}
    for engine in ("c", "numpy"):
        rig = Rig(robot, batch=(4,), substeps=10, engine=engine)
        assert rig.engine == engine
        pid = PID(*(np.asarray(g, float) for g in TABLE13_GAINS), dt=1e-3)
        runs[engine] = (run_on_rig(rig, pid, TABLE15_SP, 3.0), rig)
    (a, ra), (b, rb) = runs["c"], runs["numpy"]
    assert np.abs(a.q - b.q).max() <= 1e-6 and np.abs(a.u - b.u).max() <= 1e-6
    # Sticking really happened (the runs stop short of their set-points, Table 15's point).
    assert np.all(np.abs(a.q[-1] - TABLE15_SP) > np.radians(0.05))
    assert np.array_equal(ra.stuck, rb.stuck) and ra.t == pytest.approx(rb.t)


@pytest.mark.parametrize("mode", ["pd+g", "computed-torque"])
def test_model_based_loop_in_c_matches_the_reference_under_gravity(mode):
    robot = Robot.default(backend="c", gravity=(0.0, -9.81))
    gains = dict(kp=[85.0, 115.0], kd=[2.0, 2.0]) if mode == "pd+g" else dict(kp=[400.0, 400.0], kd=[40.0, 40.0])
    out = {}
    for engine in ("c", "numpy"):
        rig = Rig(robot, batch=(4,), engine=engine)
        out[engine] = run_on_rig(rig, ModelBased(robot, mode=mode, **gains), TABLE15_SP, 1.0)
    assert np.abs(out["c"].q - out["numpy"].q).max() <= 1e-6


def test_time_varying_setpoints_in_c_match_the_reference(robot):
    n = 500
    s = np.linspace(0, 1, n + 1)[:, None]
    path = T10 + s * np.radians([10.0, -8.0])
    out = {}
    for engine in ("c", "numpy"):
        rig = Rig(robot, q0=T10, engine=engine)
        out[engine] = run_on_rig(rig, PID([1.7, 2.3], [5.0, 5.0], [0.1, 0.1], dt=1e-3), path, 0.6)
    assert np.abs(out["c"].q - out["numpy"].q).max() <= 1e-6
    # It follows the ramp and holds its end after the series runs out.
    assert np.abs(out["c"].q[-1] - path[-1]).max() < np.radians(1.0)


def test_ideal_loop_in_c_matches_the_reference(robot, robot_numpy):
    gains = tuple(np.array([TABLE12_GAINS[k], TABLE13_GAINS[k]]) for k in range(3))
    # 0.3 s: the NumPy twin is compared on a short run (1 s took 14 s of CPU); the step
    # response's fast part, where the two could drift apart, is in its first 0.3 s.
    a = ideal_pid(robot, CAL, T10, gains, duration=0.3)
    b = ideal_pid(robot_numpy, CAL, T10, gains, duration=0.3)
    assert a.q.shape == b.q.shape == (301, 2, 2)
    assert np.abs(a.q - b.q).max() <= 1e-9


def test_free_motion_in_c_matches_the_reference_and_keeps_energy():
    rc, rn = Robot.default(backend="c", gravity=(0.0, -9.81)), Robot.default(backend="numpy", gravity=(0.0, -9.81))
    a = rk4(rc, T10, [0.2, -0.1], 1e-4, 1000, torque=[0.05, 0.02], log_every=20)
    b = rk4(rn, T10, [0.2, -0.1], 1e-4, 1000, torque=[0.05, 0.02], log_every=20)
    assert np.abs(a.q - b.q).max() <= 1e-9 and np.abs(a.qd - b.qd).max() <= 1e-9


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_a_step_across_the_singularity_is_caught_at_every_step_size(backend):
    """Issue 7: at dt = 2e-5 this run used to finish on a wrong path, having lost 76 % of its energy."""
    robot = Robot.default(backend=backend, gravity=(0.0, -9.81))
    ends = []
    # The NumPy twin skips dt = 1e-5 (half of its 25 s of CPU here); the C loop runs it.
    for dt in (1e-4, 5e-5, 2e-5, 1e-5) if backend == "c" else (1e-4, 5e-5, 2e-5):
        with pytest.raises(SimulationError) as info:
            rk4(robot, np.radians([120.0, 60.0]), [1.0, -0.5], dt, int(0.4 / dt), log_every=10)
        err = info.value
        assert isinstance(err.cause, (StepRejectedError, SingularityError))
        assert np.all(np.isfinite(err.log.q)) and len(err.log.t) > 10
        ends.append(err.log.t[-1])
    # Every step size stops at the same place: where the mechanism meets the singularity.
    assert max(ends) - min(ends) < 2e-3


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_an_unstable_step_size_raises_instead_of_returning_nan(backend):
    """Issue 7: Table 13's gains at dt = 1 ms used to return NaN from t = 0.02 s."""
    robot = Robot.default(backend=backend)
    with pytest.raises(SimulationError) as info:
        ideal_pid(robot, CAL, T10, TABLE13_GAINS, duration=0.5, dt=1e-3)
    assert isinstance(info.value.cause, StepRejectedError)
    assert "smaller dt" in str(info.value)
    assert np.all(np.isfinite(info.value.log.q))
    assert info.value.status == 5


def test_from_140_70_ends_in_a_typed_error_with_its_log():
    robot = Robot.default(backend="c", gravity=(0.0, -9.81))
    with pytest.raises(SimulationError) as info:
        rk4(robot, np.radians([140.0, 70.0]), [1.0, -0.5], 2e-4, 5000)
    assert len(info.value.log.t) > 100 and np.all(np.isfinite(info.value.log.qd))


def test_a_torque_callable_that_fails_keeps_the_log(robot):
    with pytest.raises(SimulationError) as info:
        rk4(robot, CAL, [0.0, 0.0], 1e-4, 100, torque=lambda t, q, qd: np.array([np.nan, 0.0]) if t > 0.005 else np.zeros(2))
    assert isinstance(info.value.cause, NonFiniteError) and info.value.log.t[-1] == pytest.approx(0.005, abs=2e-4)

    def boom(t, q, qd):
        if t > 0.003:
            raise RuntimeError("sensor unplugged")
        return np.zeros(2)

    with pytest.raises(SimulationError, match="sensor unplugged") as info:
        rk4(robot, CAL, [0.0, 0.0], 1e-4, 100, torque=boom)
    assert isinstance(info.value.cause, RuntimeError) and len(info.value.log.t) >= 30


def test_solve_ivp_into_a_singularity_keeps_the_log(robot):
    with pytest.raises(SimulationError) as info:
        ideal_pid(robot, CAL, np.radians([150.0, -170.0]), TABLE13_GAINS, duration=1.0, method="solve_ivp")
    assert isinstance(info.value.cause, SingularityError) and len(info.value.log.t) >= 1
    assert np.all(np.isfinite(info.value.log.q))


def test_a_batch_keeps_the_runs_that_did_not_fail(robot):
    sp = np.stack([T10, np.radians([150.0, -170.0])])
    with pytest.raises(SimulationError) as info:
        ideal_pid(robot, CAL, sp, TABLE13_GAINS, duration=0.5)
    err = info.value
    assert list(err.status) == [0, int(err.status[1])] and err.status[1] != 0
    assert err.failed_at[0] == -1 and err.failed_at[1] >= 0
    assert err.log.q.shape[0] == 501 and np.abs(err.log.q[-1, 0] - T10).max() < np.radians(2)


def test_controller_returning_nan_volts_raises_with_the_log(robot):
    class Broken:
        def reset(self):
            self.k = 0

        def volts(self, sp, q, rate):
            self.k += 1
            return np.array([1.0, np.nan]) if self.k > 20 else np.zeros(2)

    with pytest.raises(SimulationError) as info:
        run_on_rig(Rig(robot), Broken(), T10, 0.1)
    assert isinstance(info.value.cause, NonFiniteError) and len(info.value.log.t) == 21


def test_step_metrics_never_call_a_non_finite_run_settled():
    t = np.linspace(0, 1, 101)
    q = np.tile(T10, (101, 1))
    q[50:, 1] = np.nan
    m = step_metrics(Trajectory(t, q, np.zeros_like(q)), CAL, T10)
    assert m["settling_time"][1] == np.inf and np.isnan(m["steady_state_error"][1])
    assert m["settling_time"][0] == 0.0


def test_the_rig_meets_its_stop_instead_of_failing(robot):
    """A runaway command drives the mechanism into the stop before its singularity; the
    encoders keep reading and the rig never raises."""
    for engine in ("c", "numpy"):
        rig = Rig(robot, engine=engine)
        rig.write_volts([10.0, -10.0])
        rig.step(600)
        assert rig.stop_hits > 0 and np.all(np.isfinite(rig.q))
        counts = rig.encoder_counts()
        qt = robot.full_coordinates(rig.q)
        sing = np.sin(qt[1] + qt[3] - qt[0] - qt[2])
        assert abs(sing) >= rig.stop_margin * 0.999
        rig.write_volts([-10.0, 10.0])  # and it comes back off the stop
        rig.step(100)
        assert np.any(rig.encoder_counts() != counts)


def test_rig_refuses_nan_volts_and_bad_friction(robot):
    rig = Rig(robot)
    with pytest.raises(NonFiniteError):
        rig.write_volts([np.nan, 0.0])
    with pytest.raises(ValueError, match="stiction .* must be >= coulomb"):
        Rig(robot, coulomb=[1.0, 1.0], stiction=[0.5, 2.0])
    with pytest.raises(ClosureError, match="start pose"):
        Rig(robot, q0=np.radians([180.0, 0.0]))


def test_ik_never_returns_the_other_assembly_mode(robot):
    """Issue 7: `fivebar ik 39.0625 0` gave angles whose forward kinematics is (33.7, 73.5) mm."""
    with pytest.raises(UnreachableError, match="assembly mode -1"):
        robot.inverse_kinematics([0.0390625, 0.0])
    rng = np.random.default_rng(7)
    pts = np.column_stack([rng.uniform(-0.2, 0.2, 20000), rng.uniform(-0.1, 0.3, 20000)])
    q = robot.inverse_kinematics(pts, masked=True)
    ok = ~np.ma.getmaskarray(q)[:, 0]
    assert ok.sum() > 2000
    back = robot.tool_position(np.ma.getdata(q)[ok])
    assert np.abs(back - pts[ok]).max() < 1e-9
