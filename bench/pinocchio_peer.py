"""A Pinocchio peer for the benchmarks: the same five-bar as two serial chains closed by a
rigid point constraint, its accelerations from ``pinocchio.constraintDynamics``.

The model is the one tests/test_fullcoord_peers.py builds (planar revolute joints about z:
base joints at x = a_i1, elbows at a_i2 along the proximal links, the chain ends at a_i3
along the distal links held together by a CONTACT_3D constraint; masses, centres of mass and
I_zz from the description). ``bench(robot)`` first checks that the active accelerations
agree with ``Robot.forward_dynamics`` on workspace states, then times both per state, in
the same process, and returns the ratios. Needs ``pip install pin`` (the bench extra).
"""
from __future__ import annotations

import time

import numpy as np

#: Pinocchio's joint order: psi11, psi12, psi21, psi22 (fivebar's full coordinates: psi11, psi21, psi12, psi22).
ORDER = [0, 2, 1, 3]


def build(P):
    """accel(qt, qtd, tau) -> (4,) full accelerations in fivebar's order, from Pinocchio."""
    import pinocchio as pin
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

    def accel(qt, qtd, tau):
        a = pin.constraintDynamics(model, data, qt[ORDER], qtd[ORDER], np.array([tau[0], 0.0, tau[1], 0.0]),
                                   models, datas, prox)
        return np.asarray(a)[ORDER]

    return accel


def bench(robot, states: int = 400, seed: int = 5) -> dict:
    """Agreement on ``states`` workspace states, then us per state: Pinocchio's constrained
    dynamics call against fivebar's single call (C entry point) and batch, same process."""
    accel = build(robot.parameters)
    rng = np.random.default_rng(seed)
    pts = np.column_stack([rng.uniform(0.0, 0.08, states), rng.uniform(0.12, 0.20, states)])
    q = robot.inverse_kinematics(pts)
    qd, tau = rng.normal(size=q.shape), 0.01 * rng.normal(size=q.shape)
    qt = robot.full_coordinates(q)
    qtd = np.einsum("nij,nj->ni", robot.gamma(q), qd)
    ours = robot.forward_dynamics(q, qd, tau)
    theirs = np.array([accel(qt[k], qtd[k], tau[k])[:2] for k in range(states)])
    err = float(np.max(np.abs(ours - theirs)))
    scale = float(np.max(np.abs(ours)))
    res = {"states": states, "max_abs_difference_rad_s2": float(f"{err:.3g}"), "max_abs_acceleration": round(scale, 2)}
    res["agree"] = err <= 1e-8 * (1.0 + scale)
    if not res["agree"]:
        return res

    def per_state(fn, repeat=5):
        best = float("inf")
        for _ in range(repeat):
            t = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t)
        return best / states * 1e6

    pin_us = per_state(lambda: [accel(qt[k], qtd[k], tau[k]) for k in range(states)])
    single_us = per_state(lambda: [robot.forward_dynamics(q[k], qd[k], tau[k]) for k in range(states)])
    batch_us = per_state(lambda: robot.forward_dynamics(q, qd, tau), repeat=20)
    res.update(pinocchio_us_per_state=round(pin_us, 3), fivebar_single_call_us=round(single_us, 3),
               fivebar_batch_us_per_state=round(batch_us, 4))
    res["pinocchio_over_single_call"] = round(pin_us / single_us, 1)
    res["pinocchio_over_batch"] = round(pin_us / batch_us, 1)
    return res
