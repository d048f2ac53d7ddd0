"""Crossing the parallel singularity on purpose: a planner that satisfies the degeneracy condition.

In full coordinates (derive/fullcoord.py) the inverse dynamics of a planned motion q~(t) is

    E tau - A^T lambda = w,   w = M~ q~'' + C~ q~' + G~        (E = the actuated rows)

whose passive rows, -A_p^T lambda = w_p (A_p = d Phi / d[psi12, psi22]), fix the closure
force lambda, and the active rows give tau = w_a + A_a^T lambda. At a Type-2 singularity
A_p is singular: with k its null vector (A_p k = 0: the passive motion that the locked
actuators do not stop, the mechanism's uncontrollable direction), w_p has a component
along k that no closure force can balance unless

    k . w_p(t_s) = 0                                                (degeneracy condition)

-- the dynamic criterion of Briot and Arakelian (2008; Briot et al. 2016, degeneracy
conditions of the dynamic model of parallel robots): at the singular instant the wrench
the motion needs must do no work along the uncontrollable twist. When it holds, lambda =
-adj(A_p^T) w_p / det A_p is 0/0 with a finite limit and the torques stay bounded; when it
does not, the torque grows like 1 / |t - t_s|.

The planner moves the closure point along a straight line through the singular
configuration, across the singular curve (in the direction the locked actuators cannot
hold), with the chains' working modes fixed -- the closure point is a regular chart of
the mechanism there, the active angles are not. The time law s(t) (s from 0 to 1, rest
to rest, zero acceleration at both ends) is a polynomial of degree 8 through the
crossing at t_s with the speed s'(t_s) asked for and the acceleration s''(t_s) that makes
k . w_p vanish (the condition is linear in s''). A time law given by the caller is
checked instead (:func:`check_crossing`); one that violates the condition is refused
with :class:`UnboundedTorqueError`, which reports the residual and the torque the motion
would need near t_s -- never integrated silently.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import FivebarError

__all__ = ["CrossingPath", "TimeLaw", "Plan", "UnboundedTorqueError", "CrossingPlanError", "plan_crossing",
           "check_crossing", "crossing_path", "quintic", "DEGENERACY_RTOL"]

#: |k . w_p| relative to |k| |w_p| above which the condition is violated.
DEGENERACY_RTOL = 1e-9


class CrossingPlanError(FivebarError, ValueError):
    """A crossing cannot be planned from these inputs (named, with what is allowed)."""


class UnboundedTorqueError(FivebarError, ValueError):
    """The motion violates the degeneracy condition: its torque is unbounded at the crossing.

    ``residual`` k . w_p at t_s (N m), ``relative`` the same over |k| |w_p|, ``t_s`` (s),
    ``growth`` [(|t - t_s| (s), largest |tau| there (N m)), ...] as t approaches t_s.
    """

    def __init__(self, residual, relative, t_s, growth):
        self.residual, self.relative, self.t_s, self.growth = float(residual), float(relative), float(t_s), growth
        rows = ", ".join(f"{tau:.3g} N m at {dt:.0e} s" for dt, tau in growth)
        super().__init__(
            f"the motion violates the degeneracy condition at the parallel singularity (t = {t_s:.6g} s): "
            f"k . w_p = {residual:.3g} N m ({relative:.2g} of |k| |w_p|, allowed {DEGENERACY_RTOL:g}); the torque it "
            f"needs grows without bound as t -> t_s ({rows}); plan it with plan_crossing (which sets the crossing "
            "acceleration) or change the time law")


# --- the path: the closure point on a line, each chain by its own inverse kinematics -------

@dataclass(frozen=True)
class CrossingPath:
    """P(s) = start + s (end - start), s in [0, 1] (m), chain i in working mode working[i]
    (+1: elbow i counter-clockwise of the line from base i to P, Robot's convention);
    ``s_singular`` where the path meets the singularity."""

    start: np.ndarray
    end: np.ndarray
    working: tuple
    s_singular: float


def _chain(P, base_x, l2, l3, w):
    """Chain IK to the closure point P (..., 2): (psi_i1, psi_i2, unit vectors u2, u3)."""
    r = P - np.array([base_x, 0.0])
    d2 = np.einsum("...i,...i->...", r, r)
    d = np.sqrt(d2)
    cos_a = (l2 ** 2 + d2 - l3 ** 2) / (2 * l2 * d)
    if np.any(np.abs(cos_a) > 1):
        raise CrossingPlanError("the closure-point path leaves a chain's reach (|P - base| outside [|l2 - l3|, l2 + l3])")
    sin_a = w * np.sqrt(1 - cos_a ** 2)
    rx, ry = r[..., 0] / d, r[..., 1] / d
    u2 = np.stack([rx * cos_a - ry * sin_a, ry * cos_a + rx * sin_a], axis=-1)
    u3 = (P - np.array([base_x, 0.0]) - l2 * u2) / l3
    psi1 = np.arctan2(u2[..., 1], u2[..., 0])
    psi2 = np.arctan2(u2[..., 0] * u3[..., 1] - u2[..., 1] * u3[..., 0], np.einsum("...i,...i->...", u2, u3))
    return psi1, psi2, u2, u3


def _perp(u):
    return np.stack([-u[..., 1], u[..., 0]], axis=-1)


def _chain_rates(u2, u3, l2, l3, dP, ddP, dpsi_prev=None):
    """Rates and accelerations of one chain from dP, ddP of its end (chain Jacobian
    J = [l2 perp(u2) + l3 perp(u3), l3 perp(u3)]; J psi'' = ddP + l2 psi1'^2 u2 + l3 w3^2 u3)."""
    J = np.stack([l2 * _perp(u2) + l3 * _perp(u3), l3 * _perp(u3)], axis=-1)
    rates = np.linalg.solve(J, dP[..., None])[..., 0]
    w3 = rates[..., 0] + rates[..., 1]
    centripetal = l2 * rates[..., 0, None] ** 2 * u2 + l3 * w3[..., None] ** 2 * u3
    acc = np.linalg.solve(J, (ddP + centripetal)[..., None])[..., 0]
    return rates, acc


def path_state(robot, path: CrossingPath, s, ds, dds):
    """q~, q~', q~'' (..., 4) at path parameter s with its rates ds, dds (arrays)."""
    P = robot.parameters
    s, ds, dds = (np.asarray(x, dtype=float) for x in (s, ds, dds))
    d = path.end - path.start
    pos = path.start + s[..., None] * d
    vel, acc = ds[..., None] * d, dds[..., None] * d
    out_q, out_v, out_a = np.zeros(s.shape + (4,)), np.zeros(s.shape + (4,)), np.zeros(s.shape + (4,))
    for i, (bx, l2, l3) in enumerate(((P.a11, P.a12, P.a13), (P.a21, P.a22, P.a23))):
        p1, p2, u2, u3 = _chain(pos, bx, l2, l3, path.working[i])
        rates, accs = _chain_rates(u2, u3, l2, l3, vel, acc)
        out_q[..., i], out_q[..., 2 + i] = p1, p2
        out_v[..., i], out_v[..., 2 + i] = rates[..., 0], rates[..., 1]
        out_a[..., i], out_a[..., 2 + i] = accs[..., 0], accs[..., 1]
    return out_q, out_v, out_a


def crossing_path(robot, qt_singular, half_length: float = 0.01) -> CrossingPath:
    """A straight closure-point path of length 2 half_length (m) through the singular
    configuration ``qt_singular`` (full coordinates, rad), across the singular curve: along
    the normal of the aligned distal links, the direction the locked actuators cannot hold."""
    qt = np.asarray(qt_singular, dtype=float)
    if qt.shape != (4,) or not np.all(np.isfinite(qt)):
        raise CrossingPlanError(f"qt_singular must be 4 finite full coordinates in rad, got {qt_singular!r}")
    if not (np.isfinite(half_length) and 1e-4 <= half_length <= 0.05):
        raise CrossingPlanError(f"half_length must be in [1e-4, 0.05] m, got {half_length!r}")
    P = robot.parameters
    psi13, psi23 = qt[0] + qt[2], qt[1] + qt[3]
    if abs(np.sin(psi23 - psi13)) > 1e-6:
        raise CrossingPlanError(f"qt_singular is not at a parallel singularity: |sin(angle between links 13 and 23)| = "
                                f"{abs(np.sin(psi23 - psi13)):.3g} (allowed 1e-6)")
    e1 = np.array([P.a11 + P.a12 * np.cos(qt[0]), P.a12 * np.sin(qt[0])])
    e2 = np.array([P.a21 + P.a22 * np.cos(qt[1]), P.a22 * np.sin(qt[1])])
    p = e1 + P.a13 * np.array([np.cos(psi13), np.sin(psi13)])
    if np.linalg.norm(p - e2 - P.a23 * np.array([np.cos(psi23), np.sin(psi23)])) > 1e-9:
        raise CrossingPlanError("qt_singular does not close the loop (|Phi| > 1e-9 m)")
    working = []
    for base_x, e in ((P.a11, e1), (P.a21, e2)):
        r, u = p - np.array([base_x, 0.0]), e - np.array([base_x, 0.0])
        working.append(1 if r[0] * u[1] - r[1] * u[0] > 0 else -1)
    normal = np.array([-np.sin(psi13), np.cos(psi13)])
    return CrossingPath(p - half_length * normal, p + half_length * normal, tuple(working), 0.5)


# --- the time law ---------------------------------------------------------------------------

@dataclass(frozen=True)
class TimeLaw:
    """s(t) = sum c_k (t / duration)^k on [0, duration] (s), and the crossing instant."""

    coefficients: np.ndarray
    duration: float
    t_singular: float

    def __call__(self, t, order: int = 0):
        tau = np.asarray(t, dtype=float) / self.duration
        c = np.polynomial.polynomial.polyder(self.coefficients, order) if order else self.coefficients
        return np.polynomial.polynomial.polyval(tau, c) / self.duration ** order


def quintic(duration: float, s_singular: float = 0.5) -> TimeLaw:
    """The rest-to-rest quintic s = 10 x^3 - 15 x^4 + 6 x^5 (x = t / duration): smooth, and
    blind to the singularity -- what a planner that ignores the condition would use."""
    c = np.array([0, 0, 0, 10.0, -15.0, 6.0])
    roots = [r.real for r in np.roots((c - np.eye(6)[0] * s_singular)[::-1]) if abs(r.imag) < 1e-12 and 0 <= r.real <= 1]
    return TimeLaw(c, float(duration), float(roots[0] * duration))


def _octic(duration, t_s, s_s, v_s, a_s) -> TimeLaw:
    """Degree 8 through rest at both ends (s, s', s'' = 0, 0, 0 and 1, 0, 0) and (s_s, v_s, a_s) at t_s."""
    rows, rhs = [], []

    def add(x, order, value):
        row = np.zeros(9)
        for k in range(order, 9):
            row[k] = np.prod(np.arange(k - order + 1, k + 1)) * x ** (k - order)
        rows.append(row)
        rhs.append(value * duration ** order)

    for order, v0, v1 in ((0, 0.0, 1.0), (1, 0.0, 0.0), (2, 0.0, 0.0)):
        add(0.0, order, v0)
        add(1.0, order, v1)
    x_s = t_s / duration
    for order, value in ((0, s_s), (1, v_s), (2, a_s)):
        add(x_s, order, value)
    return TimeLaw(np.linalg.solve(np.array(rows), np.array(rhs)), float(duration), float(t_s))


# --- inverse dynamics and the condition -------------------------------------------------------

def _generalized_forces(robot, qt, qtd, qtdd):
    """w = M~ q~'' + C~ q~' + G~ (..., 4), N m."""
    M = robot.full_inertia(qt)
    C = robot.full_coriolis(qt, qtd)
    G = robot.full_gravity(qt)
    return (np.einsum("...ij,...j->...i", M, qtdd) + np.einsum("...ij,...j->...i", C, qtd) + G)


def _torque_and_force(robot, qt, w):
    """tau (..., 2) and lambda (..., 2) from the passive rows -A_p^T lambda = w_p (not at t_s)."""
    A = robot.constraint_jacobian(qt)
    Ap, Aa = A[..., :, 2:], A[..., :, :2]
    lam = -np.linalg.solve(np.swapaxes(Ap, -1, -2), w[..., 2:, None])[..., 0]
    tau = w[..., :2] + np.einsum("...ji,...j->...i", Aa, lam)
    return tau, lam


def _null_vector(robot, qt_s):
    A = robot.constraint_jacobian(qt_s)
    _, _, vt = np.linalg.svd(A[:, 2:])
    return vt[-1]


def _degeneracy(robot, path, v, a):
    """k . w_p at the singular point for path speed v and acceleration a, and |k| |w_p|."""
    q, qd, qdd = path_state(robot, path, np.array(path.s_singular), np.array(v), np.array(a))
    w = _generalized_forces(robot, q, qd, qdd)
    k = _null_vector(robot, q)
    return float(k @ w[2:]), float(np.linalg.norm(w[2:]))


# --- plans ------------------------------------------------------------------------------------

@dataclass
class Plan:
    """A crossing that satisfies the degeneracy condition. ``residual`` k . w_p at t_s (N m).

    :meth:`state` gives q~, q~', q~'' (rad, rad/s, rad/s^2), :meth:`torque` the joint
    torques (N m; at t_s the continuous limit), :meth:`sampled` a SampledTorque for the
    simulators (the torque at the middle of each sample period)."""

    robot: object
    path: CrossingPath
    time_law: TimeLaw
    residual: float
    relative_residual: float

    @property
    def duration(self) -> float:
        return self.time_law.duration

    @property
    def t_singular(self) -> float:
        return self.time_law.t_singular

    def state(self, t):
        """q~, q~', q~'' at t (s); before 0 and after the duration the plan rests at its ends."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        return path_state(self.robot, self.path, self.time_law(t), self.time_law(t, 1), self.time_law(t, 2))

    def torque(self, t, with_force: bool = False):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        eps = 1e-6 * self.duration
        near = np.abs(t - self.t_singular) < eps
        # The 0/0 at t_s: the mean of both sides at t_s -+ eps (the limit to O(eps^2)).
        probe = np.where(near, self.t_singular - eps, t)
        tau, lam = _torque_and_force(self.robot, *self._qt_w(probe))
        if np.any(near):
            tau2, lam2 = _torque_and_force(self.robot, *self._qt_w(np.full(int(near.sum()), self.t_singular + eps)))
            tau[near], lam[near] = 0.5 * (tau[near] + tau2), 0.5 * (lam[near] + lam2)
        return (tau, lam) if with_force else tau

    def _qt_w(self, t):
        q, qd, qdd = self.state(t)
        return q, _generalized_forces(self.robot, q, qd, qdd)

    def sampled(self, period: float):
        """The plan's torque as a zero-order hold of period ``period`` (s), sampled mid-period."""
        from ..fullcoord import SampledTorque
        n = int(np.ceil(self.duration / period - 1e-9))
        return SampledTorque(self.torque((np.arange(n) + 0.5) * period), period)

    def peak_torque(self, samples: int = 2001) -> float:
        return float(np.max(np.abs(self.torque(np.linspace(0, self.duration, samples)))))


def _check_path(robot, path):
    if not isinstance(path, CrossingPath):
        raise CrossingPlanError(f"path must be a CrossingPath (see crossing_path), got {type(path).__name__}")
    s = np.linspace(0.0, 1.0, 201)
    q, _, _ = path_state(robot, path, s, np.ones_like(s), np.zeros_like(s))
    sing = np.sin(q[:, 1] + q[:, 3] - q[:, 0] - q[:, 2])
    if not (sing[0] * sing[-1] < 0):
        raise CrossingPlanError("the path does not cross the parallel singularity (the assembly measure keeps its sign)")
    return q


def _candidate(robot, path, duration, fraction, v):
    """The octic through the crossing at fraction * duration with path speed v (1/s) and the
    acceleration the condition asks for; None when s(t) is not monotone within [0, 1]."""
    f0, _ = _degeneracy(robot, path, v, 0.0)
    f1, _ = _degeneracy(robot, path, v, 1.0)
    if abs(f1 - f0) < 1e-12 * (abs(f0) + 1e-12):
        return None
    law = _octic(duration, fraction * duration, path.s_singular, v, -f0 / (f1 - f0))
    t = np.linspace(0.0, duration, 401)
    if np.min(law(t, 1)) < -1e-9 / duration or np.min(law(t)) < -1e-9 or np.max(law(t)) > 1 + 1e-9:
        return None
    return law


def plan_crossing(robot, qt_singular, half_length: float = 0.01, duration=None, crossing_speed=None) -> Plan:
    """Plan a rest-to-rest crossing of the parallel singularity at ``qt_singular``.

    The closure point moves 2 ``half_length`` (m) along the line of :func:`crossing_path`
    in ``duration`` (s), crossing once, with the acceleration at the crossing that
    satisfies the degeneracy condition. Left out, ``duration`` (0.05-2 s), the crossing
    instant (30-70 % of it) and ``crossing_speed`` (m/s; 0.5-2 times the quintic's peak)
    are searched for the time law with the smallest peak torque among those whose path
    parameter runs monotonically from 0 to 1. Returns a :class:`Plan` (its torques are
    bounded: ``Plan.peak_torque``); CrossingPlanError when no such time law exists."""
    path = crossing_path(robot, qt_singular, half_length)
    _check_path(robot, path)
    length = float(np.linalg.norm(path.end - path.start))
    if duration is not None and not (np.isfinite(duration) and 0.01 <= duration <= 100):
        raise CrossingPlanError(f"duration must be in [0.01, 100] s, got {duration!r}")
    if crossing_speed is not None and not (np.isfinite(crossing_speed) and crossing_speed > 0):
        raise CrossingPlanError(f"crossing_speed must be a positive speed in m/s, got {crossing_speed!r}")
    durations = [float(duration)] if duration is not None else list(np.geomspace(0.05, 2.0, 12))
    best, best_peak = None, np.inf
    for T in durations:
        speeds = [crossing_speed / length] if crossing_speed is not None else \
            [f * 1.875 / T for f in (0.5, 0.75, 1.0, 1.25, 1.5, 2.0)]
        for fraction in np.linspace(0.3, 0.7, 9):
            for v in speeds:
                law = _candidate(robot, path, T, fraction, v)
                if law is None:
                    continue
                plan = Plan(robot, path, law, 0.0, 0.0)
                peak = plan.peak_torque(401)
                if peak < best_peak:
                    best, best_peak = law, peak
    if best is None:
        raise CrossingPlanError(
            "no rest-to-rest time law with a monotone path parameter meets the degeneracy condition for this path"
            + ("" if duration is None else f" in {duration:g} s (try another duration, or leave it out)")
            + "; try a longer path (half_length)")
    return check_crossing(robot, path, best)


def check_crossing(robot, path: CrossingPath, time_law: TimeLaw) -> Plan:
    """The :class:`Plan` of this path and time law, or :class:`UnboundedTorqueError` when it
    violates the degeneracy condition at the crossing."""
    _check_path(robot, path)
    t_s = time_law.t_singular
    if abs(time_law(t_s) - path.s_singular) > 1e-9:
        raise CrossingPlanError(f"the time law is not at the singular point at its t_singular ({t_s:g} s)")
    res, scale = _degeneracy(robot, path, time_law(t_s, 1), time_law(t_s, 2))
    relative = abs(res) / max(scale, 1e-300)  # k is a unit vector
    plan = Plan(robot, path, time_law, res, relative)
    if relative > DEGENERACY_RTOL:
        growth = []
        for dt in (1e-2, 1e-3, 1e-4, 1e-5):
            t = t_s + np.array([-dt, dt]) * time_law.duration
            tau, _ = _torque_and_force(robot, *plan._qt_w(t))
            growth.append((dt * time_law.duration, float(np.max(np.abs(tau)))))
        raise UnboundedTorqueError(res, relative, t_s, growth)
    return plan


def singular_configuration(robot, qt_near) -> np.ndarray:
    """The parallel singularity nearest ``qt_near`` with the same psi11 (full coordinates, rad):
    psi21 moved (Newton) until the elbows are a13 + a23 apart (distal links opposed, the
    closure point between the elbows) or |a13 - a23| (folded onto each other), whichever
    ``qt_near`` is close to; the passive angles then follow."""
    P = robot.parameters
    q = np.asarray(qt_near, dtype=float)
    if q.shape != (4,) or not np.all(np.isfinite(q)):
        raise CrossingPlanError(f"qt_near must be 4 finite full coordinates in rad, got {qt_near!r}")
    opposed = np.cos(q[1] + q[3] - q[0] - q[2]) < 0
    target = P.a13 + P.a23 if opposed else abs(P.a13 - P.a23)
    e1 = np.array([P.a11 + P.a12 * np.cos(q[0]), P.a12 * np.sin(q[0])])
    psi21, prev = q[1], np.inf
    for _ in range(50):
        e2 = np.array([P.a21 + P.a22 * np.cos(psi21), P.a22 * np.sin(psi21)])
        d = e2 - e1
        dist = np.linalg.norm(d)
        step = (dist - target) / (d @ (P.a22 * np.array([-np.sin(psi21), np.cos(psi21)])) / dist)
        psi21 -= step
        # Converged, or at the rounding floor of dist (the step no longer shrinks: it can
        # alternate +-1.2e-15 rad for ever, e.g. from the FMA build's qt_near).
        if abs(step) < 1e-15 or (abs(step) < 1e-12 and abs(step) >= abs(prev)):
            break
        prev = step
    else:
        raise CrossingPlanError("no parallel singularity found near qt_near with its psi11")
    e2 = np.array([P.a21 + P.a22 * np.cos(psi21), P.a22 * np.sin(psi21)])
    # E2 - E1 = a13 u13 - a23 u23 with u23 = -u13 (opposed) or u23 = u13 (folded).
    signed = P.a13 + P.a23 if opposed else P.a13 - P.a23
    if abs(signed) < 1e-9:
        raise CrossingPlanError("equal distal links fold onto each other only with coincident elbows")
    p = e1 + P.a13 * (e2 - e1) / signed
    r13, r23 = p - e1, p - e2
    psi13, psi23 = np.arctan2(r13[1], r13[0]), np.arctan2(r23[1], r23[0])
    wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    out = np.array([q[0], psi21, wrap(psi13 - q[0]), wrap(psi23 - psi21)])
    # Keep the branch of qt_near (angles unwrapped to it).
    out[2:] = q[2:] + wrap(out[2:] - q[2:])
    return out
