"""A planned crossing of the parallel singularity tracked on the emulated rig without its stops.

The plan (:func:`~fivebar.runtime.crossing.plan_crossing`, or a path and time law checked by
:func:`~fivebar.runtime.crossing.check_crossing`: a time law that violates the degeneracy
condition is refused with UnboundedTorqueError before anything is integrated) is run on
:class:`~fivebar.runtime.crossing.rig.FullRig` at the board's rate through its DAC and
encoders by the discrete PID of eq 6.7 (derive/laws.py ``pid_step``, the same law as the
reduced rig's controller) on the active angles, with a model feed-forward: the plan's
joint torque (the continuous limit at the crossing), the rotors' N^2 J_m q'' and the
friction the plan's rates meet, all mid-sample, as a motor torque (/ N). The output is
clipped to the DAC's range (a plan that needs more is reported, not hidden: ``saturated``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fivebar.generated import laws

from .planner import Plan, check_crossing
from .rig import FullRig

__all__ = ["TrackResult", "track_crossing", "DEFAULT_BANDWIDTH_HZ"]

#: The PD's closed-loop bandwidth on the active joints (Hz), critically damped.
DEFAULT_BANDWIDTH_HZ = 15.0


@dataclass
class TrackResult:
    """What the rig did: ``log`` (FullRig's per-sample arrays), the plan's state at the same
    instants ``planned_qt`` (n, 4), ``max_error_rad`` (active angles against the plan, by the
    rig's true angles), ``max_encoder_error_rad`` (what the controller saw), ``mode_changes``
    (s), ``max_volts`` (V, against ``dac_range``), ``saturated`` (samples at the DAC's limit),
    ``certificates`` (FullRig's)."""

    log: dict
    planned_qt: np.ndarray
    max_error_rad: float
    max_encoder_error_rad: float
    mode_changes: list
    max_volts: float
    dac_range: float
    saturated: int
    certificates: dict
    engine: str

    def summary(self) -> dict:
        return {"max_error_rad": self.max_error_rad, "max_encoder_error_rad": self.max_encoder_error_rad,
                "mode_changes_s": list(self.mode_changes), "max_volts_V": self.max_volts, "dac_range_V": self.dac_range,
                "saturated_samples": self.saturated, "samples": int(len(self.log["t"])), "engine": self.engine,
                "certificates": {k: float(v) for k, v in self.certificates.items()}}


def track_crossing(robot, plan, time_law=None, *, bandwidth_hz: float = DEFAULT_BANDWIDTH_HZ, settle_s: float = 0.05,
                   engine: str = "auto", substeps: int = 10, **rig_options) -> TrackResult:
    """Run ``plan`` (a :class:`Plan`; or a CrossingPath with ``time_law``, checked first) on a
    :class:`FullRig` started at the plan's first state, for its duration and ``settle_s`` more."""
    if not isinstance(plan, Plan):
        plan = check_crossing(robot, plan, time_law)  # UnboundedTorqueError: refused, never integrated
    q0, qd0, _ = plan.state(0.0)
    rig = FullRig(robot, qt0=q0, qtd0=qd0, engine=engine, substeps=substeps, **rig_options)
    P = robot.parameters
    rate = rig.sample_rate
    dt = 1.0 / rate
    n = int(np.ceil((plan.duration + settle_s) * rate - 1e-9))
    # Gains, joint side, for a critically damped PD on the active inertia (links' share at the
    # start plus the rotors), then as motor torques (/ N) for the PID law.
    w = 2 * np.pi * bandwidth_hz
    inertia = np.diag(robot.full_inertia(q0))[:2] + rig.reflected
    kp, kd = inertia * w ** 2 / rig.N, 2 * inertia * w / rig.N
    ki = np.zeros(2)
    limit = rig.dac_range / rig.ktt  # the output's saturation as a motor torque
    t_mid = (np.arange(n) + 0.5) * dt
    tau_ff = plan.torque(np.minimum(t_mid, plan.duration))
    _, qd_mid, qdd_mid = plan.state(t_mid)
    ff = (tau_ff + rig.reflected * qdd_mid[:, :2] + rig.viscous * qd_mid[:, :2]
          + rig.coulomb * np.sign(qd_mid[:, :2])) / rig.N
    planned_at_samples, _, _ = plan.state(np.arange(n + 1) * dt)
    integral, d = np.zeros(2), np.zeros(2)
    e_prev = np.zeros(2)
    enc_err = 0.0
    saturated = 0
    for k in range(n):
        measured = rig.counts_to_angles(rig.encoder_counts())
        e = planned_at_samples[k, :2] - measured
        enc_err = max(enc_err, float(np.max(np.abs(e))))
        u, integral, d = laws.pid_step(e, e_prev, integral, d, kp, ki, kd, ff[k], dt, 1.0, limit)
        e_prev = e
        volts = np.clip(u * rig.ktt, -rig.dac_range, rig.dac_range)
        saturated += int(np.any(np.abs(u * rig.ktt) > rig.dac_range))
        rig.write_volts(volts)
        rig.step(1)
    log = rig.log.arrays()
    err = float(np.max(np.abs(log["qt"][:, :2] - planned_at_samples[1:, :2])))
    return TrackResult(log=log, planned_qt=planned_at_samples[1:], max_error_rad=err, max_encoder_error_rad=enc_err,
                       mode_changes=list(rig.mode_changes[0]), max_volts=float(np.max(np.abs(log["volts"]))),
                       dac_range=float(P.dac_range), saturated=saturated,
                       certificates={k: float(v[0]) for k, v in rig.certificates.items()}, engine=rig.engine)
