"""The main job, `fivebar demo --out DIR`.

Reproduces the thesis's kinematic tables (Tables 6 and 7) with the embedded Quanser
description, then runs an open-loop simulation of the reduced model from the Table 10
pose (a torque pulse, RK4 at 0.1 ms), printing a summary and writing CSV logs to DIR.
The closed-loop campaign on the emulated rig extends this once the rig lands.
"""
from __future__ import annotations

import csv
import sys
import time
from pathlib import Path

import numpy as np

from .errors import FivebarError
from .robot import Robot
from .simulate import SimulationError, rk4
from .units import deg_to_rad, m_to_mm, mm_to_m, rad_to_deg

TABLE6 = [(85, 0, 145.33, 119.38), (148, 32, 43.33, 109.67), (145, 35, 43.57, 121.11),
          (120, 60, 48.30, 196.14), (105, 75, 56.73, 222.70), (90, 90, 79.04, 229.32),
          (211, 111, 51.35, 193.87)]
# Table 7 with its x and y columns put back in place (fig. 39's captions).
TABLE7 = [(50, 170, 127.99, 48.24, -95.92, 83.73), (43, 101, 150.31, 29.94, -132.87, 125.90),
          (74, 146, 121.72, 30.31, -100.94, 98.96), (22, 192, 132.91, 67.38, -89.58, 63.93)]
TABLE10_POSE_DEG = (133.4, 41.7)


def _progress(text: str, start: float) -> None:
    print(f"[{time.perf_counter() - start:5.1f} s] {text}", file=sys.stderr, flush=True)


def run_demo(out: Path, backend: str = "auto", robot_file=None) -> int:
    start = time.perf_counter()
    out.mkdir(parents=True, exist_ok=True)
    robot = Robot.from_file(robot_file, backend=backend)
    _progress(f"{robot!r}", start)

    print("\nTable 6 - forward kinematics (thesis -> fivebar)")
    print(f"{'psi11':>7} {'psi21':>7} | {'x thesis':>9} {'y thesis':>9} | {'x':>9} {'y':>9} | {'error mm':>8}")
    rows6 = []
    for psi11, psi21, x, y in TABLE6:
        try:
            gx, gy = m_to_mm(robot.tool_position(deg_to_rad([psi11, psi21])))
        except FivebarError:
            gx = gy = float("nan")
        err = float(np.hypot(gx - x, gy - y))
        rows6.append((psi11, psi21, x, y, round(gx, 4), round(gy, 4), round(err, 4)))
        print(f"{psi11:7.1f} {psi21:7.1f} | {x:9.2f} {y:9.2f} | {gx:9.3f} {gy:9.3f} | {err:8.3f}")
    print("\nTable 7 - inverse kinematics, x and y put back in place (thesis -> fivebar, deg)")
    rows7 = []
    for x, y, *ref in TABLE7:
        got = rad_to_deg(robot.inverse_kinematics(mm_to_m([x, y]), full=True))
        err = float(np.abs(got - np.array(ref)).max())
        rows7.append((x, y, *ref, *np.round(got, 4), round(err, 4)))
        print(f"({x:3d}, {y:3d}) mm: thesis {ref} -> {np.round(got, 2).tolist()}  max error {err:.3f} deg")
    with open(out / "kinematics_tables.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["table", "in1", "in2", "thesis1", "thesis2", "thesis3", "thesis4", "got1", "got2", "got3", "got4", "max_error"])
        for r in rows6:
            w.writerow(["6", r[0], r[1], r[2], r[3], "", "", r[4], r[5], "", "", r[6]])
        for r in rows7:
            w.writerow(["7", *r])

    _progress("open-loop simulation: 10 mN m / -10 mN m torque pulse for 50 ms from the Table 10 pose", start)
    q0 = deg_to_rad(TABLE10_POSE_DEG)
    dt, steps = 1e-4, 5000

    def pulse(t, q, qd):
        return np.array([0.01, -0.01]) if t < 0.05 else np.zeros(2)

    try:
        traj = rk4(robot, q0, np.zeros(2), dt, steps, torque=pulse)
        status = "completed"
    except SimulationError as exc:
        traj, status = exc.log, f"stopped: {exc.cause}"
    energy = robot.kinetic_energy(traj.q, traj.qd)
    with open(out / "open_loop.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t_s", "psi11_deg", "psi21_deg", "dpsi11_deg_s", "dpsi21_deg_s", "kinetic_energy_J"])
        for t, q, qd, e in zip(traj.t[::10], traj.q[::10], traj.qd[::10], energy[::10]):
            w.writerow([f"{t:.4f}", *np.round(rad_to_deg(q), 6), *np.round(rad_to_deg(qd), 6), f"{e:.9g}"])
    after = energy[traj.t >= 0.05]
    drift = float((after.max() - after.min()) / after.max()) if after.size and after.max() > 0 else 0.0
    final = rad_to_deg(traj.q[-1])
    print(f"\nopen loop ({status}): t = {traj.t[-1]:.3f} s, final pose ({final[0]:.3f}, {final[1]:.3f}) deg, "
          f"kinetic energy after the pulse {after.max() if after.size else 0:.3e} J, relative drift {drift:.1e}")
    _progress(f"wrote {out}/kinematics_tables.csv and {out}/open_loop.csv", start)
    return 0
