"""The rig's stop before the parallel singularity: a unilateral constraint g(q) = |s(q)| >= stop_margin
with an inelastic impact and sliding along it (derive/laws.py rig_impact, rig_slide, rig_settle).

The checks are independent of the law's own arithmetic: s from the full coordinates (the angle
between links 13 and 23), the kinetic energy from the model's inertia, finite differences.
"""
import numpy as np
import pytest

from fivebar.generated import laws
from fivebar.runtime import Robot
from fivebar.runtime.rig import STOP_MARGIN, Rig

# From the calibration pose these volts drive the mechanism straight into the singularity stop
# (near psi = (165.7, 20.3) deg), where friction holds it; ALONG then pushes it into the stop and
# along it (both joints turning, toward smaller angles), AWAY pulls it off.
INTO, ALONG, AWAY = np.array([5.0, -5.0]), np.array([1.0, -7.0]), np.array([-5.0, 5.0])


def _measure(robot, q):
    """|sin(angle from link 13 to link 23)| from the full coordinates (not the stop's own function)."""
    qt = robot.full_coordinates(q)
    return np.abs(np.sin(qt[..., 1] + qt[..., 3] - qt[..., 0] - qt[..., 2]))


def _energy(rig):
    """Kinetic energy with the reflected rotor inertia (J)."""
    M = rig.robot.reduced_inertia(rig.q) + rig.reflected[..., :, None] * np.eye(2)
    return 0.5 * np.einsum("...i,...ij,...j->...", rig.qd, M, rig.qd)


@pytest.fixture(scope="module")
def robots():
    return {"numpy": Robot.default(backend="numpy"), "c": Robot.default(backend="c")}


@pytest.mark.parametrize("backend", ["numpy", "c"])
def test_the_singularity_measure_and_its_gradient(robots, backend):
    robot = robots[backend]
    f = robot._backend.function("singularity_measure")
    rng = np.random.default_rng(3)
    q = np.radians(np.column_stack([rng.uniform(95, 175, 40), rng.uniform(5, 85, 40)]))
    out, status = f(q, robot._p, float(robot.assembly), 0.0)
    ok = status == 0
    assert ok.sum() > 30
    assert np.allclose(np.abs(out[ok, 0]), _measure(robot, q[ok]), atol=1e-12)
    for j in (0, 1):
        dq = np.zeros(2)
        dq[j] = 1e-6
        fd = (f(q + dq, robot._p, float(robot.assembly), 0.0)[0][:, 0]
              - f(q - dq, robot._p, float(robot.assembly), 0.0)[0][:, 0]) / 2e-6
        assert np.allclose(out[ok, 1 + j], fd[ok], rtol=1e-6, atol=1e-7), j


def test_the_impact_removes_only_the_rate_into_the_stop_and_loses_energy():
    """rig_impact on random inertias, normals and rates: the kinetic energy never grows, no rate
    is left into the stop, and a rate leaving the stop is kept as it is."""
    rng = np.random.default_rng(7)
    n = 2000
    L = rng.normal(size=(n, 2, 2))
    M = L @ np.swapaxes(L, 1, 2) + 0.05 * np.eye(2)
    s = rng.uniform(0.05, 0.9, n) * rng.choice([-1.0, 1.0], n)
    grad = rng.normal(size=(n, 2))
    v = rng.normal(size=(n, 2)) * 3
    refl = rng.uniform(0, 0.02, (n, 2))
    Mr = M + refl[:, :, None] * np.eye(2)
    zero = np.zeros(n)
    vp0, vp1, live = laws.rig_impact(s, grad[:, 0], grad[:, 1], zero, M[:, 0, 0], M[:, 0, 1], M[:, 1, 0],
                                     M[:, 1, 1], zero, refl[:, 0], refl[:, 1], v[:, 0], v[:, 1], zero, zero,
                                     zero + 1.0, 1e-3, 1.0)[:3]  # margin 1: every state is at the stop
    vp = np.stack([vp0, vp1], -1)
    T0 = 0.5 * np.einsum("ni,nij,nj->n", v, Mr, v)
    T1 = 0.5 * np.einsum("ni,nij,nj->n", vp, Mr, vp)
    nrm = np.sign(s)[:, None] * grad
    assert np.all(T1 <= T0 * (1 + 1e-12) + 1e-15)
    into = np.einsum("ni,ni->n", nrm, v) < 0
    assert live.all() and into.sum() > 500
    assert np.all(np.einsum("ni,ni->n", nrm, vp) >= -1e-9 * np.abs(v).sum(axis=1))
    assert np.array_equal(vp[~into], v[~into])  # leaving the stop: untouched
    # Approaching: the loss is the normal component's energy, (n.v)^2 / (2 n.M^-1 n).
    sel = into
    w = np.linalg.solve(Mr[sel], nrm[sel][..., None])[..., 0]
    loss = np.einsum("ni,ni->n", nrm[sel], v[sel]) ** 2 / (2 * np.einsum("ni,ni->n", nrm[sel], w))
    assert np.allclose(T0[sel] - T1[sel], loss, rtol=1e-9, atol=1e-13 * T0.max())


def _run_into_the_stop(robot, engine, volts, n, frictionless=False, **kw):
    extra = {"viscous": 0.0, "coulomb": 0.0, "stiction": 0.0} if frictionless else {}
    rig = Rig(robot, engine=engine, **extra, **kw)
    log = []
    for k in range(n):
        rig.write_volts(volts(k) if callable(volts) else volts)
        rig.step()
        log.append((rig.q.copy(), rig.qd.copy(), int(rig.stop_hits)))
    return rig, log


@pytest.mark.parametrize("engine", ["numpy", "c"])
def test_pushed_into_the_stop_the_robot_stays_clear_of_it_and_slides_along_it(robots, engine):
    robot = robots["c"]
    rig, log = _run_into_the_stop(robot, engine, lambda k: INTO if k < 150 else ALONG, 260)
    q = np.array([e[0] for e in log])
    g = _measure(robot, q)
    assert np.all(np.isfinite(q)) and np.all(g >= STOP_MARGIN)  # never inside the stop
    on = g < 1.01 * STOP_MARGIN  # against the stop
    assert on[100:150].all() and log[149][2] > 0  # held there, counted as stop events
    assert np.abs(np.degrees(q[149] - q[110])).max() < 0.01  # at rest: friction holds it (the drive pushes straight in)
    # ALONG: the drive pushes into the stop and along it; both joints move while it stays on the stop.
    stay = 150 + np.argmin(on[150:])  # the first sample off the stop again
    assert stay - 150 > 30
    moved = np.degrees(q[stay - 1] - q[150])
    assert np.all(moved < -5.0), moved


@pytest.mark.parametrize("engine", ["numpy", "c"])
def test_pulled_away_the_robot_leaves_the_stop(robots, engine):
    robot = robots["c"]
    rig, log = _run_into_the_stop(robot, engine, lambda k: INTO if k < 150 else AWAY, 250)
    g = _measure(robot, np.array([e[0] for e in log]))
    assert g[100:150].max() < 1.01 * STOP_MARGIN  # at the stop
    assert g[-1] > 3 * STOP_MARGIN  # and well clear of it


@pytest.mark.parametrize("engine", ["numpy", "c"])
def test_the_energy_never_grows_through_the_impact(robots, engine):
    """Frictionless, the drive off before the stop: the kinetic energy is conserved in flight
    (RK4), drops at the impact and never grows."""
    robot = robots["c"]
    rig = Rig(robot, engine=engine, viscous=0.0, coulomb=0.0, stiction=0.0)
    T, hits = [], []
    for k in range(200):
        rig.write_volts(INTO if k < 30 else np.zeros(2))
        rig.step()
        T.append(float(_energy(rig)))
        hits.append(int(rig.stop_hits))
    T, hits = np.array(T), np.array(hits)
    coast = T[30:]
    assert hits[30] == 0 and hits[-1] > 0  # free flight first, then the stop
    assert np.all(np.diff(coast) <= 1e-9 * coast[:-1])
    impact = 30 + np.argmax(hits[30:] > 0)
    assert np.ptp(T[30:impact - 1]) <= 1e-4 * T[30]  # conserved in flight (RK4, close to the singularity)
    assert T[-1] < 0.1 * T[30]  # most of it lost at the impact (it comes in nearly square)


def test_the_numpy_and_c_rigs_agree_on_a_run_along_the_stop(robots):
    runs = {}
    for engine in ("numpy", "c"):
        rig, log = _run_into_the_stop(robots["c"], engine, lambda k: INTO if k < 150 else ALONG * np.cos((k - 150) / 60.0),
                                      400)
        runs[engine] = np.array([e[0] for e in log]), [e[2] for e in log]
    (qa, ha), (qb, hb) = runs["numpy"], runs["c"]
    assert np.abs(qa - qb).max() <= 1e-6 and ha == hb and ha[-1] > 0


def test_lanes_and_scalar_are_bit_identical_along_the_stop(robots):
    volts = np.array([INTO, ALONG, AWAY, [8.0, 0.0], [0.0, -8.0]])
    out = {}
    for lanes in (True, False):
        rig = Rig(robots["c"], batch=(5,), engine="c", substeps=3)
        rig._engine.lanes = lanes
        qs = []
        for k in range(300):
            rig.write_volts(np.array([INTO] * 5) if k < 100 else volts)
            rig.step()
            qs.append(rig.q.copy())
        out[lanes] = (np.array(qs), rig.stop_hits.copy(), rig.qd.copy())
    # Bit-equal here; in general equal up to where the compiler fuses multiply-adds (test_rig_laws).
    assert np.abs(out[True][0] - out[False][0]).max() <= 1e-12 and np.abs(out[True][2] - out[False][2]).max() <= 1e-9
    assert np.array_equal(out[True][1], out[False][1]) and (out[True][1] > 0).sum() >= 3


@pytest.mark.parametrize("engine", ["numpy", "c"])
def test_a_state_that_cannot_be_evaluated_never_becomes_nan(robots, engine):
    rig = Rig(robots["c"], engine=engine)
    before = rig.q.copy()
    rig.qd = np.array([1e200, -1e200])
    rig.write_volts(np.array([10.0, -10.0]))
    rig.step(5)
    assert np.all(np.isfinite(rig.q)) and np.all(np.isfinite(rig.qd)) and int(rig.stop_hits) > 0
    assert np.all(np.abs(rig.q - before) < 0.5)


@pytest.mark.parametrize("engine", ["numpy", "c"])
def test_a_joint_held_at_its_range_leaves_the_other_the_dynamics_of_its_own_row(robots, engine):
    """Joint 11 pushed into its range limit, joint 21 driven from rest, no friction: joint 21
    accelerates as m_22 q''_2 = tau_2 (its own row with q''_1 = 0), not with the coupled
    (M^-1 tau)_2 of a free mechanism."""
    robot = robots["c"]
    rig = Rig(robot, engine=engine, viscous=0.0, coulomb=0.0, stiction=0.0)
    q0 = rig.q.copy()
    rig.joint_limits = np.array([[0.0, q0[0]], [-1.0, 3.0]])
    volts = np.array([5.0, 2.0])
    tau = rig.N * rig.write_volts(volts) / rig.ktt  # the thesis's drive (Table 9), joint side
    M = robot.reduced_inertia(q0) + rig.reflected[:, None] * np.eye(2)
    n, t = 20, 20 / rig.sample_rate
    rig.step(n)
    held = 0.5 * tau[1] / M[1, 1] * t**2
    coupled = 0.5 * np.linalg.solve(M, tau)[1] * t**2
    assert rig.q[0] == q0[0] and rig.qd[0] == 0.0  # at its limit, at rest
    assert abs(rig.q[1] - q0[1] - held) <= 0.02 * abs(held)
    assert abs(held - coupled) > 0.2 * abs(held)  # the two differ: the check can tell them apart
