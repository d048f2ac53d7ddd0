"""The main job, `fivebar demo --out DIR`: the thesis's campaign, simulated and emulated.

1. Kinematics: Tables 6 and 7 reproduced; fig. 39's configurations drawn.
2. The ideal simulation (§7.2.2): RK4 on the reduced model with ideal torques, Table 12
   (Ziegler-Nichols, fig. 43) and Table 13 (fine-tuned, fig. 44) gains, Table 10 set-point
   from the calibration pose.
3. Tuning on the model: ultimate gain by bisection, cross-checked by a relay test and
   the linearised loop; the P-only runs around it (fig. 42); Table 4's rules; fine tuning
   by ITAE minimisation.
4. Stability of the linearised 1 kHz loop (:mod:`fivebar.runtime.stability`) at the
   Table 15/16 set-points for each gain set, checked against frictionless rig runs.
5. The emulated rig (Q4 -> drive -> gearbox -> robot, friction from the description):
   from the calibration pose to the set-points of Table 15 (horizontal) and Table 16
   (vertical) with the thesis's gains, the auto-tuned gains and a model-based controller;
   model and rig overlaid as figs 46-51, a table like Table 15 beside the thesis's numbers.

The thesis's tables are compared only for the robot they were measured on: a description
whose geometry differs from the embedded Quanser one gets its own configurations and no
thesis columns. Writes CSV logs, figures (PNG and SVG), summary.json and rig.md (the
text of docs/rig.md filled with this run's numbers) to DIR; prints a progress line per stage.
"""
from __future__ import annotations

import dataclasses
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

from fivebar.thesis_tables import TABLE6, TABLE7, TABLE10_POSE_DEG, TABLE11, TABLE12_GAINS, TABLE13_GAINS, TABLE15, TABLE16

from .control import PID, ModelBased
from .errors import FivebarError
from .experiment import ideal_pid, run_on_rig, step_metrics
from .identify import DEFAULT_READOUT_TIME, VERTICAL_GRAVITY, fit_bounds
from .rig import Rig
from .robot import Robot
from .simulate import Trajectory
from .stability import loop_stability, plant_matrices
from .tuning import (classify, fine_tune, linearised_ultimate_gain, relay_test,
                     ultimate_gain, zn_gains)
from .units import deg_to_rad, m_to_mm, mm_to_m, rad_to_deg

__all__ = ["run_demo", "TABLE6", "TABLE7", "TABLE10_POSE_DEG", "is_thesis_robot"]

#: Where the issue's stability audit looks besides the Table 15/16 set-points.
EXTRA_STABILITY_POSE_DEG = (90.0, 90.0)
#: Read-out times (s) at which the Table 13 rig errors are reported (the thesis states none).
READOUT_TIMES = (DEFAULT_READOUT_TIME, 3.0)
_GEOMETRY = ("a11", "a12", "a13", "a21", "a22", "a23", "b", "assembly", "working")


def is_thesis_robot(parameters) -> bool:
    """True when the description's geometry is the embedded Quanser robot's (Tables 6, 7 apply)."""
    ref = Robot.default(backend="numpy").parameters
    return all(np.allclose(getattr(parameters, k), getattr(ref, k), rtol=0, atol=1e-9) for k in _GEOMETRY)


class _Progress:
    def __init__(self):
        self.start = time.perf_counter()

    def __call__(self, text):
        print(f"[{time.perf_counter() - self.start:5.1f} s] {text}", file=sys.stderr, flush=True)


def _pyplot():
    """pyplot for the demo's own figures; Agg when there is no display (CI, ssh)."""
    import matplotlib
    if not os.environ.get("MPLBACKEND") and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, out, stem, written):
    from .plots import save
    paths = save(fig, out / stem)
    _pyplot().close(fig)
    written.extend(p.name for p in paths)


def _drive(P):
    """The drive constants of the description, for the controllers."""
    return {"torque_to_voltage": P.torque_to_voltage, "v_limit": P.dac_range}


def _pid(P, gains, **kwargs):
    return PID(*(np.asarray(g, float) for g in gains), dt=1.0 / P.sample_rate, **_drive(P), **kwargs)


def _kinematics(robot, out, progress, thesis, written):
    from .plots import configurations
    progress("kinematics: Tables 6 and 7" if thesis else "kinematics: configurations of this description (no thesis tables)")
    rows = []
    if thesis:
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
        configs, titles = [], []
        for k, (x, y, *ref) in enumerate(TABLE7):
            qt = robot.inverse_kinematics(mm_to_m([x, y]), full=True)
            configs.append(qt)
            titles.append(f"({'abcd'[k]}) x = {x} mm, y = {y} mm")
            got = rad_to_deg(qt)
            err = float(np.abs(got - np.array(ref)).max())
            rows.append({"tool_mm": [x, y], "thesis_deg": ref, "fivebar_deg": np.round(got, 3).tolist(),
                         "max_error_deg": round(err, 3)})
            print(f"  ({x:3d}, {y:3d}) mm: thesis {ref}  fivebar {np.round(got, 2).tolist()}  max error {err:.3f}")
    else:
        configs, titles = [], []
        P = robot.parameters
        for pose in [P.calibration_pose] + [deg_to_rad(p) for p in ((90, 90), (120, 60), (145, 35))]:
            try:
                tool = robot.tool_position(np.asarray(pose, float))
                qt = robot.inverse_kinematics(tool, full=True)
            except FivebarError:
                continue
            configs.append(qt)
            x, y = m_to_mm(tool)
            titles.append(f"({'abcd'[len(titles)]}) x = {x:.1f} mm, y = {y:.1f} mm")
            rows.append({"tool_mm": [round(float(x), 3), round(float(y), 3)], "fivebar_deg": np.round(rad_to_deg(qt), 3).tolist()})
    if configs:
        _save(configurations(robot, configs, titles), out, "fig39_configurations", written)
    return rows


def _ideal(robot, out, progress, written):
    from .plots import joint_responses
    progress("ideal simulation: Tables 12 and 13 gains, Table 10 set-point, RK4 at 0.1 ms, 4 s")
    q0 = np.asarray(robot.parameters.calibration_pose)
    sp = deg_to_rad(TABLE10_POSE_DEG)
    gains = tuple(np.array([TABLE12_GAINS[k], TABLE13_GAINS[k]]) for k in range(3))
    traj = ideal_pid(robot, q0, sp, gains, duration=4.0)
    traj.save(out / "ideal_simulation.csv")
    m = step_metrics(traj, q0, sp)
    for b, (stem, title) in enumerate((("fig43_ziegler_nichols", "Fig. 43: ideal loop with the Table 12 (Ziegler-Nichols) gains"),
                                       ("fig44_fine_tuned", "Fig. 44: ideal loop with the Table 13 (fine-tuned) gains"))):
        fig = joint_responses(traj.t, traj.q[:, b], sp, [("Table 12", "Table 13")[b] + " gains, RK4 0.1 ms"],
                              title + f", from ({rad_to_deg(q0[0]):g}°, {rad_to_deg(q0[1]):g}°)")
        _save(fig, out, stem, written)
    res = {}
    for b, name in enumerate(("table12", "table13")):
        tail = traj.t >= traj.t[-1] - 1.0
        res[name] = {"settling_time_s": m["settling_time"][b].round(3).tolist(), "overshoot_pct": m["overshoot"][b].round(2).tolist(),
                     "steady_state_error_deg": rad_to_deg(m["steady_state_error"][b]).round(4).tolist(),
                     "last_second_amplitude_deg": (rad_to_deg(np.ptp(traj.q[tail, b], axis=0)) / 2).round(2).tolist()}
    print("\nIdeal simulation (RK4, ideal torques): settling (2 %), overshoot")
    for name, r in res.items():
        print(f"  {name}: settling {r['settling_time_s']} s, overshoot {r['overshoot_pct']} %, "
              f"last-second amplitude {r['last_second_amplitude_deg']} deg")
    return res


def _p_only_runs(robot, joint, pose, kps, step=np.radians(0.5), duration=1.0):
    """P-only on ``joint`` at ``pose`` for each gain in kps, the other joint held by Table 13:
    the experiment ``tuning.ultimate_gain`` bisects on (frictionless, fine encoders)."""
    P = robot.parameters
    B = len(kps)
    rig = Rig(robot, batch=(B,), q0=pose, counts_per_rev=2**24, coulomb=0.0, stiction=0.0)
    kp, ki, kd = (np.tile(np.asarray(g, float), (B, 1)) for g in TABLE13_GAINS)
    kp[:, joint], ki[:, joint], kd[:, joint] = kps, 0.0, 0.0
    pid = PID(kp, ki, kd, dt=1.0 / P.sample_rate, derivative_cutoff=None, torque_to_voltage=P.torque_to_voltage,
              v_limit=P.dac_range)
    sp = np.array(pose, float) + np.where(np.arange(2) == joint, step, 0.0)
    return run_on_rig(rig, pid, np.broadcast_to(sp, (B, 2)), duration), sp


def _tuning(robot, out, progress, thesis, written):
    from .plots import ultimate_gain_runs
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
                        "joint_inertia_kg_m2": round(float(J), 6), "links_inertia_kg_m2": round(float(M[j, j]), 6)}
        if thesis:
            result[name].update({"thesis_kcr": TABLE11[name][0], "thesis_tcr_s": TABLE11[name][1]})
        kcr.append(u["kcr"])
        tcr.append(u["tcr"])
    progress("fig. 42: P-only runs below, at and above the ultimate gain" + (" and at the thesis's Kcr" if thesis else ""))
    responses, gains, runs = [], [], {}
    for j, name in enumerate(("11", "21")):
        # Around the measured Kcr; when the bisection found none (no growth up to its bracket), a decade sweep.
        around = [0.7 * kcr[j], kcr[j], 1.3 * kcr[j]] if np.isfinite(kcr[j]) else [1.0, 10.0, 100.0]
        kps = around + ([TABLE11[name][0]] if thesis else [])
        traj, sp = _p_only_runs(robot, j, pose, kps)
        responses.append(traj.q[:, :, j])
        gains.append(kps)
        runs[name] = []
        for b, kp in enumerate(kps):
            kind, ratio, period = classify(traj.t, sp[j] - traj.q[:, b, j])
            runs[name].append({"kp": round(float(kp), 4), "kp_over_kcr": round(float(kp / kcr[j]), 3) if np.isfinite(kcr[j]) else None,
                               "kind": kind,
                               "growth_per_period": None if not np.isfinite(ratio) else round(ratio, 3),
                               "period_s": None if not np.isfinite(period) else round(period, 4)})
    result["p_only_runs"] = runs
    fig = ultimate_gain_runs(traj.t, responses, [pose[0] + np.radians(0.5), pose[1] + np.radians(0.5)], gains, kcr, tcr,
                             thesis=[TABLE11["11"], TABLE11["21"]] if thesis else None,
                             suptitle=f"Fig. 42: P-only steps of 0.5° at ({TABLE10_POSE_DEG[0]:g}°, {TABLE10_POSE_DEG[1]:g}°), "
                                      f"{P.sample_rate:g} Hz, no dry friction")
    _save(fig, out, "fig42_ultimate_gain", written)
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
    print("\nZiegler-Nichols on the model" + (" (Table 11 beside):" if thesis else ":"))
    for name in ("11", "21"):
        r = result[name]
        ref = f"; thesis {r['thesis_kcr']}" if thesis else ""
        reft = f" (thesis {r['thesis_tcr_s']})" if thesis else ""
        print(f"  joint {name}: Kcr {r['kcr_bisection']:.3f} (relay {r['kcr_relay']:.3f}, linearised {r['kcr_linearised']:.3f}{ref}), "
              f"Tcr {r['tcr_bisection_s']:.4f} s{reft}")
        for run in runs[name]:
            ratio = f" ({run['kp_over_kcr']:.2f} Kcr)" if run["kp_over_kcr"] is not None else ""
            print(f"    P-only Kp {run['kp']:.3f}{ratio}: {run['kind']}, period {run['period_s']} s")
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


def _mountings():
    """(name, set-points table, gravity) of the campaign: the thesis's set-points for any robot
    (those outside its workspace are skipped)."""
    return (("horizontal", TABLE15, (0.0, 0.0)), ("vertical", TABLE16, VERTICAL_GRAVITY))


def _with_gravity(robot, gravity):
    return Robot(dataclasses.replace(robot.parameters, gx=gravity[0], gy=gravity[1]), backend=robot.backend, model=robot.model)


def _reachable(robot, table):
    keep = []
    for spd in table:
        try:
            robot.full_coordinates(deg_to_rad(spd))
            keep.append(spd)
        except FivebarError:
            pass
    return keep


def _stability(robot, progress, tuned):
    """Spectral radius per (mounting, pose, gain set), each checked by a frictionless rig run."""
    progress("stability of the linearised 1 kHz loop at the Table 15/16 set-points, checked on the frictionless rig")
    P = robot.parameters
    gain_sets = {"table13": TABLE13_GAINS, "table12": TABLE12_GAINS, "tuned": (tuned["kp"], tuned["ki"], tuned["kd"])}
    entries = []
    for mounting, table, gravity in _mountings():
        rob = _with_gravity(robot, gravity)
        poses_deg = list(_reachable(rob, table))
        if mounting == "horizontal" and EXTRA_STABILITY_POSE_DEG not in poses_deg:
            poses_deg.append(EXTRA_STABILITY_POSE_DEG)
        poses = deg_to_rad(poses_deg)
        found = loop_stability(rob, poses, gain_sets)
        # The same loops on the rig without dry friction: a 0.2 deg step, the last 0.1 s of 0.6 s.
        names = list(gain_sets)
        n = len(found)
        q0 = np.repeat(poses, len(names), axis=0)
        g = [np.array([gain_sets[nm][k] for _ in poses for nm in names], float) for k in range(3)]
        rig = Rig(rob, batch=(n,), q0=q0, coulomb=0.0, stiction=0.0, counts_per_rev=2**24)
        traj = run_on_rig(rig, PID(*g, dt=1.0 / P.sample_rate, **_drive(P)), q0 + np.radians(0.2), 0.6)
        tail = traj.t >= traj.t[-1] - 0.1
        # And with the description's friction, the campaign's move: from the calibration pose, 1.5 s.
        rig_f = Rig(rob, batch=(n,))
        traj_f = run_on_rig(rig_f, PID(*g, dt=1.0 / P.sample_rate, **_drive(P)), q0, READOUT_TIMES[0])
        tail_f = traj_f.t >= traj_f.t[-1] - 0.1
        for k, entry in enumerate(found):
            M, _, _ = plant_matrices(rob, poses[k // len(names)])
            entry["mounting"] = mounting
            entry["joint_inertia_kg_m2"] = np.round(np.diag(M), 6).tolist()
            entry["frictionless_rig_tail_peak_to_peak_deg"] = np.round(rad_to_deg(np.ptp(traj.q[tail, k], axis=0)), 4).tolist()
            entry["frictionless_rig_max_volts"] = round(float(np.abs(traj.u[tail, k]).max()), 3)
            ptp_f = rad_to_deg(np.ptp(traj_f.q[tail_f, k], axis=0))
            entry["rig_with_friction_tail_peak_to_peak_deg"] = np.round(ptp_f, 4).tolist()
            # still: within the encoder's resolution over the last 0.1 s
            entry["settles_with_friction"] = bool(ptp_f.max() <= 360.0 / rig_f.counts_per_rev)
        entries.extend(found)
    print("\nLinearised 1 kHz loop without dry friction: spectral radius (> 1 unstable); frictionless rig, last 0.1 s")
    for e in entries:
        flag = "" if e["stable_without_friction"] else (
            "   <- stable only through friction" if e["settles_with_friction"] else "   <- unstable, with friction too")
        print(f"  {e['mounting']:10s} ({e['pose_deg'][0]:5.1f}, {e['pose_deg'][1]:5.1f}) {e['gains']:8s}: |z| {e['spectral_radius']:.6g}, "
              f"frictionless rig p-p {e['frictionless_rig_tail_peak_to_peak_deg']} deg, max {e['frictionless_rig_max_volts']:.2f} V; "
              f"with friction p-p {e['rig_with_friction_tail_peak_to_peak_deg']} deg{flag}")
    return entries


def _metrics_rows(traj, q0, sps, table, spds, thesis):
    m = step_metrics(traj, q0, sps)
    rows = []
    for k, spd in enumerate(spds):
        row = {"setpoint_deg": list(spd), "settling_time_s": m["settling_time"][k].round(3).tolist(),
               "overshoot_pct": m["overshoot"][k].round(2).tolist(),
               "error_deg": rad_to_deg(m["steady_state_error"][k]).round(3).tolist(),
               "error_pct": m["error_percent"][k].round(1).tolist()}
        if thesis:
            row.update({"thesis_error_deg": list(table[spd][:2]), "thesis_error_pct": list(table[spd][2:])})
        rows.append(row)
    return rows


def _until(traj, t_end):
    keep = traj.t <= t_end + 1e-9
    return Trajectory(traj.t[keep], traj.q[keep], traj.qd[keep], None if traj.u is None else traj.u[keep])


def _campaign(robot, out, progress, tuned, thesis, written):
    from .plots import model_vs_rig
    P = robot.parameters
    q0 = np.asarray(P.calibration_pose)
    readout = READOUT_TIMES[0]
    controllers = {
        "thesis (Table 13)": lambda: _pid(P, TABLE13_GAINS),
        "auto-tuned": lambda: _pid(P, (tuned["kp"], tuned["ki"], tuned["kd"])),
        "model-based (PD + gravity)": None,
    }
    results, later, models = {}, {}, {}
    fig_no = iter(range(46, 52))
    for mounting, table, gravity in _mountings():
        rob = _with_gravity(robot, gravity)
        spds = _reachable(rob, table)
        sps = deg_to_rad(spds)
        progress(f"model simulation, {mounting}: Table 13 gains to {len(sps)} set-points (RK4 at 0.1 ms, ideal torques)")
        model = ideal_pid(rob, np.broadcast_to(q0, sps.shape), sps, TABLE13_GAINS, duration=readout)
        model.save(out / f"model_{mounting}_table13.csv")
        models[mounting] = {"rows": _metrics_rows(model, q0, sps, table, spds, False)}
        for cname, make in controllers.items():
            duration = READOUT_TIMES[-1] if cname.startswith("thesis") else readout
            progress(f"emulated rig, {mounting}: {cname} to {len(sps)} set-points, {duration:g} s each")
            rig = Rig(rob, batch=(len(sps),))
            if make is None:
                ctrl = ModelBased(rob, kp=[85.0, 115.0], kd=[2.0, 2.0], mode="pd+g", gear_ratio=P.gear_ratio, **_drive(P))
            else:
                ctrl = make()
            traj = run_on_rig(rig, ctrl, sps, duration)
            tag = f"{mounting}_{cname.split(' ')[0]}"
            first = _until(traj, readout)
            first.save(out / f"rig_{tag}.csv")
            results.setdefault(mounting, {})[cname] = _metrics_rows(first, q0, sps, table, spds, thesis)
            if cname.startswith("thesis"):
                later[mounting] = {f"{t:g}": [r["error_deg"] for r in _metrics_rows(_until(traj, t), q0, sps, table, spds, False)]
                                   for t in READOUT_TIMES}
                progress(f"figures of Table {15 if mounting == 'horizontal' else 16}: model and rig overlaid, "
                         f"{len(spds)} PNG + SVG")
                for k, spd in enumerate(spds):
                    n = next(fig_no)
                    title = (f"Fig. {n}: ({spd[0]}°, {spd[1]}°){' (vertical)' if mounting == 'vertical' else ''}, "
                             f"Table 13 gains, from ({rad_to_deg(q0[0]):g}°, {rad_to_deg(q0[1]):g}°)")
                    fig = model_vs_rig(model.t, model.q[:, k], first.t, first.q[:, k], sps[k], title,
                                       thesis_error_deg=table[spd][:2] if thesis else None,
                                       readout=(readout - 0.1, readout),
                                       thesis_label="Table 15" if mounting == "horizontal" else "Table 16")
                    _save(fig, out, f"fig{n}_{'rig' if mounting == 'horizontal' else 'vertical'}_{spd[0]}_{spd[1]}", written)
    print(f"\nEmulated rig -- steady-state errors as Table 15/16 at {readout:g} s (deg and % of the move"
          + ("; thesis in brackets)" if thesis else ")"))
    for mounting, by_ctrl in results.items():
        for cname, rows in by_ctrl.items():
            print(f"  {mounting}, {cname}:")
            for r in rows:
                st = ", ".join("inf" if not np.isfinite(s) else f"{s:.2f}" for s in r["settling_time_s"])
                ref = (f" [{r['thesis_error_deg'][0]:+.2f} {r['thesis_error_deg'][1]:+.2f}]" if thesis else "")
                refp = (f" [{r['thesis_error_pct'][0]:+.1f} {r['thesis_error_pct'][1]:+.1f}]" if thesis else "")
                print(f"    ({r['setpoint_deg'][0]:3d}, {r['setpoint_deg'][1]:3d}): err {r['error_deg'][0]:+6.2f} {r['error_deg'][1]:+6.2f} deg"
                      f"{ref}, {r['error_pct'][0]:+6.1f} {r['error_pct'][1]:+6.1f} %{refp}, "
                      f"settling {st} s, overshoot {r['overshoot_pct'][0]:.1f} {r['overshoot_pct'][1]:.1f} %")
    print("  Table 13 errors against the read-out time (the thesis states none):")
    for mounting, by_t in later.items():
        for t, errs in by_t.items():
            print(f"    {mounting}, at {t} s: " + "; ".join(f"{e[0]:+.2f} {e[1]:+.2f}" for e in errs))
    return results, later, models


def _holdout_orientations(robot, progress):
    """Table 16 with the description's friction under each gravity direction: RMS (deg)."""
    progress("Table 16 under each gravity orientation (which way the robot hung is not stated)")
    P = robot.parameters
    out = []
    spds = list(TABLE16)
    target = np.array([TABLE16[s][:2] for s in spds])
    for g in ((0.0, -9.81), (0.0, 9.81), (9.81, 0.0), (-9.81, 0.0)):
        rob = _with_gravity(robot, g)
        sps = deg_to_rad(spds)
        traj = run_on_rig(Rig(rob, batch=(len(sps),)), _pid(P, TABLE13_GAINS), sps, READOUT_TIMES[0])
        err = rad_to_deg(step_metrics(traj, P.calibration_pose, sps)["steady_state_error"])
        readings = {}
        for name, t in (("as printed", target), ("signs flipped", -target), ("columns swapped", target[:, ::-1]),
                        ("columns swapped, signs flipped", -target[:, ::-1])):
            readings[name] = round(float(np.sqrt(np.mean((err - t) ** 2))), 3)
        out.append({"gravity_m_s2": list(g), "error_deg": err.round(3).tolist(), "rms_deg": readings["as printed"],
                    "rms_by_reading_deg": readings})
    return out


def _rotor_inertia_sensitivity(robot, progress, factors=(0.5, 1.0, 2.0, 4.0)):
    """Table 15 errors (Table 13 gains) with the assumed rotor inertia scaled: the steady
    states of a sticking loop depend on the transient, hence on the inertia."""
    progress("Table 15 errors against the assumed rotor inertia")
    P = robot.parameters
    spds = _reachable(robot, TABLE15)
    sps = deg_to_rad(spds)
    jm = np.array(factors)[:, None, None] * P.rotor_inertia * np.ones((1, len(sps), 2))
    rig = Rig(robot, batch=(len(factors), len(sps)), rotor_inertia=jm)
    traj = run_on_rig(rig, _pid(P, TABLE13_GAINS), np.broadcast_to(sps, (len(factors),) + sps.shape), READOUT_TIMES[0])
    err = rad_to_deg(step_metrics(traj, P.calibration_pose, sps)["steady_state_error"])
    return [{"factor": f, "rotor_inertia_kg_m2": f * P.rotor_inertia, "setpoints_deg": [list(s) for s in spds],
             "error_deg": err[k].round(3).tolist()} for k, f in enumerate(factors)]


def _percent_column_check(table, start_deg):
    """Does each printed % equal the printed error over the move from ``start_deg``, to the
    printed rounding? (A sign or column slip in one column would break it.)"""
    rows = []
    for spd, (e11, e21, p11, p21) in table.items():
        move = np.subtract(spd, start_deg)
        # the error is printed to 0.01 deg, the percentage to 0.1 %
        lo = [min((e - 0.005) / m * 100, (e + 0.005) / m * 100) - 0.05 for e, m in zip((e11, e21), move)]
        hi = [max((e - 0.005) / m * 100, (e + 0.005) / m * 100) + 0.05 for e, m in zip((e11, e21), move)]
        ok = [bool(a <= p <= b) for a, b, p in zip(lo, hi, (p11, p21))]
        rows.append({"setpoint_deg": list(spd), "printed_pct": [p11, p21],
                     "pct_from_error_deg": [round(e / m * 100, 2) for e, m in zip((e11, e21), move)], "consistent": ok})
    return rows


def _description(P):
    """The rig's parameters with their sources; ``assumed`` marks what nobody measured."""
    keys = {"drive.gear_ratio": P.gear_ratio, "drive.torque_to_voltage": P.torque_to_voltage,
            "drive.motor_nominal_torque": P.motor_nominal_torque, "rig.sample_rate": P.sample_rate,
            "rig.dac_range": P.dac_range, "rig.dac_bits": P.dac_bits, "rig.counts_per_rev": P.counts_per_rev,
            "rig.rotor_inertia": P.rotor_inertia, "rig.viscous": list(P.viscous), "rig.coulomb": list(P.coulomb),
            "rig.stiction": list(P.stiction), "rig.calibration_pose": list(P.calibration_pose),
            "rig.motor_torque_constant": P.motor_torque_constant, "rig.motor_resistance": P.motor_resistance,
            "rig.amplifier_gain": P.amplifier_gain, "rig.amplifier_limit": P.amplifier_limit}
    units = {"drive.gear_ratio": "1", "drive.torque_to_voltage": "V/(N m)", "drive.motor_nominal_torque": "N m",
             "rig.sample_rate": "Hz", "rig.dac_range": "V", "rig.dac_bits": "bit", "rig.counts_per_rev": "1/rev",
             "rig.rotor_inertia": "kg m²", "rig.viscous": "N m s/rad", "rig.coulomb": "N m", "rig.stiction": "N m",
             "rig.calibration_pose": "rad", "rig.motor_torque_constant": "N m/A", "rig.motor_resistance": "Ω",
             "rig.amplifier_gain": "V/V", "rig.amplifier_limit": "V"}
    sources = dict(getattr(P, "sources", {}) or {})
    out = {}
    for k, v in keys.items():
        src = sources.get(k, "")
        out[k] = {"value": v, "unit": units[k], "source": src, "assumed": src.lower().startswith("assumed")}
    out["links_total_mass_kg"] = {"value": round(float(P.m12 + P.m13 + P.m22 + P.m23), 5), "unit": "kg", "source": "Table 8",
                                  "assumed": False}
    return out


def _friction(robot, rig, thesis):
    """The description's friction against the fit's bounds, and how well it gives Tables 15/16."""
    P = robot.parameters
    b = fit_bounds(robot)
    out = {"coulomb_N_m": list(P.coulomb), "stiction_N_m": list(P.stiction), "viscous_N_m_s_rad": list(P.viscous),
           "torque_max_N_m": b["torque_max_N_m"], "viscous_max_N_m_s_rad": b["viscous_max_N_m_s_rad"],
           "coulomb_fraction_of_max": [c / b["torque_max_N_m"] for c in P.coulomb],
           "stiction_fraction_of_max": [c / b["torque_max_N_m"] for c in P.stiction]}
    if thesis:
        for mounting, key in (("horizontal", "table15_rms_deg"), ("vertical", "table16_rms_deg")):
            rows = rig[mounting]["thesis (Table 13)"]
            d = np.array([np.subtract(r["error_deg"], r["thesis_error_deg"]) for r in rows])
            out[key] = float(np.sqrt(np.mean(d**2)))
    return out


def _finite(x):
    """JSON has no infinity: a run that never settles is reported as null."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, (float, np.floating)):
        return None if not np.isfinite(x) else float(x)
    if isinstance(x, np.integer):
        return int(x)
    return x


def run_demo(out: Path, backend: str = "auto", robot_file=None, model: str = "physical") -> int:
    """Run the campaign for ``robot_file`` (the embedded Quanser robot by default) with the
    ``model`` variant on ``backend``; write everything to ``out``. Returns 0."""
    out = Path(out)
    progress = _Progress()
    out.mkdir(parents=True, exist_ok=True)
    _pyplot()
    robot = Robot.from_file(robot_file, backend=backend, model=model)
    thesis = is_thesis_robot(robot.parameters)
    progress(repr(robot) + ("" if thesis else " -- not the thesis's geometry: no comparison with its tables"))
    written: list[str] = []
    P = robot.parameters
    summary = {"robot": P.name, "model": robot.model, "backend": robot.backend, "thesis_geometry": thesis,
               "description": _description(P)}
    assumed = [k for k, v in summary["description"].items() if v["assumed"]]
    print("assumed, not measured on this robot: " + (", ".join(assumed) if assumed else "nothing"), file=sys.stderr)
    summary["kinematics"] = _kinematics(robot, out, progress, thesis, written)
    summary["ideal"] = _ideal(robot, out, progress, written)
    summary["tuning"] = _tuning(robot, out, progress, thesis, written)
    summary["stability"] = _stability(robot, progress, summary["tuning"]["fine_tuned"])
    summary["stable_only_through_friction"] = [
        {"mounting": e["mounting"], "pose_deg": e["pose_deg"], "gains": e["gains"]}
        for e in summary["stability"] if not e["stable_without_friction"] and e["settles_with_friction"]]
    summary["unstable_with_friction_too"] = [
        {"mounting": e["mounting"], "pose_deg": e["pose_deg"], "gains": e["gains"]}
        for e in summary["stability"] if not e["stable_without_friction"] and not e["settles_with_friction"]]
    rig, later, models = _campaign(robot, out, progress, summary["tuning"]["fine_tuned"], thesis, written)
    summary["rig"] = rig
    summary["readout_time_s"] = READOUT_TIMES[0]
    summary["table13_error_vs_readout_deg"] = later
    summary["model_simulation"] = models
    summary["friction"] = _friction(robot, rig, thesis)
    summary["table15_error_vs_rotor_inertia"] = _rotor_inertia_sensitivity(robot, progress)
    if thesis:
        summary["holdout_orientations"] = _holdout_orientations(robot, progress)
        start = tuple(rad_to_deg(P.calibration_pose).round(6).tolist())
        summary["percent_columns"] = {"table15": _percent_column_check(TABLE15, start),
                                      "table16": _percent_column_check(TABLE16, start)}
    from .identification.demo import identification_stage  # issue 16: identify the emulated rig
    summary["identification"] = identification_stage(robot, out, progress)
    summary["figures"] = sorted(written)
    summary = _finite(summary)
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    try:
        from .rigdoc import render_rig_doc
    except ImportError as exc:  # jinja2 is a derive/test dependency, not a runtime one
        progress(f"rig.md not written ({exc})")
    else:
        if thesis:
            (out / "rig.md").write_text(render_rig_doc(summary))
    progress(f"done: {len(written)} figure files, CSV logs and summary.json in {out}")
    return 0
