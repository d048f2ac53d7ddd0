"""The main job, `fivebar demo --out DIR`: the thesis's campaign, simulated and emulated.

1. Kinematics: Tables 6 and 7 reproduced (fig. 39's configurations drawn).
2. The ideal simulation (§7.2.2): RK4 on the reduced model with ideal torques, Table 12
   (Ziegler-Nichols) and Table 13 (fine-tuned) gains, Table 10 set-point from the
   calibration pose -- the shape of figs 43 and 44.
3. Tuning on the model: ultimate gain by bisection, cross-checked by a relay test and
   the linearised loop; Table 4's rules; fine tuning by ITAE minimisation.
4. The emulated rig (Q4 -> drive -> 1:50 gearbox -> robot, friction fitted to Table 15):
   from the calibration pose to the set-points of Table 15 (horizontal) and Table 16
   (vertical) with the thesis's gains, the auto-tuned gains and a model-based controller;
   a table like Table 15 beside the thesis's numbers.

Writes CSV logs, PNG figures and summary.json to DIR; prints a progress line per stage.
"""
from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

from .control import PID, ModelBased
from .errors import FivebarError
from .experiment import ideal_pid, run_on_rig, step_metrics
from .identify import TABLE15, TABLE16, VERTICAL_GRAVITY
from .rig import Rig
from .robot import Robot
from .tuning import TABLE11, TABLE12_GAINS, TABLE13_GAINS, fine_tune, linearised_ultimate_gain, relay_test, ultimate_gain, zn_gains
from .units import deg_to_rad, m_to_mm, mm_to_m, rad_to_deg

TABLE6 = [(85, 0, 145.33, 119.38), (148, 32, 43.33, 109.67), (145, 35, 43.57, 121.11),
          (120, 60, 48.30, 196.14), (105, 75, 56.73, 222.70), (90, 90, 79.04, 229.32),
          (211, 111, 51.35, 193.87)]
# Table 7 with its x and y columns put back in place (fig. 39's captions).
TABLE7 = [(50, 170, 127.99, 48.24, -95.92, 83.73), (43, 101, 150.31, 29.94, -132.87, 125.90),
          (74, 146, 121.72, 30.31, -100.94, 98.96), (22, 192, 132.91, 67.38, -89.58, 63.93)]
TABLE10_POSE_DEG = (133.4, 41.7)


class _Progress:
    def __init__(self):
        self.start = time.perf_counter()

    def __call__(self, text):
        print(f"[{time.perf_counter() - self.start:5.1f} s] {text}", file=sys.stderr, flush=True)


def _kinematics(robot, out, progress):
    progress("kinematics: Tables 6 and 7")
    rows = []
    print("\nTable 6 -- forward kinematics, tool point (mm)")
    for psi11, psi21, x, y in TABLE6:
        try:
            gx, gy = m_to_mm(robot.tool_position(deg_to_rad([psi11, psi21])))
        except FivebarError:
            gx = gy = float("nan")
        err = float(np.hypot(gx - x, gy - y))
        rows.append({"psi_deg": [psi11, psi21], "thesis_mm": [x, y], "fivebar_mm": [round(gx, 3), round(gy, 3)],
                     "error_mm": round(err, 3)})
        flag = "" if err < 0.01 else "   <- not reproducible (see docs/errata.md)"
        print(f"  ({psi11:5.1f}, {psi21:5.1f}) deg: thesis ({x:7.2f}, {y:7.2f})  fivebar ({gx:8.3f}, {gy:8.3f})  {err:7.3f}{flag}")
    print("Table 7 -- inverse kinematics (deg), x and y put back in place")
    configs = []
    for x, y, *ref in TABLE7:
        qt = robot.inverse_kinematics(mm_to_m([x, y]), full=True)
        configs.append(qt)
        got = rad_to_deg(qt)
        err = float(np.abs(got - np.array(ref)).max())
        rows.append({"tool_mm": [x, y], "thesis_deg": ref, "fivebar_deg": np.round(got, 3).tolist(), "max_error_deg": round(err, 3)})
        print(f"  ({x:3d}, {y:3d}) mm: thesis {ref}  fivebar {np.round(got, 2).tolist()}  max error {err:.3f}")
    from .plots import configurations
    configurations(out / "fig39_configurations.png", robot, configs, [f"x = {x} mm, y = {y} mm" for x, y, *_ in TABLE7])
    return rows


def _ideal(robot, out, progress):
    progress("ideal simulation: Tables 12 and 13 gains, Table 10 set-point, RK4 at 0.1 ms, 4 s")
    q0 = np.asarray(robot.parameters.calibration_pose)
    sp = deg_to_rad(TABLE10_POSE_DEG)
    gains = tuple(np.array([TABLE12_GAINS[k], TABLE13_GAINS[k]]) for k in range(3))
    traj = ideal_pid(robot, q0, sp, gains, duration=4.0)
    traj.save(out / "ideal_simulation.csv")
    m = step_metrics(traj, q0, sp)
    from .plots import step_responses
    step_responses(out / "fig43_44_ideal.png", "Ideal simulation (RK4): Table 12 (ZN) vs Table 13 (fine-tuned) gains",
                   traj.t, traj.q, sp, ["Table 12 (Ziegler-Nichols)", "Table 13 (fine-tuned)"])
    res = {}
    for b, name in enumerate(("table12", "table13")):
        res[name] = {"settling_time_s": m["settling_time"][b].round(3).tolist(), "overshoot_pct": m["overshoot"][b].round(2).tolist(),
                     "steady_state_error_deg": rad_to_deg(m["steady_state_error"][b]).round(4).tolist()}
    print("\nIdeal simulation (RK4, ideal torques): settling (2 %), overshoot")
    for name, r in res.items():
        print(f"  {name}: settling {r['settling_time_s']} s, overshoot {r['overshoot_pct']} %")
    return res


def _tuning(robot, out, progress):
    pose = deg_to_rad(TABLE10_POSE_DEG)
    P = robot.parameters
    result = {}
    kcr, tcr = [], []
    for j, name in enumerate(("11", "21")):
        progress(f"Ziegler-Nichols on the model, joint {name}: bisection on Kp (sampled P loop at {P.sample_rate:g} Hz)")
        u = ultimate_gain(robot, j, pose)
        rl = relay_test(robot, j, pose)
        M = robot.reduced_inertia(pose)
        J = M[j, j] + P.gear_ratio**2 * P.rotor_inertia
        lin = linearised_ultimate_gain(J, P.viscous[j], 1.0 / P.sample_rate, P.gear_ratio)
        result[name] = {"kcr_bisection": round(u["kcr"], 4), "tcr_bisection_s": round(u["tcr"], 4),
                        "kcr_relay": round(rl["ku"], 4), "tcr_relay_s": round(rl["tu"], 4),
                        "kcr_linearised": round(lin[0], 4), "tcr_linearised_s": round(lin[1], 4),
                        "thesis_kcr": TABLE11[name][0], "thesis_tcr_s": TABLE11[name][1],
                        "joint_inertia_kg_m2": round(float(J), 6)}
        kcr.append(u["kcr"])
        tcr.append(u["tcr"])
    progress("how the sample rate and the pose move joint 11's ultimate gain")
    spread = []
    for rate, pose_deg in ((500.0, TABLE10_POSE_DEG), (2000.0, TABLE10_POSE_DEG), (P.sample_rate, (90.0, 90.0)),
                           (P.sample_rate, (145.0, 35.0))):
        u = ultimate_gain(robot, 0, deg_to_rad(pose_deg), rounds=3, sample_rate=rate)
        M = robot.reduced_inertia(deg_to_rad(pose_deg))
        spread.append({"sample_rate_hz": rate, "pose_deg": list(pose_deg), "kcr": round(u["kcr"], 3),
                       "tcr_s": round(u["tcr"], 4), "M11_kg_m2": round(float(M[0, 0]), 6)})
    result["kcr_vs_rate_and_pose"] = spread
    kp, ki, kd = zn_gains(np.array(kcr), np.array(tcr))
    result["zn_gains"] = {"kp": kp.round(4).tolist(), "ki": ki.round(3).tolist(), "kd": kd.round(6).tolist()}
    print("\nZiegler-Nichols on the model (Table 11 beside):")
    for name in ("11", "21"):
        r = result[name]
        print(f"  joint {name}: Kcr {r['kcr_bisection']:.3f} (relay {r['kcr_relay']:.3f}, linearised {r['kcr_linearised']:.3f}; "
              f"thesis {r['thesis_kcr']}), Tcr {r['tcr_bisection_s']:.4f} s (thesis {r['thesis_tcr_s']})")
    print(f"  Table 4 PID rule -> Kp {result['zn_gains']['kp']}, Ki {result['zn_gains']['ki']}, Kd {result['zn_gains']['kd']}")
    for r in result["kcr_vs_rate_and_pose"]:
        print(f"  joint 11 at {r['sample_rate_hz']:g} Hz, pose {r['pose_deg']}: Kcr {r['kcr']:.3f}, Tcr {r['tcr_s']:.4f} s "
              f"(M11 {r['M11_kg_m2']:.5f} kg m^2)")
    progress("fine tuning: ITAE, overshoot <= 5 %, +-10 V (differential evolution, batched rig)")
    ft = fine_tune(robot, P.calibration_pose, pose, duration=0.8, maxiter=10, popsize=5)
    result["fine_tuned"] = {"kp": ft["kp"].round(4).tolist(), "ki": ft["ki"].round(4).tolist(), "kd": ft["kd"].round(5).tolist(),
                            "itae": round(ft["itae"], 6), "simulations": ft["evaluations"], "seconds": round(ft["seconds"], 1)}
    print(f"  fine-tuned: Kp {result['fine_tuned']['kp']}, Ki {result['fine_tuned']['ki']}, Kd {result['fine_tuned']['kd']} "
          f"({ft['evaluations']} simulations in {ft['seconds']:.1f} s)")
    return result


def _campaign(robot, out, progress, tuned):
    P = robot.parameters
    q0 = np.asarray(P.calibration_pose)
    controllers = {
        "thesis (Table 13)": lambda: PID(*(np.asarray(g, float) for g in TABLE13_GAINS), dt=1.0 / P.sample_rate),
        "auto-tuned": lambda: PID(tuned["kp"], tuned["ki"], tuned["kd"], dt=1.0 / P.sample_rate),
    }
    results = {}
    from .plots import step_responses
    for mounting, table, gravity in (("horizontal", TABLE15, (0.0, 0.0)), ("vertical", TABLE16, VERTICAL_GRAVITY)):
        rob = Robot(dataclasses.replace(P, gx=gravity[0], gy=gravity[1]), backend=robot.backend, model=robot.model)
        sps = deg_to_rad(list(table))
        for cname, make in list(controllers.items()) + [("model-based (PD + gravity)", None)]:
            progress(f"emulated rig, {mounting}: {cname} to {len(sps)} set-points")
            rig = Rig(rob, batch=(len(sps),))
            if make is None:
                ctrl = ModelBased(rob, kp=[85.0, 115.0], kd=[2.0, 2.0], mode="pd+g")
            else:
                ctrl = make()
            traj = run_on_rig(rig, ctrl, sps, 1.5)
            tag = f"{mounting}_{cname.split(' ')[0]}"
            traj.save(out / f"rig_{tag}.csv")
            step_responses(out / f"rig_{tag}.png", f"Emulated rig, {mounting}, {cname}", traj.t, traj.q, sps,
                           [f"set-point ({a}, {b}) deg" for a, b in table])
            m = step_metrics(traj, q0, sps)
            rows = []
            for k, spd in enumerate(table):
                rows.append({"setpoint_deg": list(spd), "settling_time_s": m["settling_time"][k].round(3).tolist(),
                             "overshoot_pct": m["overshoot"][k].round(2).tolist(),
                             "error_deg": rad_to_deg(m["steady_state_error"][k]).round(3).tolist(),
                             "error_pct": m["error_percent"][k].round(1).tolist(),
                             "thesis_error_deg": list(table[spd][:2]), "thesis_error_pct": list(table[spd][2:])})
            results.setdefault(mounting, {})[cname] = rows
    print("\nEmulated rig -- steady-state errors as Table 15/16 (deg and % of the move; thesis in brackets)")
    for mounting, by_ctrl in results.items():
        for cname, rows in by_ctrl.items():
            print(f"  {mounting}, {cname}:")
            for r in rows:
                st = ", ".join("inf" if not np.isfinite(s) else f"{s:.2f}" for s in r["settling_time_s"])
                print(f"    ({r['setpoint_deg'][0]:3d}, {r['setpoint_deg'][1]:3d}): err {r['error_deg'][0]:+6.2f} {r['error_deg'][1]:+6.2f} deg "
                      f"[{r['thesis_error_deg'][0]:+.2f} {r['thesis_error_deg'][1]:+.2f}], "
                      f"{r['error_pct'][0]:+6.1f} {r['error_pct'][1]:+6.1f} % [{r['thesis_error_pct'][0]:+.1f} {r['thesis_error_pct'][1]:+.1f}], "
                      f"settling {st} s, overshoot {r['overshoot_pct'][0]:.1f} {r['overshoot_pct'][1]:.1f} %")
    return results


def _finite(x):
    """JSON has no infinity: a run that never settles is reported as null."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x


def run_demo(out: Path, backend: str = "auto", robot_file=None) -> int:
    progress = _Progress()
    out.mkdir(parents=True, exist_ok=True)
    robot = Robot.from_file(robot_file, backend=backend)
    progress(repr(robot))
    summary = {"robot": robot.parameters.name, "backend": robot.backend}
    summary["kinematics"] = _kinematics(robot, out, progress)
    summary["ideal"] = _ideal(robot, out, progress)
    summary["tuning"] = _tuning(robot, out, progress)
    summary["rig"] = _campaign(robot, out, progress, summary["tuning"]["fine_tuned"])
    (out / "summary.json").write_text(json.dumps(_finite(summary), indent=1) + "\n")
    progress(f"done: figures, CSV logs and summary.json in {out}")
    return 0
