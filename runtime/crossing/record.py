"""The planner's part of the record behind docs/singularity.md (bench/crossing.py --record).

For the Quanser robot horizontal (the thesis's mounting) and vertical (gravity -9.81 m/s^2
along y): the singular configuration the issue's free motion crosses, the planned crossing
(duration, instant, peak torque against the drive's range), the plan run open loop in the
full-coordinate simulator (the emulated rig integrates the reduced model, which cannot pass
the singularity, and has no public way to run without its stops) with the exact torque and
with the rig's 1 kHz zero-order hold and 12-bit DAC, and the refusal of the quintic time law.
"""
from __future__ import annotations

import numpy as np

from ..fullcoord import SampledTorque, simulate_full
from .planner import UnboundedTorqueError, check_crossing, plan_crossing, quintic, singular_configuration

__all__ = ["issue_singular_configuration", "planner_record", "open_loop_check"]


def issue_singular_configuration(robot_vertical) -> np.ndarray:
    """The Type-2 configuration the issue's free motion reaches at t = 0.1519 s (full coordinates, rad)."""
    run = simulate_full(robot_vertical, np.radians([120.0, 60.0]), [1.0, -0.5], dt=1e-5, steps=15188, engine="auto",
                        log_every=15188)
    return singular_configuration(robot_vertical, run.qt[-1])


def _dac(robot, tau):
    """The rig's DAC: joint torque -> volts (Table 9's relation), 12 bits over the range, back."""
    P = robot.parameters
    lsb = 2 * P.dac_range / 2 ** P.dac_bits
    volts = np.clip(np.round(tau * P.torque_to_voltage / lsb) * lsb, -P.dac_range, P.dac_range)
    return volts / P.torque_to_voltage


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
    out = {"singular_configuration_rad": qs.tolist(), "mountings": {}}
    for name, g in (("horizontal", (0.0, 0.0)), ("vertical", (0.0, -9.81))):
        robot = Robot.default(backend="auto", gravity=g)
        P = robot.parameters
        plan = plan_crossing(robot, qs, half_length=0.01)
        entry = {"gravity_m_s2": list(g), "half_length_m": 0.01, "duration_s": plan.duration,
                 "t_singular_s": plan.t_singular, "relative_residual": plan.relative_residual,
                 "peak_torque_N_m": plan.peak_torque(), "drive_range_N_m": P.dac_range / P.torque_to_voltage,
                 "torque_at_crossing_N_m": plan.torque(plan.t_singular)[0].tolist(),
                 "exact_feedforward": open_loop_check(robot, plan),
                 "rig_1kHz_dac": open_loop_check(robot, plan, sample_period=1.0 / P.sample_rate, dac=True)}
        try:
            check_crossing(robot, plan.path, quintic(plan.duration))
            entry["quintic"] = {"refused": False}
        except UnboundedTorqueError as exc:
            entry["quintic"] = {"refused": True, "relative_residual": exc.relative, "t_singular_s": exc.t_s,
                                "torque_growth": [{"from_t_s_s": d, "max_torque_N_m": t} for d, t in exc.growth]}
        out["mountings"][name] = entry
    return out
