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
- ``"pid+ff"`` (default): PID with the gains :data:`DEFAULT_GAINS` (Table 13's Kp x 4,
  integral action Ki = 10, Kd / 5: measured on the emulated rig, see docs/drawing.md)
  plus the model feedforward of the plan: u_ff = [(M + N^2 J_m) q_r'' + C q_r' + G +
  b q_r' + tau_c sign(q_r')] / N (the description's viscous and Coulomb friction).
  Per sample the registry's controller "pid+ff" (derive/controllers.py: eq 6.7 on both
  joints plus the per-sample input ff, the feed-forward computed in batch per chunk) runs;
  "pid" is that law with ff = 0 (the registry's "pid" plus zero, the same numbers).
- ``"computed-torque"``: tau = (M(q) + N^2 J_m)(q_r'' + Kd e' + Kp e) + C(q, q') q' + G(q)
  + the same friction compensation, on the measured state (q' filtered from the encoders).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fivebar.generated import controllers as registry
from fivebar.generated import laws

from ..errors import FivebarError, StaleGeneratedCodeError
from ..tuning import TABLE13_GAINS
from .defaults import CONTROLLERS
from .scalar import scalar_law
from .trajectory import drive_torque, friction_compensation

__all__ = ["CONTROLLERS", "Trace", "stream", "DEFAULT_GAINS", "friction_compensation", "setpoint_chunks",
           "CHUNK_SAMPLES"]

#: Samples per chunk of set-points and of the trace (the client's working memory is a few
#: chunks, whatever the drawing's length, when the plan and the trace are streamed).
CHUNK_SAMPLES = 4096

#: (kp, ki, kd) per joint [11, 21], motor side per rad, of the default "pid+ff" controller.
#: Table 13's Kp x 4, Ki 10 (Table 13: 0.1) against the joints' sticking, Kd / 5 (the
#: encoder's 1.5 mrad steps differentiated at 1 kHz kick the drive by ~2.5 V per count at
#: Kd 0.05). Measured on the emulated rig (docs/drawing.md, "Why these gains"): at Kp x 2 a
#: joint whose set-point reverses slowly stuck, its integral wound up, and it lurched 5
#: counts past (1.04 mm at a stroke's end); Kp x 4 holds it within 0.52 mm.
DEFAULT_GAINS = ((6.8, 9.2), (10.0, 10.0), (0.02, 0.02))
#: Computed torque: natural frequency (rad/s), damping ratio and integral gain (1/s) of the
#: error dynamics e'' + 2 zeta wn e' + wn^2 (e + ki int e) = 0 (measured, docs/drawing.md).
CT_NATURAL_FREQUENCY = 300.0
CT_DAMPING = 0.7
CT_INTEGRAL = 5.0


@dataclass
class Trace:
    """What the board saw: t (n,) s, q (n, 2) rad from the encoders, volts (n, 2) written.

    With ``stream(..., trace_file=PATH)`` the arrays are read-only memory maps of that file
    (``path``): records of (t, q11, q21, v11, v21) float64, written chunk by chunk."""

    t: np.ndarray
    q: np.ndarray
    volts: np.ndarray
    controller: str
    failure: str | None = None
    path: Path | None = None


def _feedforward_motor(robot, q, qd, qdd):
    """Motor torque feedforward (m, 2) N m along set-points (m, 2) (model + friction), in batch:
    the registry's "pid+ff" input ff = [(M + N^2 J_m) q_r'' + C q_r' + G + friction] / N."""
    P = robot.parameters
    tau = drive_torque(robot, q, qd, qdd, friction=False) + friction_compensation(P, qd)
    return tau / P.gear_ratio


def setpoint_chunks(plan, size=CHUNK_SAMPLES):
    """The plan's set-points in chunks: (k0, q (m, 2), qd, qdd, pen (m,)) from sample k0.

    A :class:`~.trajectory.Plan` is sliced (views); a plan with a ``chunks(size)`` method
    (:class:`~.trajectory.StreamedPlan`) computes them chunk by chunk."""
    if hasattr(plan, "chunks"):
        yield from plan.chunks(size)
        return
    n = len(plan.t)
    for k0 in range(0, n, size):
        k1 = min(n, k0 + size)
        yield k0, plan.q[k0:k1], plan.qd[k0:k1], plan.qdd[k0:k1], plan.pen[k0:k1]


class _TraceStore:
    """The trace, chunk by chunk: in memory (arrays of the plan's length) or appended to a
    file (records t, q (2), volts (2) float64; only the chunk being filled in memory)."""

    def __init__(self, n, dt, path=None):
        self.n, self.dt, self.path, self.got = n, dt, None if path is None else Path(path), 0
        if self.path is None:
            self.q, self.v = np.zeros((n, 2)), np.zeros((n, 2))
        else:
            self.fh = open(self.path, "wb")

    def put(self, k0, q, v):
        """Rows k0 .. k0 + len(q) - 1."""
        m = len(q)
        if self.path is None:
            self.q[k0:k0 + m], self.v[k0:k0 + m] = q, v
        else:
            rec = np.empty((m, 5))
            rec[:, 0] = self.dt * np.arange(k0, k0 + m)
            rec[:, 1:3], rec[:, 3:5] = q, v
            self.fh.write(rec.tobytes())
        self.got = k0 + m

    def trace(self, controller, failure):
        got = self.got
        if self.path is None:
            return Trace(t=self.dt * np.arange(got), q=self.q[:got], volts=self.v[:got], controller=controller,
                         failure=failure)
        self.fh.close()
        rec = np.memmap(self.path, dtype=np.float64, mode="r", shape=(got, 5)) if got else np.zeros((0, 5))
        return Trace(t=rec[:, 0], q=rec[:, 1:3], volts=rec[:, 3:5], controller=controller, failure=failure,
                     path=self.path)


def stream(robot, plan, controller: str = "pid+ff", gains=None, ki=None, hil_module=None, card_id="0",
           velocity_cutoff=None, progress=None, pen_lift=None, trace_file=None, chunk=CHUNK_SAMPLES) -> Trace:
    """Draw ``plan`` through a HIL board; returns the encoder trace.

    Parameters
    ----------
    robot : Robot
        Model for the feedforward / computed torque (the board's emulated rig is set up
        by ``fivebar.runtime.quarc.configure``).
    plan : Plan or StreamedPlan
        From :func:`fivebar.runtime.drawing.trajectory.plan` (or ``plan_streamed``, whose
        set-points are computed chunk by chunk); its first set-point is the calibration
        pose the encoders are zeroed at.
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
    trace_file : path, optional
        Write the trace to this file chunk by chunk (the returned arrays map it), so that
        the memory the run holds does not grow with its length.
    chunk : int
        Samples per chunk of set-points (feed-forward computed per chunk, in batch) and of
        the trace.

    Per sample only the board calls and the PID run in Python (the feed-forward of a
    chunk is computed in batch before it; the PID is the generated law on floats,
    :mod:`.scalar`); the computed-torque controller evaluates the model per sample.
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
    n = len(plan)
    dt = plan.dt
    freq = 1.0 / dt
    cpr = P.counts_per_rev
    zero = np.asarray(plan.q_start, float)
    alpha_d = float(laws.filter_coefficient(P.derivative_cutoff, dt))
    limit = vmax / ktt

    # The first chunk's set-points before the card opens: until its task starts the
    # emulated board runs on the wall clock.
    chunks = setpoint_chunks(plan, int(chunk))
    k0, q_r, qd_r, qdd_r, pen_r = next(chunks)
    aux = _per_chunk(robot, controller, q_r, qd_r, qdd_r)
    card = HIL("q4", card_id)
    channels = np.array([0, 1], dtype=np.uint32)
    counts = np.zeros(2, dtype=np.int32)
    volts = np.zeros(2, dtype=np.float64)
    store = _TraceStore(n, dt, trace_file)
    task = None
    k = 0
    failure = None
    qbuf = np.zeros((max(1, int(chunk)), 2))
    vbuf = np.zeros((max(1, int(chunk)), 2))
    filled = [0, 0]   # (chunk start k0, rows filled) of the buffers not yet stored
    try:
        card.write_analog(channels, 2, volts)
        card.set_encoder_counts(channels, 2, np.zeros(2, dtype=np.int32))
        if pen_lift is not None:
            pen_lift.setup(card, getattr(hil_module, "amplifier_enable_channel", None))
            pen_lift.write(card, bool(pen_r[0]))
        task = card.task_create_encoder_reader(max(1, int(freq / 10)), channels, 2)
        # Sample k measures the pose at t_k and sets the volts held over [t_k, t_k+1].
        if controller == "pid+ff":
            volts[:] = np.clip(aux[0] * ktt, -vmax, vmax)
        card.write_analog(channels, 2, volts)
        qbuf[0], vbuf[0] = zero, volts
        filled[:] = [0, 1]
        card.task_start(task, Clock.HARDWARE_CLOCK_0, freq, n - 1)
        k = 1
        loop = _ct_loop if controller == "computed-torque" else _pid_loop
        state = None
        while True:
            state, k, done = loop(robot, card, task, channels, counts, volts, k, k0, q_r, aux, qdd_r, pen_r,
                                  controller, kp, ki_t, kd, dt, alpha_d, limit, ktt, vmax, N, zero, cpr, pen_lift,
                                  progress, n, qbuf, vbuf, filled, store, state, velocity_cutoff)
            if done:
                break
            try:
                k0, q_r, qd_r, qdd_r, pen_r = next(chunks)
            except StopIteration:
                break
            aux = _per_chunk(robot, controller, q_r, qd_r, qdd_r)
    except HILError as exc:
        failure = f"the board reported HIL error {exc.error_code}: {exc.get_error_message()}"
    except FivebarError as exc:
        # The (emulated) mechanism could not go on; keep the trace up to here.
        failure = f"the rig stopped at t = {k * dt:.3f} s: {exc}"
    except KeyboardInterrupt:
        failure = f"interrupted at t = {k * dt:.3f} s"
    finally:
        if filled[1]:
            store.put(filled[0], qbuf[:filled[1]], vbuf[:filled[1]])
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
    return store.trace(controller, failure)


def _per_chunk(robot, controller, q_r, qd_r, qdd_r):
    """What a chunk's loop needs besides q_r, computed in batch: the motor feed-forward (m, 2)
    N m ("pid+ff"), nothing ("pid"), the joint friction feed-forward (m, 2) ("computed-torque")."""
    if controller == "pid+ff":
        return _feedforward_motor(robot, q_r, qd_r, qdd_r)
    if controller == "computed-torque":
        return friction_compensation(robot.parameters, qd_r)
    return None


def _flush(store, qbuf, vbuf, filled):
    if filled[1]:
        store.put(filled[0], qbuf[:filled[1]], vbuf[:filled[1]])
    filled[1] = 0


#: The registry's "pid+ff" (derive/controllers.py): the PID of eq 6.7 on both joints plus the
#: per-sample feed-forward ff0, ff1 (motor torque), the generated NumPy law run on floats
#: (:mod:`.scalar`; bit for bit the NumPy law, which the C loop's agrees with).
_PID_FF = registry.CONTROLLERS["pid+ff"]
_pid_ff = scalar_law(_PID_FF["law"])
#: Where each of the law's outputs is in the tuple it returns.
_AT = {name: i for i, name in enumerate(_PID_FF["outputs"])}
#: The order in which the loop passes the law's inputs (positionally: keywords cost ~2 us a
#: sample), checked against the generated registry's when this module loads.
_INPUT_ORDER = ("alpha", "d0", "d1", "dt", "e0", "e1", "e_prev0", "e_prev1", "ff0", "ff1", "integral0", "integral1",
                "kd0", "kd1", "ki0", "ki1", "kp0", "kp1", "limit")
if tuple(_PID_FF["inputs"]) != _INPUT_ORDER:
    raise StaleGeneratedCodeError(f"generated/controllers.py's \"pid+ff\" takes its inputs in the order "
                                  f"{_PID_FF['inputs']}, the drawing client passes {_INPUT_ORDER}: update "
                                  "runtime/drawing/client.py's _INPUT_ORDER and its call")


def _pid_start(e):
    """The PID's state at the start (registry: each state at 0 or at the first error), per joint."""
    return {s: (e if init == "error" else (0.0, 0.0)) for s, init in _PID_FF["state"]}


def _pid_loop(robot, card, task, channels, counts, volts, k, k0, q_r, ff, qdd_r, pen_r, controller, kp, ki, kd, dt,
              alpha_d, limit, ktt, vmax, N, zero, cpr, pen_lift, progress, n, qbuf, vbuf, filled, store, state,
              velocity_cutoff):
    """Samples k .. of one chunk (set-points from sample k0) with the PID (+ feed-forward
    ``ff`` (m, 2) motor N m of the chunk, computed in batch).

    Returns (state, next k, done)."""
    m = len(q_r)
    if state is None:
        # Sample 0 measured the calibration pose the encoders are zeroed at, set-point q_r[0].
        st = _pid_start((float(q_r[0, 0] - zero[0]), float(q_r[0, 1] - zero[1])))
        state = [*st["e_prev"], *st["integral"], *st["d"], int(pen_r[0])]
    ep0, ep1, i0, i1, d0, d1, pen_prev = state
    if ff is None:
        ff = np.zeros((m, 2))
    r0, r1 = q_r[:, 0].tolist(), q_r[:, 1].tolist()
    f0, f1 = ff[:, 0].tolist(), ff[:, 1].tolist()
    pens = pen_r.tolist() if pen_lift is not None else None
    kp0, kp1 = float(kp[0]), float(kp[1])
    ki0, ki1 = float(ki[0]), float(ki[1])
    kd0, kd1 = float(kd[0]), float(kd[1])
    z0, z1 = float(zero[0]), float(zero[1])
    step = 2 * np.pi / cpr
    read, write, pid = card.task_read_encoder, card.write_analog, _pid_ff
    at_u0, at_u1, at_i0, at_i1, at_d0, at_d1 = (_AT[o] for o in ("out0", "out1", "integral_next0", "integral_next1",
                                                                "d_next0", "d_next1"))
    if filled[1] == 0:
        filled[0] = k
    row = k - filled[0]
    done = False
    next_report = (k // 500 + 1) * 500     # k itself, a multiple of 500, was reported in the last chunk
    try:
        for j in range(k - k0, m):
            if read(task, 1, counts) <= 0:
                done = True
                break
            c0, c1 = counts.tolist()
            q0, q1 = z0 + c0 * step, z1 + c1 * step
            e0, e1 = r0[j] - q0, r1[j] - q1
            # The registry's "pid+ff" (eq 6.7, the law of control.PID and of the C loop): the
            # feed-forward inside the saturation test, conditional integration per joint.
            out = pid(alpha_d, d0, d1, dt, e0, e1, ep0, ep1, f0[j], f1[j], i0, i1, kd0, kd1, ki0, ki1, kp0, kp1,
                      limit)  # in _INPUT_ORDER
            i0, i1, d0, d1 = out[at_i0], out[at_i1], out[at_d0], out[at_d1]
            v0, v1 = out[at_u0] * ktt, out[at_u1] * ktt
            v0 = vmax if v0 > vmax else -vmax if v0 < -vmax else v0      # the DAC's range
            v1 = vmax if v1 > vmax else -vmax if v1 < -vmax else v1
            volts[0], volts[1] = v0, v1
            ep0, ep1 = e0, e1
            write(channels, 2, volts)
            if pens is not None and pens[j] != pen_prev:
                pen_prev = pens[j]
                pen_lift.write(card, bool(pen_prev))
            qbuf[row, 0], qbuf[row, 1], vbuf[row, 0], vbuf[row, 1] = q0, q1, v0, v1
            row += 1
            k += 1
            if row == len(qbuf):
                filled[1] = row
                _flush(store, qbuf, vbuf, filled)
                filled[0], row = k, 0
            if progress is not None and k == next_report:
                progress(k, n)
                next_report += 500
        if k >= n:
            done = True
    finally:
        filled[1] = row
    return [ep0, ep1, i0, i1, d0, d1, pen_prev], k, done


def _ct_loop(robot, card, task, channels, counts, volts, k, k0, q_r, fric, qdd_r, pen_r, controller, kp, ki, kd, dt,
             alpha_d, limit, ktt, vmax, N, zero, cpr, pen_lift, progress, n, qbuf, vbuf, filled, store, state,
             velocity_cutoff):
    """Samples k .. of one chunk with computed torque (the model per sample, on the measured state)."""
    P = robot.parameters
    m = len(q_r)
    if state is None:
        state = {"integral": np.zeros(2), "prev_e": np.zeros(2), "prev_q": zero.copy(), "qd_f": np.zeros(2),
                 "d_f": np.zeros(2), "pen": int(pen_r[0])}
    s = state
    reflected = P.gear_ratio**2 * P.rotor_inertia
    # A joint-side PID in 1/s^2 (wn^2), 1/s (2 zeta wn), 1/s^3 through the inertia (wn T =
    # 0.3 at 1 kHz; 400 rad/s still stable on the emulated rig).
    wn = CT_NATURAL_FREQUENCY
    ct_kp, ct_kd, ct_ki = wn**2, 2 * CT_DAMPING * wn, CT_INTEGRAL * wn**2
    alpha = float(laws.filter_coefficient(P.velocity_cutoff if velocity_cutoff is None else velocity_cutoff, dt))
    if filled[1] == 0:
        filled[0] = k
    row = k - filled[0]
    done = False
    try:
        for j in range(k - k0, m):
            if card.task_read_encoder(task, 1, counts) <= 0:
                done = True
                break
            q = zero + counts.astype(float) * (2 * np.pi / cpr)
            e = q_r[j] - q
            s["qd_f"] = s["qd_f"] + alpha * ((q - s["prev_q"]) / dt - s["qd_f"])
            s["d_f"] = s["d_f"] + alpha_d * ((e - s["prev_e"]) / dt - s["d_f"])
            M, bias = robot.reduced_terms(q, s["qd_f"])
            v = qdd_r[j] + ct_kd * s["d_f"] + ct_kp * e + ct_ki * (s["integral"] + e * dt)
            tau = (M + reflected * np.eye(2)) @ v + bias + fric[j]
            u = tau / N
            if not np.any(np.abs(u * ktt) > vmax):
                s["integral"] = s["integral"] + e * dt
            volts[:] = np.clip(u * ktt, -vmax, vmax)
            s["prev_e"], s["prev_q"] = e, q
            card.write_analog(channels, 2, volts)
            if pen_lift is not None and int(pen_r[j]) != s["pen"]:
                s["pen"] = int(pen_r[j])
                pen_lift.write(card, bool(s["pen"]))
            qbuf[row], vbuf[row] = q, volts
            row += 1
            k += 1
            if row == len(qbuf):
                filled[1] = row
                _flush(store, qbuf, vbuf, filled)
                filled[0], row = k, 0
            if progress is not None and k % 500 == 0:
                progress(k, n)
        if k >= n:
            done = True
    finally:
        filled[1] = row
    return s, k, done
