"""Reading the trajectories the project writes, for playback in the viewer.

Accepted (by their columns, whatever the file is called):

- a joint log, CSV or ``.npz``: a time column (``t_s``, ``t``, ``time`` or ``time_s``, s) and
  the active angles ``psi11_rad`` and ``psi21_rad`` (or ``..._deg``), each with an optional
  batch suffix ``[k]``: every batch member is a run of its own. That is what
  :meth:`fivebar.runtime.simulate.Trajectory.save` writes -- the rig runs and model runs of
  ``make demo`` (Table 15/16: ``rig_<mounting>_<controller>.csv``, ``model_*.csv``,
  ``ideal_simulation.csv``) -- and what a HIL client logs as angles per sample. With the
  passive angles ``psi12_rad``, ``psi22_rad`` too (a full-coordinate log, e.g. a run through
  the parallel singularity, whose assembly mode changes on the way) the page draws the logged
  configuration itself instead of solving the closure in one assembly mode;
- a drawing's ``trace.csv`` (``t, x_target, y_target, x, y, pen``, m): the target path and
  the traced one; the joint angles are the robot's inverse kinematics of the traced points.

Anything else is refused with :class:`RunFormatError`, naming the columns found and the
ones accepted. Lines starting with ``#`` are comments.
"""
from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import FivebarError

__all__ = ["Run", "RunFormatError", "load_runs", "runs_from_trajectory", "TIME_COLUMNS"]

TIME_COLUMNS = ("t_s", "t", "time", "time_s")
_ANGLE = re.compile(r"^(psi11|psi21|psi12|psi22)_(rad|deg)(\[[0-9,]+\])?$")
_DRAWING = ("t", "x_target", "y_target", "x", "y", "pen")


class RunFormatError(FivebarError, ValueError):
    """A run file the viewer cannot read (what was found and what is accepted)."""


@dataclass
class Run:
    """One trajectory to play: t (n,) s, q (n, 2) rad; a full-coordinate log also qt (n, 4) rad
    ([psi11, psi21, psi12, psi22]); a drawing also its target (n, 2) m, traced tool points
    (n, 2) m and pen (n,) 0/1."""

    name: str
    source: str
    t: np.ndarray
    q: np.ndarray
    kind: str = "joints"  # or "drawing"
    target: np.ndarray | None = None
    traced: np.ndarray | None = None
    pen: np.ndarray | None = None
    qt: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0


def _check_time(t: np.ndarray, where: str) -> None:
    if t.ndim != 1 or len(t) < 2:
        raise RunFormatError(f"{where}: a run needs at least two samples, got {len(t)}")
    if not np.all(np.isfinite(t)):
        raise RunFormatError(f"{where}: the time column has a non-finite entry")
    if np.any(np.diff(t) < 0):
        k = int(np.argmax(np.diff(t) < 0))
        raise RunFormatError(f"{where}: time goes backwards at row {k + 2} ({t[k]:g} s -> {t[k + 1]:g} s)")


def _read_table(path: Path) -> dict[str, np.ndarray]:
    if path.suffix == ".npz":
        try:
            with np.load(path, allow_pickle=False) as data:
                return {k: np.asarray(data[k], float).ravel() for k in data.files}
        except (ValueError, OSError) as exc:
            raise RunFormatError(f"{path}: not a readable NumPy archive ({exc})") from None
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise RunFormatError(f"{path}: not a UTF-8 text file (runs are CSV or .npz)") from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise RunFormatError(f"{path}: empty (no header, no rows)")
    rows = list(csv.reader(io.StringIO("\n".join(lines))))
    header = [h.strip() for h in rows[0]]
    cols: dict[str, list[float]] = {h: [] for h in header}
    for k, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise RunFormatError(f"{path}: row {k} has {len(row)} fields, the header {len(header)}")
        for h, v in zip(header, row):
            try:
                cols[h].append(float(v))
            except ValueError:
                raise RunFormatError(f"{path}: row {k}, column {h!r}: not a number ({v!r})") from None
    return {h: np.array(v, float) for h, v in cols.items()}


def _time(cols: dict, path: Path) -> np.ndarray:
    for name in TIME_COLUMNS:
        if name in cols:
            return cols[name]
    raise RunFormatError(f"{path}: no time column (one of {', '.join(TIME_COLUMNS)}); columns found: "
                         f"{', '.join(list(cols)[:12])}")


def load_runs(path, robot) -> list[Run]:
    """The runs in one file (a batch log gives one run per member); see the module docstring."""
    path = Path(path)
    if not path.is_file():
        raise RunFormatError(f"{path}: no such file (a run is a CSV or .npz log, or a drawing's trace.csv)")
    cols = _read_table(path)
    if all(c in cols for c in _DRAWING):
        return [_drawing_run(cols, path, robot)]
    t = _time(cols, path)
    _check_time(t, str(path))
    members: dict[str, dict[str, np.ndarray]] = {}
    for name, values in cols.items():
        m = _ANGLE.match(name)
        if m:
            joint, unit, tag = m.group(1), m.group(2), m.group(3) or ""
            members.setdefault(tag, {})[joint] = values if unit == "rad" else np.radians(values)
    runs = []
    for tag, joints in members.items():
        if not {"psi11", "psi21"} <= set(joints):
            continue
        full = {"psi12", "psi22"} <= set(joints)
        q = np.column_stack([joints[n] for n in (("psi11", "psi21", "psi12", "psi22") if full else ("psi11", "psi21"))])
        bad = ~np.isfinite(q).all(axis=1)
        if bad.any():
            raise RunFormatError(f"{path}{tag}: a non-finite angle at row {int(np.argmax(bad)) + 2}")
        label = path.stem + (f" {tag}" if tag else "")
        runs.append(Run(label, str(path), t.copy(), q[:, :2].copy(), qt=q if full else None))
    if not runs:
        raise RunFormatError(
            f"{path}: no run found -- a joint log needs a time column ({', '.join(TIME_COLUMNS)}) and psi11_rad, "
            f"psi21_rad (or _deg, optionally with a batch suffix [k]); a drawing trace needs {', '.join(_DRAWING)}. "
            f"Columns found: {', '.join(list(cols)[:12])}{' ...' if len(cols) > 12 else ''}")
    return runs


def _drawing_run(cols: dict, path: Path, robot) -> Run:
    t = cols["t"]
    _check_time(t, str(path))
    target = np.column_stack([cols["x_target"], cols["y_target"]])
    traced = np.column_stack([cols["x"], cols["y"]])
    if not (np.isfinite(target).all() and np.isfinite(traced).all()):
        raise RunFormatError(f"{path}: a non-finite tool point")
    q = robot.inverse_kinematics(traced, masked=True)
    mask = np.ma.getmaskarray(q)[:, 0]
    notes = []
    if mask.all():
        raise RunFormatError(f"{path}: no traced point is reachable in the robot's modes (another robot's trace?)")
    data = np.ma.getdata(q).copy()
    if mask.any():
        # Hold the last reachable pose (never draw a pose that does not exist).
        good = np.flatnonzero(~mask)
        idx = np.maximum.accumulate(np.where(~mask, np.arange(len(mask)), -1))
        idx[idx < 0] = good[0]
        data = data[idx]
        notes.append(f"{int(mask.sum())} traced points unreachable in the robot's modes: the last reachable pose is held")
    name = path.parent.name + "/" + path.name if path.parent.name else path.name
    return Run(name, str(path), t.copy(), data, kind="drawing", target=target, traced=traced,
               pen=cols["pen"].astype(np.int8), notes=notes)


def runs_from_trajectory(traj, name: str = "trajectory") -> list[Run]:
    """Runs of a :class:`~fivebar.runtime.simulate.Trajectory` in memory (one per batch member)."""
    t = np.asarray(traj.t, float)
    _check_time(t, name)
    q = np.asarray(traj.q, float)
    batch = q.shape[1:-1]
    runs = []
    for idx in np.ndindex(*batch) if batch else [()]:
        qq = q[(slice(None),) + idx]
        tag = "" if not batch else " [" + ",".join(map(str, idx)) + "]"
        if not np.isfinite(qq).all():
            raise RunFormatError(f"{name}{tag}: a non-finite angle")
        runs.append(Run(name + tag, "<memory>", t.copy(), qq.copy()))
    return runs


def typical_step(t: np.ndarray) -> float:
    """The median sample step (s)."""
    d = np.diff(t)
    return float(np.median(d)) if len(d) else math.nan
