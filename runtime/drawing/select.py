"""What of a drawing is drawn: layers, far-away entities, a crop box, dash patterns, fills.

- Layers: entities on layers that are OFF, frozen or not plotted (and on AutoCAD's
  ``Defpoints``) are left out by default and reported; ``layers`` / ``exclude_layers``
  select by name (shell-style patterns, case-insensitive).
- Outliers: a few entities far from the rest (stray lines kilometres from a sheet) would
  decide the scale; :func:`far_entities` finds them (boxes farther than ``factor`` times the
  size of the core of the drawing from its box; at most 4 or 2 % of the entities).
- ``crop``: polylines clipped to a box (drawing units), as vpype's ``crop``.
- Line types: :func:`dash` cuts a polyline by a dash pattern (dash, gap, dash, ...; a dash of
  length 0 is a dot).
- Fills: :func:`fill_lines` covers polygons (even-odd) with parallel strokes ``spacing``
  apart (the pen width), by ezdxf's hatching engine.
"""
from __future__ import annotations

import fnmatch

import numpy as np

__all__ = ["layer_selected", "far_entities", "clip_polyline", "dash", "fill_lines", "dot"]


def layer_selected(name, layers=None, exclude_layers=None) -> bool:
    """Whether layer ``name`` is selected by the patterns (None: all)."""
    n = name.lower()
    if layers and not any(fnmatch.fnmatchcase(n, p.lower()) for p in layers):
        return False
    if exclude_layers and any(fnmatch.fnmatchcase(n, p.lower()) for p in exclude_layers):
        return False
    return True


def _box_gap(lo, hi, core_lo, core_hi):
    """Distance (n,) from boxes [lo, hi] (n, 2) to the box [core_lo, core_hi]."""
    d = np.maximum(0.0, np.maximum(core_lo - hi, lo - core_hi))
    return np.hypot(d[:, 0], d[:, 1])


def far_entities(lo, hi, factor=10.0, max_fraction=0.02):
    """Which boxes (lo, hi: (n, 2)) lie far from the rest of the drawing.

    The core: the 90 % of the boxes whose centres lie nearest the median centre; a box is
    far when its distance from the core's bounding box exceeds ``factor`` times that box's
    diagonal. Nothing is far when more than 4 and more than ``max_fraction`` of the boxes
    would be (then the drawing has several parts, not strays). Returns (far (n,) bool, distances (n,)).
    """
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    n = len(lo)
    far = np.zeros(n, bool)
    if n < 3:
        return far, np.zeros(n)
    c = 0.5 * (lo + hi)
    r = np.hypot(*(c - np.median(c, axis=0)).T)
    core = np.argsort(r)[:max(1, int(0.9 * n))]
    core_lo, core_hi = lo[core].min(axis=0), hi[core].max(axis=0)
    size = float(np.hypot(*(core_hi - core_lo)))
    gap = _box_gap(lo, hi, core_lo, core_hi)
    if size <= 0:
        return far, gap
    far = gap > factor * size
    if far.sum() > max(4, max_fraction * n) or far.sum() >= n / 2:
        return np.zeros(n, bool), gap
    return far, gap


def clip_polyline(pts, box):
    """Pieces of a polyline (k, 2) inside ``box`` = (x0, y0, x1, y1) (Liang-Barsky per segment)."""
    pts = np.asarray(pts, float)
    x0, y0, x1, y1 = box
    p, d = pts[:-1], np.diff(pts, axis=0)
    t0, t1 = np.zeros(len(d)), np.ones(len(d))
    keep = np.ones(len(d), bool)
    for q, lo_, hi_ in ((0, x0, x1), (1, y0, y1)):
        dq = d[:, q]
        with np.errstate(divide="ignore", invalid="ignore"):
            ta = (lo_ - p[:, q]) / dq
            tb = (hi_ - p[:, q]) / dq
        par = dq == 0
        keep &= ~(par & ((p[:, q] < lo_) | (p[:, q] > hi_)))
        tmin = np.where(par, -np.inf, np.minimum(ta, tb))
        tmax = np.where(par, np.inf, np.maximum(ta, tb))
        t0 = np.maximum(t0, tmin)
        t1 = np.minimum(t1, tmax)
    keep &= t0 <= t1
    pieces, cur = [], None
    for i in np.flatnonzero(keep):
        a, b = p[i] + t0[i] * d[i], p[i] + t1[i] * d[i]
        if cur is not None and t0[i] == 0.0 and last == i - 1 and ended_inside:
            cur.append(b)
        else:
            if cur is not None:
                pieces.append(np.array(cur))
            cur = [a, b]
        last, ended_inside = i, t1[i] == 1.0
    if cur is not None:
        pieces.append(np.array(cur))
    return [q for q in pieces if len(q) >= 2 and np.hypot(*(q[-1] - q[0])) + np.hypot(*np.diff(q, axis=0).T).sum() > 0]


def dash(pts, pattern):
    """Cut a polyline (k, 2) by ``pattern`` (dash, gap, dash, gap, ... lengths > = 0, drawing
    units; a dash of 0 is a dot, drawn as a point stroke). Returns the dashes, (j, 2) each."""
    pts = np.asarray(pts, float)
    pattern = np.asarray(pattern, float)
    period = float(pattern.sum())
    if len(pts) < 2 or period <= 0 or len(pattern) < 2:
        return [pts]
    seg = np.hypot(*np.diff(pts, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    total = s[-1]
    bounds = np.concatenate([[0.0], np.cumsum(pattern)])
    n_per = int(np.ceil(total / period)) + 1
    if n_per * len(pattern) > 2_000_000:
        return [pts]          # a pattern far finer than the curve: drawn solid
    starts = (np.arange(n_per)[:, None] * period + bounds[:-1:2][None, :]).ravel()
    ends = (np.arange(n_per)[:, None] * period + bounds[1::2][None, :]).ravel()
    ok = starts < total
    starts, ends = starts[ok], np.minimum(ends[ok], total)

    def at(x):
        return np.stack([np.interp(x, s, pts[:, 0]), np.interp(x, s, pts[:, 1])], -1)

    out = []
    for a, b in zip(starts, ends):
        inner = (s > a) & (s < b)
        piece = np.concatenate([at([a]), pts[inner], at([b])])
        if b - a <= 0:
            piece = at([a, a])
        out.append(piece)
    return out


def dot(centre, radius, n=8):
    """A dot: a closed polygon of ``n`` sides of ``radius`` about ``centre`` (drawing units)."""
    t = np.linspace(0, 2 * np.pi, n + 1)
    return np.asarray(centre, float)[:2] + radius * np.stack([np.cos(t), np.sin(t)], -1)


def fill_lines(polygons, spacing, angle_deg=45.0):
    """Parallel strokes ``spacing`` apart covering ``polygons`` [(k, 2) closed rings] (even-odd),
    at ``angle_deg``. Returns a list of (2, 2) segments, drawing units."""
    from ezdxf.math import Vec2
    from ezdxf.render import hatching
    if not polygons or not spacing > 0:
        return []
    allp = np.concatenate(polygons)
    size = float(np.hypot(*np.ptp(allp, axis=0)))
    if size / spacing > 20000:
        spacing = size / 20000      # a bound on the work for a pen far finer than the area
    a = np.radians(angle_deg)
    direction = Vec2(np.cos(a), np.sin(a))
    offset = Vec2(-np.sin(a) * spacing, np.cos(a) * spacing)
    base = hatching.HatchBaseLine(Vec2(*allp.min(axis=0)), direction, offset)
    rings = [[Vec2(*p) for p in ring] for ring in polygons]
    out = []
    try:
        for line in hatching.hatch_polygons(base, rings):
            out.append(np.array([[line.start.x, line.start.y], [line.end.x, line.end.y]]))
    except hatching.HatchingError:
        return []
    return out
