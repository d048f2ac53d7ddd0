"""Identify the rig's joint friction from steady-state errors (Table 15, or your own).

Table 15 (horizontal): from the calibration pose (150 deg, 30 deg), with the Table 13 gains,
the real robot stopped short of each set-point by a few tenths of a degree to a degree --
the signature of dry friction against a proportional action (Ki = 0.1 barely acts in
the time of the experiment). A least-squares fit of Coulomb, breakaway and viscous friction
per joint makes the emulated rig reproduce those errors; Table 16 (vertical, under gravity),
which the fit does not use, is the holdout.

Two things the thesis does not state are parameters here:

- ``readout_time`` (s): when after the step the error is read (the mean over the last
  0.1 s before it). The errors keep creeping under the integral action, so the fit
  depends on it; 1.5 s by default.
- the measurements: ``read_measurements(path)`` reads a CSV of your own set-points and
  errors (columns psi11_setpoint_deg, psi21_setpoint_deg, err11_deg, err21_deg).

The search is bounded to what the drive can do (:func:`fit_bounds`): a friction torque the
motor at its nominal torque cannot overcome through the gearbox would leave the robot
unable to move off the calibration pose, so Coulomb and breakaway torques stay within
motor_nominal_torque x gear_ratio (joint side; 0.0263 N m x 50 = 1.315 N m for the
Quanser robot, Table 9). The rotor inertia is not identified: the thesis tabulates no
transient; it stays an assumed description parameter (rig.rotor_inertia).
"""
from __future__ import annotations

import csv
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from fivebar.thesis_tables import TABLE13_GAINS, TABLE15, TABLE16

from .control import PID
from .errors import DescriptionError
from .experiment import run_on_rig, step_metrics
from .rig import Rig
from .robot import Robot

__all__ = ["TABLE15", "TABLE16", "VERTICAL_GRAVITY", "DEFAULT_READOUT_TIME", "MEASUREMENT_COLUMNS",
           "steady_state_errors", "fit_bounds", "fit_friction", "holdout", "read_measurements", "report"]

VERTICAL_GRAVITY = (0.0, -9.81)  # base x horizontal, y up
#: When the steady-state error is read (s after the step); the thesis does not say.
DEFAULT_READOUT_TIME = 1.5
MEASUREMENT_COLUMNS = ("psi11_setpoint_deg", "psi21_setpoint_deg", "err11_deg", "err21_deg")
#: Upper bound of the viscous coefficient (N m s/rad, joint side): at the ~2 rad/s of the
#: large moves, 0.2 N m, 15 % of the Quanser drive's nominal joint torque.
VISCOUS_MAX = 0.1


def _pid(robot, gains, dt):
    P = robot.parameters
    return PID(*(np.asarray(g, float) for g in gains), dt=dt, torque_to_voltage=P.torque_to_voltage, v_limit=P.dac_range)


def steady_state_errors(robot: Robot, setpoints_deg, coulomb, viscous, stiction=None, readout_time=DEFAULT_READOUT_TIME,
                        gains=TABLE13_GAINS):
    """Steady-state errors (deg), shape (S, P, 2), for S friction sets and P set-points.

    The rig starts at the calibration pose; the error is the mean of set-point - angle
    over the 0.1 s before ``readout_time``.
    """
    coulomb = np.atleast_2d(np.asarray(coulomb, float))
    viscous = np.atleast_2d(np.asarray(viscous, float))
    stiction = coulomb if stiction is None else np.atleast_2d(np.asarray(stiction, float))
    S, P = len(coulomb), len(setpoints_deg)
    sp = np.radians(np.asarray(setpoints_deg, float))
    rig = Rig(robot, batch=(S, P), coulomb=coulomb[:, None, :], viscous=viscous[:, None, :],
              stiction=stiction[:, None, :])
    traj = run_on_rig(rig, _pid(robot, gains, 1.0 / rig.sample_rate), np.broadcast_to(sp, (S, P, 2)), readout_time)
    m = step_metrics(traj, robot.parameters.calibration_pose, sp)
    return np.degrees(m["steady_state_error"])


def fit_bounds(robot: Robot, viscous_max: float = VISCOUS_MAX) -> dict:
    """The physically plausible box of the fit, joint side.

    torque_max = motor_nominal_torque x gear_ratio (N m): Coulomb and breakaway torques in
    [0, torque_max]; viscous in [0, viscous_max] N m s/rad.
    """
    P = robot.parameters
    tmax = float(P.motor_nominal_torque * P.gear_ratio)
    return {"torque_max_N_m": tmax, "viscous_max_N_m_s_rad": float(viscous_max),
            "rule": "Coulomb <= breakaway <= drive.motor_nominal_torque x drive.gear_ratio; 0 <= viscous <= viscous_max"}


def read_measurements(path) -> dict:
    """Set-points and steady-state errors from a CSV file.

    Columns (header row, any order, extra columns ignored): psi11_setpoint_deg,
    psi21_setpoint_deg, err11_deg, err21_deg -- the errors as Table 15 (set-point - reached,
    degrees). Returns {"setpoints_deg": [(psi11, psi21), ...], "errors_deg": (n, 2) array,
    "source": path}. Raises DescriptionError(path, column_or_row, message) on a missing
    file or column, an empty table, a non-numeric or non-finite cell or a repeated set-point.
    """
    path = Path(path)
    src = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise DescriptionError(src, "file", "no such file") from None
    except IsADirectoryError:
        raise DescriptionError(src, "file", "is a directory, expected a CSV file") from None
    except UnicodeDecodeError:
        raise DescriptionError(src, "file", "is not UTF-8 text") from None
    except OSError as exc:
        raise DescriptionError(src, "file", f"cannot be read ({exc.strerror})") from None
    reader = csv.DictReader(line for line in text.splitlines() if line.strip() and not line.lstrip().startswith("#"))
    header = [h.strip() for h in (reader.fieldnames or [])]
    for col in MEASUREMENT_COLUMNS:
        if col not in header:
            raise DescriptionError(src, col, f"missing column; the header must name {', '.join(MEASUREMENT_COLUMNS)}")
    setpoints, errors = [], []
    for k, raw in enumerate(reader, start=2):
        row = {(key or "").strip(): (val or "").strip() for key, val in raw.items()}
        vals = []
        for col in MEASUREMENT_COLUMNS:
            try:
                v = float(row[col])
            except (TypeError, ValueError):
                raise DescriptionError(src, f"row {k}, {col}", f"{row.get(col)!r} is not a number") from None
            if not np.isfinite(v):
                raise DescriptionError(src, f"row {k}, {col}", f"{row[col]!r} is not a finite number")
            if col.endswith("setpoint_deg") and abs(v) > 360:
                raise DescriptionError(src, f"row {k}, {col}", f"{v:g} deg is outside [-360, 360]")
            if col.startswith("err") and abs(v) > 90:
                raise DescriptionError(src, f"row {k}, {col}", f"an error of {v:g} deg is not a steady-state error (|err| <= 90)")
            vals.append(v)
        sp = (vals[0], vals[1])
        if sp in setpoints:
            raise DescriptionError(src, f"row {k}", f"set-point {sp} deg appears twice")
        setpoints.append(sp)
        errors.append(vals[2:])
    if not setpoints:
        raise DescriptionError(src, "rows", "no measurements (a header and at least one row are needed)")
    return {"setpoints_deg": setpoints, "errors_deg": np.array(errors, float), "source": src}


def fit_friction(robot: Robot, measurements=None, readout_time=DEFAULT_READOUT_TIME, maxiter=15, popsize=8, seed=3,
                 progress=True, viscous_max=VISCOUS_MAX):
    """Fit (Coulomb, breakaway, viscous) per joint to steady-state errors.

    ``measurements``: None for Table 15, or the dict of :func:`read_measurements`. The
    robot's own gravity applies (mount it as the measurements were taken). Sticking makes
    the errors a non-smooth function of the friction, so the least-squares problem is
    solved by differential evolution (each generation one batched rig run) over the box
    of :func:`fit_bounds`: x = (coulomb11, coulomb21, s11, s21, viscous11, viscous21) with
    breakaway = coulomb + s (torque_max - coulomb), s in [0, 1]. Returns the friction, the
    simulated and measured errors (deg), their RMS, the bounds and the read-out time.
    """
    from scipy.optimize import differential_evolution

    if not (np.isfinite(readout_time) and readout_time > 0.1):
        raise ValueError(f"readout_time must be a number of seconds > 0.1 (the error is averaged over its last 0.1 s), "
                         f"got {readout_time!r}")
    if measurements is None:
        setpoints = list(TABLE15)
        target = np.array([TABLE15[s][:2] for s in setpoints])
        source = "Table 15"
    else:
        setpoints = [tuple(s) for s in measurements["setpoints_deg"]]
        target = np.asarray(measurements["errors_deg"], float)
        source = measurements.get("source", "measurements")
    bounds = fit_bounds(robot, viscous_max)
    tmax = bounds["torque_max_N_m"]
    box = [(0.0, tmax), (0.0, tmax), (0.0, 1.0), (0.0, 1.0), (0.0, viscous_max), (0.0, viscous_max)]
    start = time.perf_counter()
    gen = [0]

    def friction(xs):
        coul = xs[:, 0:2]
        return coul, coul + xs[:, 2:4] * (tmax - coul), xs[:, 4:6]

    def cost(x):
        xs = np.atleast_2d(x.T)  # (S, 6)
        coul, stic, visc = friction(xs)
        got = steady_state_errors(robot, setpoints, coul, visc, stic, readout_time)
        return ((got - target) ** 2).sum(axis=(1, 2))

    def report_gen(xk, convergence):
        gen[0] += 1
        if progress:
            print(f"\r  friction fit: generation {gen[0]}/{maxiter}, {time.perf_counter() - start:5.1f} s",
                  end="", file=sys.stderr, flush=True)

    res = differential_evolution(cost, box, maxiter=maxiter, popsize=popsize, seed=seed, vectorized=True,
                                 updating="deferred", polish=False, callback=report_gen, tol=1e-8)
    if progress:
        print(file=sys.stderr)
    coul, stic, visc = (a[0] for a in friction(res.x[None, :]))
    got = steady_state_errors(robot, setpoints, [coul], [visc], [stic], readout_time)[0]
    return {"coulomb": coul, "stiction": stic, "viscous": visc, "simulated_deg": got, "printed_deg": target,
            "rms_deg": float(np.sqrt(np.mean((got - target) ** 2))), "setpoints_deg": setpoints, "source": source,
            "readout_time_s": float(readout_time), "bounds": bounds,
            "fraction_of_torque_max": {"coulomb": (coul / tmax).tolist(), "stiction": (stic / tmax).tolist()},
            "seconds": time.perf_counter() - start}


def holdout(robot: Robot, coulomb, viscous, stiction=None, readout_time=DEFAULT_READOUT_TIME, gravity=VERTICAL_GRAVITY):
    """Table 16 (vertical) with the given friction: simulated and printed errors (deg)."""
    vertical = Robot(dataclasses.replace(robot.parameters, gx=gravity[0], gy=gravity[1]),
                     backend=robot.backend, model=robot.model)
    setpoints = list(TABLE16)
    got = steady_state_errors(vertical, setpoints, [coulomb], [viscous], None if stiction is None else [stiction],
                              readout_time)[0]
    target = np.array([TABLE16[s][:2] for s in setpoints])
    return {"simulated_deg": got, "printed_deg": target, "setpoints_deg": setpoints,
            "rms_deg": float(np.sqrt(np.mean((got - target) ** 2))), "gravity_m_s2": list(gravity)}


def report(fit: dict, hold: dict | None = None) -> dict:
    """The JSON report of a fit (and its holdout), full precision (docs/rig_fit.json)."""
    def plain(v):
        if isinstance(v, dict):
            return {k: plain(x) for k, x in v.items()}
        if hasattr(v, "tolist"):
            return v.tolist()
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        return v
    out = {"fit": {k: plain(v) for k, v in fit.items() if k != "seconds"}}
    if hold is not None:
        out["holdout_table16"] = plain(hold)
        out["gravity_vertical_m_s2"] = list(hold.get("gravity_m_s2", VERTICAL_GRAVITY))
    return out
