"""The tool path in time: speed and acceleration limits, joint set-points, the drive check.

1. :func:`tool_path` joins the placed strokes with straight travel moves (the Quanser robot
   has no pen axis: travels are traced too and marked ``pen = 0``), starting from the
   robot's start pose.
2. :func:`time_parametrise`: along each move (a stroke or a travel, at rest at both ends)
   the tool speed is at most ``speed`` and the tangential acceleration at most
   ``accel``; at a vertex the speed is also limited by the junction-deviation rule
   v^2 <= a delta sin(theta/2) / (1 - sin(theta/2)) (theta the angle between the
   incoming and outgoing directions, delta = ``junction_deviation``): a straight
   continuation is free, a sharp corner nearly stops, a flattened curve of radius r is
   taken at about sqrt(a r). Forward and backward passes give trapezoidal profiles,
   sampled at the board's rate.
3. :func:`joint_setpoints`: inverse kinematics of every sample (working mode of the
   description), unwrapped; rates and accelerations by central differences, smoothed over
   a few samples (the flattened path has small corners).
4. :func:`drive_check`: the joint torque the model needs,
   tau = (M(q) + N^2 J_m) q'' + C(q, q') q' + G(q) + b q' + tau_c sign(q') (eqs 5.69-5.72
   plus the drive's reflected rotor inertia and the description's joint friction), as
   drive volts tau / N * K_tt, against ``headroom`` of the DAC's range (the rest is left
   to the feedback). :func:`plan` slows the whole drawing down (speed x k, acceleration
   x k^2) until the check passes, or refuses saying which joint needs what and when.
"""
from __future__ import annotations

from dataclasses import dataclass, asdict, replace

import numpy as np

from .defaults import DEFAULT_ACCEL, DEFAULT_SPEED
from .dxf import DrawingError
from .fit import DEFAULT_CONDITIONING, conditioning
from ..inverse_dynamics import friction_feedforward, needed_torque

__all__ = ["Limits", "Plan", "StreamedPlan", "tool_path", "time_parametrise", "joint_setpoints", "drive_torque", "friction_compensation", "drive_check",
           "plan"]


@dataclass(frozen=True)
class Limits:
    """Motion limits of a drawing (SI).

    speed : m/s, tool speed (default 25 mm/s)
    accel : m/s^2, tool tangential acceleration (default 250 mm/s^2)
    junction_deviation : m, corner rounding allowance of the corner-speed rule (0.02 mm)
    headroom : fraction of the DAC range the feedforward may use (0.6; the rest is the
        feedback's)
    min_speed : m/s, slowest drawing before the plan is refused (1 mm/s)
    """

    speed: float = DEFAULT_SPEED
    accel: float = DEFAULT_ACCEL
    junction_deviation: float = 2e-5
    headroom: float = 0.6
    min_speed: float = 1e-3

    def __post_init__(self):
        for name in ("speed", "accel", "junction_deviation", "min_speed"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        if not (0 < self.headroom <= 1):
            raise ValueError(f"headroom must be in (0, 1], got {self.headroom!r}")

    def as_dict(self) -> dict:
        return {k: float(v) for k, v in asdict(self).items()}


@dataclass
class Plan:
    """A sampled drawing: everything the client streams and the reports show.

    t (n,) s; xy (n, 2) m tool targets; pen (n,) 0/1; stroke (n,) index of the stroke
    being drawn (-1 travelling); q, qd, qdd (n, 2) joint set-points (rad, rad/s, rad/s^2);
    tau_ff (n, 2) joint torque the model needs (N m); volts_ff (n, 2) the same as drive
    volts; limits used; slowdown factor (1 = as asked); notes (why it was slowed);
    rms_motor_torque (2,) N m of the feedforward over the drawing.
    """

    t: np.ndarray
    xy: np.ndarray
    pen: np.ndarray
    stroke: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau_ff: np.ndarray
    volts_ff: np.ndarray
    limits: Limits
    slowdown: float
    notes: list
    rms_motor_torque: np.ndarray | None = None

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0]) if len(self.t) > 1 else 0.0

    def __len__(self):
        return len(self.t)

    @property
    def q_start(self):
        """(2,) rad, the first set-point (where the encoders are zeroed)."""
        return self.q[0]

    @property
    def duration(self) -> float:
        return float(self.t[-1]) if len(self.t) else 0.0


def approach_path(robot, start_q, target_xy, min_conditioning=DEFAULT_CONDITIONING, spacing=5e-4):
    """Tool polyline (k, 2) m from the start pose to ``target_xy`` through the usable workspace.

    Tries the straight tool line, then the straight line in joint space (as a tool
    polyline); each must stay usable (same working and assembly modes, conditioning)
    along its whole length. Raises DrawingError when neither does.
    """
    from .fit import densify, usable
    start_q = np.asarray(start_q, float)
    a = robot.tool_position(start_q)
    b = np.asarray(target_xy, float)
    line = densify(np.stack([a, b]), spacing)
    if usable(robot, line, min_conditioning)[0].all():
        return np.stack([a, b])
    qt_b, _ = robot.inverse_kinematics_with_assembly(b)
    qb = qt_b[:2] + 2 * np.pi * np.round((start_q - qt_b[:2]) / (2 * np.pi))
    n = int(np.ceil(np.abs(qb - start_q).max() / 2e-3)) + 1
    qs = start_q + np.linspace(0, 1, n)[:, None] * (qb - start_q)
    xy = robot.tool_position(qs, masked=True)
    if not np.ma.getmaskarray(xy).any():
        xy = np.ma.getdata(xy)
        ok, qt, _ = usable(robot, xy, min_conditioning)
        back = qt[:, :2] + 2 * np.pi * np.round((qs - qt[:, :2]) / (2 * np.pi))
        if ok.all() and np.allclose(back, qs, atol=1e-6):
            return xy
    # Around obstacles (the workspace is a ring about the base): a route on its raster.
    from .fit import grid_route, simplify_route, workspace_grid
    grid = workspace_grid(robot, 2e-3, min_conditioning, start_xy=a)
    route = grid_route(grid, a, b)
    if route is not None:
        route = simplify_route(robot, route, min_conditioning)
        if usable(robot, densify(route, spacing), min_conditioning)[0].all():
            return route
    raise DrawingError(f"no usable travel from the start pose ({a[0] * 1e3:.1f}, {a[1] * 1e3:.1f}) mm to the "
                       f"drawing's first point ({b[0] * 1e3:.1f}, {b[1] * 1e3:.1f}) mm: both the straight tool line "
                       f"and the joint-space line leave the usable workspace")


def tool_path(strokes_m, start_m, approach=None):
    """Strokes (list of (n_i, 2) m) -> moves: list of (points (k, 2), pen, stroke index).

    Travel moves (pen 0, index -1) go straight between strokes; from the start point to
    the first stroke straight too, or along ``approach`` ((k, 2) m, see :func:`approach_path`).
    """
    moves = []
    pen_at = np.asarray(start_m, float)
    for i, s in enumerate(strokes_m):
        s = np.asarray(s, float)
        if i == 0 and approach is not None:
            moves.append((np.asarray(approach, float), 0, -1))
        elif np.hypot(*(s[0] - pen_at)) > 1e-9:
            moves.append((np.stack([pen_at, s[0]]), 0, -1))
        moves.append((s, 1, i))
        pen_at = s[-1]
    return moves


def _vertex_speed_limits(pts, speed, accel, delta):
    d = np.diff(pts, axis=0)
    L = np.hypot(*d.T)
    u = d / L[:, None]
    vlim = np.full(len(pts), speed)
    vlim[0] = vlim[-1] = 0.0
    if len(pts) > 2:
        cos_theta = np.clip(-np.einsum("ij,ij->i", u[:-1], u[1:]), -1.0, 1.0)
        sin_half = np.sqrt(np.maximum(0.0, 0.5 * (1.0 - cos_theta)))
        with np.errstate(divide="ignore"):
            vj = np.sqrt(accel * delta * sin_half / np.maximum(1.0 - sin_half, 1e-300))
        vlim[1:-1] = np.minimum(speed, vj)
    return L, vlim


def _profile(L, vlim, speed, accel):
    """Vertex speeds after forward/backward passes."""
    v = vlim.copy()
    for i in range(len(L)):
        v[i + 1] = min(v[i + 1], np.sqrt(v[i] ** 2 + 2 * accel * L[i]))
    for i in range(len(L) - 1, -1, -1):
        v[i] = min(v[i], np.sqrt(v[i + 1] ** 2 + 2 * accel * L[i]))
    return v


def _segment_times(L, v0, v1, vmax, a):
    """Trapezoid per segment: (t_acc, t_cruise, t_dec, v_peak)."""
    vp2 = np.minimum(vmax**2, 0.5 * (v0**2 + v1**2) + a * L)
    vp = np.sqrt(np.maximum(vp2, np.maximum(v0, v1) ** 2))
    ta = (vp - v0) / a
    td = (vp - v1) / a
    la = (vp**2 - v0**2) / (2 * a)
    ld = (vp**2 - v1**2) / (2 * a)
    lc = np.maximum(L - la - ld, 0.0)
    tc = np.where(vp > 0, lc / np.maximum(vp, 1e-300), 0.0)
    return ta, tc, td, vp


def _move_profile(pts, speed, accel, delta, dt):
    """The time law of one move (a polyline at rest at both ends): per segment the
    trapezoid (t_acc, t_cruise, t_dec, v_peak), the vertex speeds, and ``n`` whole samples."""
    L, vlim = _vertex_speed_limits(pts, speed, accel, delta)
    v = _profile(L, vlim, speed, accel)
    ta, tc, td, vp = _segment_times(L, v[:-1], v[1:], speed, accel)
    T = ta + tc + td
    ends = np.cumsum(T)
    total = float(ends[-1])
    # Whole samples: the last one (at or just after the move's end) is the end point, at rest.
    n = max(1, int(np.ceil(total / dt - 1e-9)))
    return {"pts": pts, "L": L, "v0": v[:-1], "ta": ta, "tc": tc, "vp": vp, "T": T, "ends": ends,
            "starts": ends - T, "total": total, "accel": accel, "n": n, "dt": dt}


def _sample_profile(prof, tl):
    """Tool points (m, 2) of a move at times ``tl`` (m,) s from its start (clipped to its end)."""
    ta, tc, vp, T, L, pts, a = prof["ta"], prof["tc"], prof["vp"], prof["T"], prof["L"], prof["pts"], prof["accel"]
    tl = np.minimum(tl, prof["total"])
    k = np.minimum(np.searchsorted(prof["ends"], tl, side="left"), len(L) - 1)
    tau = np.clip(tl - prof["starts"][k], 0, T[k])
    v0 = prof["v0"][k]
    s = np.where(tau <= ta[k], v0 * tau + 0.5 * a * tau**2, 0.0)
    s_acc = v0 * ta[k] + 0.5 * a * ta[k] ** 2
    s = np.where((tau > ta[k]) & (tau <= ta[k] + tc[k]), s_acc + vp[k] * (tau - ta[k]), s)
    t3 = tau - ta[k] - tc[k]
    s = np.where(tau > ta[k] + tc[k], s_acc + vp[k] * tc[k] + vp[k] * t3 - 0.5 * a * t3**2, s)
    s = np.clip(s, 0, L[k])
    return pts[k] + (pts[k + 1] - pts[k]) * (s / L[k])[:, None]


def _schedule(moves, limits: Limits, dt: float, settle: float = 0.1, pen_delay: float = 0.0):
    """The drawing as consecutive pieces of whole samples, after the first one (t = 0, the
    start point): ``(kind, n, pen, stroke, what)`` with kind "move" (what: its time law) or
    "hold" (what: the point held). Memory: the drawing's vertices, not its samples."""
    first = (np.asarray(moves[0][0][0], float), int(moves[0][1]), int(moves[0][2]))
    pieces = []
    n_delay = int(round(pen_delay / dt)) if pen_delay > 0 else 0
    pen_now = moves[0][1]
    for pts, pen, idx in moves:
        keep = np.ones(len(pts), bool)
        keep[1:] = np.hypot(*np.diff(pts, axis=0).T) > 1e-12
        pts = pts[keep]
        if len(pts) < 2:
            continue
        if n_delay and pen != pen_now:
            pieces.append(("hold", n_delay, int(pen), int(idx), pts[0]))
        pen_now = pen
        prof = _move_profile(pts, limits.speed, limits.accel, limits.junction_deviation, dt)
        pieces.append(("move", prof["n"], int(pen), int(idx), prof))
    last = pieces[-1][4]["pts"][-1] if pieces and pieces[-1][0] == "move" else \
        (pieces[-1][4] if pieces else first[0])
    n_settle = int(round(settle / dt))
    if n_settle:
        pieces.append(("hold", n_settle, 0, -1, np.asarray(last, float)))
    return first, pieces


def _materialise(first, pieces, k0, k1):
    """Samples k0 <= k < k1 of a schedule: (xy (m, 2), pen (m,), stroke (m,))."""
    xy, pen, stroke = [], [], []
    if k0 == 0 and k1 > 0:
        xy.append(first[0][None, :])
        pen.append([first[1]])
        stroke.append([first[2]])
    at = 1                                   # global index of the piece's first sample
    for kind, n, p, idx, what in pieces:
        a, b = max(k0, at), min(k1, at + n)
        if a < b:
            if kind == "move":
                xy.append(_sample_profile(what, _local_times(what, a - at + 1, b - at + 1)))
            else:
                xy.append(np.repeat(np.asarray(what, float)[None, :], b - a, 0))
            pen.append(np.full(b - a, p))
            stroke.append(np.full(b - a, idx))
        at += n
        if at >= k1:
            break
    if not xy:
        return np.zeros((0, 2)), np.zeros(0, int), np.zeros(0, int)
    return np.concatenate(xy), np.concatenate(pen).astype(int), np.concatenate(stroke).astype(int)


def _local_times(prof, i0, i1):
    """Times (s from the move's start) of its local samples i0 <= i < i1 (sample i at i dt)."""
    return prof["dt"] * np.arange(i0, i1)


def _samples(pieces) -> int:
    return 1 + sum(n for _, n, _, _, _ in pieces)


def time_parametrise(moves, limits: Limits, dt: float, settle: float = 0.1, pen_delay: float = 0.0):
    """Moves -> samples (t (n,), xy (n, 2), pen (n,), stroke (n,)) every ``dt`` s.

    The first sample (t = 0) is the start point; each move ends at rest on its last point
    (the remainder of the last sample period is spent there); ``settle`` s of holding at
    the end. With ``pen_delay`` (s, a pen lift) the tool holds still that long at every
    change of the pen, the samples already marked with the new pen state (the pen moves
    while the tool waits).
    """
    first, pieces = _schedule(moves, limits, dt, settle, pen_delay)
    n = _samples(pieces)
    xy, pen, stroke = _materialise(first, pieces, 0, n)
    return dt * np.arange(n), xy, pen, stroke


def _smooth(x, n):
    if n <= 1:
        return x
    kernel = np.ones(n) / n
    pad = n // 2
    xp = np.pad(x, ((pad, n - 1 - pad), (0, 0)), mode="edge")
    return np.stack([np.convolve(xp[:, j], kernel, mode="valid") for j in range(x.shape[1])], -1)


def joint_setpoints(robot, xy, dt, q_start=None, smooth=5):
    """Tool targets (n, 2) m -> q, qd, qdd (n, 2) in the description's working mode.

    Raises DrawingError when a target is not usable (it should have been fitted).
    """
    from ..errors import ConfigurationError
    try:
        qt, asm = robot.inverse_kinematics_with_assembly(xy)
    except ConfigurationError as exc:
        raise DrawingError(f"a tool target is unreachable: {exc}") from None
    if np.any(asm != robot.assembly):
        k = int(np.argmax(asm != robot.assembly))
        raise DrawingError(f"tool target {xy[k]} m needs the other assembly mode")
    q = np.unwrap(qt[:, :2], axis=0)
    if q_start is not None:
        # Same branch as the start pose (angles modulo 2 pi).
        q += 2 * np.pi * np.round((np.asarray(q_start) - q[0]) / (2 * np.pi))
    qd = _smooth(np.gradient(q, dt, axis=0), smooth)
    qdd = _smooth(np.gradient(qd, dt, axis=0), smooth)
    return q, qd, qdd, qt


def friction_compensation(params, qd_ref, rate_band=2e-3):
    """Joint-side friction feedforward (n, 2) N m: viscous b q_r' + Coulomb tau_c tanh(q_r' / band).

    (Raising the Coulomb level to the breakaway torque near rest was tried and measured
    worse: the joint, once free, overshoots.)
    """
    qd_ref = np.asarray(qd_ref, float)
    return friction_feedforward(params, qd_ref, np.tanh(qd_ref / rate_band))


def drive_torque(robot, q, qd, qdd, friction=True, rate_band=1e-2):
    """Joint torque (n, 2) N m the model needs for q, qd, qdd (see the module docstring).

    Friction (viscous and Coulomb, from the description: :func:`friction_compensation`) is
    included with ``friction``; sign(q') is smoothed as tanh(q' / rate_band).
    """
    qd = np.asarray(qd, float)
    return needed_torque(robot, q, qd, qdd, np.tanh(qd / rate_band) if friction else None)


def drive_check(robot, tau, headroom):
    """(ok, volts (n, 2), worst (index, joint), limit V) of joint torques tau (n, 2)."""
    P = robot.parameters
    volts = tau / P.gear_ratio * P.torque_to_voltage
    limit = headroom * P.dac_range
    a = np.abs(volts)
    k, j = np.unravel_index(int(np.argmax(a)), a.shape)
    return bool(a[k, j] <= limit), volts, (int(k), int(j)), limit


#: Bytes a whole plan holds per sample (its arrays, the trace's and the client's logs:
#: measured 160 before plans could be streamed, with margin) and the most a plan may take.
#: A streamed plan (``plan(..., streamed=True)``) holds its vertices only and is not limited.
PLAN_BYTES_PER_SAMPLE = 200
MAX_PLAN_BYTES = 2e9


def _check_size(moves, limits, dt):
    """Refuse at once a drawing whose plan cannot fit in memory (its duration at full speed
    is a lower bound), saying how much it needs and what to change."""
    length = sum(float(np.hypot(*np.diff(np.asarray(p), axis=0).T).sum()) for p, _, _ in moves)
    t_min = length / limits.speed
    need = t_min / dt * PLAN_BYTES_PER_SAMPLE
    if need > MAX_PLAN_BYTES:
        raise DrawingError(f"the drawing is too long to plan in one piece: {length:.1f} m of tool path, at least "
                           f"{t_min / 60:.0f} min of robot time, {need / 1e9:.1f} GB of set-points (at most "
                           f"{MAX_PLAN_BYTES / 1e9:.0f} GB); draw it in parts (--crop, --layers) or faster (--speed)")


#: Samples of overlap around a chunk of set-points: the rates and accelerations (central
#: differences, smoothed over 5 samples, twice) of a chunk's samples are those of the whole plan.
HALO = 8
#: Samples per chunk of a streamed plan.
PLAN_CHUNK = 4096


def _setpoint_chunks(robot, first, pieces, dt, start_q, size=None, smooth=5):
    """Joint set-points of a schedule, chunk by chunk: (k0, xy, pen, stroke, q, qd, qdd, qt).

    Each chunk is computed over a window HALO samples wider on both sides (IK in batch,
    unwrapped, continued on the branch of the previous chunk's last sample) and trimmed;
    ``size`` None: one chunk of all samples (the whole plan at once)."""
    n = _samples(pieces)
    size = n if size is None else max(1, int(size))
    q_last = None
    for k0 in range(0, n, size):
        k1 = min(n, k0 + size)
        w0, w1 = (0, n) if size >= n else (max(0, k0 - HALO), min(n, k1 + HALO))
        xy, pen, stroke = _materialise(first, pieces, w0, w1)
        q, qd, qdd, qt = joint_setpoints(robot, xy, dt, start_q if k0 == 0 else None, smooth)
        if k0 > 0:
            q += 2 * np.pi * np.round((q_last - q[k0 - 1 - w0]) / (2 * np.pi))
        a, b = k0 - w0, k1 - w0
        q_last = q[b - 1].copy()
        yield k0, xy[a:b], pen[a:b], stroke[a:b], q[a:b], qd[a:b], qdd[a:b], qt[a:b]


def _sum_on(total, rows):
    """``total`` (2,) + the column sums of ``rows`` (m, 2), added in the order np.sum(axis=0)
    of the rows of all chunks adds them (0 + the first row is that row exactly)."""
    return np.add.reduce(np.vstack([total[None], rows]), axis=0)


class _DriveCheck:
    """The drive check accumulated over chunks: the largest feed-forward volts (and where),
    the rms motor torque and the rms Coulomb share (see :func:`plan`)."""

    def __init__(self, robot, headroom, min_conditioning):
        self.robot, self.headroom, self.min_conditioning = robot, headroom, min_conditioning
        self.worst, self.where, self.count = -1.0, (0, 0), 0
        self.sq, self.sq_fric = np.zeros(2), np.zeros(2)
        self.max_abs_volts = np.zeros(2)   # per joint, V

    def add(self, k0, xy, q, qd, qdd, qt):
        P = self.robot.parameters
        cond = conditioning(qt)
        if np.any(cond < 0.5 * self.min_conditioning):
            i = int(np.argmin(cond))
            raise DrawingError(f"the tool path passes near a singularity at {xy[i] * 1e3} mm (conditioning "
                               f"{cond[i]:.3f}; travel from the start pose?)")
        tau = drive_torque(self.robot, q, qd, qdd)
        ok, volts, (i, j), vlim = drive_check(self.robot, tau, self.headroom)
        self.limit = vlim
        self.max_abs_volts = np.maximum(self.max_abs_volts, np.abs(volts).max(axis=0))
        if abs(volts[i, j]) > self.worst:
            self.worst, self.where, self.worst_volts = abs(volts[i, j]), (k0 + i, j), float(volts[i, j])
        # Summed on from the previous chunks' total (numpy sums a column of a (n, 2) array
        # sample after sample): the chunked sums equal a whole plan's bit for bit.
        self.sq = _sum_on(self.sq, (tau / P.gear_ratio) ** 2)
        # Slowing down shrinks the inertial share, never the friction's.
        self.sq_fric = _sum_on(self.sq_fric, (np.asarray(P.coulomb) * np.tanh(qd / 1e-2) / P.gear_ratio) ** 2)
        self.count += len(q)
        return tau, volts

    @property
    def rms(self):
        return np.sqrt(self.sq / max(self.count, 1))

    @property
    def rms_fric(self):
        return np.sqrt(self.sq_fric / max(self.count, 1))


class StreamedPlan:
    """A plan whose samples are computed chunk by chunk when used (:func:`plan` with
    ``streamed=True``): it holds the drawing's time law (its vertices), not its samples, so
    the memory of a long drawing does not grow with its robot time. ``chunks(size)`` yields
    (k0, q, qd, qdd, pen) for the client; ``samples(size)`` the tool targets and strokes too.
    The set-points equal :func:`plan`'s (tests/test_drawing_trajectory.py)."""

    def __init__(self, robot, first, pieces, dt, start_q, limits, slowdown, notes, rms_motor_torque, max_volts,
                 max_volts_per_joint=None):
        self.robot, self._first, self._pieces, self.dt, self.start_q = robot, first, pieces, dt, start_q
        self.limits, self.slowdown, self.notes = limits, slowdown, notes
        self.rms_motor_torque, self.max_feedforward_volts = rms_motor_torque, max_volts
        #: (2,) V, the largest |feed-forward volts| of each joint (a whole plan's np.abs(volts_ff).max(axis=0))
        self.max_feedforward_volts_per_joint = max_volts_per_joint
        self.n = _samples(pieces)
        self.q_start = next(self.samples(1))[4][0]

    def __len__(self):
        return self.n

    @property
    def duration(self) -> float:
        return (self.n - 1) * self.dt

    def samples(self, size=PLAN_CHUNK):
        """(k0, xy, pen, stroke, q, qd, qdd, qt) chunk by chunk."""
        return _setpoint_chunks(self.robot, self._first, self._pieces, self.dt, self.start_q, size)

    def chunks(self, size=PLAN_CHUNK):
        for k0, _, pen, _, q, qd, qdd, _ in self.samples(size):
            yield k0, q, qd, qdd, pen


def plan(robot, strokes_m, limits: Limits | None = None, start_q=None, dt=None, min_conditioning=DEFAULT_CONDITIONING,
         settle: float = 0.1, pen_delay: float = 0.0, streamed: bool = False, chunk: int = PLAN_CHUNK):
    """Time-parametrise, turn into joint set-points and check against the drive.

    ``start_q``: start pose (rad), default the description's calibration pose (where the
    rig starts and its encoders read zero). The drawing is slowed down (speed x k,
    acceleration x k^2, k = 0.8 per try, at most 15 tries) until the drive check passes;
    refused with a DrawingError saying which joint needs what when it fails even at
    ``limits.min_speed``, or at once when friction alone is over the motors' rating.
    ``pen_delay``: s held at every pen change (a pen lift, see :mod:`.pen`).
    ``streamed``: return a :class:`StreamedPlan` (set-points computed ``chunk`` samples at
    a time, for the check and again when streamed; memory bounded) instead of a
    :class:`Plan` holding every sample.
    """
    P = robot.parameters
    limits = limits or Limits()
    dt = 1.0 / P.sample_rate if dt is None else float(dt)
    start_q = np.asarray(P.calibration_pose if start_q is None else start_q, float)
    start_xy = robot.tool_position(start_q)
    approach = approach_path(robot, start_q, np.asarray(strokes_m[0])[0], min_conditioning)
    moves = tool_path(strokes_m, start_xy, approach)
    if not streamed:
        _check_size(moves, limits, dt)
    notes = []
    coulomb_motor = np.asarray(P.coulomb) / P.gear_ratio
    if np.any(coulomb_motor > P.motor_nominal_torque):
        raise DrawingError(f"the drive cannot draw at any speed: Coulomb friction alone needs "
                           f"{coulomb_motor.round(4).tolist()} N m of motor torque, above the motors' nominal "
                           f"{P.motor_nominal_torque:g} N m")
    k = 1.0
    asked = limits
    while True:
        lim = replace(asked, speed=asked.speed * k, accel=asked.accel * k * k)
        first, pieces = _schedule(moves, lim, dt, settle, pen_delay)
        check = _DriveCheck(robot, lim.headroom, min_conditioning)
        kept = []
        for k0, xy, pen, stroke, q, qd, qdd, qt in _setpoint_chunks(robot, first, pieces, dt, start_q,
                                                                    chunk if streamed else None):
            tau, volts = check.add(k0, xy, q, qd, qdd, qt)
            if not streamed:
                kept = [xy, pen, stroke, q, qd, qdd, tau, volts]
        rms, rms_fric = check.rms, check.rms_fric
        hot = rms > P.motor_nominal_torque
        ok = check.worst <= check.limit
        (i, j), vlim = check.where, check.limit
        # Slowing down shrinks the inertial share, never the friction's: refuse at once when
        # friction alone (at this path's joint motion) is over the continuous rating.
        if np.any(rms_fric > P.motor_nominal_torque):
            j = int(np.argmax(rms_fric / P.motor_nominal_torque))
            raise DrawingError(f"the drive cannot draw this at any speed: Coulomb friction alone needs "
                               f"{rms_fric[j]:.4f} N m rms on motor {('psi11', 'psi21')[j]}, above its nominal "
                               f"(continuous) torque {P.motor_nominal_torque:g} N m")
        if ok and not hot.any():
            break
        if not ok:
            joint = ("psi11", "psi21")[j]
            reason = (f"joint {joint} needs {check.worst:.2f} V at t = {i * dt:.2f} s (feedforward limit "
                      f"{vlim:.2f} V = {lim.headroom:g} x {P.dac_range:g} V) at {lim.speed * 1e3:.1f} mm/s")
        else:
            j = int(np.argmax(rms / P.motor_nominal_torque))
            reason = (f"motor {('psi11', 'psi21')[j]} needs {rms[j]:.4f} N m rms over the drawing, above its "
                      f"nominal (continuous) torque {P.motor_nominal_torque:g} N m, at {lim.speed * 1e3:.1f} mm/s")
        if lim.speed * 0.8 < lim.min_speed or len(notes) >= 15:
            tau_f = np.asarray(P.coulomb) / P.gear_ratio * P.torque_to_voltage
            raise DrawingError(f"the drive cannot follow this drawing even at {lim.speed * 1e3:.1f} mm/s: {reason}; "
                               f"Coulomb friction alone needs {tau_f.round(2).tolist()} V, "
                               f"{coulomb_motor.round(4).tolist()} N m of motor torque")
        notes.append(f"slowed down: {reason}")
        k *= 0.8
    if streamed:
        return StreamedPlan(robot, first, pieces, dt, start_q, lim, k, notes, rms, check.worst,
                            check.max_abs_volts.copy())
    xy, pen, stroke, q, qd, qdd, tau, volts = kept
    return Plan(t=dt * np.arange(len(xy)), xy=xy, pen=pen, stroke=stroke, q=q, qd=qd, qdd=qdd, tau_ff=tau,
                volts_ff=volts, limits=lim, slowdown=k, notes=notes, rms_motor_torque=rms)
