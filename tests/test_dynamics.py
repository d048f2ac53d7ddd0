"""The reduced dynamics against an independent Lagrange-multiplier model, and physics laws."""
import numpy as np
import pytest

from fivebar.runtime import Robot, SingularityError
from fivebar.runtime.simulate import SimulationError, rk4

from reference import ReferenceModel, sample_states

GRAVITY = {"horizontal": (0.0, 0.0), "vertical": (0.0, -9.81), "tilted": (3.1, -7.7)}


@pytest.mark.parametrize("assembly", [1, -1])
@pytest.mark.parametrize("gravity", list(GRAVITY))
def test_forward_dynamics_matches_lagrange_multipliers(robot, rng, assembly, gravity):
    r = Robot(robot.parameters.with_gravity(GRAVITY[gravity]), backend="c", assembly=assembly)
    ref = ReferenceModel(r.parameters)
    q, qd, tau = sample_states(r, 1000, rng)
    got = r.forward_dynamics(q, qd, tau)
    expected = np.array([ref.accelerations(*s, assembly) for s in zip(q, qd, tau)])
    rel = np.linalg.norm(got - expected, axis=-1) / np.linalg.norm(expected, axis=-1)
    assert rel.max() < 1e-9


@pytest.mark.parametrize("assembly", [1, -1])
def test_full_model_matches_rigid_body_jacobians(robot, rng, assembly):
    r = Robot(robot.parameters.with_gravity((1.0, -9.81)), backend="c", assembly=assembly)
    ref = ReferenceModel(r.parameters)
    q, qd, _ = sample_states(r, 200, rng)
    for qi, qdi in zip(q, qd):
        qt, qtd = ref.full_state(qi, qdi, assembly)
        M = r.full_inertia(qt)
        assert np.allclose(M, ref.mass_matrix(qt), rtol=1e-12, atol=1e-16)
        C = r.full_coriolis(qt, qtd)
        # Bias forces: C~ q~' + G~ equals the rigid-body velocity-product plus gravity forces.
        h = C @ qtd + r.full_gravity(qt)
        assert np.allclose(h, ref.bias(qt, qtd), rtol=1e-10, atol=1e-14)
        A, _ = ref.constraint(qt, qtd)
        assert np.allclose(r.constraint_jacobian(qt), A, rtol=1e-12, atol=1e-15)


def test_gamma_is_eq_5_61_and_maps_rates(robot, rng):
    q, qd, _ = sample_states(robot, 200, rng)
    ref = ReferenceModel(robot.parameters)
    G = robot.gamma(q)
    assert np.array_equal(G[:, :2, :], np.broadcast_to(np.eye(2), (200, 2, 2)))
    for qi, qdi, Gi in zip(q, qd, G):
        qt, qtd = ref.full_state(qi, qdi, robot.assembly)
        assert np.allclose(Gi @ qdi, qtd, rtol=1e-10, atol=1e-13)
        A, _ = ref.constraint(qt, qtd)
        assert np.abs(A @ Gi).max() < 1e-13  # gamma spans the constraint's null space
    # gamma' q' by central differences of q~' along the motion.
    h = 1e-6
    for qi, qdi in zip(q[:50], qd[:50]):
        fwd = robot.gamma(qi + h * qdi) @ qdi
        bwd = robot.gamma(qi - h * qdi) @ qdi
        assert np.allclose(robot.gamma_dot_qd(qi, qdi), (fwd - bwd) / (2 * h), rtol=1e-6, atol=1e-8)


@pytest.mark.parametrize("assembly", [1, -1])
def test_reduced_inertia_symmetric_positive_definite(robot, rng, assembly):
    r = Robot(robot.parameters, backend="c", assembly=assembly)
    q, _, _ = sample_states(r, 5000, rng, min_sing=0.02)
    M = r.reduced_inertia(q)
    assert np.abs(M - np.swapaxes(M, -1, -2)).max() <= 1e-15 * np.abs(M).max()
    assert np.linalg.eigvalsh(M).min() > 0
    # The inertia varies by an order of magnitude or more across the workspace.
    ev = np.linalg.eigvalsh(M)
    assert ev[:, 1].max() / ev[:, 1].min() > 10


def test_dm_dt_minus_2c_is_skew_symmetric(robot, rng):
    q, qd, _ = sample_states(robot, 300, rng)
    h = 1e-6
    Mdot = (robot.reduced_inertia(q + h * qd) - robot.reduced_inertia(q - h * qd)) / (2 * h)
    N = Mdot - 2 * robot.reduced_coriolis(q, qd)
    scale = np.abs(Mdot).max(axis=(-1, -2))
    assert (np.abs(N + np.swapaxes(N, -1, -2)).max(axis=(-1, -2)) / scale).max() < 1e-6
    # And the full model's Christoffel form, exactly: dM~/dt is linear in q~'.
    ref = ReferenceModel(robot.parameters)
    for qi, qdi in zip(q[:20], qd[:20]):
        qt, qtd = ref.full_state(qi, qdi, robot.assembly)
        Md = (robot.full_inertia(qt + h * qtd) - robot.full_inertia(qt - h * qtd)) / (2 * h)
        Nf = Md - 2 * robot.full_coriolis(qt, qtd)
        assert np.abs(Nf + Nf.T).max() < 1e-8 * np.abs(Md).max()


def _rk4_away_from_singularities(robot, q0, qd0, dt, steps, torque=None, keep=4):
    """RK4 on the states of a batch whose motion stays clear of singularities.

    A free five-bar can run into its type II singularity (or, under gravity, fall to
    it). A coarse screening run (10 dt, |sin| >= 0.05 required) drops such states; the
    survivors are then integrated at dt.
    """
    screen = Robot(robot.parameters, backend=robot.backend, assembly=robot.assembly, singular_tol=0.05)
    while True:
        try:
            rk4(screen, q0, qd0, 10 * dt, steps // 10, torque=torque)
            break
        except SimulationError as exc:
            drop = exc.cause.index[0]
            q0, qd0 = np.delete(q0, drop, axis=0), np.delete(qd0, drop, axis=0)
            assert len(q0) >= keep
    return q0, qd0, rk4(robot, q0, qd0, dt, steps, torque=torque)


@pytest.mark.parametrize("gravity", ["horizontal", "vertical"])
def test_zero_torque_rk4_conserves_energy(robot, rng, gravity):
    r = Robot(robot.parameters.with_gravity(GRAVITY[gravity]), backend="c")
    ref = ReferenceModel(r.parameters)
    q0, qd0, _ = sample_states(r, 24 if gravity == "horizontal" else 96, rng, min_sing=0.3, qd_scale=1.0)
    q0, qd0, traj = _rk4_away_from_singularities(r, q0, qd0, dt=1e-4, steps=10_000)
    # Energy scale: the largest kinetic energy met along each run.
    scale = r.kinetic_energy(traj.q, traj.qd).max(axis=0)
    for k in range(len(q0)):
        e0 = ref.energy(traj.q[0, k], traj.qd[0, k], r.assembly)
        e1 = ref.energy(traj.q[-1, k], traj.qd[-1, k], r.assembly)
        assert abs(e1 - e0) / scale[k] < 1e-8


def test_power_balance_with_torque(robot, rng):
    """E(T) - E(0) = integral of tau . q' dt, both integrated with RK4 at 1e-4 s (0.25 s: 2500 steps)."""
    r = Robot(robot.parameters.with_gravity((0.0, -9.81)), backend="c")
    ref = ReferenceModel(r.parameters)
    q0, qd0, _ = sample_states(r, 48, rng, min_sing=0.3, qd_scale=0.5)

    def tau(t, q, qd):
        one = np.ones(q.shape[:-1])
        return np.stack([0.02 * np.cos(7 * t) * one, -0.015 * np.sin(5 * t) * one], axis=-1)

    dt, steps = 1e-4, 2500
    q0, qd0, traj = _rk4_away_from_singularities(r, q0, qd0, dt, steps, torque=tau, keep=3)
    # Simpson's rule over the logged power tau . q'.
    power = np.einsum("nki,nki->nk", np.stack([tau(t, q, v) for t, q, v in zip(traj.t, traj.q, traj.qd)]), traj.qd)
    w = np.ones(steps + 1)
    w[1:-1:2], w[2:-1:2] = 4, 2
    work = dt / 3 * (w[:, None] * power).sum(axis=0)
    scale = r.kinetic_energy(traj.q, traj.qd).max(axis=0)
    for k in range(len(q0)):
        de = ref.energy(traj.q[-1, k], traj.qd[-1, k], 1) - ref.energy(q0[k], qd0[k], 1)
        assert abs(work[k]) > 1e-4  # the torques do real work
        assert abs(de - work[k]) < 1e-8 * scale[k]


def test_singularity_is_a_typed_error_with_the_configuration(robot):
    """At the edge of the closure (h = 0) links 13 and 23 are aligned: a type II singularity."""
    ref = ReferenceModel(robot.parameters)

    def closes(psi21):
        try:
            ref.passive_angles(np.array([np.pi, psi21]), 1)
            return True
        except ValueError:
            return False

    lo, hi = np.pi / 2, 0.0  # closes at psi21 = pi/2, does not at 0 (elbows 0.248 m apart)
    assert closes(lo) and not closes(hi)
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if closes(mid) else (lo, mid)
    q = np.array([[np.pi, np.pi / 2], [np.pi, lo]])
    with pytest.raises(SingularityError) as info:
        robot.forward_dynamics(q, np.zeros((2, 2)), np.zeros((2, 2)))
    assert info.value.index == (1,)
    assert np.allclose(info.value.configuration, [np.pi, lo])
    with pytest.raises(SingularityError):
        robot.reduced_inertia(q[1])
    # Just inside the tolerance band it is still refused; well outside it evaluates.
    loose = Robot(robot.parameters, backend="c", singular_tol=0.5)
    with pytest.raises(SingularityError):
        loose.gamma(q)
    assert np.isfinite(robot.forward_dynamics(q[0], [0, 0], [0, 0])).all()


def test_backends_agree(robot, robot_numpy, rng):
    for gravity in ((0.0, 0.0), (0.0, -9.81)):
        rc = Robot(robot.parameters.with_gravity(gravity), backend="c")
        rn = Robot(robot.parameters.with_gravity(gravity), backend="numpy")
        q, qd, tau = sample_states(rc, 10_000, rng, min_sing=0.05)
        for name, args in [("forward_dynamics", (q, qd, tau)), ("reduced_inertia", (q,)),
                           ("reduced_coriolis", (q, qd)), ("reduced_gravity", (q,)),
                           ("full_coordinates", (q,)), ("tool_position", (q,)), ("gamma", (q,))]:
            a, b = getattr(rc, name)(*args), getattr(rn, name)(*args)
            norm = np.linalg.norm(b.reshape(len(q), -1), axis=-1)
            err = np.linalg.norm((a - b).reshape(len(q), -1), axis=-1)
            if name == "reduced_gravity" and gravity == (0.0, 0.0):
                assert np.abs(a).max() == 0 and np.abs(b).max() == 0
                continue
            assert (err / norm).max() < 1e-12, name
        pts = rc.tool_position(q)
        a = rc.inverse_kinematics(pts, full=True, masked=True)
        b = rn.inverse_kinematics(pts, full=True, masked=True)
        assert np.array_equal(np.ma.getmaskarray(a), np.ma.getmaskarray(b))
        assert (~np.ma.getmaskarray(a)).sum() > 1000
        # Where a chain is nearly straight (|sin psi_i2| small) the inverse kinematics' sqrt
        # magnifies a last-bit difference of the tool point by 1/|sin psi_i2|: compare there
        # to that bound (a point at psi12 = -1.1e-5 differs by 2.5e-11).
        scale = 1.0 / np.maximum(np.minimum(np.abs(np.sin(b[:, 2])), np.abs(np.sin(b[:, 3]))), 1e-6)
        assert (np.abs(a - b).max(axis=-1) / np.maximum(scale, 1.0)).max() < 1e-12


# --- the thesis variant (Appendix A's kinetic energy) --------------------------------------

@pytest.mark.parametrize("assembly", [1, -1])
def test_thesis_variant_matches_its_own_lagrange_multiplier_model(robot, rng, assembly):
    r = Robot(robot.parameters.with_gravity((0.0, -9.81)), backend="c", model="thesis", assembly=assembly)
    ref = ReferenceModel(r.parameters, variant="thesis")
    q, qd, tau = sample_states(r, 1000, rng)
    got = r.forward_dynamics(q, qd, tau)
    expected = np.array([ref.accelerations(*s, assembly) for s in zip(q, qd, tau)])
    assert (np.linalg.norm(got - expected, axis=-1) / np.linalg.norm(expected, axis=-1)).max() < 1e-9
    # ... and differs from the physical model by far more than round-off.
    phys = Robot(r.parameters, backend="c", assembly=assembly).forward_dynamics(q, qd, tau)
    assert np.median(np.linalg.norm(got - phys, axis=-1) / np.linalg.norm(phys, axis=-1)) > 0.01


def test_thesis_factorisation_is_not_skew_symmetric(robot, rng):
    r = Robot(robot.parameters, backend="c", model="thesis")
    q, qd, _ = sample_states(r, 100, rng)
    h = 1e-6
    Mdot = (r.reduced_inertia(q + h * qd) - r.reduced_inertia(q - h * qd)) / (2 * h)
    N = Mdot - 2 * r.reduced_coriolis(q, qd)
    asym = np.abs(N + np.swapaxes(N, -1, -2)).max(axis=(-1, -2)) / np.abs(Mdot).max(axis=(-1, -2))
    assert np.median(asym) > 1e-2
    # Same C q' as a Christoffel factorisation would give: the energy balance still holds.
    ref = ReferenceModel(r.parameters, variant="thesis")
    q0, qd0, traj = _rk4_away_from_singularities(r, *sample_states(r, 24, rng, min_sing=0.3)[:2], 1e-4, 5000)
    scale = r.kinetic_energy(traj.q, traj.qd).max(axis=0)
    for k in range(len(q0)):
        drift = ref.energy(traj.q[-1, k], traj.qd[-1, k], 1) - ref.energy(q0[k], qd0[k], 1)
        assert abs(drift) < 1e-8 * scale[k]
