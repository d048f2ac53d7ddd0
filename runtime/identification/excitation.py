"""Optimal excitation: a finite Fourier series per joint, designed for a well-conditioned fit.

The reference of joint i is

    q_i(t) = q_cal,i + r(t) (d_i + sum_l a_il sin(l w t) + b_il cos(l w t)),   l = 1..L,

with r(t) = 10 s^3 - 15 s^4 + 6 s^5 (s = t / ramp, then 1) so that it leaves the
calibration pose -- where the encoders are zeroed -- at rest, w = 2 pi f the base
frequency. The coefficients minimise the condition number of the *identification
regressor* stacked over the trajectory (the base regressor of the model, then per joint
the drive's columns: viscous q'_i and Coulomb sign(q'_i); the rotor's N^2 J_m q''_i is the
column of the proximal link's zz_i2R and joins it), columns scaled to unit norm so that the
number does not depend on the parameters' units. Constraints, checked on the whole
trajectory, ramp included:

- the joint ranges (the description's ``[limits]``, else the board's stops) with a margin;
- every singularity sine (|sin psi12|, |sin psi22|, links 13 and 23) at least
  ``min_conditioning`` (0.25, as the drawing planner) along the reference, and at least
  0.12 with each joint 3 deg off it (the tracking error the controller may leave; near
  the workspace's edge the sine falls fast, and the stops are at 0.05);
- the drive: the voltage the nominal model needs at most ``voltage_fraction`` of the DAC
  range (room for the feedback), its RMS motor torque at most the motor's nominal torque.

The search: random feasible starts, then Nelder-Mead on log(cond) with a penalty for
violated constraints (deterministic for a given seed).
"""
from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import FivebarError
from ..inverse_dynamics import needed_torque

__all__ = ["Excitation", "design_excitation", "ExcitationError", "identification_columns", "links_detached",
           "drive_torque_model",
           "RATE_BAND"]

#: Coulomb friction sign(q') is smoothed as tanh(q' / RATE_BAND) in the design (rad/s).
RATE_BAND = 0.02
#: The singularity margin is checked at the reference shifted by this much in each joint
#: (rad, 3 deg): the tracking error the controller may leave.
TRACKING_ALLOWANCE = math.radians(3.0)
#: ... where the singularity sine must stay at least this (the stops are at 0.05).
ROBUST_CONDITIONING = 0.12
_SHIFTS = (np.array([0.0, 0.0]), np.array([1.0, 1.0]), np.array([1.0, -1.0]), np.array([-1.0, 1.0]),
           np.array([-1.0, -1.0]))


class ExcitationError(FivebarError, ValueError):
    """No excitation satisfies the constraints (or the request is malformed)."""


@dataclass
class Excitation:
    """A designed excitation: coefficients and how it was judged."""

    q_cal: np.ndarray            # (2,) rad, where the trajectory starts at rest
    offset: np.ndarray           # (2,) rad, d_i
    sin_coef: np.ndarray         # (2, L) rad, a_il
    cos_coef: np.ndarray         # (2, L) rad, b_il
    base_frequency: float        # Hz
    ramp: float                  # s
    duration: float              # s
    condition_number: float = math.nan
    margins: dict = field(default_factory=dict)

    def reference(self, t):
        """(n,) s -> q, qd, qdd (n, 2): rad, rad/s, rad/s^2."""
        t = np.asarray(t, float)[:, None]
        L = self.sin_coef.shape[1]
        w = 2 * np.pi * self.base_frequency * np.arange(1, L + 1)
        s, c = np.sin(t[..., None] * w), np.cos(t[..., None] * w)  # (n, 1, L)
        F = self.offset + np.sum(self.sin_coef * s + self.cos_coef * c, axis=-1)
        Fd = np.sum(w * (self.sin_coef * c - self.cos_coef * s), axis=-1)
        Fdd = np.sum(-w**2 * (self.sin_coef * s + self.cos_coef * c), axis=-1)
        x = np.clip(t / self.ramp, 0.0, 1.0)
        r = 10 * x**3 - 15 * x**4 + 6 * x**5
        rd = np.where(x < 1, (30 * x**2 - 60 * x**3 + 30 * x**4) / self.ramp, 0.0)
        rdd = np.where(x < 1, (60 * x - 180 * x**2 + 120 * x**3) / self.ramp**2, 0.0)
        q = self.q_cal + r * F
        qd = rd * F + r * Fd
        qdd = rdd * F + 2 * rd * Fd + r * Fdd
        return q, qd, qdd

    def as_dict(self) -> dict:
        return {"kind": "finite Fourier series per joint, q = q_cal + r(t) (d + sum a sin(l w t) + b cos(l w t))",
                "q_cal_rad": self.q_cal.tolist(), "offset_rad": self.offset.tolist(),
                "sin_rad": self.sin_coef.tolist(), "cos_rad": self.cos_coef.tolist(),
                "base_frequency_hz": self.base_frequency, "ramp_s": self.ramp, "duration_s": self.duration,
                "condition_number": self.condition_number, "margins": self.margins}

    @classmethod
    def from_dict(cls, d: dict) -> "Excitation":
        return cls(np.array(d["q_cal_rad"], float), np.array(d["offset_rad"], float), np.array(d["sin_rad"], float),
                   np.array(d["cos_rad"], float), float(d["base_frequency_hz"]), float(d["ramp_s"]),
                   float(d["duration_s"]), float(d.get("condition_number", math.nan)), dict(d.get("margins", {})))


def links_detached(parameters) -> bool:
    """True for a description without links (every link's mass and inertia zero): the
    drives alone, as on the bench when the links are taken off to measure the rotors."""
    return all(getattr(parameters, f"{k}{link}") == 0.0 for k in ("m", "I") for link in ("12", "13", "22", "23"))


def identification_columns(robot, q, qd, qdd, sign=None) -> np.ndarray:
    """(n, 2) states -> (n, 2, nb + 4) the identification regressor: the base regressor, then
    viscous (q'_1, q'_2) and Coulomb (sign q'_1, sign q'_2) columns of each joint.

    ``sign``: the Coulomb columns (n, 2) to use instead of sign(q') (the design smooths them).
    The rotor inertia N^2 J_m acts through the columns of zz12R and zz22R (q''_i): it is
    identified grouped with them. With the links detached (:func:`links_detached`) the
    regressor is the drives' alone: (n, 2, 6), N^2 J_m of each joint (q''_i), then the friction.
    """
    if links_detached(robot.parameters):
        s = np.sign(qd) if sign is None else sign
        W = np.zeros(np.shape(q)[:1] + (2, 6))
        for i in range(2):
            W[:, i, i], W[:, i, 2 + i], W[:, i, 4 + i] = qdd[:, i], qd[:, i], s[:, i]
        return W
    Y = robot.regressor(q, qd, qdd)
    n = Y.shape[0]
    drive = np.zeros((n, 2, 4))
    s = np.sign(qd) if sign is None else sign
    for i in range(2):
        drive[:, i, i] = qd[:, i]
        drive[:, i, 2 + i] = s[:, i]
    return np.concatenate([Y, drive], axis=-1)


def drive_torque_model(robot, q, qd, qdd, smooth: bool = True) -> np.ndarray:
    """Joint torques (n, 2) N m the description says the motion needs: the model, the
    reflected rotor inertia and the joint friction (Coulomb smoothed when ``smooth``)."""
    qd = np.asarray(qd, float)
    return needed_torque(robot, q, qd, qdd, np.tanh(qd / RATE_BAND) if smooth else np.sign(qd))


def _joint_limits(robot, margin):
    from ..drawing.fit import board_joint_limits
    lim = np.asarray(board_joint_limits(robot), float).reshape(2, 2)
    return lim[:, 0] + margin, lim[:, 1] - margin


class _Problem:
    """Evaluation of one candidate coefficient vector on a coarse time grid."""

    def __init__(self, robot, q_cal, duration, base_frequency, harmonics, ramp, min_conditioning, voltage_fraction,
                 limit_margin, rate):
        self.robot = robot
        self.q_cal = np.asarray(q_cal, float)
        self.duration, self.f, self.L, self.ramp = duration, base_frequency, harmonics, ramp
        self.t = np.arange(0.0, duration, 1.0 / rate)
        self.min_cond = min_conditioning
        P = robot.parameters
        self.v_max = voltage_fraction * P.dac_range
        self.tau_rms_max = P.motor_nominal_torque
        self.lo, self.hi = _joint_limits(robot, limit_margin)
        self.fk = robot._backend.function("full_coordinates")

    def excitation(self, x) -> Excitation:
        x = np.asarray(x, float).reshape(2, 2 * self.L + 1)
        return Excitation(self.q_cal, x[:, 0].copy(), x[:, 1:self.L + 1].copy(), x[:, self.L + 1:].copy(),
                          self.f, self.ramp, self.duration)

    def evaluate(self, x):
        """(log10 cond + penalty, cond, margins) -- cond is inf when the trajectory is infeasible."""
        from ..drawing.fit import conditioning
        ex = self.excitation(x)
        q, qd, qdd = ex.reference(self.t)
        viol = 0.0
        viol += np.sum(np.maximum(self.lo - q, 0) + np.maximum(q - self.hi, 0))
        # The margin must hold for the robot, not only for its reference: near the workspace's
        # edge a few degrees of tracking error take the singularity sine from 0.2 to the
        # stop's 0.05. So it is checked at the reference shifted by +-TRACKING_ALLOWANCE too.
        cmin = crob = math.inf
        for shift in _SHIFTS:
            qt, status = self.fk(q + shift * TRACKING_ALLOWANCE, self.robot._p, float(self.robot.assembly))
            if np.any(status != 0):
                return 10.0 + 10.0 * np.mean(status != 0) + viol, math.inf, {}
            c = float(conditioning(qt).min())
            if shift.any():
                crob = min(crob, c)
            else:
                cmin = c
        viol += max(self.min_cond - cmin, 0.0) * 10 + max(ROBUST_CONDITIONING - crob, 0.0) * 10
        robot = self.robot
        try:
            tau = drive_torque_model(robot, q, qd, qdd)
            W = identification_columns(robot, q, qd, qdd, sign=np.tanh(qd / RATE_BAND))
        except FivebarError:
            return 10.0 + viol, math.inf, {}
        P = robot.parameters
        volts = np.abs(tau) / P.gear_ratio * P.torque_to_voltage
        vpk = float(volts.max())
        motor_rms = float(np.sqrt(np.mean((tau / P.gear_ratio) ** 2, axis=0)).max())
        viol += max(vpk / self.v_max - 1.0, 0.0) + max(motor_rms / self.tau_rms_max - 1.0, 0.0)
        A = W.reshape(-1, W.shape[-1])
        norms = np.linalg.norm(A, axis=0)
        if np.any(norms == 0):
            return 10.0 + viol, math.inf, {}
        s = np.linalg.svd(A / norms, compute_uv=False)
        cond = float(s[0] / s[-1]) if s[-1] > 0 else math.inf
        margins = {"min_conditioning": cmin, "min_conditioning_3deg_off": crob, "peak_volts": vpk, "v_max": self.v_max,
                   "rms_motor_torque_nm": motor_rms, "motor_nominal_torque_nm": self.tau_rms_max,
                   "joint_range_rad": [[float(q[:, j].min()), float(q[:, j].max())] for j in range(2)],
                   "joint_limits_rad": [[float(self.lo[j]), float(self.hi[j])] for j in range(2)]}
        penalty = 100.0 * viol
        # The condition number of unit-norm columns does not reward signal over the
        # quantisation: prefer trajectories that use more of the drive.
        snr = 0.5 * math.log10(self.v_max / max(vpk, 1e-9))
        return math.log10(cond) + snr + penalty, (cond if viol == 0 else math.inf), margins


def design_excitation(robot, duration: float = 20.0, base_frequency: float = 0.25, harmonics: int = 6,
                      ramp: float = 1.0, min_conditioning: float = 0.25, voltage_fraction: float = 0.6,
                      limit_margin: float = 0.1, starts: int = 24, iterations: int = 500, seed: int = 0,
                      amplitude: float = 0.25, progress=None) -> Excitation:
    """The excitation of least condition number found (see the module docstring).

    ``duration`` s (>= 2 periods of ``base_frequency`` Hz plus the ramp), ``harmonics`` L,
    ``amplitude`` (rad) the scale of the random starts. ``progress``: a callable taking a
    line of text (None: quiet). Raises ExcitationError when no feasible start is found.
    """
    if not (math.isfinite(duration) and duration >= ramp + 2.0 / base_frequency):
        raise ExcitationError(f"duration must be at least the ramp plus two periods of the base frequency "
                              f"({ramp + 2.0 / base_frequency:g} s), got {duration!r} s")
    from scipy.optimize import minimize
    prob = _Problem(robot, robot.parameters.calibration_pose, duration, base_frequency, harmonics, ramp,
                    min_conditioning, voltage_fraction, limit_margin, rate=25.0)
    rng = np.random.default_rng(seed)
    n = 2 * (2 * harmonics + 1)
    scale = amplitude / np.sqrt(np.concatenate([[1.0], np.arange(1, harmonics + 1), np.arange(1, harmonics + 1)]))
    centre = 0.5 * (prob.lo + prob.hi) - prob.q_cal
    best = None
    t0 = time.perf_counter()
    for k in range(starts):
        x = rng.normal(size=(2, 2 * harmonics + 1)) * scale
        x[:, 0] = centre * rng.uniform(0.0, 1.0) + rng.normal(scale=0.1, size=2)
        f, cond, _ = prob.evaluate(x.ravel())
        if best is None or f < best[0]:
            best = (f, x.ravel(), cond)
    if progress:
        progress(f"excitation: best of {starts} random starts: condition number {best[2]:.4g} "
                 f"({time.perf_counter() - t0:.1f} s)")
    res = minimize(lambda x: prob.evaluate(x)[0], best[1], method="Nelder-Mead",
                   options={"maxiter": iterations, "maxfev": iterations, "xatol": 1e-4, "fatol": 1e-5,
                            "initial_simplex": best[1] + np.vstack([np.zeros(n), 0.2 * np.diag(np.abs(best[1]) + 0.02)])})
    f, cond, margins = prob.evaluate(res.x)
    x = res.x if math.isfinite(cond) and (not math.isfinite(best[2]) or cond <= best[2]) else best[1]
    f, cond, margins = prob.evaluate(x)
    if not math.isfinite(cond):
        raise ExcitationError("no excitation found that stays inside the joint limits, clear of the singularities "
                              f"(|sin| >= {min_conditioning:g}) and within the drive ({voltage_fraction:.0%} of "
                              f"{robot.parameters.dac_range:g} V, RMS motor torque <= "
                              f"{robot.parameters.motor_nominal_torque:g} N m); try a smaller amplitude or a "
                              "lower base frequency")
    ex = prob.excitation(x)
    ex.condition_number = cond
    ex.margins = margins
    if progress:
        progress(f"excitation: condition number {cond:.4g} after {res.nfev} evaluations "
                 f"({time.perf_counter() - t0:.1f} s); peak {margins['peak_volts']:.2f} V, "
                 f"smallest singularity sine {margins['min_conditioning']:.3f}")
    return ex


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)
