"""Ziegler-Nichols on the model, cross-checked, and fine tuning by optimisation.

- :func:`ultimate_gain`: per joint, P-only control on the sampled rig (the other joint
  held by a PID), a batched bisection on Kp with a classifier of growing / sustained /
  decaying oscillation; returns Kcr and Tcr.
- :func:`relay_test`: the relay experiment (Astrom-Hagglund) on the same plant:
  Ku = 4 d / (pi a), Tu the relay period.
- :func:`linearised_ultimate_gain`: the same loop linearised -- a joint inertia J with
  viscous friction b behind a zero-order hold of period T -- solved for its phase
  crossover.
- :func:`zn_gains`: Table 4's rules.
- :func:`fine_tune`: minimise ITAE under an overshoot bound, with the +-10 V limit
  enforced by the rig's DAC, by differential evolution over a batch of gain sets.

Without a sampled (delayed) loop there is no ultimate gain: the continuous model under
P control has no damping but friction, so every Kp gives a sustained (viscous: decaying)
oscillation whose period T = 2 pi sqrt(J / (N Kp)) falls with Kp.
"""
from __future__ import annotations

import sys
import time

import numpy as np
from scipy.optimize import brentq, differential_evolution

from fivebar.description import load_description
from fivebar.thesis_tables import TABLE11, TABLE12_GAINS, TABLE13_GAINS

from .control import PID
from .experiment import run_on_rig
from .rig import Rig
from .robot import Robot

__all__ = ["classify", "ultimate_gain", "relay_test", "linearised_ultimate_gain", "zn_gains", "fine_tune",
           "TABLE11", "TABLE13_GAINS", "TABLE12_GAINS"]



def classify(t, e, skip: float = 0.05):
    """Oscillation of e(t) after ``skip`` s: (kind, ratio per period, period s).

    Peaks of |e - mean| are found between zero crossings; ``ratio`` is the geometric
    mean growth of successive peaks. kind: "growing" (> 1.02), "decaying" (< 0.98),
    "sustained" otherwise, "none" without two crossings.
    """
    t, e = np.asarray(t), np.asarray(e)
    sel = t >= skip
    t, e = t[sel], e[sel] - np.mean(e[sel])
    s = np.sign(e)
    crossings = np.nonzero(s[1:] * s[:-1] < 0)[0]
    if len(crossings) < 4:
        return "none", np.nan, np.nan
    peaks = np.array([np.abs(e[a:b + 1]).max() for a, b in zip(crossings[:-1], crossings[1:])])
    period = 2 * np.mean(np.diff(t[crossings]))
    peaks = peaks[peaks > 0]
    if len(peaks) < 3:
        return "none", np.nan, period
    ratio = float(np.exp(np.mean(np.diff(np.log(peaks))) * 2))  # per period (two half-waves)
    kind = "growing" if ratio > 1.02 else "decaying" if ratio < 0.98 else "sustained"
    return kind, ratio, float(period)


def _p_only_rig(robot, joint, kps, pose, step, duration, hold_gains, rig_options):
    kps = np.asarray(kps, float)
    B = len(kps)
    rig = Rig(robot, batch=(B,), q0=pose, counts_per_rev=2**24, coulomb=0.0, stiction=0.0, **rig_options)
    kp = np.tile(np.asarray(hold_gains[0], float), (B, 1))
    ki = np.tile(np.asarray(hold_gains[1], float), (B, 1))
    kd = np.tile(np.asarray(hold_gains[2], float), (B, 1))
    kp[:, joint], ki[:, joint], kd[:, joint] = kps, 0.0, 0.0
    # The P-only runs use the rig's own DAC (+-range, its bits), as Ziegler-Nichols on the real
    # robot would: the 0.5 deg step stays well inside it until an oscillation has grown.
    pid = PID(kp, ki, kd, dt=1.0 / rig.sample_rate, derivative_cutoff=None, v_limit=1e6)
    sp = np.array(pose, float) + np.where(np.arange(2) == joint, step, 0.0)
    traj = run_on_rig(rig, pid, np.broadcast_to(sp, (B, 2)), duration)
    return traj, sp


def ultimate_gain(robot: Robot, joint: int, pose, step=np.radians(0.5), duration=1.0,
                  hold_gains=TABLE13_GAINS, lo=0.01, hi=100.0, rounds=4, width=12, **rig_options):
    """Kcr (N m/rad, motor side) and Tcr (s) of ``joint`` (0 = joint 11) at ``pose``.

    A batch of ``width`` gains spread over [lo, hi] is classified at once; the bracket
    (last decaying, first growing) is narrowed ``rounds`` times. Returns a dict with
    kcr, tcr, the final bracket and the classification history.
    """
    history = []
    for _ in range(rounds):
        kps = np.geomspace(lo, hi, width)
        traj, sp = _p_only_rig(robot, joint, kps, pose, step, duration, hold_gains, rig_options)
        kinds = []
        for b in range(width):
            kinds.append(classify(traj.t, sp[joint] - traj.q[:, b, joint]))
        history.append([(float(k), c[0], c[1], c[2]) for k, c in zip(kps, kinds)])
        growing = [i for i, c in enumerate(kinds) if c[0] == "growing"]
        if not growing:
            return {"kcr": np.inf, "tcr": np.nan, "bracket": (lo, hi), "history": history}
        g = growing[0]
        if g == 0:
            return {"kcr": float(kps[0]), "tcr": kinds[0][2], "bracket": (0.0, float(kps[0])), "history": history}
        lo, hi = float(kps[g - 1]), float(kps[g])
    kcr = float(np.sqrt(lo * hi))
    traj, sp = _p_only_rig(robot, joint, [kcr], pose, step, duration, hold_gains, rig_options)
    kind, ratio, period = classify(traj.t, sp[joint] - traj.q[:, 0, joint])
    return {"kcr": kcr, "tcr": period, "bracket": (lo, hi), "ratio_at_kcr": ratio, "history": history}


def relay_test(robot: Robot, joint: int, pose, amplitude=0.02, duration=1.0, hold_gains=TABLE13_GAINS, **rig_options):
    """Relay feedback u = amplitude sign(e) (motor torque, N m) on ``joint``.

    Returns Ku = 4 d / (pi a) and Tu, from the last half of the run.
    """
    rig = Rig(robot, batch=(), q0=pose, counts_per_rev=2**24, coulomb=0.0, stiction=0.0, **rig_options)
    hold = PID(*(np.asarray(g, float) for g in hold_gains), dt=1.0 / rig.sample_rate)
    hold.bind(robot.parameters)
    n = int(duration * rig.sample_rate)
    sp = np.asarray(pose, float)
    t, e = np.empty(n), np.empty(n)
    for k in range(n):
        q = rig.q
        volts = hold.volts(sp, q)
        err = sp[joint] - q[joint]
        volts[joint] = amplitude * np.sign(err if err != 0 else 1.0) * rig.ktt
        rig.write_volts(volts)
        rig.step()
        t[k], e[k] = rig.t, err
    half = t >= t[-1] / 2
    kind, ratio, period = classify(t[half], e[half], skip=0.0)
    a = (e[half].max() - e[half].min()) / 2
    return {"ku": float(4 * amplitude / (np.pi * a)), "tu": period, "amplitude_rad": float(a)}


def linearised_ultimate_gain(inertia: float, viscous: float, sample_period: float, gear_ratio: float | None = None):
    """Phase crossover of N Kp / (s (J s + b)) e^{-s T/2}: (Kcr motor side, Tcr).

    ``gear_ratio`` N: by default the embedded description's (1:50)."""
    if gear_ratio is None:
        gear_ratio = load_description().gear_ratio
    J, b, T = inertia, max(viscous, 1e-12), sample_period

    def phase(w):
        return -np.pi / 2 - np.arctan2(J * w, b) - w * T / 2 + np.pi

    w = brentq(phase, 1e-6, np.pi / T)
    k_joint = w * np.sqrt((J * w) ** 2 + b**2)
    return float(k_joint / gear_ratio), float(2 * np.pi / w)


def zn_gains(kcr, tcr, kind: str = "PID"):
    """Table 4: P (0.5 Kcr), PI (0.45 Kcr, 1.2 Kp/Tcr), PID (0.6 Kcr, 2 Kp/Tcr, 0.125 Kp Tcr)."""
    kcr, tcr = np.asarray(kcr, float), np.asarray(tcr, float)
    if kind == "P":
        kp = 0.5 * kcr
        return kp, np.zeros_like(kp), np.zeros_like(kp)
    if kind == "PI":
        kp = 0.45 * kcr
        return kp, 1.2 * kp / tcr, np.zeros_like(kp)
    if kind == "PID":
        kp = 0.6 * kcr
        return kp, 2 * kp / tcr, 0.125 * kp * tcr
    raise ValueError(f"kind must be P, PI or PID, got {kind!r}")


def fine_tune(robot: Robot, q0, setpoint, duration=1.0, overshoot_limit=5.0, bounds=None, maxiter=12,
              popsize=6, seed=1, progress=True, **rig_options):
    """Minimise the ITAE of both joints for the step q0 -> setpoint, overshoot <= limit (%).

    Parameters are log10 of (kp11, kp21, ki11, ki21, kd11, kd21). Each generation of
    differential evolution is one batched rig run. Returns the gains and the optimum.
    """
    bounds = bounds or [(-1, 1.5), (-1, 1.5), (-2, 1.5), (-2, 1.5), (-3, 0), (-3, 0)]
    q0, sp = np.asarray(q0, float), np.asarray(setpoint, float)
    move = sp - q0
    start = time.perf_counter()
    state = {"gen": 0, "evals": 0}

    def cost(x):
        x = np.atleast_2d(x.T).T if x.ndim == 1 else x  # (6, S)
        g = 10.0 ** x.T  # (S, 6)
        S = len(g)
        rig = Rig(robot, batch=(S,), q0=q0, **rig_options)
        pid = PID(g[:, 0:2], g[:, 2:4], g[:, 4:6], dt=1.0 / rig.sample_rate)
        traj = run_on_rig(rig, pid, np.broadcast_to(sp, (S, 2)), duration)
        e = np.abs(sp - traj.q)
        itae = np.trapezoid(traj.t[:, None, None] * e, traj.t, axis=0).sum(-1)
        past = np.clip(-(sp - traj.q) * np.sign(move), 0, None).max(axis=0) / np.abs(move) * 100
        penalty = np.clip(past - overshoot_limit, 0, None).sum(-1)
        state["evals"] += S
        return itae * (1 + penalty)

    def report(xk, convergence):
        state["gen"] += 1
        if progress:
            print(f"\r  fine tuning: generation {state['gen']}/{maxiter}, {state['evals']} simulations, "
                  f"{time.perf_counter() - start:5.1f} s", end="", file=sys.stderr, flush=True)

    res = differential_evolution(cost, bounds, maxiter=maxiter, popsize=popsize, seed=seed, vectorized=True,
                                 updating="deferred", polish=False, callback=report, tol=1e-6)
    if progress:
        print(file=sys.stderr)
    g = 10.0 ** res.x
    return {"kp": g[0:2], "ki": g[2:4], "kd": g[4:6], "itae": float(res.fun), "evaluations": state["evals"],
            "seconds": time.perf_counter() - start}
