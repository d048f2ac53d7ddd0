"""The HIL client: streams a drawing's joint set-points to the board, one per sample.

Written against the HIL API only, like examples/hil_position_control.py: open the card,
write 0 V, zero the encoders at the calibration pose, run an encoder-reader task on a
hardware clock at the board's rate, and per sample read the encoders, compute the
control law, write the two analog outputs; finally stop the task, write 0 V, close. The
same code drives the real Q4 when ``hil_module`` is ``quanser.hardware``.

Controllers (``controller=``), all per joint on the motor side (volts = K_tt u, eq 6.7):

- ``"pid"``: Table 13's PID as the thesis ran it (Kp 1.7/2.3, Ki 0.1, Kd 0.1 N m per
  rad), on the set-point stream. The rig's joint friction (breakaway 1.3 / 2.2 N m) leaves
  it millimetres behind.
- ``"pid+ff"`` (default): PID with the gains :data:`DEFAULT_GAINS` (Table 13's Kp doubled,
  integral action Ki = 10, Kd halved: measured on the emulated rig, see docs/drawing.md)
  plus the model feedforward of the plan: u_ff = [(M + N^2 J_m) q_r'' + C q_r' + G +
  b q_r' + tau_c sign(q_r')] / N (the description's viscous and Coulomb friction).
- ``"computed-torque"``: tau = (M(q) + N^2 J_m)(q_r'' + Kd e' + Kp e) + C(q, q') q' + G(q)
  + the same friction compensation, on the measured state (q' filtered from the encoders).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fivebar.generated import laws

from ..errors import FivebarError
from ..tuning import TABLE13_GAINS
from .defaults import CONTROLLERS

__all__ = ["CONTROLLERS", "Trace", "stream", "DEFAULT_GAINS", "friction_compensation"]

#: (kp, ki, kd) per joint [11, 21], motor side per rad, of the default "pid+ff" controller.
#: Table 13's Kp x 2, Ki 10 (Table 13: 0.1) against the joints' sticking, Kd / 2 (the
#: encoder's 1.5 mrad steps differentiated at 1 kHz otherwise saturate the drive).
DEFAULT_GAINS = ((3.4, 4.6), (10.0, 10.0), (0.05, 0.05))
#: Computed torque: natural frequency (rad/s), damping ratio and integral gain (1/s) of the
#: error dynamics e'' + 2 zeta wn e' + wn^2 (e + ki int e) = 0 (measured, docs/drawing.md).
CT_NATURAL_FREQUENCY = 300.0
CT_DAMPING = 0.7
CT_INTEGRAL = 5.0


@dataclass
class Trace:
    """What the board saw: t (n,) s, q (n, 2) rad from the encoders, volts (n, 2) written."""

    t: np.ndarray
    q: np.ndarray
    volts: np.ndarray
    controller: str
    failure: str | None = None


def friction_compensation(params, qd_ref, rate_band=2e-3):
    """Joint-side friction feedforward (n, 2) N m: viscous b q_r' + Coulomb tau_c tanh(q_r' / band).

    (Raising the Coulomb level to the breakaway torque near rest was tried and measured
    worse: the joint, once free, overshoots.)
    """
    qd_ref = np.asarray(qd_ref, float)
    return np.asarray(params.viscous) * qd_ref + np.asarray(params.coulomb) * np.tanh(qd_ref / rate_band)


def _feedforward_motor(robot, plan):
    """Motor torque feedforward (n, 2) N m along the plan (model + friction, breakaway)."""
    from .trajectory import drive_torque
    P = robot.parameters
    tau = drive_torque(robot, plan.q, plan.qd, plan.qdd, friction=False) + friction_compensation(P, plan.qd)
    return tau / P.gear_ratio


def stream(robot, plan, controller: str = "pid+ff", gains=None, ki=None, hil_module=None, card_id="0",
           velocity_cutoff=None, progress=None, pen_lift=None) -> Trace:
    """Draw ``plan`` through a HIL board; returns the encoder trace.

    Parameters
    ----------
    robot : Robot
        Model for the feedforward / computed torque (the board's emulated rig is set up
        by ``fivebar.runtime.quarc.configure``).
    plan : Plan
        From :func:`fivebar.runtime.drawing.trajectory.plan`; its first set-point is the
        calibration pose the encoders are zeroed at.
    controller : "pid+ff" | "pid" | "computed-torque"
    gains : ((kp11, kp21), (ki11, ki21), (kd11, kd21)), optional
        Motor side per rad; DEFAULT_GAINS for "pid+ff", Table 13's otherwise.
    hil_module : module, optional
        Providing HIL, HILError, Clock: ``fivebar.runtime.quarc`` by default, or
        ``quanser.hardware`` for the real card.
    velocity_cutoff : float, optional
        Hz, first-order filter of the encoder rate (computed torque); by default the
        description's ``[control] velocity_cutoff``.
    progress : callable(k, n), optional
        Called every 500 samples with the samples done and their number. An interrupt
        (Ctrl-C) ends the run like a board error: the trace so far, ``failure`` saying so.
    pen_lift : PenLift, optional
        Its output is written at every change of ``plan.pen`` (:mod:`.pen`); up at the end.
    """
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    if hil_module is None:
        from .. import quarc as hil_module
    HIL, HILError, Clock = hil_module.HIL, hil_module.HILError, hil_module.Clock
    P = robot.parameters
    if gains is None:
        gains = DEFAULT_GAINS if controller == "pid+ff" else TABLE13_GAINS
    kp, ki_t, kd = (np.asarray(g, float) for g in gains)
    if ki is not None:
        ki_t = np.full(2, float(ki))
    ktt, vmax, N = P.torque_to_voltage, P.dac_range, P.gear_ratio
    n = len(plan.t)
    freq = 1.0 / plan.dt
    dt = plan.dt
    cpr = P.counts_per_rev
    zero = np.asarray(plan.q[0], float)
    ff = _feedforward_motor(robot, plan) if controller == "pid+ff" else None
    fric = friction_compensation(P, plan.qd) if controller == "computed-torque" else None
    reflected = P.gear_ratio**2 * P.rotor_inertia
    # Computed torque: a joint-side PID in 1/s^2 (wn^2), 1/s (2 zeta wn), 1/s^3 through the
    # inertia (wn T = 0.3 at 1 kHz; 400 rad/s still stable on the emulated rig).
    wn = CT_NATURAL_FREQUENCY
    ct_kp, ct_kd, ct_ki = wn**2, 2 * CT_DAMPING * wn, CT_INTEGRAL * wn**2
    alpha = float(laws.filter_coefficient(P.velocity_cutoff if velocity_cutoff is None else velocity_cutoff, dt))
    # The PID's derivative filter from the description's cut-off and this sample rate, as control.PID.
    alpha_d = float(laws.filter_coefficient(P.derivative_cutoff, dt))
    limit = vmax / ktt

    card = HIL("q4", card_id)
    channels = np.array([0, 1], dtype=np.uint32)
    counts = np.zeros(2, dtype=np.int32)
    volts = np.zeros(2, dtype=np.float64)
    q_log = np.zeros((n, 2))
    v_log = np.zeros((n, 2))
    task = None
    got = 0
    k = 0
    failure = None
    try:
        card.write_analog(channels, 2, volts)
        card.set_encoder_counts(channels, 2, np.zeros(2, dtype=np.int32))
        if pen_lift is not None:
            pen_lift.setup(card, getattr(hil_module, "amplifier_enable_channel", None))
            pen_lift.write(card, bool(plan.pen[0]))
        task = card.task_create_encoder_reader(max(1, int(freq / 10)), channels, 2)
        integral = np.zeros(2)
        prev_e = np.zeros(2)
        prev_q = zero.copy()
        qd_f = np.zeros(2)
        d_f = np.zeros(2)
        q_log[0] = zero
        # Sample k measures the pose at t_k and sets the volts held over [t_k, t_k+1].
        if ff is not None:
            volts[:] = np.clip(ff[0] * ktt, -vmax, vmax)
        card.write_analog(channels, 2, volts)
        v_log[0] = volts
        card.task_start(task, Clock.HARDWARE_CLOCK_0, freq, n - 1)
        k = 1
        while k < n and card.task_read_encoder(task, 1, counts) > 0:
            q = zero + counts.astype(float) * (2 * np.pi / cpr)
            e = plan.q[k] - q
            if controller == "computed-torque":
                qd_f += alpha * ((q - prev_q) / dt - qd_f)
                d_f += alpha_d * ((e - prev_e) / dt - d_f)
                M, bias = robot.reduced_terms(q, qd_f)
                v = plan.qdd[k] + ct_kd * d_f + ct_kp * e + ct_ki * (integral + e * dt)
                tau = (M + reflected * np.eye(2)) @ v + bias + fric[k]
                u = tau / N
                if not np.any(np.abs(u * ktt) > vmax):
                    integral = integral + e * dt
            else:
                # The PID of eq 6.7 (control.PID's law, generated from derive/laws.py): the
                # feed-forward inside the saturation test, conditional integration per joint.
                u, integral, d_f = laws.pid_step(e, prev_e, integral, d_f, kp, ki_t, kd,
                                                 0.0 if ff is None else ff[k], dt, alpha_d, limit)
            volts[:] = np.clip(u * ktt, -vmax, vmax)
            prev_e, prev_q = e, q
            card.write_analog(channels, 2, volts)
            if pen_lift is not None and plan.pen[k] != plan.pen[k - 1]:
                pen_lift.write(card, bool(plan.pen[k]))
            q_log[k] = q
            v_log[k] = volts
            k += 1
            if progress is not None and k % 500 == 0:
                progress(k, n)
        got = k
    except HILError as exc:
        failure = f"the board reported HIL error {exc.error_code}: {exc.get_error_message()}"
    except FivebarError as exc:
        # The (emulated) mechanism could not go on; keep the trace up to here.
        failure = f"the rig stopped at t = {k * dt:.3f} s: {exc}"
    except KeyboardInterrupt:
        failure = f"interrupted at t = {k * dt:.3f} s"
    finally:
        if task is not None:
            card.task_stop(task)
            card.task_delete(task)
        card.write_analog(channels, 2, np.zeros(2, dtype=np.float64))
        if pen_lift is not None and failure is None:
            try:
                pen_lift.write(card, False)
            except HILError:
                pass
        card.close()
    if failure is not None:
        got = max(k, 1)
    return Trace(t=plan.t[:got].copy(), q=q_log[:got], volts=v_log[:got], controller=controller, failure=failure)
