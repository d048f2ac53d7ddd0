"""The full-coordinate model against independent peers (issue 18).

- A Lagrange-multiplier model built here from scratch with sympy.physics.mechanics
  (LagrangesMethod with the loop closure as holonomic constraints; nothing from
  fivebar.derive): accelerations and multipliers at random states, singular ones included,
  and the issue's crossing integrated by SciPy's DOP853 at tight tolerances.
- Pinocchio's constrained dynamics (``constraintDynamics`` with a 3-D point constraint
  between the chain ends), an optional test extra: ``pip install -e '.[peers]'`` (or
  ``pip install pin``) to run it; skipped with that message otherwise.
"""
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from sympy.physics import mechanics as me

from fivebar.runtime import Robot
from fivebar.runtime.fullcoord import fullcoord_module, parameters_of, simulate_full

GRAVITY = (0.0, -9.81)
Q0 = np.radians([120.0, 60.0])
QD0 = np.array([1.0, -0.5])
T_END = 0.3
PIN_HINT = "Pinocchio is not installed: pip install -e '.[peers]' (or pip install pin) to run this peer check"


@pytest.fixture(scope="module")
def robot():
    return Robot.default(backend="auto", gravity=GRAVITY)


@pytest.fixture(scope="module")
def reference(robot):
    """simulate_full on the issue's case, logged every 0.1 ms."""
    return simulate_full(robot, Q0, QD0, dt=1e-5, steps=30000, log_every=10)


@pytest.fixture(scope="module")
def lagrange(robot):
    """The five-bar by LagrangesMethod: y' = f(y) with y = [q~, q~'] (rad, rad/s), and the
    multipliers, as NumPy functions of the state and the torques."""
    P = robot.parameters
    q = me.dynamicsymbols("psi11 psi21 psi12 psi22")
    qd = [x.diff(me.dynamicsymbols._t) for x in q]
    t1, t2 = sp.symbols("tau11 tau21")
    N = me.ReferenceFrame("N")
    O = me.Point("O")
    O.set_vel(N, 0)
    bodies, loads, ends = [], [], []
    for i, (qa, qp) in enumerate(((q[0], q[2]), (q[1], q[3]))):
        c = [(P.a11, P.a12, P.a13, P.m12, P.m13, P.a12g, P.a13g, P.I12, P.I13),
             (P.a21, P.a22, P.a23, P.m22, P.m23, P.a22g, P.a23g, P.I22, P.I23)][i]
        base_x, l2, l3, m2, m3, g2, g3, I2, I3 = (sp.Float(v, 17) for v in c)
        prox = N.orientnew(f"P{i}", "Axis", (qa, N.z))
        dist = prox.orientnew(f"D{i}", "Axis", (qp, prox.z))
        base = O.locatenew(f"B{i}", base_x * N.x)
        base.set_vel(N, 0)
        elbow = base.locatenew(f"E{i}", l2 * prox.x)
        cm2 = base.locatenew(f"G{i}2", g2 * prox.x)
        cm3 = elbow.locatenew(f"G{i}3", g3 * dist.x)
        end = elbow.locatenew(f"T{i}", l3 * dist.x)
        for pt, fr, org in ((elbow, prox, base), (cm2, prox, base), (cm3, dist, elbow), (end, dist, elbow)):
            pt.v2pt_theory(org, N, fr)
        bodies += [me.RigidBody(f"L{i}2", cm2, prox, m2, (me.inertia(prox, 0, 0, I2), cm2)),
                   me.RigidBody(f"L{i}3", cm3, dist, m3, (me.inertia(dist, 0, 0, I3), cm3))]
        g = sp.Float(P.gx, 17) * N.x + sp.Float(P.gy, 17) * N.y
        loads += [(cm2, m2 * g), (cm3, m3 * g), (prox, (t1 if i == 0 else t2) * N.z)]
        ends.append(end.pos_from(O))
    closure = ends[0] - ends[1]
    lm = me.LagrangesMethod(me.Lagrangian(N, *bodies), q, forcelist=loads, frame=N,
                            hol_coneqs=[closure.dot(N.x), closure.dot(N.y)])
    lm.form_lagranges_equations()
    args = (*q, *qd, t1, t2)
    mass = sp.lambdify(args, lm.mass_matrix_full, "numpy")
    forcing = sp.lambdify(args, lm.forcing_full, "numpy")

    def solve(y, tau):
        values = (*y, *tau)
        return np.linalg.solve(np.array(mass(*values), float), np.array(forcing(*values), float).ravel())

    return solve


def test_accelerations_match_the_lagrange_multiplier_model(robot, reference, lagrange):
    fc = fullcoord_module(robot.model)
    pk = parameters_of(robot)
    rng = np.random.default_rng(18)
    # States of the crossing (the singular instant among them) with random torques.
    picks = rng.choice(len(reference.t), 40, replace=False)
    k_s = int(np.argmin(np.abs(reference.assembly_measure)))
    qt = reference.qt[np.append(picks, k_s)]
    qtd = reference.qtd[np.append(picks, k_s)]
    tau = rng.uniform(-0.1, 0.1, (len(qt), 2))
    out, status = fc.dynamics(qt, qtd, tau, pk, 0.0, 0.0)
    assert not status.any()
    assert abs(reference.assembly_measure[k_s]) < 1e-2  # that one is at the singularity
    for k in range(len(qt)):
        sol = lagrange(np.concatenate([qt[k], qtd[k]]), tau[k])
        qdd, lam = sol[4:8], sol[8:10]
        scale = 1.0 + np.max(np.abs(qdd))
        np.testing.assert_allclose(out[k, :4], qdd, atol=1e-11 * scale, rtol=0)
        # LagrangesMethod's multipliers enter with the opposite sign convention.
        np.testing.assert_allclose(np.abs(out[k, 4:]), np.abs(lam), rtol=1e-9, atol=1e-12)


def test_the_crossing_matches_an_adaptive_integration_of_the_multiplier_model(reference, lagrange):
    sol = solve_ivp(lambda t, y: lagrange(y, (0.0, 0.0))[:8], (0.0, reference.t[-1]),
                    np.concatenate([reference.qt[0], reference.qtd[0]]), method="DOP853",
                    rtol=1e-12, atol=1e-13, t_eval=reference.t[::30], dense_output=False)
    assert sol.success
    err = np.max(np.abs(sol.y[:4].T - reference.qt[::30]))
    print(f"multiplier model vs simulate_full: {err:.3g} rad, {sol.nfev} evaluations")
    assert err < 1e-8, f"largest difference {err:.3g} rad"


def _pinocchio_model(P):
    pin = pytest.importorskip("pinocchio", reason=PIN_HINT)
    model = pin.Model()
    model.gravity.linear = np.array([P.gx, P.gy, 0.0])
    ends = []
    for base, a2, a3, m2, m3, c2, c3, I2, I3 in ((P.a11, P.a12, P.a13, P.m12, P.m13, P.a12g, P.a13g, P.I12, P.I13),
                                                 (P.a21, P.a22, P.a23, P.m22, P.m23, P.a22g, P.a23g, P.I22, P.I23)):
        # Planar links: only I_zz matters; the other two make the inertia physically valid.
        j1 = model.addJoint(0, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([base, 0.0, 0.0])), "base")
        model.appendBodyToJoint(j1, pin.Inertia(m2, np.array([c2, 0.0, 0.0]), np.diag([I2, I2, I2])), pin.SE3.Identity())
        j2 = model.addJoint(j1, pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([a2, 0.0, 0.0])), "elbow")
        model.appendBodyToJoint(j2, pin.Inertia(m3, np.array([c3, 0.0, 0.0]), np.diag([I3, I3, I3])), pin.SE3.Identity())
        ends.append((j2, pin.SE3(np.eye(3), np.array([a3, 0.0, 0.0]))))
    data = model.createData()
    cm = pin.RigidConstraintModel(pin.ContactType.CONTACT_3D, model, ends[0][0], ends[0][1], ends[1][0], ends[1][1],
                                  pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    models, datas = pin.StdVec_RigidConstraintModel(), pin.StdVec_RigidConstraintData()
    models.append(cm)
    datas.append(cm.createData())
    pin.initConstraintDynamics(model, data, models, datas)
    prox = pin.ProximalSettings(1e-14, 1e-12, 50)
    order = [0, 2, 1, 3]  # Pinocchio's joints: psi11, psi12, psi21, psi22

    def accel(qt, qtd, tau):
        a = pin.constraintDynamics(model, data, qt[order], qtd[order], np.array([tau[0], 0.0, tau[1], 0.0]),
                                   models, datas, prox)
        return np.asarray(a)[order]

    return accel


def test_pinocchio_constrained_dynamics_agrees(robot, reference):
    accel = _pinocchio_model(robot.parameters)
    fc = fullcoord_module(robot.model)
    pk = parameters_of(robot)
    k_s = int(np.argmin(np.abs(reference.assembly_measure)))
    rng = np.random.default_rng(7)
    for k in [k_s, *rng.choice(len(reference.t), 20, replace=False)]:
        tau = rng.uniform(-0.1, 0.1, 2)
        out, status = fc.dynamics(reference.qt[k], reference.qtd[k], tau, pk, 0.0, 0.0)
        assert status == 0
        ref = accel(reference.qt[k], reference.qtd[k], tau)
        np.testing.assert_allclose(out[:4], ref, atol=1e-10 * (1.0 + np.max(np.abs(ref))), rtol=0)
    # The whole crossing, integrated by DOP853 on Pinocchio's accelerations.
    sol = solve_ivp(lambda t, y: np.concatenate([y[4:], accel(y[:4], y[4:], (0.0, 0.0))]), (0.0, reference.t[-1]),
                    np.concatenate([reference.qt[0], reference.qtd[0]]), method="DOP853", rtol=1e-12, atol=1e-13,
                    t_eval=reference.t[::30])
    assert sol.success
    err = np.max(np.abs(sol.y[:4].T - reference.qt[::30]))
    print(f"Pinocchio vs simulate_full: {err:.3g} rad, {sol.nfev} evaluations")
    assert err < 1e-8, f"largest difference to Pinocchio {err:.3g} rad"
