"""Fixed-step RK4 over the reduced model (the thesis's integrator, §7.2.2).

The state is the active pair (q, q'); the passive coordinates are recomputed from the
active ones at every evaluation (fig. 38), so the loop closure never drifts. Any batch
shape is integrated at once. A run that meets a singularity or leaves the workspace
raises :class:`SimulationError`, which carries the log up to the last good step.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ConfigurationError, FivebarError

__all__ = ["Trajectory", "SimulationError", "rk4"]


@dataclass
class Trajectory:
    """Time (s), active angles (rad) and rates (rad/s): t (n,), q and qd (n, ..., 2);
    optionally ``u``, the commanded input per sample (volts on the rig, N m in the ideal
    simulation), (n, ..., 2)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    u: np.ndarray | None = None

    def columns(self) -> dict:
        """Named columns (1-D arrays); batch members get a suffix ``[k]``."""
        cols = {"t_s": self.t}
        batch = self.q.shape[1:-1]
        for idx in np.ndindex(*batch) if batch else [()]:
            tag = "" if not batch else "[" + ",".join(map(str, idx)) + "]"
            for j, name in enumerate(("psi11", "psi21")):
                cols[f"{name}_rad{tag}"] = self.q[(slice(None),) + idx + (j,)]
                cols[f"d{name}_rad_s{tag}"] = self.qd[(slice(None),) + idx + (j,)]
                if self.u is not None:
                    cols[f"u{j}{tag}"] = self.u[(slice(None),) + idx + (j,)]
        return cols

    def save(self, path) -> None:
        """Write the log as CSV (``.csv``) or NumPy archive (``.npz``), named columns."""
        from pathlib import Path
        path = Path(path)
        cols = self.columns()
        if path.suffix == ".npz":
            np.savez(path, **cols)
        elif path.suffix == ".csv":
            data = np.column_stack(list(cols.values()))
            np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")
        else:
            raise ValueError(f"log files are .csv or .npz, got {path.name!r}")


class SimulationError(FivebarError, RuntimeError):
    """A simulation stopped early; ``log`` is the trajectory up to the failure, ``cause`` why."""

    def __init__(self, log: Trajectory, cause: Exception):
        self.log = log
        self.cause = cause
        super().__init__(f"simulation stopped at t = {log.t[-1]:.6g} s after {len(log.t) - 1} steps: {cause}")


def rk4(robot, q0, qd0, dt: float, steps: int, torque=None) -> Trajectory:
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
    """
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    if int(steps) != steps or steps < 0:
        raise ValueError(f"steps must be a non-negative integer, got {steps!r}")
    q = np.array(q0, dtype=float)
    qd = np.array(qd0, dtype=float)
    if callable(torque):
        tau_at = torque
    else:
        tau_const = np.zeros(np.broadcast_shapes(q.shape, qd.shape)) if torque is None else np.asarray(torque, float)
        tau_at = lambda t, q_, qd_: tau_const  # noqa: E731
    t_log = np.empty(steps + 1)
    q_log = np.empty((steps + 1,) + np.broadcast_shapes(q.shape, qd.shape))
    qd_log = np.empty_like(q_log)
    t_log[0], q_log[0], qd_log[0] = 0.0, q, qd

    def f(t, q_, qd_):
        return qd_, robot.forward_dynamics(q_, qd_, tau_at(t, q_, qd_))

    t = 0.0
    for k in range(int(steps)):
        try:
            k1q, k1v = f(t, q, qd)
            k2q, k2v = f(t + dt / 2, q + dt / 2 * k1q, qd + dt / 2 * k1v)
            k3q, k3v = f(t + dt / 2, q + dt / 2 * k2q, qd + dt / 2 * k2v)
            k4q, k4v = f(t + dt, q + dt * k3q, qd + dt * k3v)
        except ConfigurationError as exc:
            raise SimulationError(Trajectory(t_log[: k + 1], q_log[: k + 1], qd_log[: k + 1]), exc) from exc
        q = q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        qd = qd + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        t = (k + 1) * dt
        t_log[k + 1], q_log[k + 1], qd_log[k + 1] = t, q, qd
    return Trajectory(t_log, q_log, qd_log)
