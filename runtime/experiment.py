"""Closed-loop experiments: the ideal simulation, the emulated rig, step-response metrics.

- :func:`ideal_pid`: the thesis's simulation (§7.2.2, fig. 38): the reduced model with
  ideal joint torques tau = RV (Kp e + Ki integral e + Kd de/dt) in continuous time,
  integrated by fixed-step RK4 or by ``scipy.integrate.solve_ivp``.
- :func:`run_on_rig`: a controller at the board's sample rate on a :class:`Rig`, reading
  encoders and writing volts, batched.
- :func:`step_metrics`: settling time, overshoot and steady-state error, as Table 15.
"""
from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from .control import PID
from .errors import ConfigurationError
from .rig import Rig
from .robot import Robot
from .simulate import SimulationError, Trajectory

__all__ = ["ideal_pid", "run_on_rig", "step_metrics", "DEFAULT_IDEAL_STEP"]

#: RK4 step of the ideal simulation. The Table 13 loop is stiff: its fast poles are near
#: -RV Kd / M, with M's smaller eigenvalue ~2.3e-3 kg m^2 about -2e3 1/s. `make bench`
#: measures the RK4 stability limit on the Table 10 step (bench/results.json: stable up to
#: 0.9 ms, divergent at 1 ms); 0.1 ms keeps a factor of 9.
DEFAULT_IDEAL_STEP = 1e-4


def ideal_pid(robot: Robot, q0, setpoint, gains, duration: float, dt: float = DEFAULT_IDEAL_STEP,
              method: str = "rk4", rtol: float = 1e-10, atol: float = 1e-12, log_every: int = 10) -> Trajectory:
    """The thesis's ideal closed loop. ``gains`` = (kp, ki, kd), each (..., 2), motor side.

    State (q, q', integral of e); joint torque RV (Kp e + Ki int e - Kd q') (de/dt = -q'
    for a constant set-point). ``method``: "rk4" (fixed step dt) or "solve_ivp" (DOP853
    at rtol/atol; logged at the same times). Returns the trajectory with u = joint torque.
    """
    kp, ki, kd = (np.asarray(g, float) for g in gains)
    N = robot.parameters.gear_ratio
    sp = np.asarray(setpoint, float)
    q0 = np.broadcast_to(np.asarray(q0, float), np.broadcast_shapes(np.shape(q0), sp.shape, kp.shape)).copy()
    shape = q0.shape

    def torque(q, qd, z):
        return N * (kp * (sp - q) + ki * z - kd * qd)

    fd = robot.fast("forward_dynamics")

    def f(x):
        q, qd, z = x[0], x[1], x[2]
        return np.stack([qd, fd(q, qd, torque(q, qd, z)), sp - q])

    n = int(round(duration / dt))
    x = np.stack([q0, np.zeros(shape), np.zeros(shape)])
    keep = list(range(0, n + 1, log_every))
    if keep[-1] != n:
        keep.append(n)
    t_log = np.array(keep) * dt
    if method == "solve_ivp":
        def rhs(t, y):
            return f(y.reshape((3,) + shape)).ravel()
        sol = solve_ivp(rhs, (0.0, n * dt), x.ravel(), method="DOP853", t_eval=t_log, rtol=rtol, atol=atol)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed: {sol.message}")
        xs = sol.y.T.reshape((len(t_log), 3) + shape)
        u = np.stack([torque(s[0], s[1], s[2]) for s in xs])
        return Trajectory(t_log, xs[:, 0], xs[:, 1], u)
    if method != "rk4":
        raise ValueError(f"method must be 'rk4' or 'solve_ivp', got {method!r}")
    logs = []
    for k in range(n + 1):
        if k % log_every == 0 or k == n:
            logs.append(x.copy())
        if k == n:
            break
        try:
            k1 = f(x)
            k2 = f(x + dt / 2 * k1)
            k3 = f(x + dt / 2 * k2)
            k4 = f(x + dt * k3)
        except ConfigurationError as exc:
            xs = np.array(logs)
            raise SimulationError(Trajectory(t_log[: len(xs)], xs[:, 0], xs[:, 1]), exc) from exc
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    xs = np.array(logs)
    u = np.stack([torque(s[0], s[1], s[2]) for s in xs])
    return Trajectory(t_log, xs[:, 0], xs[:, 1], u)


def run_on_rig(rig: Rig, controller, setpoint, duration: float, velocity_cutoff: float = 50.0) -> Trajectory:
    """Run ``controller`` on ``rig`` for ``duration`` s; one sample per board period.

    The controller sees the encoder angles (quantised) and, for model-based control, a
    rate estimated by a filtered difference of them. Returns t, q (true), qd (true) and
    u = the volts the DAC put out. A configuration error (singularity, workspace) raises
    SimulationError with the log up to the last sample.
    """
    n = int(round(duration * rig.sample_rate))
    dt = 1.0 / rig.sample_rate
    sp = np.broadcast_to(np.asarray(setpoint, float), rig.q.shape)
    t = np.empty(n + 1)
    q = np.empty((n + 1,) + rig.q.shape)
    qd = np.empty_like(q)
    u = np.zeros_like(q)
    t[0], q[0], qd[0] = 0.0, rig.q, rig.qd
    q_meas = rig.counts_to_angles(rig.encoder_counts())
    rate = np.zeros_like(q_meas)
    alpha = 1.0 - np.exp(-2 * np.pi * velocity_cutoff * dt)
    controller.reset()
    for k in range(n):
        if isinstance(controller, PID):
            volts = controller.volts(sp, q_meas)
        else:
            volts = controller.volts(sp, q_meas, rate)
        u[k] = rig.write_volts(volts)
        try:
            rig.step()
        except ConfigurationError as exc:
            raise SimulationError(Trajectory(t[: k + 1], q[: k + 1], qd[: k + 1], u[: k + 1]), exc) from exc
        new = rig.counts_to_angles(rig.encoder_counts())
        rate = rate + alpha * ((new - q_meas) / dt - rate)
        q_meas = new
        t[k + 1], q[k + 1], qd[k + 1] = (k + 1) * dt, rig.q, rig.qd
    u[n] = u[n - 1] if n else 0.0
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
    band = np.maximum(band_fraction * np.abs(move), min_band)
    outside = np.abs(e) > band
    last = np.where(outside.any(axis=0), outside.shape[0] - 1 - np.argmax(outside[::-1], axis=0), -1)
    settling = np.where(last < 0, 0.0, traj.t[np.minimum(last + 1, len(traj.t) - 1)])
    settling = np.where(last == len(traj.t) - 1, np.inf, settling)
    past = -(e * np.sign(move))  # > 0 once the joint has gone beyond the set-point
    overshoot = np.clip(past.max(axis=0), 0, None) / np.maximum(np.abs(move), 1e-12) * 100
    ss = e[traj.t >= traj.t[-1] - tail].mean(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        pct = np.where(np.abs(move) > 0, ss / move * 100, 0.0)
    return {"settling_time": settling, "overshoot": overshoot, "steady_state_error": ss, "error_percent": pct}
