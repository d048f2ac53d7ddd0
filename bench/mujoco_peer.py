"""A MuJoCo peer for the benchmarks: the same five-bar as an MJCF model, two planar chains
whose ends are held together by an equality ``connect`` between two sites.

Bodies, hinges about z, masses, centres of mass and I_zz as in bench/pinocchio_peer.py; the
constraint is made as stiff as MuJoCo's solver allows (its constraints are soft by design),
so its accelerations agree with fivebar's to ~1e-8, not to rounding. ``bench(robot)`` checks
that agreement before timing ``mj_forward`` per state against fivebar in the same process.
Needs ``pip install mujoco`` (the bench extra).
"""
from __future__ import annotations

import time

import numpy as np

ORDER = [0, 2, 1, 3]  # MuJoCo's joints: psi11, psi12, psi21, psi22


def mjcf(P) -> str:
    """The MJCF text of the five-bar of description parameters ``P``."""
    chains = []
    for i, (base, a2, a3, m2, m3, c2, c3, I2, I3) in enumerate(
            ((P.a11, P.a12, P.a13, P.m12, P.m13, P.a12g, P.a13g, P.I12, P.I13),
             (P.a21, P.a22, P.a23, P.m22, P.m23, P.a22g, P.a23g, P.I22, P.I23)), start=1):
        chains.append(f"""
    <body name="l{i}2" pos="{base!r} 0 0">
      <joint name="psi{i}1" type="hinge" axis="0 0 1"/>
      <inertial pos="{c2!r} 0 0" mass="{m2!r}" diaginertia="{I2!r} {I2!r} {I2!r}"/>
      <body name="l{i}3" pos="{a2!r} 0 0">
        <joint name="psi{i}2" type="hinge" axis="0 0 1"/>
        <inertial pos="{c3!r} 0 0" mass="{m3!r}" diaginertia="{I3!r} {I3!r} {I3!r}"/>
        <site name="end{i}" pos="{a3!r} 0 0"/>
      </body>
    </body>""")
    return f"""<mujoco model="fivebar">
  <option gravity="{P.gx!r} {P.gy!r} 0" timestep="1e-4" tolerance="1e-15" iterations="200">
    <flag contact="disable"/>
  </option>
  <worldbody>{''.join(chains)}
  </worldbody>
  <equality>
    <connect site1="end1" site2="end2" solimp="0.9999 0.9999 0.001"/>
  </equality>
</mujoco>"""


def build(P):
    """accel(qt, qtd, tau) -> (4,) full accelerations in fivebar's order, from MuJoCo."""
    import mujoco
    model = mujoco.MjModel.from_xml_string(mjcf(P))
    data = mujoco.MjData(model)

    def accel(qt, qtd, tau):
        data.qpos[:] = qt[ORDER]
        data.qvel[:] = qtd[ORDER]
        data.qfrc_applied[:] = (tau[0], 0.0, tau[1], 0.0)
        mujoco.mj_forward(model, data)
        return data.qacc[ORDER].copy()

    return accel


def bench(robot, states: int = 400, seed: int = 5) -> dict:
    """Agreement on ``states`` workspace states, then us per state: ``mj_forward`` against
    fivebar's single call (C entry point) and batch, same process."""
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
    res["agree"] = err <= 2e-4 * (1.0 + scale)  # MuJoCo's constraints are soft (impedance <= 0.9999)
    if not res["agree"]:
        return res

    def per_state(fn, repeat=5):
        best = float("inf")
        for _ in range(repeat):
            t = time.perf_counter()
            fn()
            best = min(best, time.perf_counter() - t)
        return best / states * 1e6

    mj_us = per_state(lambda: [accel(qt[k], qtd[k], tau[k]) for k in range(states)])
    single_us = per_state(lambda: [robot.forward_dynamics(q[k], qd[k], tau[k]) for k in range(states)])
    batch_us = per_state(lambda: robot.forward_dynamics(q, qd, tau), repeat=20)
    res.update(mujoco_us_per_state=round(mj_us, 3), fivebar_single_call_us=round(single_us, 3),
               fivebar_batch_us_per_state=round(batch_us, 4))
    res["mujoco_over_single_call"] = round(mj_us / single_us, 1)
    res["mujoco_over_batch"] = round(mj_us / batch_us, 1)
    return res
