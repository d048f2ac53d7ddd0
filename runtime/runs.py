"""What a simulated run returns, shared by the NumPy simulators and the generated loop's engine.

The log (:class:`Trajectory`), the errors a failed run raises with its log
(:class:`SimulationError`, :class:`StepRejectedError`), the step guard's tolerances, and the
log grid. A module of its own so that simulate (the NumPy reference) and engine (the C
loop) both read it without importing each other.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fivebar.contract import STATUS

from .errors import FivebarError

__all__ = ["Trajectory", "SimulationError", "StepRejectedError", "ENERGY_ATOL", "ENERGY_RTOL", "RUN_STATUS",
           "log_steps", "single_run_log", "check_step"]

#: Step guard tolerances (J, and relative to the energy turned over in the step).
ENERGY_ATOL = 1e-12
ENERGY_RTOL = 1e-2
#: Per-run status codes of a simulation.
RUN_STATUS = {code: name for name, code in STATUS.items()}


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
        path = Path(path)
        cols = self.columns()
        if path.suffix == ".npz":
            np.savez(path, **cols)
        elif path.suffix == ".csv":
            data = np.column_stack(list(cols.values()))
            np.savetxt(path, data, delimiter=",", header=",".join(cols), comments="", fmt="%.9g")
        else:
            raise ValueError(f"log files are .csv or .npz, got {path.name!r}")


class StepRejectedError(FivebarError, RuntimeError):
    """The step guard refused a step: the energy balance broke (see the module docstring)."""

    def __init__(self, t: float, imbalance: float, scale: float, configuration):
        self.t, self.imbalance, self.scale = float(t), float(imbalance), float(scale)
        self.configuration = np.asarray(configuration, float).copy()
        amount = (f" by {imbalance:.3g} J (tolerance {scale:.3g} J)" if np.isfinite(imbalance) else "")
        super().__init__(
            f"step guard: the energy balance broke{amount} in the step from "
            f"t = {t:.6g} s at q = {np.array2string(self.configuration, precision=6)} rad -- a step across the "
            "parallel singularity or an unstable step size; try a smaller dt")


class SimulationError(FivebarError, RuntimeError):
    """A simulation stopped early; ``log`` is the trajectory up to the failure, ``cause`` why.

    ``status`` (batch shape, see RUN_STATUS) and ``failed_at`` (step index, -1 for runs that
    finished) say which runs failed, how and when.
    """

    def __init__(self, log: Trajectory, cause: Exception, status=None, failed_at=None):
        self.log = log
        self.cause = cause
        self.status = None if status is None else np.asarray(status)
        self.failed_at = None if failed_at is None else np.asarray(failed_at)
        n_failed = 1 if self.status is None else int(np.count_nonzero(self.status))
        runs = "" if self.status is None or self.status.ndim == 0 else f" ({n_failed} of {self.status.size} runs failed)"
        super().__init__(f"simulation stopped at t = {log.t[-1]:.6g} s after {len(log.t) - 1} logged samples{runs}: {cause}")


def log_steps(steps: int, log_every: int) -> list:
    """The steps a log keeps: every ``log_every``-th and the last."""
    keep = list(range(0, steps + 1, log_every))
    if keep[-1] != steps:
        keep.append(steps)
    return keep


def single_run_log(logs, failed_at: int, dt: float, frozen):
    """One run's log (t, then per-sample arrays) cut at its last good sample, step
    ``failed_at``; that sample is appended (``frozen``: its arrays) when it is off the grid."""
    good = logs[0] <= failed_at * dt + 1e-12 * dt
    logs = [a[good] for a in logs]
    if failed_at >= 0 and (len(logs[0]) == 0 or logs[0][-1] < failed_at * dt - 1e-12 * dt):
        logs = [np.append(logs[0], failed_at * dt)] + [np.concatenate([a, np.asarray(b)[None]])
                                                      for a, b in zip(logs[1:], frozen)]
    return logs


def check_step(dt, steps):
    if isinstance(dt, bool) or not isinstance(dt, (int, float, np.floating, np.integer)) or not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer, float)) or int(steps) != steps or steps < 0:
        raise ValueError(f"steps must be a non-negative integer, got {steps!r}")
    return float(dt), int(steps)
