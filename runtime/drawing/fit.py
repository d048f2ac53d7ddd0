"""Fitting a drawing into the robot's usable workspace.

The usable workspace is the set of tool points that the inverse kinematics reaches in the
description's working mode, with the loop closing in the description's assembly mode,
kept away from both kinds of singularity by a conditioning threshold, and inside the
joint ranges where the description gives them (``Parameters.joint_limits``). The
conditioning of a configuration is the smallest of three sines:

- |sin psi12|: chain 1 to the tool (link 12 and the line elbow 11 -> tool, which is link
  13 extended by b) -- 0 where chain 1 is stretched or folded (inverse / serial singularity);
- |sin psi22|: the same for chain 2 (links 22 and 23);
- |sin(psi11 + psi12 - psi21 - psi22)|: links 13 and 23 aligned (parallel singularity;
  the quantity the generated code guards, see derive/kinematics.py).

:data:`DEFAULT_CONDITIONING` = 0.25 keeps every one of those angles at least 14.5 deg from
alignment.

The fit is the largest uniform scale s (with an offset, optionally a rotation) such that
p = s R(theta) p_dxf + offset is usable for *every* point of the tool path -- the strokes
and the travel moves between them, sampled densely along every segment, not only at the
vertices. It is found on a raster of the workspace (a conservative, eroded grid; the set
of feasible offsets is the intersection of shifted copies of it), by bisection on s, then
checked exactly with the inverse kinematics along the densely sampled path and shrunk
until that check passes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from .defaults import DEFAULT_CONDITIONING
from .dxf import DrawingError

__all__ = ["DEFAULT_CONDITIONING", "Transform", "usable", "conditioning", "densify", "fit_drawing",
           "check_placement", "workspace_grid"]



@dataclass(frozen=True)
class Transform:
    """p = scale R(rotation_rad) p_dxf + offset_m; scale in metres per drawing unit."""

    scale: float
    rotation_rad: float
    offset_m: tuple[float, float]

    def apply(self, pts) -> np.ndarray:
        """(..., 2) drawing units -> (..., 2) metres."""
        c, s = np.cos(self.rotation_rad), np.sin(self.rotation_rad)
        R = np.array([[c, -s], [s, c]])
        return self.scale * np.asarray(pts, float) @ R.T + np.asarray(self.offset_m, float)

    def invert(self, pts_m) -> np.ndarray:
        """(..., 2) metres -> (..., 2) drawing units (the inverse of :meth:`apply`)."""
        c, s = np.cos(self.rotation_rad), np.sin(self.rotation_rad)
        R = np.array([[c, -s], [s, c]])
        return (np.asarray(pts_m, float) - np.asarray(self.offset_m, float)) @ R / self.scale

    def as_dict(self) -> dict:
        return {"scale": float(self.scale), "rotation_rad": float(self.rotation_rad),
                "offset_m": [float(self.offset_m[0]), float(self.offset_m[1])]}


def conditioning(qt) -> np.ndarray:
    """(..., 4) full coordinates -> (...,) the smallest of the three singularity sines."""
    qt = np.asarray(qt, float)
    s1 = np.abs(np.sin(qt[..., 2]))
    s2 = np.abs(np.sin(qt[..., 3]))
    sp = np.abs(np.sin(qt[..., 0] + qt[..., 2] - qt[..., 1] - qt[..., 3]))
    return np.minimum(np.minimum(s1, s2), sp)


def _in_range(angle, lo, hi):
    wrapped = lo + np.mod(angle - lo, 2 * np.pi)
    return wrapped <= hi


def board_joint_limits(robot):
    """The joint ranges the drawing must respect: the description's ``[limits]``, else the
    emulated board's stops (:data:`fivebar.runtime.quarc.ASSUMED_JOINT_LIMITS`: each proximal
    link on the workspace side of the base line), so that a planned path never runs into
    the stops the rig it is drawn on has."""
    limits = getattr(robot.parameters, "joint_limits", None)
    if limits is not None:
        return limits
    from fivebar.contract import ASSUMED_JOINT_LIMITS
    return ASSUMED_JOINT_LIMITS


def usable(robot, points, min_conditioning: float = DEFAULT_CONDITIONING, joint_limits="description"):
    """Which tool points (..., 2) m lie in the usable workspace.

    Returns
    -------
    ok : (...,) bool
    qt : (..., 4) full coordinates (rad), zero where unreachable
    reasons : dict reason -> count of failed points (first reason per point)
    """
    if not (0 <= min_conditioning < 1):
        raise ValueError(f"min_conditioning must be in [0, 1), got {min_conditioning!r}")
    pts = np.asarray(points, float)
    qt, asm = robot.inverse_kinematics_with_assembly(pts, masked=True)
    reach = ~np.ma.getmaskarray(qt)[..., 0]
    q = np.ma.getdata(qt)
    asm = np.ma.getdata(asm)
    mode = reach & (asm == robot.assembly)
    cond = np.where(reach, conditioning(q), 0.0)
    well = mode & (cond >= min_conditioning)
    limits = board_joint_limits(robot) if joint_limits == "description" else joint_limits
    inside = well.copy()
    if limits is not None:
        for j in range(2):
            lo, hi = limits[j]
            inside &= _in_range(q[..., j], lo, hi)
    reasons = {}
    for name, fail in (("unreachable in the working mode", ~reach),
                       ("other assembly mode", reach & ~mode),
                       (f"conditioning below {min_conditioning:g} (near a singularity)", mode & ~well),
                       ("outside the joint limits", well & ~inside)):
        n = int(np.count_nonzero(fail))
        if n:
            reasons[name] = n
    return inside, q, reasons


def densify(polyline, spacing: float) -> np.ndarray:
    """(n, 2) polyline -> the same polyline with points at most ``spacing`` apart on every segment."""
    p = np.asarray(polyline, float)
    if len(p) < 2:
        return p.copy()
    seg = np.diff(p, axis=0)
    n = np.maximum(1, np.ceil(np.hypot(*seg.T) / spacing).astype(int))
    k = np.repeat(np.arange(len(seg)), n)
    frac = (np.arange(len(k)) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n, n)
    return np.concatenate([p[k] + frac[:, None] * seg[k], p[-1:]])


def workspace_grid(robot, step: float, min_conditioning: float = DEFAULT_CONDITIONING, joint_limits="description",
                   start_xy=None):
    """A raster of the usable workspace: (x (nx,), y (ny,), ok (ny, nx)), eroded by one cell.

    With ``start_xy`` (m) only the connected region the robot can reach from there without
    leaving the usable workspace is kept (the one containing that point, or the nearest).
    """
    P = robot.parameters
    reach = P.a12 + P.a13 + P.b
    x0, x1 = min(P.a11, P.a21) - reach, max(P.a11, P.a21) + reach
    xs = np.arange(x0, x1 + step, step)
    ys = np.arange(-reach, reach + step, step)
    X, Y = np.meshgrid(xs, ys)
    ok = usable(robot, np.stack([X, Y], -1), min_conditioning, joint_limits)[0]
    # Conservative: a cell counts only when its 8 neighbours are usable too.
    ok = ndimage.binary_erosion(ok, structure=np.ones((3, 3), bool), border_value=0)
    if start_xy is not None:
        ok = _component(xs, ys, ok, start_xy)
    return xs, ys, ok


def _component(xs, ys, ok, point):
    labels, n = ndimage.label(ok, structure=np.ones((3, 3), bool))
    if n == 0:
        return ok
    r = int(np.clip(np.round((point[1] - ys[0]) / (ys[1] - ys[0])), 0, len(ys) - 1))
    c = int(np.clip(np.round((point[0] - xs[0]) / (xs[1] - xs[0])), 0, len(xs) - 1))
    lab = labels[r, c]
    if lab == 0:
        rr, cc = np.nonzero(labels)
        k = int(np.argmin((rr - r) ** 2 + (cc - c) ** 2))
        lab = labels[rr[k], cc[k]]
    return labels == lab


def _feasible_offsets(ok, cells):
    """Offsets o (grid cells) with ok[o + c] for every c in ``cells`` (k, 2) [row, col].

    The count of unusable cells under the shape's footprint at every offset is a
    correlation of the unusable raster with the footprint, computed by FFT
    (``scipy.fft``), O(N log N) in the raster size whatever the number of
    cells; few cells are intersected directly."""
    ny, nx = ok.shape
    r0, c0 = cells.min(axis=0)
    r1, c1 = cells.max(axis=0)
    if r1 - r0 >= ny or c1 - c0 >= nx:
        return None
    # Offsets o with o + c inside the grid for all c: rows -r0 .. ny-1-r1.
    H, W = ny - (r1 - r0), nx - (c1 - c0)
    if len(cells) <= 32:
        acc = np.ones((H, W), bool)
        for r, c in cells:
            acc &= ok[r - r0:r - r0 + H, c - c0:c - c0 + W]
            if not acc.any():
                return None
    else:
        from scipy import fft as sfft
        hr, wr = r1 - r0 + 1, c1 - c0 + 1
        foot = np.zeros((hr, wr))
        foot[cells[:, 0] - r0, cells[:, 1] - c0] = 1.0
        # Valid part of the convolution of the unusable raster with the flipped footprint.
        full = (ny + hr - 1, nx + wr - 1)
        size = [sfft.next_fast_len(n, real=True) for n in full]
        spec = sfft.rfft2((~ok).astype(float), size) * sfft.rfft2(foot[::-1, ::-1], size)
        bad = sfft.irfft2(spec, size)[hr - 1:ny, wr - 1:nx]
        acc = bad < 0.5
        if not acc.any():
            return None
    return acc, (-r0, -c0)


def _rot(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def _unique_cells(cells):
    """The distinct rows of an (n, 2) int array, by marking a raster (no sort)."""
    lo = cells.min(axis=0)
    span = cells.max(axis=0) - lo + 1
    mark = np.zeros(tuple(span), bool)
    mark[cells[:, 0] - lo[0], cells[:, 1] - lo[1]] = True
    return np.argwhere(mark) + lo


def _place(grid, shape_pts, scale, theta):
    """Best offset (m) for the shape at this scale and rotation on the grid, or None."""
    xs, ys, ok = grid
    h = xs[1] - xs[0]
    local = scale * shape_pts @ _rot(theta).T
    cells = _unique_cells(np.round(local[:, ::-1] / h).astype(int))  # [row (y), col (x)]
    res = _feasible_offsets(ok, cells)
    if res is None:
        return None
    acc, (dr, dc) = res
    # The most central feasible offset: farthest from an infeasible one.
    dist = ndimage.distance_transform_edt(np.pad(acc, 1))[1:-1, 1:-1]
    r, c = np.unravel_index(int(np.argmax(dist)), dist.shape)
    row, col = r + dr, c + dc   # grid index that the shape origin maps to
    return np.array([xs[0] + col * h, ys[0] + row * h]), float(dist[r, c]) * h


def check_placement(robot, tool_path_m, min_conditioning=DEFAULT_CONDITIONING, spacing=2e-4,
                    joint_limits="description"):
    """Exact check of a placed tool path (n, 2) m, sampled every ``spacing`` m: (ok, reasons)."""
    dense = densify(tool_path_m, spacing)
    ok, _, reasons = usable(robot, dense, min_conditioning, joint_limits)
    return bool(ok.all()), reasons


def _largest_scale(grid, shape_pts, theta, lo, hi, rel_tol):
    best = None
    first = _place(grid, shape_pts, lo, theta)
    if first is None:
        return None
    best = (lo, first)
    while hi / lo - 1 > rel_tol:
        mid = np.sqrt(lo * hi)
        pl = _place(grid, shape_pts, mid, theta)
        if pl is None:
            hi = mid
        else:
            lo, best = mid, (mid, pl)
    return best


def hull_points(pts, n=25) -> np.ndarray:
    """Points filling the convex hull of ``pts`` (an n x n lattice over its box, kept inside)."""
    from matplotlib.path import Path as MplPath
    from scipy.spatial import ConvexHull, QhullError
    pts = np.asarray(pts, float)
    try:
        hull = pts[ConvexHull(pts).vertices]
    except (QhullError, ValueError):
        return pts  # collinear: the hull is the path itself
    lo, hi = pts.min(0), pts.max(0)
    X, Y = np.meshgrid(np.linspace(lo[0], hi[0], n), np.linspace(lo[1], hi[1], n))
    lattice = np.stack([X.ravel(), Y.ravel()], -1)
    inside = MplPath(np.vstack([hull, hull[:1]])).contains_points(lattice)
    return np.concatenate([lattice[inside], densify(np.vstack([hull, hull[:1]]), np.ptp(pts, 0).max() / n)])


def fit_drawing(robot, path_dxf, min_conditioning=DEFAULT_CONDITIONING, rotation=0.0, scale=None,
                joint_limits="description", grid_step=2e-3, fine_step=5e-4, spacing=2e-4, start_xy="calibration",
                sheet=True):
    """Largest scale (or the requested one) placing the tool path in the usable workspace.

    Parameters
    ----------
    robot : Robot
    path_dxf : (n, 2) array
        The whole tool path in drawing units, travel moves included (a polyline).
    rotation : float, "auto" or "best"
        Rotation (rad) applied to the drawing; "auto": of 24 angles the largest fit;
        "best": of 0, 90, 180 and 270 deg the one traced best (:func:`_best_traced`: within
        5 % of the largest fit, farthest from the singularities; upright unless another is
        better by more than 0.05 in the smallest sine).
    scale : float, optional
        Requested scale (m per drawing unit); refused with the largest feasible one when
        it does not fit.
    spacing : float
        Sampling (m) of the exact check along every segment.
    start_xy : (2,) m, "calibration" or None
        Keep to the part of the workspace connected to this tool point (default: the
        tool point of the description's calibration pose, where the rig starts).
    sheet : bool
        Also keep the convex hull of the drawing (the sheet it is drawn on) in the usable
        workspace, so that a drawing never encloses the unusable region about the base
        (without joint limits the usable workspace is a ring around it).

    Returns
    -------
    Transform, dict (the fit's details: largest scale, clearance, reasons)

    Raises
    ------
    DrawingError
        Nothing fits, or the requested scale does not.
    """
    pts = np.asarray(path_dxf, float)
    size = float(np.hypot(*np.ptp(pts, axis=0)))
    if not size > 0:
        raise DrawingError("the drawing has no extent (all its points coincide)")
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    shape = pts - centre
    fill = hull_points(shape) if sheet else np.zeros((0, 2))
    if isinstance(start_xy, str) and start_xy == "calibration":
        start_xy = robot.tool_position(robot.parameters.calibration_pose)
    coarse = workspace_grid(robot, grid_step, min_conditioning, joint_limits, start_xy)
    reach = 2 * (robot.parameters.a12 + robot.parameters.a13 + robot.parameters.b)
    if rotation == "auto":
        thetas = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    elif rotation == "best":
        thetas = np.array([0.0, 0.5 * np.pi, np.pi, 1.5 * np.pi])
    else:
        thetas = [float(rotation)]

    def shape_points(s, step=grid_step):
        # Sample the shape so that consecutive points are at most half a cell apart.
        return np.concatenate([densify(shape, 0.5 * step / s), fill])

    def exact(s, th, off):
        ok, reasons = check_placement(robot, Transform(s, th, tuple(off)).apply(shape), min_conditioning, spacing,
                                      joint_limits)
        if ok and len(fill):
            inside = usable(robot, Transform(s, th, tuple(off)).apply(fill), min_conditioning, joint_limits)
            if not inside[0].all():
                return False, {"sheet (convex hull) outside the usable workspace": int((~inside[0]).sum())}
        return ok, reasons

    results = []
    for th in thetas:
        lo = 4 * grid_step / size          # a few cells across: the smallest meaningful scale
        best = _largest_scale(coarse, shape_points(lo), th, lo, reach / size, 0.01)
        if best is not None:
            s_c = best[0]
            best = _largest_scale(coarse, shape_points(s_c), th, s_c, min(1.5 * s_c, reach / size), 0.01) or best
            results.append((best[0], th, best[1]))
    if not results:
        raise DrawingError(f"the drawing fits nowhere in the usable workspace (conditioning >= {min_conditioning:g})")
    if rotation == "best":
        s_max, theta, (off_c, _) = _best_traced(robot, results, shape, scale, min_conditioning, joint_limits)
    else:
        s_max, theta, (off_c, _) = max(results, key=lambda r: r[0])
    # Refine on a finer raster around the coarse placement.
    box = 0.5 * s_max * np.ptp(shape, axis=0).max() * 1.6 + 0.01
    fine = _local_grid(robot, off_c, box, fine_step, min_conditioning, joint_limits, coarse)
    dense = shape_points(s_max, fine_step)
    refined = _largest_scale(fine, dense, theta, s_max, 1.2 * s_max, 0.002)
    if refined is not None:
        s_max, (off_c, _) = refined[0], refined[1]
    info = {"largest_scale": None, "reasons": {}, "rotation_rad": float(theta)}
    # Exact check along the whole path; shrink about the centre until it passes.
    s_ok, off_ok = None, None
    s_try, off = s_max, off_c
    for _ in range(60):
        ok, reasons = exact(s_try, theta, off)
        if ok:
            s_ok, off_ok = s_try, off
            break
        info["reasons"] = reasons
        s_try *= 0.99
        pl = _place(fine, shape_points(s_try, fine_step), s_try, theta)
        if pl is not None:
            off = pl[0]
    if s_ok is None:
        raise DrawingError(f"no placement passed the exact workspace check ({info['reasons']})")
    info["largest_scale"] = float(s_ok)
    if scale is not None:
        s_req = float(scale)
        pl = _place(fine, shape_points(s_req, fine_step), s_req, theta) if s_req <= s_ok * 1.2 else None
        placed = None
        if pl is not None:
            placed = pl[0] if exact(s_req, theta, pl[0])[0] else None
        if placed is None and s_req <= s_ok:
            # The largest placement scaled down about its centre: check it.
            placed = off_ok if exact(s_req, theta, off_ok)[0] else None
        if placed is None:
            raise DrawingError(f"the drawing does not fit the usable workspace at scale {s_req:.6g} m/unit "
                               f"({s_req * np.ptp(pts[:, 0]) * 1e3:.1f} x {s_req * np.ptp(pts[:, 1]) * 1e3:.1f} mm); "
                               f"the largest scale that fits is {s_ok:.6g} m/unit "
                               f"({s_ok * np.ptp(pts[:, 0]) * 1e3:.1f} x {s_ok * np.ptp(pts[:, 1]) * 1e3:.1f} mm)")
        s_ok, off_ok = s_req, placed
    # Offset for p = s R p_dxf + offset (the shape was centred).
    offset = np.asarray(off_ok) - s_ok * _rot(theta) @ centre
    return Transform(float(s_ok), float(theta), (float(offset[0]), float(offset[1]))), info


def _best_traced(robot, results, shape, scale, min_conditioning, joint_limits, keep=0.95, prefer_upright=0.05):
    """Of the candidate placements (scale, theta, (offset, clearance)), the one traced best:
    among those within ``keep`` of the largest scale (or fitting the requested ``scale``),
    the one whose placed path keeps farthest from the singularities (largest smallest
    conditioning, see :func:`conditioning`): there the joints move least per mm of the tool
    and the tracking errors of the joints map to the smallest errors of the tool."""
    s_top = max(r[0] for r in results)
    pool = [r for r in results if (r[0] >= scale if scale is not None else r[0] >= keep * s_top)]
    if not pool:
        pool = [max(results, key=lambda r: r[0])]

    def score(r):
        s, th, (off, _) = r
        s_eval = scale if scale is not None else s
        pts = Transform(s_eval, th, tuple(off)).apply(densify(shape, 0.02 * np.ptp(shape, axis=0).max()))
        ok, qt, _ = usable(robot, pts, 0.0, joint_limits)
        return float(conditioning(qt[ok]).min()) if ok.any() else 0.0

    scores = [score(r) for r in pool]
    best = int(np.argmax(scores))
    # Upright unless another rotation is clearly better: a drawing is turned only when that
    # makes it more than 5 % larger or keeps it markedly (0.05 in the sine) farther from the
    # singularities.
    upright = [i for i, r in enumerate(pool) if abs(np.sin(r[1])) < 1e-12 and np.cos(r[1]) > 0]
    if upright and scores[best] - scores[upright[0]] < prefer_upright:
        return pool[upright[0]]
    return pool[best]


def _local_grid(robot, centre, half, step, min_conditioning, joint_limits, coarse):
    xs = np.arange(centre[0] - half, centre[0] + half + step, step)
    ys = np.arange(centre[1] - half, centre[1] + half + step, step)
    X, Y = np.meshgrid(xs, ys)
    ok = usable(robot, np.stack([X, Y], -1), min_conditioning, joint_limits)[0]
    ok = ndimage.binary_erosion(ok, structure=np.ones((3, 3), bool), border_value=0)
    # Only the coarse grid's connected region (nearest coarse cell).
    cx, cy, cok = coarse
    h = cx[1] - cx[0]
    ci = np.clip(np.round((X - cx[0]) / h).astype(int), 0, len(cx) - 1)
    ri = np.clip(np.round((Y - cy[0]) / h).astype(int), 0, len(cy) - 1)
    return xs, ys, ok & cok[ri, ci]


def grid_route(grid, a, b):
    """A polyline (k, 2) m from a to b through usable cells of ``grid`` (8-connected,
    fewest cells, breadth first), or None when no route exists. Ends are a and b."""
    from collections import deque
    xs, ys, ok = grid
    h = xs[1] - xs[0]

    def cell(p):
        return (int(np.clip(np.round((p[1] - ys[0]) / h), 0, len(ys) - 1)),
                int(np.clip(np.round((p[0] - xs[0]) / h), 0, len(xs) - 1)))

    start, goal = cell(a), cell(b)
    ok = ok.copy()
    ok[start] = ok[goal] = True
    prev = {start: None}
    queue = deque([start])
    steps = [(-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1)]
    ny, nx = ok.shape
    while queue:
        cur = queue.popleft()
        if cur == goal:
            break
        for dr, dc in steps:
            nxt = (cur[0] + dr, cur[1] + dc)
            if 0 <= nxt[0] < ny and 0 <= nxt[1] < nx and ok[nxt] and nxt not in prev:
                prev[nxt] = cur
                queue.append(nxt)
    if goal not in prev:
        return None
    cells = []
    cur = goal
    while cur is not None:
        cells.append(cur)
        cur = prev[cur]
    cells = np.array(cells[::-1])
    pts = np.stack([xs[cells[:, 1]], ys[cells[:, 0]]], -1)
    pts[0], pts[-1] = a, b
    return pts


def simplify_route(robot, route, min_conditioning=DEFAULT_CONDITIONING, spacing=5e-4, joint_limits="description"):
    """Shortcut a route: from each kept point jump to the farthest later point whose straight
    segment is usable along its whole length (exact check every ``spacing`` m)."""
    keep = [0]
    i = 0
    n = len(route)
    while i < n - 1:
        j = n - 1
        while j > i + 1:
            seg = densify(route[[i, j]], spacing)
            if usable(robot, seg, min_conditioning, joint_limits)[0].all():
                break
            j = (i + j) // 2 if j - i > 8 else j - 1
        keep.append(j)
        i = j
    return route[keep]
