"""How well a trace follows its drawing: distances of the traced tool point from the strokes.

Tracking error (the contract's ``max_tracking_error_mm`` and ``rms_tracking_error_mm``): for
every sample while drawing (pen 1), the distance of the traced tool point (from the encoder
readings) to the stroke being drawn -- the polyline, densified so that the nearest sample
is within ``resolution`` of the nearest point of the segment. Coverage: for every point of
every stroke, the distance to the nearest traced point of that stroke (no part of the
drawing left out when it is small).
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .fit import densify

__all__ = ["tracking_errors"]


def tracking_errors(strokes_m, traced_xy, pen, stroke, resolution=1e-5):
    """(errors (n,) m, nan while travelling; coverage gap per stroke (k,) m)."""
    traced_xy = np.asarray(traced_xy, float)
    err = np.full(len(traced_xy), np.nan)
    gaps = np.zeros(len(strokes_m))
    # The pen-down samples of each stroke, grouped once (not one pass over all samples per stroke).
    down = np.flatnonzero((np.asarray(pen) == 1) & (np.asarray(stroke) >= 0))
    down = down[np.argsort(np.asarray(stroke)[down], kind="stable")]
    bounds = np.searchsorted(np.asarray(stroke)[down], np.arange(len(strokes_m) + 1))
    for i, s in enumerate(strokes_m):
        sel = down[bounds[i]:bounds[i + 1]]
        dense = densify(np.asarray(s, float), resolution)
        if not len(sel):
            gaps[i] = np.inf
            continue
        d, _ = cKDTree(dense).query(traced_xy[sel])
        err[sel] = d
        g, _ = cKDTree(traced_xy[sel]).query(dense)
        gaps[i] = g.max()
    return err, gaps
