"""The planner's part of the record behind docs/singularity.md (bench/crossing.py --record).

For the Quanser robot horizontal (the thesis's mounting) and vertical (gravity -9.81 m/s^2
along y): the singular configuration the issue's free motion crosses, the planned crossing
(duration, instant, peak torque against the drive's joint-side range), the plan run open
loop in the full-coordinate simulator with the exact torque and with a 1 kHz zero-order
hold through the 12-bit DAC, the plan tracked on the emulated rig without its stops
(runtime/crossing/rig.py, track.py: DAC, drive, gearbox and rotors, friction, encoders, the
PID law with a model feed-forward), and the refusal of the quintic time law.
"""
from __future__ import annotations

import numpy as np

from ..fullcoord import SampledTorque, simulate_full
from .planner import UnboundedTorqueError, check_crossing, plan_crossing, quintic, singular_configuration
from .track import DEFAULT_BANDWIDTH_HZ, track_crossing

__all__ = ["issue_singular_configuration", "planner_record", "open_loop_check", "drive_range", "RIG_DURATION"]

#: The horizontal plan tracked on the rig (s): the planner's own choice (the smallest peak
#: torque) is a slow crossing whose torques, a few mN m, the joints' friction dwarfs.
RIG_DURATION = {"horizontal": 0.2, "vertical": None}


def issue_singular_configuration(robot_vertical) -> np.ndarray:
    """The Type-2 configuration the issue's free motion reaches at t = 0.1519 s (full coordinates, rad)."""
    run = simulate_full(robot_vertical, np.radians([120.0, 60.0]), [1.0, -0.5], dt=1e-5, steps=15188, engine="auto",
                        log_every=15188)
    return singular_configuration(robot_vertical, run.qt[-1])


def drive_range(robot) -> float:
    """The largest joint torque the drive gives (N m): the DAC's range through Table 9's relation
    (volts = K_tt x motor torque) and the gearbox (joint torque = N x motor torque)."""
    P = robot.parameters
    return P.gear_ratio * P.dac_range / P.torque_to_voltage


def _dac(robot, tau):
    """The rig's DAC: joint torque -> motor torque -> volts (Table 9's relation), 12 bits over
    the range, and back to the joint torque the drive gives."""
    P = robot.parameters
    lsb = 2 * P.dac_range / 2 ** P.dac_bits
    volts = np.clip(np.round(tau / P.gear_ratio * P.torque_to_voltage / lsb) * lsb, -P.dac_range, P.dac_range)
    return volts / P.torque_to_voltage * P.gear_ratio


def open_loop_check(robot, plan, dt: float = 1e-4, sample_period=None, dac: bool = False) -> dict:
    """Run the plan's torque open loop in the full-coordinate simulator; how closely it follows."""
    q0, qd0, _ = plan.state(0.0)
    steps = int(round(plan.duration / dt))
    period = dt if sample_period is None else sample_period
    torque = plan.sampled(period)
    if dac:
        torque = SampledTorque(_dac(robot, torque.values), period)
    run = simulate_full(robot, qt0=q0, qtd0=qd0, dt=dt, steps=steps, torque=torque, engine="auto")
    planned, _, _ = plan.state(run.t)
    return {"dt_s": dt, "torque_period_s": period, "dac_12_bit": dac,
            "max_deviation_rad": float(np.max(np.abs(run.qt - planned))),
            "mode_changes_s": [float(x) for x in run.mode_changes[0]],
            "certificates": {k: float(v) for k, v in run.certificates.items()}}


def planner_record(robot=None) -> dict:
    from fivebar.runtime import Robot
    vertical = Robot.default(backend="auto", gravity=(0.0, -9.81))
    qs = issue_singular_configuration(vertical)
    P = vertical.parameters
    out = {"singular_configuration_rad": qs.tolist(), "mountings": {},
           "rig_constants": {"dac_range_V": P.dac_range, "dac_bits": int(P.dac_bits), "gear_ratio": P.gear_ratio,
                             "counts_per_rev": int(P.counts_per_rev), "coulomb_N_m": list(map(float, P.coulomb)),
                             "bandwidth_hz": DEFAULT_BANDWIDTH_HZ,
                             "dac_step_joint_N_m": P.gear_ratio * 2 * P.dac_range / 2 ** P.dac_bits / P.torque_to_voltage}}
    for name, g in (("horizontal", (0.0, 0.0)), ("vertical", (0.0, -9.81))):
        robot = Robot.default(backend="auto", gravity=g)
        P = robot.parameters
        plan = plan_crossing(robot, qs, half_length=0.01)
        entry = {"gravity_m_s2": list(g), "half_length_m": 0.01, "duration_s": plan.duration,
                 "t_singular_s": plan.t_singular, "relative_residual": plan.relative_residual,
                 "peak_torque_N_m": plan.peak_torque(), "drive_range_N_m": drive_range(robot),
                 "torque_at_crossing_N_m": plan.torque(plan.t_singular)[0].tolist(),
                 "exact_feedforward": open_loop_check(robot, plan),
                 "rig_1kHz_dac": open_loop_check(robot, plan, sample_period=1.0 / P.sample_rate, dac=True)}
        rig_plan = plan if RIG_DURATION[name] is None else plan_crossing(robot, qs, half_length=0.01,
                                                                         duration=RIG_DURATION[name])
        entry["rig"] = {"duration_s": rig_plan.duration, "t_singular_s": rig_plan.t_singular,
                        "peak_torque_N_m": rig_plan.peak_torque(), **track_crossing(robot, rig_plan).summary()}
        if rig_plan is not plan:
            entry["rig_planner_choice"] = {"duration_s": plan.duration, **track_crossing(robot, plan).summary()}
        try:
            check_crossing(robot, plan.path, quintic(plan.duration))
            entry["quintic"] = {"refused": False}
        except UnboundedTorqueError as exc:
            entry["quintic"] = {"refused": True, "relative_residual": exc.relative, "t_singular_s": exc.t_s,
                                "torque_growth": [{"from_t_s_s": d, "max_torque_N_m": t} for d, t in exc.growth]}
        out["mountings"][name] = entry
    return out
