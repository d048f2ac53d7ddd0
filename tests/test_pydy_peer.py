"""fivebar's reduced model against an independent second formulation: Kane's method with
holonomic loop-closure constraints (sympy.physics.mechanics + PyDy, bench/pydy_peer.py).

fivebar: Lagrange in four coordinates, gamma reduction (eqs 5.56-5.72), closed-form
passive angles. The peer: Kane's method with dependent coordinates and speeds, the
constrained system solved numerically. They share only the physical description.
Skipped without pydy (an optional bench dependency).
"""
import importlib.util
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pydy", reason="the PyDy peer is not installed: .venv/bin/pip install -e '.[bench]' (pydy, cython)")

from fivebar.runtime import Robot  # noqa: E402
from fivebar.runtime.experiment import ideal_pid  # noqa: E402
from fivebar.runtime.tuning import TABLE13_GAINS  # noqa: E402


def _load_peer_module():
    path = Path(__file__).resolve().parents[1] / "bench" / "pydy_peer.py"
    spec = importlib.util.spec_from_file_location("fivebar_bench_pydy_peer", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


pp = _load_peer_module()

GRAVITIES = [(0.0, 0.0), (0.0, -9.81), (4.0, -8.5)]


@pytest.fixture(scope="module")
def peer(robot):
    backend = "cython" if importlib.util.find_spec("Cython") else "lambdify"
    return pp.build(robot.parameters, backend=backend, count_ops=False)


def _workspace(robot, n, rng):
    pts = np.column_stack([rng.uniform(0.0, 0.08, n), rng.uniform(0.12, 0.20, n)])
    q = robot.inverse_kinematics(pts)
    return q, rng.normal(scale=2.0, size=q.shape), 0.02 * rng.normal(size=q.shape)


@pytest.mark.parametrize("gravity", GRAVITIES)
def test_accelerations_agree_with_forward_dynamics(peer, robot, rng, gravity):
    r = Robot(robot.parameters.with_gravity(gravity), backend="c")
    q, qd, tau = _workspace(r, 50, rng)
    ref = r.forward_dynamics(q, qd, tau)
    got = pp.accelerations(peer.rhs, r, q, qd, tau)
    scale = np.abs(ref).max(axis=-1, keepdims=True)
    assert scale.min() > 1e-3  # the states are not trivially at rest
    assert np.all(np.abs(got - ref) <= 1e-8 * scale), np.abs(got - ref).max()


def test_gravity_changes_the_accelerations(peer, robot, rng):
    """The vertical case is not the horizontal one in disguise (gravity reaches the rhs)."""
    q, qd, tau = _workspace(robot, 10, rng)
    flat = pp.accelerations(peer.rhs, robot, q, qd, tau)
    vertical = pp.accelerations(peer.rhs, Robot(robot.parameters.with_gravity((0.0, -9.81)), backend="c"), q, qd, tau)
    assert np.abs(vertical - flat).min() > 1.0  # rad/s^2


def test_passive_accelerations_follow_the_constraints(peer, robot, rng):
    """PyDy's dependent rows against fivebar's gamma: q~'' = gamma q'' + gamma' q' (eq 5.61),
    and the kinematical equations q~' = u."""
    q, qd, tau = _workspace(robot, 20, rng)
    x = pp.states(robot, q, qd)
    p = pp.constants(robot.parameters)
    xd = np.array([peer.rhs(xi, 0.0, np.ascontiguousarray(ti), p).copy() for xi, ti in zip(x, tau)])
    np.testing.assert_allclose(xd[:, :4], x[:, 4:], rtol=0, atol=1e-14)
    qdd = robot.forward_dynamics(q, qd, tau)
    full = np.einsum("nij,nj->ni", robot.gamma(q), qdd) + robot.gamma_dot_qd(q, qd)
    scale = np.abs(full).max(axis=-1, keepdims=True)
    assert np.all(np.abs(xd[:, 4:] - full) <= 1e-8 * scale)


def test_closed_loop_matches_ideal_pid(peer, robot):
    """The Python RK4 loop on PyDy's rhs (8 states) and fivebar's ideal_pid (ki = 0, 2
    states) are the same loop: final angles within 1e-9 rad after 20 ms at 0.1 ms."""
    kp, kd = np.asarray(TABLE13_GAINS[0], float), np.asarray(TABLE13_GAINS[2], float)
    gear = robot.parameters.gear_ratio
    q0 = np.asarray(robot.parameters.calibration_pose)
    sp = np.radians([133.4, 41.7])
    x = pp.closed_loop(pp.peer_accel(peer, pp.constants(robot.parameters)), pp.states(robot, q0, [0.0, 0.0])[0],
                       sp, gear * kp, gear * kd, 0.02)
    ref = ideal_pid(robot, q0, sp, (kp, np.zeros(2), kd), duration=0.02, dt=1e-4)
    assert np.abs(ref.q[-1] - q0).max() > 0.05  # it moved
    assert np.abs(x[:2] - ref.q[-1]).max() < 1e-9


def test_bench_refuses_to_time_a_disagreeing_peer(peer, robot):
    def off(x, t, r, p):
        out = peer.rhs(x, t, r, p).copy()
        out[4:6] *= 1.0 + 1e-6
        return out
    with pytest.raises(RuntimeError, match="disagree"):
        pp.bench(robot, peer=replace(peer, rhs=off), n_states=5)


def test_the_thesis_variant_is_refused(peer):
    with pytest.raises(ValueError, match="physical"):
        pp.agreement(peer, Robot.default(backend="numpy", model="thesis"), n=2)


def test_fivebar_passive_angles_close_the_peer_loop(peer, robot, rng):
    """fivebar's full coordinates satisfy the peer's configuration constraints (the chain
    ends meet): the base positions a11, a21 reach the comparison only through these."""
    q, _, _ = _workspace(robot, 50, rng)
    p = pp.constants(robot.parameters)
    gaps = np.array([peer.closure(qt, p) for qt in robot.full_coordinates(q)])
    assert np.abs(gaps).max() < 1e-12  # m, on links of about 0.1 m
    shifted = p.copy()
    shifted[pp.CONSTANT_NAMES.index("a21")] += 1e-6
    assert np.abs(peer.closure(robot.full_coordinates(q[0]), shifted)[0] + 1e-6) < 1e-12
