"""Argument checks shared by the public entry points (Robot, the simulators, the rig, the controllers).

One rule for all of them: a bad argument is refused at once by name, with what was given and
what is allowed, as a :class:`~fivebar.runtime.errors.ArgumentError` (a ``ValueError``):

- arrays: real numbers (a complex, string, object or masked input is refused, never cast
  with NumPy's warning or read as its fill value), finite, of shape (..., n);
- batch shapes: arguments that must broadcast together (q and q', gains and set-points,
  a rig's batch and everything given per rig) are compared once, and a mismatch names every
  argument and its shape (:class:`~fivebar.runtime.errors.ShapeError`);
- numbers: whole numbers are ints (not bools, not 2.5), periods and gains finite and of the
  right sign;
- sizes: a run whose log cannot fit in memory is refused before it starts
  (:class:`~fivebar.runtime.errors.RunTooLargeError`), saying how much it needs and what to
  change. :func:`run_bytes` is the one estimate of a run's memory.

Empty batches (a batch axis of length 0) are not errors: Robot calls, :func:`rk4` and
:func:`ideal_pid` return empty results on every backend. A :class:`Rig` needs at least one rig.
"""
from __future__ import annotations

import math
import numbers
import os

import numpy as np

from .errors import ArgumentError, NonFiniteError, RunTooLargeError, ShapeError

__all__ = ["all_finite", "all_finite_nonnegative", "real_array", "split_mask", "remask", "agree", "agree_states", "fit", "batch_shape", "whole_number",
           "positive_number", "choice", "nonnegative_gains", "finite_result", "check_singular_tol", "available_memory",
           "run_bytes", "log_rows", "check_run_size", "check_controller_period", "simulation_arguments",
           "rig_arguments", "rig_run_arguments", "controller_arguments", "robot_arguments", "sign", "mode_pair", "MAX_STEPS",
           "MEMORY_BUDGET", "PERIOD_RTOL", "SINGULAR_TOL_MIN"]

#: The most steps a run may take: t = k dt stays exact in a double and k fits a C long.
MAX_STEPS = 2**53
#: Bytes a run may use for its log; None: the memory the machine has available now.
MEMORY_BUDGET: int | None = None
#: A controller period and the board's agree when they differ by less than this (relative).
PERIOD_RTOL = 1e-9

#: Default of the optional checks' arguments: "not given" (None is a value, and refused).
_MISSING = object()

_NUMERIC_KINDS = "fiu"  # float, signed and unsigned int (booleans are not numbers here)


def _kind_error(name, what, arr, value):
    if arr.dtype.kind == "c":
        return ArgumentError(name, f"{name} must be real ({what}), got complex values (dtype {arr.dtype}); "
                                   "pass the real part explicitly if that is what is meant")
    if arr.dtype.kind == "b":
        return ArgumentError(name, f"{name} must be numbers ({what}), got booleans {_short(value)}")
    return ArgumentError(name, f"{name} must be an array of numbers ({what}), got {_short(value)}")


#: Arrays of at most this many entries are checked entry by entry in Python (a few hundred ns)
#: rather than by NumPy reductions (a few us each, mostly call overhead): the same verdicts.
_SMALL = 16


def all_finite(arr: np.ndarray) -> bool:
    """Every entry of a float64 array finite."""
    if arr.size <= _SMALL:
        return all(map(math.isfinite, arr.ravel().tolist()))
    return bool(np.isfinite(arr).all())


def all_finite_nonnegative(arr: np.ndarray) -> bool:
    """Every entry of a float64 array finite and >= 0 (-0.0 counts as 0)."""
    if arr.size <= _SMALL:
        values = arr.ravel().tolist()
        return all(map(math.isfinite, values)) and (not values or min(values) >= 0)
    return bool(np.isfinite(arr).all()) and not np.any(arr < 0)


def _short(value) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


def real_array(value, name: str, what: str, size: int | None = None, finite: bool = True) -> np.ndarray:
    """``value`` as a float64 array, refused by name unless real, finite and of shape (..., size).

    A masked array with masked entries is refused (its fill values are not states): see
    :func:`split_mask` for the calls that carry masks through.
    """
    if isinstance(value, np.ma.MaskedArray) and np.ma.getmaskarray(value).any():
        n = int(np.count_nonzero(np.ma.getmaskarray(value)))
        raise ArgumentError(name, f"{name} has {n} masked entries ({what}): a masked result (for example of "
                                  "inverse_kinematics(..., masked=True)) is not a state; pass only the unmasked "
                                  "states, or call with masked=True to keep them masked")
    try:
        arr = np.asarray(value)
    except Exception:  # ragged lists and the like
        raise ArgumentError(name, f"{name} must be an array of numbers ({what}), got {_short(value)}") from None
    if arr.dtype.kind not in _NUMERIC_KINDS:
        if arr.dtype.kind != "O":
            raise _kind_error(name, what, arr, value)
        items = arr.ravel()
        if any(isinstance(v, (complex, np.complexfloating)) for v in items):
            raise _kind_error(name, what, np.asarray(0j), value)
        if not all(isinstance(v, numbers.Real) and not isinstance(v, (bool, np.bool_)) for v in items):
            raise _kind_error(name, what, arr, value)
        arr = arr.astype(np.float64)
    arr = np.asarray(arr, dtype=np.float64)
    if size is not None and (arr.ndim == 0 or arr.shape[-1] != size):
        raise ArgumentError(name, f"{name} must have shape (..., {size}) ({what}), got shape {arr.shape}")
    if finite and not all_finite(arr):
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise ArgumentError(name, f"{name} must be finite ({what}); got {arr[bad]} at index {bad}")
    return arr


def split_mask(value, name: str, what: str, size: int):
    """(states, per-state mask or None) for a call that keeps masked states masked.

    Masked entries are replaced by 0 (any finite number would do: their results are masked
    again by :func:`remask`); a state is masked when any of its entries is."""
    if not (isinstance(value, np.ma.MaskedArray) and np.ma.getmaskarray(value).any()):
        return real_array(value, name, what, size), None
    mask = np.ma.getmaskarray(value)
    data = real_array(np.where(mask, 0.0, np.ma.getdata(value)), name, what, size)
    return data, np.broadcast_to(mask, data.shape).any(axis=-1)


def remask(result, state_mask):
    """``result`` (a masked array over the same batch) with the states of ``state_mask`` masked too."""
    if state_mask is None:
        return result
    extra = state_mask.reshape(state_mask.shape + (1,) * (np.ndim(result) - state_mask.ndim))
    mask = np.ma.getmaskarray(result) | np.broadcast_to(extra, np.shape(result))
    return np.ma.masked_array(np.where(mask, 0.0, np.ma.getdata(result)), mask=mask)


def _shape_list(shapes: dict) -> str:
    return ", ".join(f"{k} {tuple(v)}" for k, v in shapes.items())


def agree(target: tuple | None = None, target_name: str = "", **arrays) -> tuple:
    """The common shape of ``arrays`` (name -> array or shape), refused by name when they do not broadcast.

    With ``target`` (a full shape, batch + entries), every array must broadcast *to* it
    exactly; ``target_name`` says whose shape that is (e.g. "the rig's batch (3,)").
    """
    shapes = {k: v if isinstance(v, tuple) else v.shape if type(v) is np.ndarray else tuple(np.shape(v))
              for k, v in arrays.items() if v is not None}
    if target is not None and all(s == target for s in shapes.values()):
        return tuple(target)  # each already the target's shape (the common case): nothing to broadcast
    if target is None and shapes:
        first = next(iter(shapes.values()))
        if all(s == first for s in shapes.values()):
            return first
    if target is not None:
        bad = {}
        for k, s in shapes.items():
            try:
                if np.broadcast_shapes(s, target) != tuple(target):
                    bad[k] = s
            except ValueError:
                bad[k] = s
        if bad:
            verb = "does not fit" if len(bad) == 1 else "do not fit"
            raise ShapeError(bad, f"{_shape_list(bad)} {verb} {target_name}: the shape must broadcast to "
                                  f"{tuple(target)}")
        return tuple(target)
    try:
        return np.broadcast_shapes(*shapes.values())
    except ValueError:
        raise ShapeError(shapes, f"the batch shapes of {_shape_list(shapes)} do not agree: they must be equal "
                                 "or broadcast (a batch axis of length 1, or a missing leading axis)") from None


def batch_shape(batch, name: str = "batch", minimum: int = 1) -> tuple:
    """A batch shape: a tuple of whole numbers >= ``minimum`` (not 2.5, not True)."""
    if isinstance(batch, (str, bytes)) or not hasattr(batch, "__iter__"):
        raise ArgumentError(name, f"{name} must be a tuple of sizes, e.g. (3,) or () for one, got {_short(batch)}")
    out = []
    for b in batch:
        if isinstance(b, (bool, np.bool_)) or not isinstance(b, (int, np.integer, float, np.floating)) \
                or not float(b).is_integer() or b < minimum:
            raise ArgumentError(name, f"{name} must be a tuple of whole numbers >= {minimum}, got {_short(batch)}")
        out.append(int(b))
    return tuple(out)


def whole_number(value, name: str, minimum: int = 1, maximum: int | None = None) -> int:
    """A whole number in [minimum, maximum] (an int or an integral float; never a bool)."""
    ok = (not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, np.integer, float, np.floating))
          and math.isfinite(value) and float(value).is_integer() and value >= minimum
          and (maximum is None or value <= maximum))
    if not ok:
        upper = "" if maximum is None else f" and <= {maximum:.4g}"
        raise ArgumentError(name, f"{name} must be a whole number >= {minimum}{upper}, got {_short(value)}")
    return int(value)


def positive_number(value, name: str, unit: str, allow_zero: bool = False) -> float:
    """A finite real number > 0 (>= 0 with ``allow_zero``) in ``unit``."""
    ok = (not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, np.integer, float, np.floating))
          and math.isfinite(value) and (value >= 0 if allow_zero else value > 0))
    if not ok:
        sign = ">= 0" if allow_zero else "> 0"
        raise ArgumentError(name, f"{name} must be a finite number {sign} ({unit}), got {_short(value)}")
    return float(value)


def nonnegative_gains(what: str, **gains) -> tuple:
    """Gains (name -> scalar or (..., 2) array) as float64 arrays: real, finite, >= 0, batch
    shapes that agree. Returns them in the order given."""
    out = []
    for name, g in gains.items():
        arr = real_array(g, name, what, finite=False)
        if arr.ndim and arr.shape[-1] not in (1, 2):
            raise ArgumentError(name, f"{name} must be a scalar or of shape (..., 2) ({what}), got shape {arr.shape}")
        if not all_finite_nonnegative(arr):
            raise ArgumentError(name, f"{name} must be finite and >= 0 ({what}), got "
                                      f"{arr.tolist() if arr.size < 7 else arr}")
        out.append(arr)
    agree(**dict(zip(gains, out)))
    return tuple(out)


# --- memory of a run ------------------------------------------------------------------------

def available_memory() -> int:
    """Bytes a run may use: MEMORY_BUDGET when set, else the memory available now
    (MemAvailable of /proc/meminfo, else free pages; 4 GiB when neither can be read)."""
    if MEMORY_BUDGET is not None:
        return int(MEMORY_BUDGET)
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 4 * 2**30


def _free_bytes() -> int:
    """Free memory now (free pages, a lower bound of MemAvailable; 0 when it cannot be read)."""
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 0


def log_rows(steps, log_every: int = 1) -> float:
    """Rows of a log that keeps every ``log_every``-th of ``steps`` steps, the first and the last
    (a float: ``steps`` may be far beyond what a list could count)."""
    return math.floor(steps / log_every) + 2 if steps % log_every else math.floor(steps / log_every) + 1


def run_bytes(rows, batch: tuple, arrays: int) -> float:
    """Bytes of a run's log: ``rows`` samples of a time (8 bytes) and ``arrays`` float64
    arrays of shape batch + (2,) -- the one estimate every entry point uses."""
    runs = math.prod(batch) if batch else 1
    return float(rows) * (8.0 + arrays * runs * 2 * 8.0)


def _bytes(n: float) -> str:
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} B"


def check_run_size(caller: str, rows, batch: tuple, arrays: int, advice: str, argument: str = "duration",
                   steps=None, noun: str = "the log of this run") -> None:
    """Refuse (RunTooLargeError) a run whose log of ``rows`` samples would not fit in memory.

    ``advice`` says what to change; with ``steps`` (a log that can be decimated) the
    smallest log_every that fits is added to it."""
    if not math.isfinite(rows) or rows - 1 > MAX_STEPS:
        raise RunTooLargeError(argument, math.inf, available_memory(),
                               f"{caller}: {rows:.4g} samples is beyond what a run can take "
                               f"(at most {MAX_STEPS:.4g} steps); {advice}")
    need = run_bytes(rows, batch, arrays)
    if MEMORY_BUDGET is None and need <= _free_bytes():
        return  # free pages alone hold it (free <= MemAvailable): no read of /proc/meminfo (~0.1 ms a run)
    have = available_memory()
    if need > have:
        runs = math.prod(batch) if batch else 1
        max_rows = int(have // run_bytes(1, batch, arrays))
        if max_rows < 2:
            hint = "" if rows == 1 else f" (two samples of this batch alone need {_bytes(run_bytes(2, batch, arrays))}: split the batch)"
        elif steps is not None:
            # A log of steps with log_every k has ceil(steps / k) + 1 rows: the smallest k that fits.
            k = math.ceil(steps / (max_rows - 1))
            hint = f" (log_every >= {k:.0f} fits)"
        else:
            hint = ""
        raise RunTooLargeError(argument, need, have,
                               f"{caller}: {noun} needs {_bytes(need)} ({rows:.6g} samples x {runs} "
                               f"run{'s' if runs != 1 else ''} x {arrays} arrays of 2 doubles), more than the "
                               f"{_bytes(have)} of memory available; {advice}{hint}")


# --- one meaning in every engine, values ---------------------------------------------------

def _is_a(obj, module: str, name: str) -> bool:
    """isinstance(obj, module.name) without importing the module: validation sits below the
    rig, the robot and the controllers, which all import it (no import circle)."""
    cls = type(obj)
    if cls.__name__ == name and cls.__module__ == module:  # the class itself (the common case)
        return True
    return any(c.__name__ == name and c.__module__ == module for c in cls.__mro__)


def check_controller_period(controller, sample_rate: float) -> None:
    """A :class:`PID` runs once per board sample: its period ``dt`` must be the board's, in
    every engine (the generated loop steps it at the board's period, the NumPy reference
    with its own dt: another period would mean two different laws)."""
    # Duck-typed (a controller with a fixed period ``dt``): importing control here would
    # close an import circle (control -> robot -> validation).
    if not (_is_a(controller, "fivebar.runtime.control", "PID") or _is_a(controller, "fivebar.runtime.control", "Registered")):
        return
    dt = controller.dt
    period = 1.0 / sample_rate
    if abs(dt - period) > PERIOD_RTOL * period:
        raise ArgumentError("dt", f"the controller's period dt = {dt:g} s is not the rig's sample period "
                                  f"{period:g} s ({sample_rate:g} Hz): the controller runs once per board sample; "
                                  f"make it with dt=1/rig.sample_rate, or the rig with sample_rate={1.0 / dt:g}")


def agree_states(array_inputs, arrays) -> tuple:
    """The batch shape of a generated function's per-state ``arrays``, named as its
    ``ARRAY_INPUTS`` (name, size) list names them (p excluded)."""
    names = [n for n, _ in array_inputs if n != "p"]
    try:
        return np.broadcast_shapes(*(a.shape[:-1] for a in arrays))
    except ValueError:
        shapes = {n: a.shape for n, a in zip(names, arrays)}
        raise ShapeError(shapes, f"the batch shapes of {_shape_list(shapes)} do not agree: they must be equal "
                                 "or broadcast (a batch axis of length 1, or a missing leading axis)") from None


def finite_result(result, primary, detail: str) -> None:
    """NonFiniteError for the first state (of ``primary``, (..., n)) whose result is not finite."""
    res = np.asarray(result)
    if np.isfinite(res).all():
        return
    bad = ~np.isfinite(res)
    first = tuple(int(i) for i in np.argwhere(bad)[0]) if res.ndim else ()
    prim = np.asarray(primary, float)
    config = np.broadcast_to(prim, res.shape + prim.shape[-1:])[first] if prim.ndim else prim
    raise NonFiniteError(config, first, int(np.count_nonzero(bad)), detail)


#: The smallest singular_tol. Near the singularity the backends' results differ by one-ulp
#: differences of their sin/cos, amplified by the reduced inertia's condition number (~1/sin^2):
#: measured, 2e-8 relative at |sin| = 2e-4, 4e-7 at 1.3e-5, 3e-6 at 3e-6, 1e-3 at 2e-7. At
#: |sin| >= 1e-5 they agree to 3e-5 relative at worst (tests/test_adversarial_api.py); below,
#: they would not agree in the fourth digit, so the tolerance is refused there.
from fivebar.contract import SINGULAR_TOL_MIN  # noqa: E402  (one floor, shared with the MATLAB code)


def check_singular_tol(value) -> float:
    """singular_tol in [SINGULAR_TOL_MIN, 1) (the same refusal for every backend)."""
    ok = (not isinstance(value, (bool, np.bool_)) and isinstance(value, (int, np.integer, float, np.floating))
          and SINGULAR_TOL_MIN <= value < 1)
    if not ok:
        raise ArgumentError("singular_tol", f"singular_tol must be in [{SINGULAR_TOL_MIN:g}, 1) "
                                            f"(|sin(angle between links 13 and 23)| refused as singular), got "
                                            f"{_short(value)}: below {SINGULAR_TOL_MIN:g} the model's rounding "
                                            "error near the singularity (growing as 1/sin^2) would make the C and "
                                            "NumPy engines disagree")
    return float(value)


# --- the entry points' checks, one call at the top of each ------------------------------------

def fit(value, target: tuple, name: str, what: str, whose: str, finite: bool = True, size=None) -> np.ndarray:
    """``value`` as a real array that broadcasts to ``target`` (ShapeError naming ``whose`` shape)."""
    arr = real_array(value, name, what, size, finite=finite)
    agree(target, whose, **{name: arr.shape})
    return arr


def simulation_arguments(caller: str, q0, qd0=_MISSING, torque=None, setpoint=_MISSING, gains=_MISSING, dt=None,
                         steps=None, duration=None, log_every=1, method=_MISSING) -> tuple:
    """Everything rk4 and ideal_pid are given, checked before any work: real finite states
    and gains whose batch shapes agree (named), a positive step, a whole number of steps (or
    a duration), log_every a whole number >= 1, and a log that fits in memory. Returns the
    state shape."""
    if method is not _MISSING:
        choice(method, "method", ("rk4", "solve_ivp"))
    shapes = {"q0": real_array(q0, "q0", "initial active angles in rad", 2).shape}
    if qd0 is not _MISSING:
        shapes["qd0"] = real_array(qd0, "qd0", "initial active rates in rad/s", 2).shape
    if setpoint is not _MISSING:
        shapes["setpoint"] = real_array(setpoint, "setpoint", "joint set-point in rad", 2).shape
    if torque is not None and not callable(torque):
        shapes["torque"] = real_array(torque, "torque", "active joint torques in N m").shape
    if gains is not _MISSING:
        try:
            kp, ki, kd = gains
        except (TypeError, ValueError):
            raise ArgumentError("gains", f"gains must be (kp, ki, kd), each (..., 2), got {_short(gains)}") from None
        for name, g in zip(("kp", "ki", "kd"), nonnegative_gains("gains, motor side", kp=kp, ki=ki, kd=kd)):
            if g.ndim == 0 or g.shape[-1] != 2:
                raise ArgumentError(name, f"{name} must be of shape (..., 2) (gains, motor side), got shape {g.shape}")
            shapes[name] = g.shape
    shape = agree(**shapes)
    dt = positive_number(dt, "dt", "s")
    log_every = whole_number(log_every, "log_every", 1, MAX_STEPS)
    if duration is not None:
        duration = positive_number(duration, "duration", "s", allow_zero=True)
        steps, argument = duration / dt, "duration"
        if not steps <= MAX_STEPS:
            raise RunTooLargeError("duration", math.inf, available_memory(),
                                   f"{caller}: duration / dt = {steps:.4g} steps is beyond what a run can take "
                                   f"(at most {MAX_STEPS:.4g}); take a larger dt or a shorter duration")
        steps = round(steps)
    else:
        steps, argument = whole_number(steps, "steps", 0, MAX_STEPS), "steps"
    check_run_size(caller, log_rows(steps, log_every), shape[:-1], 4,
                   "log less often (log_every), run shorter, or split the batch", argument, steps=steps)
    return shape


def choice(value, name: str, options: tuple):
    """``value`` when it is one of ``options`` (strings), else ArgumentError listing them."""
    if not (isinstance(value, str) and value in options):
        raise ArgumentError(name, f"{name} must be one of {', '.join(options)}, got {_short(value)}")
    return value


def rig_arguments(batch, robot=None, q0=None, drive="thesis", engine="auto", encoder_side="joint", substeps=2,
                  sample_rate=None, counts_per_rev=None, stop_margin=0.05, **per_rig) -> tuple:
    """Rig(...)'s arguments: the batch (whole sizes >= 1, a state that fits in memory), q0
    (finite angles) and everything given per rig (friction, rotor inertia: finite, >= 0),
    which must broadcast to batch + (2,); the options by name. Returns the batch."""
    batch = batch_shape(batch)
    check_run_size("Rig", 1, batch, 16, "make the batch smaller", "batch", noun="the state of this batch of rigs")
    target = batch + (2,)
    whose = f"the rig's batch {batch}"
    if q0 is not None:
        fit(q0, target, "q0", "start pose, active angles in rad", whose, size=2)
    for name, value in per_rig.items():
        if value is not None:
            arr = fit(value, target, name, "per rig and joint", whose, finite=False)
            if not all_finite_nonnegative(arr):
                raise ArgumentError(name, f"{name} must be finite and >= 0 (per rig and joint), got {_short(value)}")
    choice(drive, "drive", ("thesis", "voltpaq"))
    choice(engine, "engine", ("auto", "c", "numpy"))
    choice(encoder_side, "encoder_side", ("joint", "motor"))
    whole_number(substeps, "substeps", 1, 10**6)
    if sample_rate is not None:
        positive_number(sample_rate, "sample_rate", "Hz")
    if counts_per_rev is not None:
        whole_number(counts_per_rev, "counts_per_rev", 1, 2**53)
    low = getattr(robot, "singular_tol", 0.0)
    ok = (not isinstance(stop_margin, (bool, np.bool_)) and isinstance(stop_margin, numbers.Real)
          and low <= stop_margin < 1)
    if not ok:
        raise ArgumentError("stop_margin", f"stop_margin must be in [singular_tol, 1) = [{low:g}, 1) (|sin| of the "
                                           f"stop before the singularity), got {_short(stop_margin)}")
    stiction, coulomb = per_rig.get("stiction"), per_rig.get("coulomb")
    if stiction is not None and robot is not None:
        floor = np.asarray(robot.parameters.coulomb if coulomb is None else coulomb, float)
        # Both fit the target: compared as they broadcast, the same pairs as at the target's shape.
        if np.asarray(np.asarray(stiction, float) < floor).any():
            raise ArgumentError("stiction", f"stiction (breakaway torque) must be >= coulomb for every joint, got "
                                            f"stiction {_short(stiction)} and coulomb {_short(floor.tolist())} N m")
    return batch


def rig_run_arguments(rig, controller, setpoint, duration, velocity_cutoff=50.0, log_every=1) -> None:
    """run_on_rig(...)'s set-point (constant or one row per sample) and controller gains
    against the rig's batch, the controller's period against the board's, and the log's size."""
    if not _is_a(rig, "fivebar.runtime.rig", "Rig"):
        raise ArgumentError("rig", f"rig must be a fivebar Rig, got {type(rig).__name__}")
    if not (hasattr(controller, "volts") and callable(controller.volts)):
        raise ArgumentError("controller", "controller must have a volts(setpoint, q[, qd]) method (PID, ModelBased "
                                          f"or your own), got {type(controller).__name__}")
    shape = tuple(rig.batch) + (2,)
    duration = positive_number(duration, "duration", "s", allow_zero=True)
    positive_number(velocity_cutoff, "velocity_cutoff", "Hz")
    sp = real_array(setpoint, "setpoint", "joint set-point in rad", 2)
    if not (sp.shape == shape or sp.ndim < len(shape) + 1):
        agree((sp.shape[0],) + shape, f"a set-point series (n_samples + 1,) + {shape} of the rig's batch {rig.batch}",
              setpoint=sp.shape)
    else:
        agree(shape, f"the rig's batch {rig.batch} (or a series (n_samples + 1,) + {shape})", setpoint=sp.shape)
    for name in ("kp", "ki", "kd", "reflected"):
        g = getattr(controller, name, None)
        if isinstance(g, np.ndarray) and g.shape != shape:
            agree(shape, f"the rig's batch {rig.batch}", **{f"controller.{name}": g.shape})
    if _is_a(controller, "fivebar.runtime.control", "Registered"):
        controller.sampled_rows(shape)  # its per-sample inputs' rows (the feed-forward) against the batch
    check_controller_period(controller, rig.sample_rate)
    steps = duration * rig.sample_rate
    if not steps <= MAX_STEPS:
        raise RunTooLargeError("duration", math.inf, available_memory(),
                               f"run_on_rig: {steps:.4g} samples is beyond what a run can take; run shorter")
    log_every = whole_number(log_every, "log_every", 1, MAX_STEPS)
    check_run_size("run_on_rig", log_rows(round(steps), log_every), tuple(rig.batch), 4,
                   "log less often (log_every), shorten the run (duration), or split the batch into smaller rigs",
                   steps=round(steps))


def controller_arguments(what: str, robot=None, dt=_MISSING, mode=_MISSING, **named) -> None:
    """A controller's constructor arguments: gains (``kp``, ``ki``, ``kd``) finite and >= 0
    with agreeing batch shapes; the period and drive constants positive and finite; a Robot."""
    if robot is not None:
        if not _is_a(robot, "fivebar.runtime.robot", "Robot"):
            raise ArgumentError("robot", f"robot must be a fivebar Robot, got {type(robot).__name__}")
    if mode is not _MISSING:
        choice(mode, "mode", ("pd+g", "computed-torque"))
    gains = {k: v for k, v in named.items() if k in ("kp", "ki", "kd")}
    nonnegative_gains(what, **gains)
    if dt is not _MISSING:
        positive_number(dt, "dt", "s")
    for name, unit in (("torque_to_voltage", "V per N m"), ("v_limit", "V"), ("gear_ratio", "joint turns per motor turn"),
                       ("derivative_cutoff", "Hz")):
        if named.get(name) is not None:
            positive_number(named[name], name, unit)
    if "rotor_inertia_reflected" in named:
        nonnegative_gains("kg m^2, joint side", rotor_inertia_reflected=named["rotor_inertia_reflected"])


def sign(value, name: str) -> int:
    """A mode: +1 or -1 (an int or an integral float; not True)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real) or value not in (1, -1):
        raise ArgumentError(name, f"{name} must be +1 or -1, got {_short(value)}")
    return int(value)


def mode_pair(value, name: str) -> tuple:
    """A pair of modes, each +1 or -1 (a working mode)."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__len__") or len(value) != 2:
        raise ArgumentError(name, f"{name} must be a pair of signs (+1 or -1), got {_short(value)}")
    return (sign(value[0], f"{name}[0]"), sign(value[1], f"{name}[1]"))


def robot_arguments(backend, model, assembly, working_mode, singular_tol) -> None:
    """Robot(...)'s options by name: the backend, the model variant's name, the modes (+1 or
    -1) and singular_tol (see check_singular_tol)."""
    choice(backend, "backend", ("auto", "c", "numpy"))
    if not isinstance(model, str):
        raise ArgumentError("model", f"model must be the name of a model variant ('physical', 'thesis'), got {_short(model)}")
    if assembly is not None:
        sign(assembly, "assembly")
    if working_mode is not None:
        mode_pair(working_mode, "working_mode")
    check_singular_tol(singular_tol)
