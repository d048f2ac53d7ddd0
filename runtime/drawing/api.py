"""Drawing a DXF file with the five-bar: the Python API behind ``fivebar draw``.

    from fivebar.runtime.drawing import draw
    result = draw("examples/drawings/flower.dxf", out="out/flower")   # read, fit, plan, draw
    result.summary["max_tracking_error_mm"]

Steps (each its own module): :mod:`.dxf` reads and flattens with ezdxf, :mod:`.fit` finds
the largest scale at which the whole tool path is usable, :mod:`.trajectory` plans the
time law, the joint set-points and the drive check, :mod:`.client` streams the set-points
through the (emulated) HIL board, :mod:`.evaluate` measures the traced path against the
drawing, :mod:`.preview` draws the figures.

Outputs in ``out`` (written into a temporary folder beside it, moved in at the end: a
failed run leaves nothing half-written): ``summary.json``, ``trace.csv``
(t, x_target, y_target, x, y, pen; SI), ``drawing.png``, ``drawing.gif``.
"""
from __future__ import annotations

import csv
import json
import os
import shutil
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .defaults import DEFAULT_TOLERANCE
from .dxf import DrawingError, DrawingWarning, flatten, order_strokes, read_dxf
from .fit import board_joint_limits, DEFAULT_CONDITIONING, Transform, fit_drawing
from .trajectory import Limits, plan as make_plan

__all__ = ["DrawResult", "DrawingRunError", "prepare", "draw", "DEFAULT_TOLERANCE", "SUMMARY_KEYS", "TRACE_COLUMNS"]

TRACE_COLUMNS = ("t", "x_target", "y_target", "x", "y", "pen")
SUMMARY_KEYS = ("transform", "max_tracking_error_mm", "rms_tracking_error_mm", "duration_s", "path_length_m", "limits")


class DrawingRunError(DrawingError):
    """The rig or the board stopped mid-drawing; ``result`` holds (and ``out`` has) the trace so far."""

    def __init__(self, message, result):
        super().__init__(message)
        self.result = result


@dataclass
class DrawResult:
    """A drawing run: the placed strokes (m), the transform, the plan, the trace and the summary."""

    strokes_m: list
    transform: Transform
    plan: object
    trace: object
    traced_xy: np.ndarray
    errors: np.ndarray
    summary: dict
    out: Path | None = None


def _path_with_travels(strokes):
    return np.concatenate(strokes)


def _length(poly):
    return float(np.hypot(*np.diff(poly, axis=0).T).sum()) if len(poly) > 1 else 0.0


def _scale_m_per_unit(drawing, scale, true_size):
    """The requested scale in m per drawing unit, or None to fit."""
    if true_size:
        if drawing.unit_to_m is None:
            raise DrawingError(f"{drawing.source}: the drawing is unitless ($INSUNITS = {drawing.insunits}): it has "
                               "no true size; give --scale")
        return drawing.unit_to_m
    if scale is None:
        return None
    if not (np.isfinite(scale) and scale > 0):
        raise DrawingError(f"scale must be a number > 0, got {scale!r}")
    return float(scale) * (drawing.unit_to_m if drawing.unit_to_m is not None else 1e-3)


def prepare(dxf_path, robot, tolerance=DEFAULT_TOLERANCE, min_conditioning=DEFAULT_CONDITIONING, rotation=0.0,
            scale=None, true_size=False, sheet=True):
    """Read, flatten at ``tolerance`` (m, at the final size), order and fit a DXF drawing.

    ``scale``: size factor (1 = true size from $INSUNITS; unitless drawings are taken in
    millimetres); ``true_size``: the same as scale 1 but refused for unitless drawings;
    neither: the largest scale that fits. ``sheet``: keep the drawing's convex hull usable
    too (see :func:`fit_drawing`). Returns (drawing, strokes_m, transform, fit info).
    """
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise DrawingError(f"chord tolerance must be > 0 m, got {tolerance!r}")
    drawing = read_dxf(dxf_path)
    requested = _scale_m_per_unit(drawing, scale, true_size)
    # Flatten at the tolerance divided by the scale; the fit's scale depends a little on
    # the flattening, so iterate until the flattening is at least as fine as asked.
    s_flat = requested
    if s_flat is None or rotation == "auto":
        rough = order_strokes(flatten(drawing, drawing.extent * 1e-3))
        rough_fit = fit_drawing(robot, _path_with_travels(rough), min_conditioning, rotation, sheet=sheet)[0]
        rotation = rough_fit.rotation_rad  # "auto" is decided once, on the rough flattening
        s_flat = s_flat or rough_fit.scale
    for _ in range(4):
        strokes = order_strokes(flatten(drawing, tolerance / s_flat))
        tr, info = fit_drawing(robot, _path_with_travels(strokes), min_conditioning, rotation, scale=requested,
                               sheet=sheet)
        if requested is not None or tr.scale <= s_flat * 1.0005:
            break
        s_flat = tr.scale
    info["chord_tolerance_m"] = float(tolerance * tr.scale / s_flat)
    strokes_m = [tr.apply(s) for s in strokes]
    return drawing, strokes_m, tr, info


def _check_out(out: Path) -> Path:
    out = Path(out)
    parent = out.parent if str(out.parent) else Path(".")
    if out.exists() and not out.is_dir():
        raise DrawingError(f"--out {out}: exists and is not a folder")
    try:
        parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=parent))
        mask = os.umask(0)  # mkdtemp makes 0700; the folder it becomes follows the umask, as mkdir's do
        os.umask(mask)
        os.chmod(tmp, 0o777 & ~mask)
    except OSError as exc:
        raise DrawingError(f"--out {out}: cannot write there ({exc.strerror or exc})") from None
    return tmp


def _commit(tmp: Path, out: Path):
    if not out.exists():
        os.replace(tmp, out)
        return
    for f in tmp.iterdir():
        os.replace(f, out / f.name)
    tmp.rmdir()


def draw(dxf_path, out=None, robot=None, speed=None, accel=None, controller="pid+ff", min_conditioning=DEFAULT_CONDITIONING,
         rotation=0.0, scale=None, true_size=False, tolerance=DEFAULT_TOLERANCE, gif=True, gif_frames=60,
         hil_module=None, sheet=True) -> DrawResult:
    """Read ``dxf_path``, fit it, plan it and draw it on the (emulated) rig; write ``out``.

    Parameters
    ----------
    speed, accel : float, optional
        Tool speed (m/s) and acceleration (m/s^2); :class:`Limits` defaults (25 mm/s,
        250 mm/s^2).
    controller : "pid+ff" | "pid" | "computed-torque" | None
        None: no rig, the kinematic preview only (the trace is the plan).
    min_conditioning : float
        Singularity margin (see :mod:`.fit`), default 0.25.
    rotation : float (rad) or "auto"
    scale : float, optional
        Size factor (1 = true size); default the largest that fits.
    tolerance : float
        Chord tolerance at the final size (m), default 0.05 mm.
    out : path, optional
        Folder for the outputs (created; files in it replaced only at the end).
    sheet : bool
        Keep the drawing's convex hull in the usable workspace too (default), so that it
        never encloses the base; False fits the path alone.

    Raises
    ------
    DrawingError
        Unreadable, empty or undrawable file; does not fit; the drive cannot follow;
        unwritable ``out``.
    """
    from ..robot import Robot
    wall0 = time.perf_counter()
    tmp = _check_out(Path(out)) if out is not None else None
    try:
        robot = robot or Robot.default()
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", DrawingWarning)
            drawing, strokes_m, tr, info = prepare(dxf_path, robot, tolerance, min_conditioning, rotation, scale,
                                                   true_size, sheet)
        for w in caught:
            warnings.warn(w.message, DrawingWarning, stacklevel=2)
        kw = {}
        if speed is not None:
            kw["speed"] = float(speed)
        if accel is not None:
            kw["accel"] = float(accel)
        try:
            limits = Limits(**kw)
        except ValueError as exc:
            raise DrawingError(str(exc)) from None
        plan = make_plan(robot, strokes_m, limits, min_conditioning=min_conditioning)
        print(f"fivebar: drawing: {len(strokes_m)} strokes planned, {plan.duration:.1f} s of robot time; "
              + ("previewing the plan..." if controller is None else "streaming it through the emulated board..."),
              file=sys.stderr, flush=True)
        if controller is None:
            from .client import Trace
            trace = Trace(t=plan.t.copy(), q=plan.q.copy(), volts=np.zeros_like(plan.q), controller="none (preview)")
        else:
            from .. import quarc
            from .client import stream
            if hil_module is None:
                quarc.configure(robot=robot)
            trace = stream(robot, plan, controller=controller, hil_module=hil_module)
        from .evaluate import tracking_errors
        traced_xy = robot.tool_position(trace.q)
        n = len(trace.t)
        errors, gaps = tracking_errors(strokes_m, traced_xy, plan.pen[:n], plan.stroke[:n])
        drawn = errors[~np.isnan(errors)]
        pen_len = float(sum(_length(s) for s in strokes_m))
        seg = np.hypot(*np.diff(plan.xy, axis=0).T)
        travel = float(seg[plan.pen[1:] == 0].sum())
        summary = {
            "transform": tr.as_dict(),
            "max_tracking_error_mm": float(drawn.max() * 1e3) if drawn.size else None,
            "rms_tracking_error_mm": float(np.sqrt(np.mean(drawn**2)) * 1e3) if drawn.size else None,
            "duration_s": float(plan.duration),
            "path_length_m": pen_len,
            "travel_length_m": travel,
            "limits": {"speed_m_s": plan.limits.speed, "accel_m_s2": plan.limits.accel,
                       "junction_deviation_m": plan.limits.junction_deviation,
                       "requested_speed_m_s": limits.speed, "requested_accel_m_s2": limits.accel,
                       "slowdown": plan.slowdown, "feedforward_headroom": plan.limits.headroom,
                       "dac_range_V": robot.parameters.dac_range, "min_conditioning": float(min_conditioning),
                       "chord_tolerance_m": info["chord_tolerance_m"],
                       "joint_limits_rad": [list(r) for r in board_joint_limits(robot)],
                       "sheet_in_workspace": bool(sheet)},
            "max_coverage_gap_mm": float(gaps.max() * 1e3),
            "controller": trace.controller,
            "largest_scale": info["largest_scale"],
            "strokes": len(strokes_m),
            "samples": int(n),
            "sample_rate_hz": float(1.0 / plan.dt),
            "max_feedforward_V": np.abs(plan.volts_ff).max(axis=0).tolist(),
            "rms_motor_torque_Nm": plan.rms_motor_torque.tolist(),
            "motor_nominal_torque_Nm": robot.parameters.motor_nominal_torque,
            "max_drive_V": np.abs(trace.volts).max(axis=0).tolist(),
            "notes": plan.notes + drawing.notes,
            "not_drawn": dict(drawing.skipped),
            "insunits": drawing.insunits,
            "source": str(dxf_path),
            "failure": trace.failure,
        }
        if tmp is not None:
            print(f"fivebar: drawing: traced in {time.perf_counter() - wall0:.1f} s; writing drawing.png"
                  + (" and the drawing.gif animation..." if gif else "..."), file=sys.stderr, flush=True)
            _write_outputs(tmp, robot, strokes_m, plan, trace, traced_xy, summary, min_conditioning, gif, gif_frames)
        summary["wall_time_s"] = time.perf_counter() - wall0
        if tmp is not None:
            (tmp / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
            _commit(tmp, Path(out))
            tmp = None
        result = DrawResult(strokes_m=strokes_m, transform=tr, plan=plan, trace=trace, traced_xy=traced_xy,
                            errors=errors, summary=summary, out=Path(out) if out is not None else None)
        if trace.failure:
            where = f" (the trace so far is in {out})" if out is not None else ""
            raise DrawingRunError(f"the drawing stopped: {trace.failure}{where}", result)
        return result
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)


def _write_outputs(folder, robot, strokes_m, plan, trace, traced_xy, summary, min_conditioning, gif, gif_frames):
    from .preview import save_animation, save_still
    n = len(trace.t)
    with open(folder / "trace.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(TRACE_COLUMNS)
        for k in range(n):
            w.writerow([f"{trace.t[k]:.6f}", f"{plan.xy[k, 0]:.9f}", f"{plan.xy[k, 1]:.9f}",
                        f"{traced_xy[k, 0]:.9f}", f"{traced_xy[k, 1]:.9f}", int(plan.pen[k])])
    if summary["max_tracking_error_mm"] is None:
        title = f"{Path(summary['source']).name}: nothing drawn ({summary['failure']})"
    else:
        title = (f"{Path(summary['source']).name}: max {summary['max_tracking_error_mm']:.2f} mm, "
                 f"rms {summary['rms_tracking_error_mm']:.2f} mm ({summary['controller']}), "
                 f"{summary['duration_s']:.1f} s")
    save_still(folder / "drawing.png", robot, strokes_m, plan, traced_xy, min_conditioning, title)
    if gif:
        save_animation(folder / "drawing.gif", robot, strokes_m, plan, trace.q, frames=gif_frames)
