"""Identify the rig's joint friction from the thesis's real-robot steady-state errors.

Table 15 (horizontal): from the calibration pose (150 deg, 30 deg), with the Table 13 gains,
the real robot stopped short of each set-point by a few tenths of a degree to a degree --
the signature of Coulomb friction against a proportional action (Ki = 0.1 barely acts in
the time of the experiment). A least-squares fit of Coulomb and viscous friction per joint
makes the emulated rig reproduce those eight numbers; Table 16 (vertical, under gravity),
which the fit does not use, is the holdout. The rotor inertia is not identified: steady
states do not depend on it, and the thesis tabulates no transient.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .control import PID
from .experiment import run_on_rig, step_metrics
from .rig import Rig
from .robot import Robot
from .tuning import TABLE13_GAINS

__all__ = ["TABLE15", "TABLE16", "steady_state_errors", "fit_friction", "holdout"]

# (set-point deg) -> (err11 deg, err21 deg, % of move 11, % of move 21), as printed.
TABLE15 = {(90, 90): (-0.16, 0.54, 0.3, 0.9), (120, 60): (-0.45, 0.41, 1.5, 1.4),
           (145, 35): (-0.93, 1.06, 18.6, 21.3), (148, 32): (-1.32, 0.76, 66.1, 37.9)}
TABLE16 = {(90, 90): (0.49, 0.05, -0.8, 0.1), (145, 35): (-2.75, 2.41, 55.1, 48.2)}
VERTICAL_GRAVITY = (0.0, -9.81)  # base x horizontal, y up


def steady_state_errors(robot: Robot, setpoints_deg, coulomb, viscous, stiction=None, duration=1.5, gains=TABLE13_GAINS):
    """Steady-state errors (deg), shape (S, P, 2), for S friction sets and P set-points."""
    coulomb = np.atleast_2d(np.asarray(coulomb, float))
    viscous = np.atleast_2d(np.asarray(viscous, float))
    stiction = coulomb if stiction is None else np.atleast_2d(np.asarray(stiction, float))
    S, P = len(coulomb), len(setpoints_deg)
    sp = np.radians(np.asarray(setpoints_deg, float))
    rig = Rig(robot, batch=(S, P), coulomb=coulomb[:, None, :], viscous=viscous[:, None, :],
              stiction=stiction[:, None, :])
    pid = PID(*(np.asarray(g, float) for g in gains), dt=1.0 / rig.sample_rate)
    traj = run_on_rig(rig, pid, np.broadcast_to(sp, (S, P, 2)), duration)
    m = step_metrics(traj, robot.parameters.calibration_pose, sp)
    return np.degrees(m["steady_state_error"])


#: Search box of the fit: Coulomb and breakaway torque (N m), viscous (N m s/rad), joint side.
FIT_BOUNDS = [(0.0, 3.0), (0.0, 3.0), (0.0, 3.0), (0.0, 3.0), (0.0, 0.1), (0.0, 0.1)]


def fit_friction(robot: Robot, duration=1.5, maxiter=15, popsize=8, seed=3, progress=True):
    """Fit (coulomb11, coulomb21, stiction excess 11, 21, viscous11, viscous21) to Table 15.

    Sticking makes the errors a non-smooth function of the friction, so the least-squares
    problem is solved by differential evolution (each generation one batched rig run),
    then reported with its residuals. The breakaway torque is coulomb + excess.
    """
    import sys
    import time

    from scipy.optimize import differential_evolution

    setpoints = list(TABLE15)
    target = np.array([TABLE15[s][:2] for s in setpoints])
    start = time.perf_counter()
    gen = [0]

    def cost(x):
        xs = np.atleast_2d(x.T)  # (S, 6)
        got = steady_state_errors(robot, setpoints, xs[:, 0:2], xs[:, 4:6], xs[:, 0:2] + xs[:, 2:4], duration)
        return ((got - target) ** 2).sum(axis=(1, 2))

    def report(xk, convergence):
        gen[0] += 1
        if progress:
            print(f"\r  friction fit: generation {gen[0]}/{maxiter}, {time.perf_counter() - start:5.1f} s",
                  end="", file=sys.stderr, flush=True)

    res = differential_evolution(cost, FIT_BOUNDS, maxiter=maxiter, popsize=popsize, seed=seed, vectorized=True,
                                 updating="deferred", polish=False, callback=report, tol=1e-8)
    if progress:
        print(file=sys.stderr)
    x = res.x
    got = steady_state_errors(robot, setpoints, [x[0:2]], [x[4:6]], [x[0:2] + x[2:4]], duration)[0]
    return {"coulomb": x[0:2], "stiction": x[0:2] + x[2:4], "viscous": x[4:6], "simulated_deg": got,
            "printed_deg": target, "rms_deg": float(np.sqrt(np.mean((got - target) ** 2))),
            "setpoints_deg": setpoints, "seconds": time.perf_counter() - start}


def holdout(robot: Robot, coulomb, viscous, stiction=None, duration=1.5):
    """Table 16 (vertical) with the fitted friction: simulated and printed errors (deg)."""
    vertical = Robot(dataclasses.replace(robot.parameters, gx=VERTICAL_GRAVITY[0], gy=VERTICAL_GRAVITY[1]),
                     backend=robot.backend, model=robot.model)
    setpoints = list(TABLE16)
    got = steady_state_errors(vertical, setpoints, [coulomb], [viscous], None if stiction is None else [stiction],
                              duration)[0]
    target = np.array([TABLE16[s][:2] for s in setpoints])
    return {"simulated_deg": got, "printed_deg": target, "setpoints_deg": setpoints,
            "rms_deg": float(np.sqrt(np.mean((got - target) ** 2)))}
