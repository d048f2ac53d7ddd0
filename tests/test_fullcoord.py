"""Full-coordinate simulation through the parallel singularity (issue 18): certificates,
the two engines against each other, the reduced model away from the singularity, inputs.

The independent peers (a Lagrange-multiplier model from sympy.physics.mechanics, and
Pinocchio) are in tests/test_fullcoord_peers.py.
"""
import numpy as np
import pytest

from fivebar.runtime import FivebarError, Robot, SingularityError
from fivebar.runtime.fullcoord import FullCoordinateInputError, SampledTorque, simulate_full
from fivebar.runtime.simulate import SimulationError, rk4

GRAVITY = (0.0, -9.81)
Q0 = np.radians([120.0, 60.0])
QD0 = np.array([1.0, -0.5])


@pytest.fixture(scope="module")
def robot():
    return Robot.default(backend="auto", gravity=GRAVITY)


@pytest.fixture(scope="module")
def crossing(robot):
    """The issue's case: 0.3 s from (120, 60) deg at (1, -0.5) rad/s under gravity, 10 us steps."""
    return simulate_full(robot, Q0, QD0, dt=1e-5, steps=30000, log_every=100, engine="auto")


def test_the_crossing_is_certified(crossing):
    c = crossing.certificates
    assert c["closure_position_max_m"] <= 1e-12
    assert c["closure_velocity_max_m_s"] <= 1e-12
    assert c["energy_drift_max_J"] <= 1e-10
    # The energy is far from zero: the drift bound means something.
    assert np.max(crossing.kinetic) > 0.5
    # One change of assembly mode, at the instant the issue names.
    (changes,) = crossing.mode_changes
    assert len(changes) == 1 and abs(changes[0] - 0.1519) < 2e-4
    before, after = crossing.assembly[crossing.t < changes[0]], crossing.assembly[crossing.t > changes[0]]
    assert set(before) == {1} and set(after) == {-1}


def test_the_log_is_consistent_with_itself(robot, crossing):
    # The tool point of the log is the robot's forward kinematics of the logged active angles
    # in the logged mode (before the crossing: the robot's own assembly mode).
    early = crossing.t < 0.1
    np.testing.assert_allclose(crossing.tool[early], robot.tool_position(crossing.q[early]), atol=1e-12)
    # The measured energy balance is what the certificate reports.
    assert np.max(np.abs(crossing.energy_balance)) <= crossing.certificates["energy_drift_max_J"] + 1e-15


def test_c_and_numpy_engines_agree_across_the_singularity(robot, crossing):
    # From the logged state at 0.15 s (just before the crossing), 50 steps of 0.1 ms with both.
    k = int(np.argmin(np.abs(crossing.t - 0.150)))
    start = dict(qt0=crossing.qt[k], qtd0=crossing.qtd[k], dt=1e-4, steps=50)
    c = simulate_full(robot, engine="c", **start)
    n = simulate_full(robot, engine="numpy", **start)
    assert c.engine == "c" and n.engine == "numpy"
    assert len(c.mode_changes[0]) == 1 and len(n.mode_changes[0]) == 1
    np.testing.assert_allclose(c.qt, n.qt, atol=1e-11)
    np.testing.assert_allclose(c.qtd, n.qtd, atol=1e-9)
    np.testing.assert_allclose(c.mode_changes[0], n.mode_changes[0], atol=1e-12)
    for name in c.certificates:
        assert np.isfinite(c.certificates[name]) and np.isfinite(n.certificates[name])


def test_away_from_the_singularity_it_is_the_reduced_model(robot):
    torque = np.array([0.02, -0.01])
    reduced = rk4(robot, Q0, QD0, 1e-4, 800, torque=torque, log_every=10)
    full = simulate_full(robot, Q0, QD0, dt=1e-4, steps=800, torque=torque, log_every=10)
    np.testing.assert_allclose(full.q, reduced.q, atol=1e-10, rtol=0)
    np.testing.assert_allclose(full.qt[..., 2:], robot.passive_angles(reduced.q), atol=1e-10, rtol=0)
    # The torques did work and the balance holds with it.
    assert abs(full.work[-1]) > 1e-4
    assert full.certificates["energy_drift_max_J"] < 1e-9


def test_torque_forms_and_batches(robot):
    start = dict(q0=Q0, qd0=QD0, dt=1e-4, steps=120)
    constant = simulate_full(robot, torque=[0.05, 0.0], engine="c", **start)
    callable_ = simulate_full(robot, torque=lambda t, qt, qtd: np.array([0.05, 0.0]), **start)
    assert callable_.engine == "numpy"
    np.testing.assert_allclose(constant.qt, callable_.qt, atol=1e-12)
    # Sampled set-points, 1 ms zero-order hold: in C and NumPy alike.
    values = np.stack([np.linspace(0, 0.1, 20), np.zeros(20)], axis=-1)
    zoh = SampledTorque(values, 1e-3)
    a = simulate_full(robot, torque=zoh, engine="c", **start)
    b = simulate_full(robot, torque=zoh, engine="numpy", **start)
    np.testing.assert_allclose(a.qt, b.qt, atol=1e-12)
    np.testing.assert_array_equal(a.tau[10:20, 0], np.full(10, values[1, 0]))
    # A batch of three starts in one call: each run is the single run.
    q0s = Q0 + np.array([[0.0, 0.0], [0.05, 0.0], [0.0, -0.05]])
    batch = simulate_full(robot, q0s, QD0, dt=1e-4, steps=200, engine="c")
    assert batch.qt.shape == (201, 3, 4) and batch.certificates["energy_drift_max_J"].shape == (3,)
    single = simulate_full(robot, q0s[1], QD0, dt=1e-4, steps=200, engine="c")
    np.testing.assert_array_equal(batch.qt[:, 1], single.qt)


def test_starting_on_the_singularity_needs_full_coordinates(robot, crossing):
    # The state at the crossing (interpolated onto the singular set by the projection).
    t_s = crossing.mode_changes[0][0]
    run = simulate_full(robot, Q0, QD0, dt=1e-5, steps=int(t_s / 1e-5), engine="c")
    qt_s, qtd_s = run.qt[-1], run.qtd[-1]
    assert abs(run.assembly_measure[-1]) < 1e-3
    with pytest.raises(SingularityError):
        simulate_full(robot, qt_s[:2], qtd_s[:2], dt=1e-4, steps=1)
    onward = simulate_full(robot, qt0=qt_s, qtd0=qtd_s, dt=1e-4, steps=20)
    assert onward.certificates["closure_position_max_m"] <= 1e-12


@pytest.mark.parametrize("kwargs, needle", [
    (dict(q0=[0.1, 0.2, 0.3]), "q0 must be finite with shape (..., 2)"),
    (dict(q0=[np.nan, 1.0]), "q0 must be finite"),
    (dict(qt0=[0.0, 1.0]), "qt0 must be finite with shape (..., 4)"),
    (dict(q0=Q0, qt0=[0, 0, 0, 0]), "not both"),
    (dict(), "the initial state is missing"),
    (dict(q0=Q0, torque=[1.0, 2.0, 3.0]), "torque must be None, finite (..., 2) N m"),
    (dict(q0=Q0, torque=np.zeros((3, 2))), "torque (shape (3, 2)) must broadcast"),
    (dict(q0=Q0, torque=SampledTorque(np.zeros((3, 2)), 1.5e-4)), "whole number of steps"),
    (dict(q0=Q0, engine="gpu"), "engine must be one of"),
    (dict(q0=Q0, ptol=0.0), "ptol must be a positive tolerance"),
    (dict(q0=Q0, max_newton=0), "max_newton must be an integer"),
    (dict(q0=Q0, torque=lambda t, q, v: [0, 0], engine="c"), "a callable runs on engine='numpy'"),
])
def test_bad_inputs_are_typed_errors(robot, kwargs, needle):
    with pytest.raises(FullCoordinateInputError) as info:
        simulate_full(robot, dt=1e-4, steps=10, **kwargs)
    assert isinstance(info.value, FivebarError) and needle in str(info.value)


def test_a_failing_torque_callable_keeps_the_log(robot):
    def torque(t, qt, qtd):
        if t > 5e-4:
            raise RuntimeError("sensor lost")
        return np.zeros(2)

    with pytest.raises(SimulationError) as info:
        simulate_full(robot, Q0, QD0, dt=1e-4, steps=20, torque=torque)
    assert "sensor lost" in str(info.value) and info.value.log.t[-1] == pytest.approx(5e-4)
    assert int(info.value.status) == 6

    def nan_torque(t, qt, qtd):
        return np.array([np.nan, 0.0]) if t > 3e-4 else np.zeros(2)

    with pytest.raises(SimulationError) as info:
        simulate_full(robot, Q0, QD0, dt=1e-4, steps=20, torque=nan_torque)
    assert "non-finite" in str(info.value)


@pytest.mark.parametrize("engine", ["c", "numpy"])
def test_a_start_the_projection_cannot_settle_fails_typed(robot, engine):
    from fivebar.runtime.fullcoord import ProjectionError
    qt = robot.full_coordinates(Q0) + np.array([6e-3, 0.0, 0.0, 0.0])  # 6 mrad off the closure
    with pytest.raises(SimulationError) as info:
        simulate_full(robot, qt0=qt, qtd0=np.zeros(4), dt=1e-4, steps=5, max_newton=1, engine=engine)
    assert isinstance(info.value.cause, ProjectionError) and int(info.value.status) == 7
    # With the default budget the same start is settled onto the closure.
    ok = simulate_full(robot, qt0=qt, qtd0=np.zeros(4), dt=1e-4, steps=5, engine=engine)
    assert ok.certificates["closure_position_max_m"] <= 1e-13


def test_the_thesis_variant_conserves_its_own_energy():
    thesis = Robot.default(backend="auto", model="thesis", gravity=GRAVITY)
    run = simulate_full(thesis, Q0, QD0, dt=1e-5, steps=20000, log_every=100)
    assert run.certificates["energy_drift_max_J"] <= 1e-10
    assert len(run.mode_changes[0]) >= 1


@pytest.mark.parametrize("engine", ["c", "numpy"])
def test_in_a_batch_a_failed_run_is_frozen_and_the_others_finish(robot, engine):
    good = robot.full_coordinates(Q0)
    bad = good + np.array([6e-3, 0.0, 0.0, 0.0])
    with pytest.raises(SimulationError) as info:
        simulate_full(robot, qt0=np.stack([good, bad]), qtd0=np.zeros((2, 4)), dt=1e-4, steps=20, max_newton=1,
                      engine=engine)
    err = info.value
    assert err.status.tolist() == [0, 7] and err.failed_at.tolist() == [-1, 0]
    log = err.log
    assert log.qt.shape == (21, 2, 4)
    np.testing.assert_array_equal(log.qt[:, 1], np.broadcast_to(log.qt[0, 1], (21, 4)))  # frozen
    assert np.max(np.abs(log.qt[-1, 0] - log.qt[0, 0])) > 1e-6  # the good run moved
