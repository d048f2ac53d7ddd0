"""Closed-loop experiments: the ideal simulation, the emulated rig, step-response metrics.

- :func:`ideal_pid`: the thesis's simulation (§7.2.2, fig. 38): the reduced model with
  ideal joint torques tau = RV (Kp e + Ki integral e + Kd de/dt) in continuous time,
  integrated by fixed-step RK4 or by ``scipy.integrate.solve_ivp``.
- :func:`run_on_rig`: a controller at the board's sample rate on a :class:`Rig`, reading
  encoders and writing volts, batched.
- :func:`step_metrics`: settling time, overshoot and steady-state error, as Table 15.
"""
from __future__ import annotations

import math

import numpy as np

from . import validation
from fivebar.generated import laws

from .control import PID
from .errors import FivebarError, NonFiniteError
from .rig import Rig
from .robot import Robot
from .simulate import SimulationError, Trajectory, _c_engine, check_step, integrate, log_steps

__all__ = ["ideal_pid", "run_on_rig", "step_metrics", "DEFAULT_IDEAL_STEP"]

#: RK4 step of the ideal simulation. The Table 13 loop is stiff: its fast poles are near
#: -RV Kd / M, with M's smaller eigenvalue ~2.3e-3 kg m^2 about -2e3 1/s. `make bench`
#: measures the largest step the Table 10 run survives (bench/results.json: 0.7 ms -- from
#: 0.8 ms the step guard stops it, the energy balance off by more than 1 % per step; RK4
#: diverges at 1 ms); 0.1 ms keeps a factor of 7.
DEFAULT_IDEAL_STEP = 1e-4


def _gains(gains, shape_hint=()):
    try:
        kp, ki, kd = (np.asarray(g, dtype=float) for g in gains)
    except (TypeError, ValueError):
        raise ValueError(f"gains must be (kp, ki, kd), each (..., 2), got {gains!r}") from None
    for name, g in (("kp", kp), ("ki", ki), ("kd", kd)):
        if g.ndim == 0 or g.shape[-1] != 2 or not validation.all_finite_nonnegative(g):
            raise ValueError(f"{name} must be finite, >= 0 and of shape (..., 2), got {g!r}")
    return kp, ki, kd


def ideal_pid(robot: Robot, q0, setpoint, gains, duration: float, dt: float = DEFAULT_IDEAL_STEP,
              method: str = "rk4", rtol: float = 1e-10, atol: float = 1e-12, log_every: int = 10) -> Trajectory:
    """The thesis's ideal closed loop. ``gains`` = (kp, ki, kd), each (..., 2), motor side.

    State (q, q', integral of e); joint torque RV (Kp e + Ki int e - Kd q') (de/dt = -q'
    for a constant set-point). ``method``: "rk4" (fixed step dt; the generated loop with the
    C backend) or "solve_ivp" (DOP853 at rtol/atol; logged at the same times). Returns the
    trajectory with u = joint torque. A run that fails (see :mod:`fivebar.runtime.simulate`)
    raises SimulationError carrying the log up to its last good sample.
    """
    validation.simulation_arguments("ideal_pid", q0, setpoint=setpoint, gains=gains, dt=dt, duration=duration,
                                    log_every=log_every, method=method)
    if method not in ("rk4", "solve_ivp"):
        raise ValueError(f"method must be 'rk4' or 'solve_ivp', got {method!r}")
    kp, ki, kd = _gains(gains)
    N = robot.parameters.gear_ratio
    sp = _state(setpoint, "setpoint", "joint set-point in rad")
    q0 = _state(q0, "q0", "initial active angles in rad")
    if not (isinstance(duration, (int, float, np.floating, np.integer)) and math.isfinite(duration) and duration >= 0):
        raise ValueError(f"duration must be a non-negative number of seconds, got {duration!r}")
    dt, _ = check_step(dt, 0)
    shape = validation.agree(q0=q0.shape, setpoint=sp.shape, kp=kp.shape, ki=ki.shape, kd=kd.shape)

    def full(a):  # a view at the common shape (none needed when it has it)
        return a if a.shape == shape else np.broadcast_to(a, shape)

    q0 = full(q0).copy()
    sp = full(sp)
    n = int(round(duration / dt))

    def torque(t, q, qd, z):
        return N * (kp * (sp - q) + ki * z - kd * qd)

    if method == "rk4":
        engine = _c_engine(robot)
        if engine is not None:
            return engine.ideal(q0, sp, (full(kp), full(ki), full(kd)), dt, n, log_every)
        t, q, qd, _, tau = integrate(robot, q0, np.zeros(shape), dt, n, torque, log_every, dz=lambda q: sp - q)
        return Trajectory(t, q, qd, tau)
    return _ideal_solve_ivp(robot, q0, sp, torque, dt, n, log_every, rtol, atol)


def _ideal_solve_ivp(robot, q0, sp, torque, dt, n, log_every, rtol, atol):
    """DOP853 stepped by hand so that a failure keeps the log up to the last good sample."""
    from scipy.integrate import DOP853

    shape = q0.shape
    t_log = np.array(log_steps(n, log_every)) * dt
    fd = robot.fast("forward_dynamics")

    def rhs(t, y):
        x = y.reshape((3,) + shape)
        q, qd, z = x[0], x[1], x[2]
        return np.stack([qd, fd(q, qd, torque(t, q, qd, z)), sp - q]).ravel()

    y0 = np.stack([q0, np.zeros(shape), np.zeros(shape)]).ravel()
    rows = []
    try:
        rows.append(y0.copy())
        if n > 0:
            solver = DOP853(rhs, 0.0, y0, t_log[-1], rtol=rtol, atol=atol)
            i = 1
            while i < len(t_log):
                msg = solver.step()
                if solver.status == "failed":
                    raise SimulationFailure(f"solve_ivp (DOP853) failed: {msg}")
                dense = solver.dense_output()
                while i < len(t_log) and t_log[i] <= solver.t:
                    y = dense(t_log[i])
                    if not np.all(np.isfinite(y)):
                        raise NonFiniteError(y[: y.size // 3].reshape(shape).reshape(-1, 2)[0],
                                             detail=f"at t = {t_log[i]:.6g} s")
                    rows.append(y)
                    i += 1
                if solver.status == "finished" and i < len(t_log):
                    rows.append(solver.y.copy())
                    i += 1
    except (FivebarError, SimulationFailure) as exc:
        xs = np.array(rows).reshape((len(rows), 3) + shape)
        u = np.stack([torque(0.0, s[0], s[1], s[2]) for s in xs])
        raise SimulationError(Trajectory(t_log[: len(xs)], xs[:, 0], xs[:, 1], u), exc) from exc
    xs = np.array(rows).reshape((len(rows), 3) + shape)
    u = np.stack([torque(0.0, s[0], s[1], s[2]) for s in xs])
    return Trajectory(t_log, xs[:, 0], xs[:, 1], u)


class SimulationFailure(FivebarError, RuntimeError):
    """An integrator gave up (the solver's own message)."""


def _state(value, name, what):
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers (..., 2) ({what}), got {value!r}") from None
    if arr.ndim == 0 or arr.shape[-1] != 2 or not validation.all_finite(arr):
        raise ValueError(f"{name} must be finite with shape (..., 2) ({what}), got {value!r}")
    return arr


def run_on_rig(rig: Rig, controller, setpoint, duration: float, velocity_cutoff: float | None = None,
               log_every: int = 1) -> Trajectory:
    """Run ``controller`` on ``rig`` for ``duration`` s; one sample per board period.

    The controller sees the encoder angles (quantised) and, for model-based control, a
    rate estimated by a filtered difference of them. ``setpoint`` is (..., 2) rad, or a
    sampled trajectory (n_samples + 1, ..., 2) rad, one row per board sample (held after
    its end). Returns t, q (true), qd (true) and u = the volts the DAC put out. With a
    :class:`PID` or :class:`ModelBased` controller and the C backend the whole run is one
    call of the generated loop. Anything that goes wrong (a controller that raises or
    returns NaN volts, ...) raises SimulationError with the log up to the last sample.
    A :class:`PID`'s period ``dt`` must be the board's (ArgumentError otherwise).
    ``velocity_cutoff`` (Hz) of the rate estimate: by default the description's
    (``[control] velocity_cutoff``, 50 Hz). ``log_every`` k keeps every k-th sample and the
    last (as :func:`ideal_pid`'s): rows at samples 0, k, 2k, ..., n; u at a row is the
    volts written at that sample (at the last, the last volts written). A failed run's log
    keeps the rows up to its failed sample.
    """
    if velocity_cutoff is None and isinstance(rig, Rig):
        velocity_cutoff = rig.robot.parameters.velocity_cutoff
    validation.rig_run_arguments(rig, controller, setpoint, duration, velocity_cutoff, log_every)
    if not (isinstance(duration, (int, float, np.floating, np.integer)) and math.isfinite(duration) and duration >= 0):
        raise ValueError(f"duration must be a non-negative number of seconds, got {duration!r}")
    if not (math.isfinite(velocity_cutoff) and velocity_cutoff > 0):
        raise ValueError(f"velocity_cutoff must be a positive number of Hz, got {velocity_cutoff!r}")
    n = int(round(duration * rig.sample_rate))
    dt = 1.0 / rig.sample_rate
    sp = _state(setpoint, "setpoint", "joint set-point in rad")
    if hasattr(controller, "bind"):
        controller.bind(rig.robot.parameters)
    engine = getattr(rig, "_engine", None)
    if engine is not None and engine.supports(controller):
        # The engine copies the set-points into its own block: a constant one of the rig's shape as it is.
        if not (sp.shape == rig.q.shape or sp.ndim < rig.q.ndim + 1):
            sp = np.broadcast_to(sp, (sp.shape[0],) + rig.q.shape)
        elif sp.shape != rig.q.shape:
            sp = np.broadcast_to(sp, rig.q.shape)
        return engine.run(controller, sp, n, velocity_cutoff, int(log_every))
    if sp.shape == rig.q.shape or sp.ndim < rig.q.ndim + 1:
        sp_at = np.broadcast_to(sp, rig.q.shape)
        series = None
    else:
        series = np.broadcast_to(sp, (sp.shape[0],) + rig.q.shape)
        sp_at = None
    keep = log_steps(n, int(log_every))
    row_of = {s: i for i, s in enumerate(keep)}
    t = np.array(keep, dtype=float) * dt
    q = np.empty((len(keep),) + rig.q.shape)
    qd = np.empty_like(q)
    u = np.zeros_like(q)
    q[0], qd[0] = rig.q, rig.qd
    last_u = np.zeros(rig.q.shape)
    q_meas = rig.counts_to_angles(rig.encoder_counts())
    rate = np.zeros_like(q_meas)
    alpha = float(laws.filter_coefficient(velocity_cutoff, dt))
    controller.reset()
    for k in range(n):
        target = sp_at if series is None else series[min(k, len(series) - 1)]
        prev_u = last_u
        try:
            if isinstance(controller, PID):
                volts = controller.volts(target, q_meas)
            else:
                volts = controller.volts(target, q_meas, rate)
            last_u = np.array(rig.write_volts(volts), dtype=float)
            if k in row_of:
                u[row_of[k]] = last_u
            rig.step()
        except Exception as exc:  # noqa: BLE001 - the log is kept, the cause travels with it
            upto = sum(1 for s in keep if s <= k)
            if k in row_of:
                u[row_of[k]] = prev_u if k else 0.0
            raise SimulationError(Trajectory(t[:upto], q[:upto], qd[:upto], u[:upto]), exc) from exc
        new = rig.counts_to_angles(rig.encoder_counts())
        rate = rate + alpha * ((new - q_meas) / dt - rate)
        q_meas = new
        if k + 1 in row_of:
            q[row_of[k + 1]], qd[row_of[k + 1]] = rig.q, rig.qd
    u[-1] = last_u if n else 0.0
    return Trajectory(t, q, qd, u)


def step_metrics(traj: Trajectory, q0, setpoint, band_fraction: float = 0.02, min_band=np.radians(0.1),
                 tail: float = 0.1) -> dict:
    """Step-response figures per joint (arrays of shape batch + (2,)).

    settling_time (s): last time |e| leaves max(band_fraction |move|, min_band);
    overshoot (% of the move); steady_state_error (rad, mean of e over the last ``tail``
    s, e = set-point - q, Table 15's sign); error_percent (% of the move).
    """
    sp = np.asarray(setpoint, float)
    move = sp - np.asarray(q0, float)
    e = sp - traj.q
    # A run with a non-finite sample is never settled: its error counts as outside every band.
    e = np.where(np.isfinite(e), e, np.inf)
    band = np.maximum(band_fraction * np.abs(move), min_band)
    outside = np.abs(e) > band
    last = np.where(outside.any(axis=0), outside.shape[0] - 1 - np.argmax(outside[::-1], axis=0), -1)
    settling = np.where(last < 0, 0.0, traj.t[np.minimum(last + 1, len(traj.t) - 1)])
    settling = np.where(last == len(traj.t) - 1, np.inf, settling)
    with np.errstate(invalid="ignore"):
        past = -(e * np.sign(move))  # > 0 once the joint has gone beyond the set-point
        overshoot = np.clip(past.max(axis=0), 0, None) / np.maximum(np.abs(move), 1e-12) * 100
    overshoot = np.where(np.isfinite(traj.q).all(axis=0), overshoot, np.nan)
    with np.errstate(invalid="ignore"):
        ss = e[traj.t >= traj.t[-1] - tail].mean(axis=0)
        if not np.all(np.isfinite(traj.q)):
            ss = np.where(np.isfinite(traj.q).all(axis=0), ss, np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        pct = np.where(np.abs(move) > 0, ss / move * 100, 0.0)
    return {"settling_time": settling, "overshoot": overshoot, "steady_state_error": ss, "error_percent": pct}
