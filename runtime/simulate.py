"""Fixed-step RK4 over the reduced model (the thesis's integrator, §7.2.2), and its failure rules.

The state is the active pair (q, q') -- plus, for the ideal closed loop, the integral of
the error; the passive coordinates are recomputed from the active ones at every
evaluation (fig. 38), so the loop closure never drifts. Any batch shape is integrated at
once; with the C backend the same loop runs generated code (``generated/<variant>_loop.c``).

Failure rules (the same in the NumPy reference and in the generated loop). A run fails, and
stays frozen at its last good state, when

- an RK4 stage cannot be evaluated: outside the workspace (status 1), within
  ``singular_tol`` of the parallel singularity (2), a non-finite state, torque or
  acceleration (4);
- the step guard rejects a step (5): over every step the kinetic energy must follow the
  power balance, T(t+h) - T(t) + V(t+h) - V(t) = int q'.tau dt (the RK4 weights applied to the
  stage powers; the potential change from the trapezoid 1/2 (G0 + G1).(q1 - q0)), within
  ENERGY_ATOL + ENERGY_RTOL (T0 + T1 + |work| + |dV|), ENERGY_RTOL = 1 %. A step that
  tunnels through the singular set, where the fixed-assembly model would silently reflect
  the motion, breaks the balance by a large fraction of the energy (76 % in one measured
  case); RK4's own imbalance is O(h^5) against an energy of O(h^2) in the first step from
  rest -- 0.24 % for the thesis's loop at 0.1 ms on a 200 deg step, falling as h^3;
- a torque callable raises or returns a non-finite torque (6).

A failed run raises :class:`SimulationError` carrying the log up to the last good sample
(a batch keeps every run's log; failed runs hold their last good state), the cause, and
per run the status and the step at which it failed.
"""
from __future__ import annotations

import numpy as np

from fivebar.contract import STATUS
from fivebar.generated import laws

from . import validation
from .engine import c_loop_engine
from .errors import STATUS_ERRORS, NonFiniteError
from .fullcoord import simulate_full  # noqa: F401  (the full-coordinate formulation: through the singularity)
from .runs import (ENERGY_ATOL, ENERGY_RTOL, RUN_STATUS, SimulationError, StepRejectedError, Trajectory,  # noqa: F401
                   check_step, log_steps, single_run_log)

__all__ = ["Trajectory", "SimulationError", "StepRejectedError", "rk4", "integrate", "ENERGY_ATOL", "ENERGY_RTOL",
           "RUN_STATUS", "simulate_full"]

def _check_state(value, name, what):
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 or arr.shape[-1] != 2:
        raise ValueError(f"{name} must have shape (..., 2) ({what}), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite ({what}), got {value!r}")
    return arr


class _Model:
    """M, the bias C q' + G and (with gravity) G of a robot, with per-state status codes."""

    def __init__(self, robot):
        self.robot = robot
        self._terms = robot._backend.function("reduced_terms")
        self._gravity = robot._backend.function("reduced_gravity")
        self.scalars = (float(robot.assembly), robot.singular_tol)
        self.gravity_on = tuple(robot.gravity) != (0.0, 0.0)

    def accel(self, q, qd, tau):
        """(q'' , M, status) with status 0 ok, else 1-4; q'' is 0 where status != 0."""
        with np.errstate(all="ignore"):
            out, status = self._terms(q, qd, self.robot._p, *self.scalars)
            status = np.where((status == 0) & ~np.isfinite(out).all(axis=-1), 4, status)
            status = np.where((status == 0) & ~np.isfinite(tau).all(axis=-1), 4, status)
            ok = status == 0
            out = np.where(ok[..., None], out, 0.0)
            M = out[..., :4].reshape(out.shape[:-1] + (2, 2))
            rhs = np.where(ok[..., None], tau, 0.0) - out[..., 4:]
            det = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
            det = np.where(ok, det, 1.0)
            acc = np.stack([(M[..., 1, 1] * rhs[..., 0] - M[..., 0, 1] * rhs[..., 1]) / det,
                            (M[..., 0, 0] * rhs[..., 1] - M[..., 1, 0] * rhs[..., 0]) / det], axis=-1)
            status = np.where(ok & ~np.isfinite(acc).all(axis=-1), 4, status)
            acc = np.where((status == 0)[..., None], acc, 0.0)
        return acc, M, status

    def gravity(self, q):
        if not self.gravity_on:
            return np.zeros_like(q)
        with np.errstate(all="ignore"):
            out, status = self._gravity(q, self.robot._p, *self.scalars)
        return np.where((status == 0)[..., None], out, 0.0)


def _kinetic(M, v):
    return 0.5 * np.einsum("...i,...ij,...j->...", v, M, v)


def _record(bad, codes, k, q, t, status, failed_at, alive, cause):
    """Mark the runs in ``bad`` failed at step k with their status codes; the first cause wins."""
    if not np.any(bad):
        return status, failed_at, alive, cause
    status = np.where(bad, codes, status)
    failed_at = np.where(bad, k, failed_at)
    if cause is None:
        w = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
        cause = _cause(codes, q, w, t)
    return status, failed_at, alive & ~bad, cause


def _cause(status, q, where, t):
    code = int(status[where]) if status.ndim else int(status)
    config = q[where] if q.ndim > 1 else q
    return STATUS_ERRORS.get(code, NonFiniteError)(config, where if status.ndim else (), int(np.count_nonzero(status)),
                                                   f"at t = {t:.6g} s")


def integrate(robot, q0, qd0, dt: float, steps: int, torque, log_every: int = 1, z0=None, dz=None,
              guard: bool = True):
    """The one RK4 loop of the reference simulators (NumPy).

    State (q, q', z): q'' from the reduced model under ``torque(t, q, qd, z)`` (N m,
    (..., 2)), z' = ``dz(q)`` (the ideal PID's error integral; zero when None). Logs every
    ``log_every`` steps (and the last). Returns (t, q, qd, z, tau) logs; raises
    SimulationError per the module's failure rules.
    """
    dt, steps = check_step(dt, steps)
    if isinstance(log_every, bool) or int(log_every) != log_every or log_every < 1:
        raise ValueError(f"log_every must be a positive integer, got {log_every!r}")
    model = _Model(robot)
    q = np.array(q0, dtype=float)
    qd = np.array(qd0, dtype=float)
    shape = np.broadcast_shapes(q.shape, qd.shape)
    q, qd = np.broadcast_to(q, shape).copy(), np.broadcast_to(qd, shape).copy()
    z = np.zeros(shape) if z0 is None else np.broadcast_to(np.asarray(z0, float), shape).copy()
    batch = shape[:-1]
    status = np.zeros(batch, dtype=np.int32)
    failed_at = np.full(batch, -1, dtype=np.int64)
    cause = None

    def tau_at(t, q_, v_, z_):
        try:
            tau = np.broadcast_to(np.asarray(torque(t, q_, v_, z_), dtype=float), shape)
        except Exception as exc:  # a user's callable: its failure ends every run, the log is kept
            raise _TorqueFailure(exc) from exc
        return tau

    def deriv(t, q_, v_, z_):
        tau = tau_at(t, q_, v_, z_)
        acc, M, st = model.accel(q_, v_, tau)
        zd = np.zeros(shape) if dz is None else dz(q_)
        power = np.einsum("...i,...i->...", v_, np.where((st == 0)[..., None], tau, 0.0))
        return acc, zd, M, st, tau, power

    keep = log_steps(steps, log_every)
    n_log = len(keep)
    t_log = np.array(keep, dtype=float) * dt
    q_log = np.empty((n_log,) + shape)
    qd_log = np.empty_like(q_log)
    z_log = np.empty_like(q_log)
    tau_log = np.empty_like(q_log)
    li = 0
    alive = np.ones(batch, dtype=bool)
    pending = None  # (T0, work, scale parts, q0, G0) of the step taken last, checked after the next stage 1
    t = 0.0
    last_logged = -1
    try:
        for k in range(steps + 1):
            t = k * dt
            a1, zd1, M1, st1, tau1, P1 = deriv(t, q, qd, z)
            T_now = _kinetic(M1, qd)
            G_now = model.gravity(q) if model.gravity_on else None
            if pending is not None and guard:
                T0, W, Wabs, q_prev, G_prev, state_prev = pending
                # The step guard (derive/laws.py), the same as the generated loop's.
                G0, G1 = (np.zeros_like(q), np.zeros_like(q)) if G_now is None else (G_prev, G_now)
                dq = q - q_prev
                reject, imbalance, scale = laws.energy_guard(T0, T_now, W, Wabs, G0[..., 0], G0[..., 1], G1[..., 0],
                                                             G1[..., 1], dq[..., 0], dq[..., 1], ENERGY_ATOL, ENERGY_RTOL)
                rejected = alive & (st1 == 0) & (reject != 0.0)
                if np.any(rejected):
                    sq, sv, sz = state_prev
                    q = np.where(rejected[..., None], sq, q)
                    qd = np.where(rejected[..., None], sv, qd)
                    z = np.where(rejected[..., None], sz, z)
                    status = np.where(rejected, STATUS["step_rejected"], status)
                    failed_at = np.where(rejected, k - 1, failed_at)
                    if cause is None:
                        w = tuple(int(i) for i in np.argwhere(rejected)[0]) if rejected.ndim else ()
                        cause = StepRejectedError((k - 1) * dt, float(imbalance[w]), float(scale[w]), sq[w])
                    alive &= ~rejected
            status, failed_at, alive, cause = _record(alive & (st1 != 0), st1, k, q, t, status, failed_at, alive, cause)
            if li < n_log and keep[li] == k:
                q_log[li], qd_log[li], z_log[li], tau_log[li] = q, qd, z, tau1
                last_logged = li
                li += 1
            if k == steps or (alive.size and not np.any(alive)):  # (an empty batch runs its time grid)
                break
            # The stages in the order of derive/laws.py's RK4_NODES (the C loop runs the same):
            # stage i at rk4_stage(start, the slope of stage i - 1, node i).
            slopes, sts, powers = [(qd, a1, zd1)], [st1], [P1]
            for c in laws.RK4_NODES[1:]:
                kq, kv, kz = slopes[-1]
                v = laws.rk4_stage(qd, kv, c, dt)
                a, zd, _, st_i, _, P = deriv(t + c * dt, laws.rk4_stage(q, kq, c, dt), v, laws.rk4_stage(z, kz, c, dt))
                slopes.append((v, a, zd))
                sts.append(st_i)
                powers.append(P)
            st = np.where(sts[1] != 0, sts[1], np.where(sts[2] != 0, sts[2], sts[3]))
            q_new, qd_new, z_new = (laws.rk4_combine(x0, *(s[i] for s in slopes), dt)
                                    for i, x0 in enumerate((q, qd, z)))
            st = np.where((st == 0) & ~(np.isfinite(q_new).all(-1) & np.isfinite(qd_new).all(-1)), 4, st)
            status, failed_at, alive, cause = _record(alive & (st != 0), st, k, q, t, status, failed_at, alive, cause)
            P1, P2, P3, P4 = powers
            W = dt / 6 * (P1 + 2 * P2 + 2 * P3 + P4)
            Wabs = dt / 6 * (np.abs(P1) + 2 * np.abs(P2) + 2 * np.abs(P3) + np.abs(P4))
            pending = (T_now, W, Wabs, q.copy(), G_now, (q.copy(), qd.copy(), z.copy()))
            q = np.where(alive[..., None], q_new, q)
            qd = np.where(alive[..., None], qd_new, qd)
            z = np.where(alive[..., None], z_new, z)
    except _TorqueFailure as fail:
        cause = fail.cause
        status = np.where(alive, STATUS["torque_error"], status)
        failed_at = np.where(alive, k, failed_at)
    n = last_logged + 1
    logs = (t_log[:n], q_log[:n], qd_log[:n], z_log[:n], tau_log[:n])
    if np.any(status):
        if status.ndim == 0 or status.size == 1:
            # One run: the log ends at its last good sample (appended if off the log grid).
            fk = int(np.asarray(failed_at).reshape(-1)[0])
            logs = single_run_log(logs, fk, dt, (q, qd, z, np.zeros(shape)))
        raise SimulationError(Trajectory(logs[0], logs[1], logs[2], logs[4]), cause, status, failed_at)
    return logs


class _TorqueFailure(Exception):
    def __init__(self, cause):
        self.cause = cause
        super().__init__(str(cause))


def rk4(robot, q0, qd0, dt: float, steps: int, torque=None, log_every: int = 1) -> Trajectory:
    """Integrate q'' = forward_dynamics(q, q', tau) with classical RK4.

    Parameters
    ----------
    robot : Robot
    q0, qd0 : array_like (..., 2)
        Initial active angles (rad) and rates (rad/s).
    dt : float
        Step (s), > 0.
    steps : int
        Number of steps, >= 0.
    torque : None, array_like (..., 2) or callable(t, q, qd) -> (..., 2)
        Active joint torques (N m); zero when None. A callable is sampled at the RK4 stages.
    log_every : int
        Keep every n-th step in the log (and the last).

    Returns the trajectory with ``u`` = the torque at each logged sample. Raises
    SimulationError (with the log) per the module's failure rules.
    """
    validation.simulation_arguments("rk4", q0, qd0, torque=torque, dt=dt, steps=steps, log_every=log_every)
    q0 = _check_state(q0, "q0", "initial active angles in rad")
    qd0 = _check_state(qd0, "qd0", "initial active rates in rad/s")
    shape = np.broadcast_shapes(q0.shape, qd0.shape)
    if callable(torque):
        fn = torque

        def tau_fn(t, q, qd, z):
            out = np.asarray(fn(t, q, qd), dtype=float)
            if not np.all(np.isfinite(out)):
                raise NonFiniteError(q.reshape(-1, 2)[0], detail=f"the torque callable returned {out!r} at t = {t:.6g} s")
            return out
    else:
        tau_const = np.zeros(shape) if torque is None else np.asarray(torque, dtype=float)
        try:
            tau_const = np.broadcast_to(tau_const, shape)
        except ValueError:
            raise ValueError(f"torque must broadcast against the state shape {shape}, got shape {tau_const.shape}") from None
        if not np.all(np.isfinite(tau_const)):
            raise ValueError(f"torque must be finite (N m), got {torque!r}")
        engine = _c_engine(robot)
        if engine is not None:
            return engine.free(q0, qd0, tau_const, *check_step(dt, steps), log_every)

        def tau_fn(t, q, qd, z):  # the constant torque
            return tau_const
    t, q, qd, _, tau = integrate(robot, q0, qd0, dt, steps, tau_fn, log_every)
    return Trajectory(t, q, qd, tau)


def _c_engine(robot):
    """The generated closed loop of this robot, when its backend is C (else None)."""
    if robot.backend != "c":
        return None
    return c_loop_engine(robot)
