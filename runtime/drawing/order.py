"""Ordering the strokes of a drawing to keep pen-up travel short, in O(n log n).

The strokes are joined where their ends meet (within a tolerance), reversed where that
helps, and ordered by nearest neighbour from the robot's start point over a k-d tree of
the stroke ends (``scipy.spatial.cKDTree``; rebuilt over the strokes still left whenever
half of its points are used, so every query stays local), then improved by 2-opt over the
nearest-neighbour lists of the stroke ends (reversing a run of strokes reverses each of
them; only moves that shorten the travel are taken), bounded by work (candidate moves
evaluated), not by time: the same drawing gets the same order on any machine, at any load.

The order is computed once per drawing, as a list of :class:`Step` (which curve, which way
round, where a closed one starts), and applied to any flattening of the same curves by
:func:`apply_order`: finer flattenings during the fit keep the order.

As in vpype's ``linemerge`` / ``linesort`` and the AxiDraw software's plot optimisation.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["Step", "plan_order", "plan_passes", "apply_order", "travel_length", "order_strokes",
           "TWO_OPT_EVALUATIONS"]

#: Work bound of the 2-opt: candidate moves evaluated at most (per drawing or pass). About
#: 1-2 s of Python on one core of the 2-core machine (bench/drawing.py ``ordering``); small
#: drawings converge long before it.
TWO_OPT_EVALUATIONS = 2_000_000


@dataclass(frozen=True)
class Step:
    """One stroke of the order: curve ``index``, drawn ``reverse``d or not; a closed curve
    starts at the vertex nearest ``start`` (drawing units) when given."""

    index: int
    reverse: bool = False
    start: tuple | None = None


def _ends(strokes):
    """(m, 2) first and (m, 2) last points of each stroke."""
    a = np.array([s[0] for s, _ in strokes], float).reshape(-1, 2)
    b = np.array([s[-1] for s, _ in strokes], float).reshape(-1, 2)
    return a, b


def travel_length(strokes, start=None) -> float:
    """Pen-up travel (drawing units) of strokes drawn in the given order from ``start``."""
    if not len(strokes):
        return 0.0
    a = np.array([s[0] for s in strokes], float)
    b = np.array([s[-1] for s in strokes], float)
    gaps = np.hypot(*(a[1:] - b[:-1]).T).sum()
    if start is not None:
        gaps += float(np.hypot(*(a[0] - np.asarray(start, float))))
    return float(gaps)


def _nearest_neighbour(A, B, closed, start, join_tol=0.0):
    """Greedy order: (order (m,), reverse (m,) bool) from ``start``.

    Each stroke has two ends in the tree (a closed one: its start twice); taking an end
    means entering there. The tree is rebuilt over the unused ends whenever half of its
    points are used, so that queries do not wade through used ones. Ends that coincide (to
    ``join_tol``, hashed on a grid of that size) are looked up in a dictionary first: a
    stroke continuing where the last one ended is taken without a tree query."""
    m = len(A)
    pts = np.concatenate([A, B])               # end e < m: stroke e entered at its start
    owner = np.concatenate([np.arange(m), np.arange(m)])
    used = np.zeros(m, bool)
    order = np.empty(m, int)
    reverse = np.zeros(m, bool)
    alive = np.arange(2 * m)
    tree = cKDTree(pts)
    n_dead = 0
    pen = np.asarray(start, float)
    q = float(join_tol)
    keys = np.floor(pts / q).astype(np.int64)
    at = {}
    for e, key in enumerate(map(tuple, keys.tolist())):
        at.setdefault(key, []).append(e)
    last_key = None
    for step in range(m):
        hit = None
        if last_key is not None:
            for e in at.get(last_key, ()):
                if not used[owner[e]]:
                    hit = e
                    break
        if hit is not None:
            s = owner[hit]
            used[s] = True
            n_dead += 2
            order[step] = s
            rev = hit >= m and not closed[s]
            reverse[step] = rev
            exit_e = s if rev else m + s
            pen = pts[exit_e]
            last_key = tuple(keys[exit_e].tolist())
            continue
        if n_dead > len(alive) // 2:
            alive = alive[~used[owner[alive]]]
            tree = cKDTree(pts[alive])
            n_dead = 0
        k = 8
        while True:
            kk = min(k, len(alive))
            _, j = tree.query(pen, k=kk)
            cand = alive[np.atleast_1d(j)]
            free = ~used[owner[cand]]
            if free.any():
                hit = int(cand[int(np.argmax(free))])
                break
            if kk == len(alive):  # cannot happen while a stroke is left
                raise RuntimeError("nearest-neighbour search exhausted")
            k *= 4
        s = owner[hit]
        used[s] = True
        n_dead += 2
        order[step] = s
        rev = hit >= m and not closed[s]
        reverse[step] = rev
        exit_e = s if rev else m + s
        pen = pts[exit_e]
        last_key = tuple(keys[exit_e].tolist())
    return order, reverse


def _two_opt(A, B, order, reverse, start, max_evaluations, neighbours=8):
    """Improve the order by 2-opt moves (reverse a run of the sequence), at most
    ``max_evaluations`` candidate moves evaluated (so the result does not depend on the
    machine's speed or load). Returns (order, reverse, evaluations, passes).

    Position p draws stroke order[p] from its entry point to its exit point; exit(-1) is
    ``start``. Reversing positions i..j replaces the travels exit(i-1) -> entry(i) and
    exit(j) -> entry(j+1) by exit(i-1) -> exit(j) and entry(i) -> entry(j+1) (the path is
    open: no entry(m)). For every travel exit(p-1) -> entry(p) two kinds of move are tried,
    each with candidates from the nearest neighbours of a stroke end (a k-d tree over all
    ends): runs starting at p (i = p, j among the strokes near exit(p-1)) and runs ending
    at p-1 (j = p-1, i among the strokes near entry(p)). The gain is computed exactly; the
    best of each travel's candidates is taken when it is positive."""
    m = len(order)
    if m < 3 or max_evaluations <= 0:
        return order, reverse, 0, 0
    evaluations, passes = 0, 0
    ends = np.concatenate([A, B])
    k = min(neighbours + 1, len(ends))
    _, near = cKDTree(ends).query(ends, k=k)
    near = (np.atleast_2d(near) % m).tolist()     # stroke ids near each end point
    start_near = (cKDTree(ends).query(start, k=k)[1] % m).tolist()
    ax, ay, bx, by = A[:, 0].tolist(), A[:, 1].tolist(), B[:, 0].tolist(), B[:, 1].tolist()
    order = order.copy()
    reverse = reverse.copy()
    sx, sy = float(start[0]), float(start[1])
    hyp = math.hypot

    def entry(p):
        s = order[p]
        return (bx[s], by[s]) if reverse[p] else (ax[s], ay[s])

    def exit_(p):
        if p < 0:
            return sx, sy
        s = order[p]
        return (ax[s], ay[s]) if reverse[p] else (bx[s], by[s])

    def d(u, v):
        return hyp(u[0] - v[0], u[1] - v[1])

    def end_id(p, which):   # ends index of position p's entry (0) or exit (1) point
        s = int(order[p])
        at_b = bool(reverse[p]) != bool(which)
        return m + s if at_b else s

    improved = True
    while improved and evaluations < max_evaluations:
        improved = False
        passes += 1
        pos = np.empty(m, int)
        pos[order] = np.arange(m)
        for p in range(m):
            if evaluations >= max_evaluations:
                break
            prev, ep = exit_(p - 1), entry(p)
            d_old = d(prev, ep)
            if d_old <= 1e-15:
                continue
            best, move = 1e-12 * (1 + d_old), None
            cands = near[end_id(p - 1, 1)] if p > 0 else start_near
            back = near[end_id(p, 0)]
            evaluations += len(cands) + len(back)
            # Runs p..j: new travels prev -> exit(j), entry(p) -> entry(j+1).
            for s in cands:
                j = int(pos[s])
                if j < p:
                    continue
                ej = exit_(j)
                dn = d(prev, ej)
                if dn >= d_old:
                    continue
                gain = d_old - dn
                if j + 1 < m:
                    nj = entry(j + 1)
                    gain += d(ej, nj) - d(ep, nj)
                if gain > best:
                    best, move = gain, (p, j)
            # Runs i..p-1: new travels exit(i-1) -> exit(p-1), entry(i) -> entry(p).
            for s in back:
                i = int(pos[s])
                if i >= p:
                    continue
                ei = entry(i)
                dn = d(ei, ep)
                if dn >= d_old:
                    continue
                pi = exit_(i - 1)
                gain = d_old + d(pi, ei) - dn - d(pi, prev)
                if gain > best:
                    best, move = gain, (i, p - 1)
            if move is not None:
                i, j = move
                order[i:j + 1] = order[i:j + 1][::-1].copy()
                reverse[i:j + 1] = ~reverse[i:j + 1][::-1]
                pos[order[i:j + 1]] = np.arange(i, j + 1)
                improved = True
    return order, reverse, evaluations, passes


def plan_order(strokes, start=None, join_tol=None, two_opt_evaluations=TWO_OPT_EVALUATIONS, closed_rotation=True):
    """The order of ``strokes`` [(points (n, 2), closed)] that keeps travel short.

    Parameters
    ----------
    start : (2,), optional
        Where the pen is before the first stroke (drawing units); default the lower-left
        corner of the drawing.
    join_tol : float, optional
        Ends closer than this count as meeting (no travel); default 1e-6 of the extent.
    two_opt_evaluations : int
        Work bound of the 2-opt improvement: candidate moves evaluated at most (0: nearest
        neighbour only). A bound on work, not time, so that the order is reproducible.
    closed_rotation : bool
        Start each closed stroke at its vertex nearest to where the pen arrives from.

    Returns
    -------
    steps : list of Step
    stats : dict with ``travel_file_order`` (strokes as in the file, from ``start``),
        ``travel_nearest_neighbour``, ``travel`` (after 2-opt), drawing units; ``strokes_in``,
        ``strokes`` (after joining), ``two_opt_s`` (its wall time), ``two_opt_evaluations``,
        ``two_opt_passes``, ``two_opt_converged`` (no improving move left within the bound).
    """
    strokes = [(np.asarray(p, float), bool(c)) for p, c in strokes]
    if not strokes:
        return [], {"travel_file_order": 0.0, "travel_nearest_neighbour": 0.0, "travel": 0.0, "strokes_in": 0,
                    "strokes": 0, "two_opt_s": 0.0}
    A, B = _ends(strokes)
    closed = np.array([c for _, c in strokes], bool)
    allp = np.concatenate([A, B])
    lo = allp.min(axis=0)
    extent = float(np.hypot(*np.ptp(allp, axis=0))) or 1.0
    join_tol = 1e-6 * extent if join_tol is None else float(join_tol)
    start = lo if start is None else np.asarray(start, float)
    file_travel = travel_length([s for s, _ in strokes], start)
    order, reverse = _nearest_neighbour(A, B, closed, start, max(join_tol, 1e-9 * extent))
    nn_travel = _travel(A, B, order, reverse, start)
    t0 = time.perf_counter()
    order, reverse, evaluations, passes = _two_opt(A, B, order, reverse, start, int(two_opt_evaluations))
    t_opt = time.perf_counter() - t0
    steps = []
    pen = start
    for s, rev in zip(order.tolist(), reverse.tolist()):
        pts, c = strokes[s]
        if c and closed_rotation:
            d = np.hypot(*(pts[:-1] - pen).T)
            v = pts[int(np.argmin(d))]
            steps.append(Step(int(s), False, (float(v[0]), float(v[1]))))
            pen = v
        else:
            steps.append(Step(int(s), bool(rev)))
            pen = pts[0] if rev else pts[-1]
    out = apply_order(strokes, steps, join_tol)
    stats = {"travel_file_order": file_travel, "travel_nearest_neighbour": nn_travel,
             "travel": travel_length(out, start), "strokes_in": len(strokes), "strokes": len(out),
             "two_opt_s": t_opt, "two_opt_evaluations": evaluations, "two_opt_passes": passes,
             "two_opt_converged": bool(evaluations < two_opt_evaluations), "join_tol": join_tol}
    return steps, stats


def _travel(A, B, order, reverse, start):
    entry = np.where(reverse[:, None], B[order], A[order])
    exit_ = np.where(reverse[:, None], A[order], B[order])
    d = np.hypot(*(entry[1:] - exit_[:-1]).T).sum()
    return float(d + np.hypot(*(entry[0] - start)))


def apply_order(strokes, steps, join_tol, split=None):
    """Strokes [(points, closed)] in the order ``steps``; consecutive strokes that meet
    within ``join_tol`` are joined into one. ``split(index, points)``, optional, cuts a
    stroke (oriented as drawn) into pieces (a dash pattern). Returns a list of (n, 2) arrays."""
    out = []
    last = None
    for st in steps:
        pts, closed = strokes[st.index]
        pts = np.asarray(pts, float)
        if st.reverse:
            pts = pts[::-1]
        if closed and st.start is not None and len(pts) > 2:
            j = int(np.argmin(np.hypot(*(pts[:-1] - np.asarray(st.start)).T)))
            if j:
                pts = np.concatenate([pts[j:-1], pts[:j + 1]])
        for piece in (split(st.index, pts) if split is not None else (pts,)):
            if last is not None and np.hypot(*(piece[0] - last)) <= join_tol:
                out[-1].append(piece[1:])
            else:
                out.append([piece])
            last = piece[-1]
    return [np.concatenate(parts) for parts in out]


def plan_passes(strokes, keys, start=None, join_tol=None, two_opt_evaluations=TWO_OPT_EVALUATIONS):
    """Order strokes in passes: all strokes of the first key (sorted), then the next...,
    each pass ordered by :func:`plan_order` from where the last one ended.

    Returns (steps, stats summed over the passes, passes [{key, curves, first_step}])."""
    groups = {}
    for i, k in enumerate(keys):
        groups.setdefault(k, []).append(i)
    steps, passes = [], []
    total = {"travel_file_order": 0.0, "travel_nearest_neighbour": 0.0, "travel": 0.0, "strokes_in": 0,
             "strokes": 0, "two_opt_s": 0.0}
    pen = start
    names = sorted(groups, key=str)
    for k in names:
        idx = groups[k]
        sub = [strokes[i] for i in idx]
        st, stats = plan_order(sub, start=pen, join_tol=join_tol, two_opt_evaluations=two_opt_evaluations // len(names))
        passes.append({"key": k, "curves": len(idx), "first_step": len(steps)})
        steps += [Step(idx[s.index], s.reverse, s.start) for s in st]
        for name in total:
            total[name] += stats[name]
        total["join_tol"] = stats["join_tol"]
        last = apply_order(sub, st[-1:], 0.0)[-1]
        pen = last[-1]
    return steps, total, passes


def order_strokes(strokes, start=None, join_tol=None, two_opt_evaluations=TWO_OPT_EVALUATIONS):
    """Order and join strokes [(points (n, 2), closed)]: list of (n, 2) arrays (see :func:`plan_order`)."""
    strokes = [(np.asarray(p, float), bool(c)) for p, c in strokes]
    steps, stats = plan_order(strokes, start, join_tol, two_opt_evaluations)
    return apply_order(strokes, steps, stats.get("join_tol", 0.0)) if steps else []
