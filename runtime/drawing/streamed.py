"""The outputs of a drawing run computed chunk by chunk (``fivebar draw`` on a streamed plan).

One pass over the :class:`~.trajectory.StreamedPlan`'s samples and the file-backed trace
(:func:`.client.stream` with ``trace_file``) measures the tracking errors and the coverage
(as :func:`.evaluate.tracking_errors`: a k-d tree of the stroke being drawn, densified at
10 um, and one of its traced points), writes ``trace.csv`` and the per-sample columns the
figures and :class:`~.api.DrawResult` read (memory-mapped files). What the run holds is a
few chunks and one stroke's samples, whatever the drawing's robot time.

The sums (rms tracking error, travel length) are numpy's pairwise sums of the whole column,
reproduced over the file (:func:`pairwise_sum`), so the summary equals the whole-plan path's
bit for bit (tests/test_drawing_streamed.py).
"""
from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

from .defaults import TRACE_COLUMNS
from .fit import densify
from .trajectory import PLAN_CHUNK

__all__ = ["pairwise_sum", "StreamedOutputs", "evaluate_streamed", "PLOT_SAMPLES"]

#: The most samples the figures plot (20 s at 1 kHz; a longer run is decimated for drawing.png and
#: drawing.gif, so that the figures too hold the same memory whatever the robot time).
PLOT_SAMPLES = 20_000
#: numpy's pairwise summation is reproduced down to blocks of this many samples.
_LEAF = 65536


def pairwise_sum(column, square=False) -> float:
    """``np.sum(column)`` (or of its squares) of a 1-D float64 array (or a :class:`FileColumn`), bit for bit,
    reading at most ``_LEAF`` samples at a time: numpy's pairwise summation splits an array of
    n > 128 at n // 2 rounded down to a multiple of 8; the same splits down to blocks summed by
    numpy give the same rounding."""
    def rec(lo, hi):
        n = hi - lo
        if n <= _LEAF:
            a = np.asarray(column[lo:hi], float)
            return np.add.reduce(a * a if square else a)
        n2 = n // 2
        n2 -= n2 % 8
        return rec(lo, lo + n2) + rec(lo + n2, hi)
    return float(rec(0, len(column))) if len(column) else 0.0


class FileColumn:
    """A float64 column (n,) of a file, read a slice at a time with ``np.fromfile`` (not mapped:
    the pages read do not stay in the process's resident memory)."""

    def __init__(self, path, n, width=1, field=0, dtype=np.float64):
        self.path, self.n, self.width, self.field, self.dtype = Path(path), int(n), width, field, np.dtype(dtype)

    def __len__(self):
        return self.n

    def __getitem__(self, sl):
        lo, hi, _ = sl.indices(self.n)
        rec = np.fromfile(self.path, dtype=self.dtype, count=max(0, hi - lo) * self.width,
                          offset=lo * self.width * self.dtype.itemsize).reshape(-1, self.width)
        return rec[:, self.field] if self.width > 1 else rec[:, 0]


def read_records(path, k0, m, width=5):
    """Rows k0 .. k0 + m - 1 (m, width) of a file of float64 records (the trace), read, not mapped."""
    return np.fromfile(path, dtype=np.float64, count=m * width, offset=k0 * width * 8).reshape(m, width)


class _Column:
    """Values appended to a file, read back memory-mapped (for the caller: this module reads
    them with :class:`FileColumn`)."""

    def __init__(self, path, width=None, dtype=np.float64):
        self.path, self.width, self.dtype, self.n = Path(path), width, np.dtype(dtype), 0
        self.fh = open(self.path, "wb")

    def add(self, values):
        values = np.ascontiguousarray(values, self.dtype)
        self.fh.write(values.tobytes())
        self.n += len(values)

    def array(self):
        self.fh.close()
        shape = (self.n,) if self.width is None else (self.n, self.width)
        return np.memmap(self.path, dtype=self.dtype, mode="r", shape=shape) if self.n else np.zeros(shape, self.dtype)


class StreamedOutputs:
    """What :func:`evaluate_streamed` measured: per-sample columns (memory-mapped: ``xy`` plan
    targets (N, 2), ``pen``, ``stroke`` (N,); ``traced_xy`` (n, 2), ``errors`` (n,) m, nan while
    travelling) and the totals for the summary."""

    def __init__(self, **kw):
        self.__dict__.update(kw)


class _Stroke:
    """The stroke being drawn: its densified k-d tree and its traced points so far."""

    def __init__(self, index, points, resolution):
        self.index = index
        self.dense = densify(np.asarray(points, float), resolution)
        self.tree = cKDTree(self.dense)
        self.traced = []

    def gap(self):
        g, _ = cKDTree(np.concatenate(self.traced)).query(self.dense)
        return g.max()


def evaluate_streamed(robot, strokes_m, plan, trace, scratch, csv_path=None, chunk=PLAN_CHUNK, resolution=1e-5):
    """One pass over ``plan`` (a StreamedPlan) and ``trace`` (n <= len(plan) samples): the
    tracking errors, the coverage gaps, the travel length, the completed strokes, the largest
    drive volts; ``trace.csv`` at ``csv_path`` (columns of :data:`.defaults.TRACE_COLUMNS`). The
    columns are files in ``scratch`` (a folder). Returns :class:`StreamedOutputs`."""
    scratch = Path(scratch)
    n = len(trace.t)
    cols = {"xy": _Column(scratch / "xy.bin", 2), "pen": _Column(scratch / "pen.bin", dtype=np.int8),
            "stroke": _Column(scratch / "stroke.bin", dtype=np.int32), "traced": _Column(scratch / "traced.bin", 2),
            "err": _Column(scratch / "err.bin"), "drawn": _Column(scratch / "drawn.bin"),
            "travel": _Column(scratch / "travel.bin")}
    gaps = np.full(len(strokes_m), np.inf)
    last = np.full(len(strokes_m), -1)
    current, finished = None, set()
    max_drive = np.zeros(2)
    max_err = -np.inf
    xy_prev = None
    n_plan, top = 0, -1
    stride = plot_stride(n)
    plot = {"traced": [], "q": [], "pen": []}
    fh = open(csv_path, "w", newline="") if csv_path is not None else None
    try:
        w = csv.writer(fh) if fh is not None else None
        if w is not None:
            w.writerow(TRACE_COLUMNS)
        for k0, xy, pen, stroke, *_ in plan.samples(chunk):
            k1 = k0 + len(xy)
            cols["xy"].add(xy)
            cols["pen"].add(pen)
            cols["stroke"].add(stroke)
            seg = np.hypot(*np.diff(xy if xy_prev is None else np.vstack([xy_prev, xy]), axis=0).T)
            ends = pen[1:] if xy_prev is None else pen   # the pen at each segment's end (sample k+1)
            cols["travel"].add(seg[ends == 0])
            xy_prev = xy[-1:]
            drawn_here = stroke >= 0
            last[stroke[drawn_here]] = k0 + np.flatnonzero(drawn_here)
            n_plan = k1
            if drawn_here.any():
                top = max(top, int(stroke[drawn_here].max()))
            m = max(0, min(k1, n) - k0)
            if not m:
                continue
            rec = read_records(trace.path, k0, m)
            q, volts, t = rec[:, 1:3], rec[:, 3:5], rec[:, 0]
            traced = robot.tool_position(q)
            keep = np.flatnonzero((k0 + np.arange(m)) % stride == 0)   # the figures' samples
            plot["traced"].append(traced[keep])
            plot["q"].append(q[keep])
            plot["pen"].append(pen[:m][keep])
            err = np.full(m, np.nan)
            down = np.flatnonzero((pen[:m] == 1) & (stroke[:m] >= 0))
            # The pen-down samples of a stroke are consecutive: one stroke's tree at a time.
            for i in np.unique(stroke[down]):
                sel = down[stroke[down] == i]
                if current is None or current.index != i:
                    if current is not None:
                        gaps[current.index] = current.gap()
                        finished.add(current.index)
                    if i in finished:
                        raise RuntimeError(f"stroke {i} drawn in two parts: the plan's strokes are not consecutive")
                    current = _Stroke(i, strokes_m[i], resolution)
                d, _ = current.tree.query(traced[sel])
                err[sel] = d
                current.traced.append(traced[sel])
            cols["traced"].add(traced)
            cols["err"].add(err)
            drawn = err[~np.isnan(err)]
            cols["drawn"].add(drawn)
            if drawn.size:
                max_err = max(max_err, float(drawn.max()))
            max_drive = np.maximum(max_drive, np.abs(volts).max(axis=0))
            if w is not None:
                for j in range(m):
                    w.writerow([f"{t[j]:.6f}", f"{xy[j, 0]:.9f}", f"{xy[j, 1]:.9f}",
                                f"{traced[j, 0]:.9f}", f"{traced[j, 1]:.9f}", int(pen[j])])
        if current is not None:
            gaps[current.index] = current.gap()
    finally:
        if fh is not None:
            fh.close()
    arrays = {k: c.array() for k, c in cols.items()}
    drawn = FileColumn(cols["drawn"].path, cols["drawn"].n)
    travel = FileColumn(cols["travel"].path, cols["travel"].n)
    nd = len(drawn)
    if n >= n_plan:
        completed = top + 1 if (last >= 0).any() else 0
    else:
        completed = int(np.count_nonzero((last >= 0) & (last < n - 1)))
    return StreamedOutputs(
        xy=arrays["xy"], pen=arrays["pen"], stroke=arrays["stroke"], traced_xy=arrays["traced"],
        errors=arrays["err"], gaps=gaps, completed=completed,
        max_error=max_err if nd else None,
        rms_error=float(np.sqrt(pairwise_sum(drawn, square=True) / nd)) if nd else None,
        travel=pairwise_sum(travel), max_drive_volts=max_drive if n else None,
        files=[c.path for c in cols.values()], stride=stride,
        plot={k: np.concatenate(v) if v else np.zeros((0, 2) if k != "pen" else 0) for k, v in plot.items()})


class DrawnPlan:
    """A streamed plan with its per-sample columns memory-mapped (``xy``, ``pen``, ``stroke``):
    what :class:`~.api.DrawResult` ``.plan`` is on the streamed path."""

    def __init__(self, plan, outputs):
        self._plan, self.xy, self.pen, self.stroke = plan, outputs.xy, outputs.pen, outputs.stroke

    def __getattr__(self, name):
        return getattr(self._plan, name)

    def __len__(self):
        return len(self._plan)

    @property
    def q(self):
        """The first set-point only (the start pose), (1, 2) rad: the figures draw the mechanism there."""
        return np.asarray(self._plan.q_start, float)[None]


def plot_stride(n) -> int:
    """Every how many samples the figures plot (1 up to PLOT_SAMPLES samples)."""
    return max(1, -(-int(n) // PLOT_SAMPLES))
