"""The generated full-coordinate loop's lanes (issue 18): a batch advanced FIVEBAR_FULL_LANES
runs at a time is bit-identical to the same runs one after the other -- through the
singularity, with a short last group, with a run that fails in the middle of its group --
and the rotor-inertia term of the rig's kernel against a dense solve of the KKT system."""
import numpy as np
import pytest

from fivebar.runtime import Robot
from fivebar.runtime.fullcoord import SampledTorque, fullcoord_module, lane_width, parameters_of, simulate_full
from fivebar.runtime.simulate import SimulationError

GRAVITY = (0.0, -9.81)
Q0 = np.radians([120.0, 60.0])


@pytest.fixture(scope="module")
def robot():
    return Robot.default(backend="c", gravity=GRAVITY)


def _fields(run):
    return (run.qt, run.qtd, run.lam, run.tau, run.work, run.kinetic, run.potential, run.tool, run.assembly_measure,
            *run.certificates.values())


def test_lanes_are_the_serial_runs_bit_for_bit(robot):
    n = lane_width() + 3  # one full group and a short one
    assert lane_width() > 1
    starts = Q0 + np.linspace(0.0, 0.04, n)[:, None] * [1.0, -1.0]
    rng = np.random.default_rng(4)
    zoh = SampledTorque(rng.uniform(-0.002, 0.002, (40, n, 2)), 5e-4)
    kw = dict(dt=1e-4, steps=2000, torque=zoh, log_every=7, engine="c")
    lanes = simulate_full(robot, starts, [1.0, -0.5], lanes=True, **kw)
    serial = simulate_full(robot, starts, [1.0, -0.5], lanes=False, **kw)
    assert all(len(c) >= 1 for c in lanes.mode_changes)  # every run crossed the singularity
    for a, b in zip(_fields(lanes), _fields(serial)):
        np.testing.assert_array_equal(a, b)
    for a, b in zip(lanes.mode_changes, serial.mode_changes):
        np.testing.assert_array_equal(a, b)
    # And a run of the batch alone is the same run.
    alone = simulate_full(robot, starts[n - 2], [1.0, -0.5], **dict(kw, torque=SampledTorque(zoh.values[:, n - 2], 5e-4)))
    np.testing.assert_array_equal(alone.qt, lanes.qt[:, n - 2])


def test_a_failing_lane_leaves_its_group_unchanged(robot):
    qt = robot.full_coordinates(Q0 + np.linspace(0.0, 0.03, 5)[:, None] * [1.0, -1.0])
    qt[2, 0] += 6e-3  # 6 mrad off the closure: one projection call cannot settle it
    kw = dict(qt0=qt, qtd0=np.zeros((5, 4)), dt=1e-4, steps=300, max_newton=1, engine="c")
    errors = []
    for lanes in (True, False):
        with pytest.raises(SimulationError) as info:
            simulate_full(robot, lanes=lanes, **kw)
        errors.append(info.value)
    a, b = errors
    assert a.status.tolist() == b.status.tolist() == [0, 0, 7, 0, 0]
    for x, y in zip(_fields(a.log), _fields(b.log)):
        np.testing.assert_array_equal(x, y)


def test_the_rig_kernel_is_the_dense_kkt_solve_with_rotor_inertia():
    robot = Robot.default(backend="numpy", gravity=GRAVITY)
    fc, pk = fullcoord_module("physical"), parameters_of(robot)
    rng = np.random.default_rng(9)
    q = Q0 + rng.uniform(-0.3, 0.3, (20, 2))
    qt = robot.full_coordinates(q)
    qtd = np.einsum("kij,kj->ki", robot.gamma(q), rng.uniform(-2, 2, (20, 2)))
    tau = rng.uniform(-0.5, 0.5, (20, 2))
    refl = np.array([2500 * 3.9e-7, 2500 * 5e-7])
    cs = np.stack([f(qt[:, j]) for j in range(4) for f in (np.cos, np.sin)], axis=-1)
    out, status = fc.dynamics_cs(cs, qtd, tau, refl, pk, 0.0, 0.0)
    assert not status.any()
    # Independent: M~ + diag(refl, 0, 0), C~ q~' + G~ and A from the Robot, the 6x6 KKT solved densely.
    M = robot.full_inertia(qt) + np.diag([*refl, 0.0, 0.0])
    h = np.einsum("kij,kj->ki", robot.full_coriolis(qt, qtd), qtd) + robot.full_gravity(qt)
    A = robot.constraint_jacobian(qt)
    eps = 1e-7  # A' q~' by a central difference along the motion
    Ad = (robot.constraint_jacobian(qt + eps * qtd) - robot.constraint_jacobian(qt - eps * qtd)) / (2 * eps)
    K = np.zeros((20, 6, 6))
    K[:, :4, :4], K[:, :4, 4:], K[:, 4:, :4] = M, np.swapaxes(A, 1, 2), A
    rhs = np.concatenate([np.concatenate([tau, np.zeros((20, 2))], -1) - h, -np.einsum("kij,kj->ki", Ad, qtd)], -1)
    sol = np.linalg.solve(K, rhs[..., None])[..., 0]
    np.testing.assert_allclose(out[:, :4], sol[:, :4], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(out[:, 4:], sol[:, 4:], rtol=1e-6, atol=1e-6)
    # Zero rotor inertia is the free mechanism's kernel.
    free, _ = fc.dynamics(qt, qtd, tau, pk, 0.0, 0.0)
    zero, _ = fc.dynamics_cs(cs, qtd, tau, np.zeros(2), pk, 0.0, 0.0)
    np.testing.assert_allclose(zero, free, rtol=1e-12, atol=1e-12)
    assert np.max(np.abs(out[:, :2] - free[:, :2])) > 1e-3  # the rotors matter


def test_the_rig_mode_in_lanes_is_the_serial_rig():
    # The loop's rig mode (volts -> drive law + friction at every stage, rotor inertia) for a
    # batch of rigs with different friction: across the lanes and one after the other.
    from fivebar.runtime.crossing.rig import FullRig
    robot = Robot.default(backend="c", gravity=GRAVITY)
    q0 = Q0 + np.linspace(0.0, 0.03, 5)[:, None] * [1.0, -1.0]
    rigs = [FullRig(robot, q0, [1.0, -0.5], viscous=np.linspace(0.0, 0.1, 5)[:, None], drive="voltpaq", lanes=lanes)
            for lanes in (True, False)]
    for v in np.random.default_rng(2).uniform(-4, 4, (30, 5, 2)):
        for rig in rigs:
            rig.write_volts(v)
            rig.step(1)
    a, b = rigs[0].log.arrays(), rigs[1].log.arrays()
    assert np.max(np.abs(a["qt"][-1] - a["qt"][0])) > 1e-3
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
