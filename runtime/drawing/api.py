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
import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .defaults import DEFAULT_PEN_WIDTH, DEFAULT_TOLERANCE, TRACE_COLUMNS
from .dxf import DrawingError, DrawingWarning, flatten, read_dxf
from .fit import board_joint_limits, DEFAULT_CONDITIONING, Transform, fit_drawing
from .order import TWO_OPT_EVALUATIONS, apply_order, plan_order, plan_passes, travel_length
from .trajectory import Limits, plan as make_plan

__all__ = ["DrawResult", "DrawingRunError", "prepare", "draw", "DEFAULT_TOLERANCE", "SUMMARY_KEYS", "TRACE_COLUMNS"]

SUMMARY_KEYS = ("transform", "max_tracking_error_mm", "rms_tracking_error_mm", "duration_s", "path_length_m", "limits",
                "ordering")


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


def _hull_outline(pts):
    """The closed outline (k, 2) of the convex hull of ``pts`` (the points themselves when flat)."""
    from scipy.spatial import ConvexHull, QhullError
    try:
        v = pts[ConvexHull(pts).vertices]
    except (QhullError, ValueError):
        return pts
    return np.vstack([v, v[:1]])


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


@dataclass(frozen=True)
class Content:
    """What of the file is drawn, and how (see :func:`.dxf.read_dxf` and :func:`.dxf.flatten`).

    layers, exclude_layers : layer name patterns to draw / leave out (None: all)
    hidden_layers : also draw layers that are OFF, frozen or not plotted
    text : draw text in the single-stroke font
    fill : cover HATCH / SOLID / TRACE areas with parallel strokes ``pen_width`` apart
    pen_width : m at the final size (fill spacing, size of a POINT's dot), default 0.5 mm
    outlier_guard : leave out a few entities far from the rest (reported)
    crop : (x0, y0, x1, y1) drawing units, or None
    passes : None, "layer" or "color": order (and draw) each layer / colour as its own pass
    min_dash_period : m, a line type's pattern is stretched to at least this period at the final size
    """

    layers: tuple | None = None
    exclude_layers: tuple | None = None
    hidden_layers: bool = False
    text: bool = True
    fill: bool = False
    pen_width: float = DEFAULT_PEN_WIDTH
    outlier_guard: bool = True
    crop: tuple | None = None
    passes: str | None = None
    min_dash_period: float = 1e-3

    def __post_init__(self):
        if not (np.isfinite(self.pen_width) and self.pen_width > 0):
            raise DrawingError(f"pen width must be a number > 0 m, got {self.pen_width!r}")
        if self.passes not in (None, "layer", "color"):
            raise DrawingError(f"passes must be 'layer' or 'color', got {self.passes!r}")


def _dash_splitter(infos, scale, min_period):
    """split(index, points) cutting curves with a line type by their pattern (stretched to at least
    ``min_period`` m at ``scale`` m/unit), or None when no curve has one."""
    from .select import dash
    if not any(i.pattern for i in infos):
        return None, 0

    def pattern(i):
        pat = np.asarray(infos[i].pattern, float)
        period = pat.sum() * scale
        return pat * (min_period / period) if period < min_period else pat

    def split(i, pts):
        return dash(pts, pattern(i)) if infos[i].pattern else (pts,)

    return split, sum(1 for i in infos if i.pattern and sum(i.pattern) * scale < min_period)


def prepare(dxf_path, robot, tolerance=DEFAULT_TOLERANCE, min_conditioning=DEFAULT_CONDITIONING, rotation="best",
            scale=None, true_size=False, sheet=True, two_opt_evaluations=TWO_OPT_EVALUATIONS, start_q=None, progress=None,
            content: Content | None = None):
    """Read, flatten at ``tolerance`` (m, at the final size), order and fit a DXF drawing.

    ``scale``: size factor (1 = true size from $INSUNITS; unitless drawings are taken in
    millimetres); ``true_size``: the same as scale 1 but refused for unitless drawings;
    neither: the largest scale that fits. ``sheet``: keep the drawing's convex hull usable
    too (see :func:`fit_drawing`). The strokes are ordered once (:mod:`.order`: from the
    robot's start pose, ``start_q`` default the calibration pose, 2-opt bounded by
    ``two_opt_evaluations`` candidate moves: the same order on every run). ``content``: what is drawn (:class:`Content`). Returns (drawing,
    strokes_m, transform, fit info); the info holds ``ordering`` (travel in m as in the
    file, after nearest neighbour, after 2-opt; the passes).
    """
    if not (np.isfinite(tolerance) and tolerance > 0):
        raise DrawingError(f"chord tolerance must be > 0 m, got {tolerance!r}")
    content = content or Content()
    say = progress or (lambda msg: None)
    t0 = time.perf_counter()
    drawing = read_dxf(dxf_path, layers=content.layers, exclude_layers=content.exclude_layers,
                       hidden_layers=content.hidden_layers, text=content.text, outlier_guard=content.outlier_guard,
                       crop=content.crop)
    say(f"read {len(drawing.paths)} curves in {time.perf_counter() - t0:.1f} s")
    requested = _scale_m_per_unit(drawing, scale, true_size)
    start_q = robot.parameters.calibration_pose if start_q is None else start_q
    start_xy = robot.tool_position(np.asarray(start_q, float))

    def flat_at(s):
        return flatten(drawing, tolerance / s, pen_width=content.pen_width / s, fill=content.fill, with_info=True)

    # A rough flattening gives a first placement; that maps the robot's start point into
    # the drawing, from where the order is planned once. The fit's scale depends a little
    # on the flattening, so flatten again (keeping the order) until the flattening is at
    # least as fine as asked.
    s_rough = requested or (robot.parameters.a12 / drawing.extent)
    rough, _ = flatten(drawing, drawing.extent * 1e-3, pen_width=content.pen_width / s_rough,
                       fill=content.fill, with_info=True)
    if sheet:
        # The fit keeps the drawing's convex hull usable, and every stroke and straight
        # travel lies in it: the hull's outline places the drawing as its whole path would
        # (the fit after the ordering checks every point).
        rough_path = _hull_outline(np.concatenate([p for p, _ in rough]))
    else:
        steps0, _ = plan_order(rough, two_opt_evaluations=0)
        rough_path = _path_with_travels(apply_order(rough, steps0, 1e-6 * drawing.extent))
    rough_fit = fit_drawing(robot, rough_path, min_conditioning, rotation, scale=requested, sheet=sheet)[0]
    rotation = rough_fit.rotation_rad  # "auto" / "best" is decided once, on the rough flattening
    s_flat = requested or rough_fit.scale
    start_units = rough_fit.invert(start_xy)
    steps = passes = None
    for _ in range(4):
        flat, infos = flat_at(s_flat)
        if steps is None or len(flat) != n_ordered:  # (a curve degenerate at one flattening only)
            t1 = time.perf_counter()
            if content.passes:
                keys = [i.layer if content.passes == "layer" else i.color for i in infos]
                steps, ostats, passes = plan_passes(flat, keys, start_units, tolerance / s_flat,
                                                             two_opt_evaluations)
            else:
                steps, ostats = plan_order(flat, start=start_units, join_tol=tolerance / s_flat,
                                           two_opt_evaluations=two_opt_evaluations)
            n_ordered = len(flat)
            t_order = time.perf_counter() - t1
            say(f"ordered {len(flat)} curves into {ostats['strokes']} strokes in {t_order:.1f} s")
        split, n_stretched = _dash_splitter(infos, s_flat, content.min_dash_period)
        strokes = apply_order(flat, steps, tolerance / s_flat, split)
        tr, info = fit_drawing(robot, _path_with_travels(strokes), min_conditioning, rotation, scale=requested,
                               sheet=sheet)
        if requested is not None or tr.scale <= s_flat * 1.0005:
            break
        s_flat = tr.scale
    info["chord_tolerance_m"] = float(tolerance * tr.scale / s_flat)
    strokes_m = [tr.apply(s) for s in strokes]
    info["ordering"] = {
        "travel_file_order_m": ostats["travel_file_order"] * tr.scale,
        "travel_nearest_neighbour_m": ostats["travel_nearest_neighbour"] * tr.scale,
        "travel_planned_m": travel_length(strokes_m, start_xy),
        "curves": ostats["strokes_in"], "strokes": len(strokes_m), "two_opt_s": ostats["two_opt_s"],
        "two_opt_evaluations": ostats.get("two_opt_evaluations"),
        "wall_s": t_order,
    }
    if passes:
        info["ordering"]["passes"] = [{"key": p["key"], "curves": p["curves"]} for p in passes]
    if n_stretched:
        drawing.notes.append(f"{n_stretched} curves' line-type patterns were finer than "
                             f"{content.min_dash_period * 1e3:g} mm at the final size: stretched to it")
    say(f"fitted at {tr.scale:.4g} m/unit in {time.perf_counter() - t0:.1f} s")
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


#: Every file a run may write into ``out``: those this run did not write are removed from
#: it, so that no stale output of an earlier run (a GIF, a trace) is left beside new ones.
OUTPUT_FILES = ("summary.json", "trace.csv", "drawing.png", "drawing.gif", "strokes.npz")


def _commit(tmp: Path, out: Path):
    if not out.exists():
        os.replace(tmp, out)
        return
    written = {f.name for f in tmp.iterdir()}
    for f in tmp.iterdir():
        os.replace(f, out / f.name)
    for name in OUTPUT_FILES:
        if name not in written and (out / name).is_file():
            (out / name).unlink()
    tmp.rmdir()


def draw(dxf_path, out=None, robot=None, speed=None, accel=None, controller="pid+ff", min_conditioning=DEFAULT_CONDITIONING,
         rotation="best", scale=None, true_size=False, tolerance=DEFAULT_TOLERANCE, gif=True, gif_frames=60,
         hil_module=None, sheet=True, content: Content | None = None, progress=None, pen_lift=None,
         resume: bool = False, streamed: bool = True) -> DrawResult:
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
    rotation : float (rad), "auto" or "best"
        "best" (default): of 0/90/180/270 deg the one traced best (within 5 % of the largest
        fit, farthest from the singularities); "auto": the largest fit of 24 angles.
    scale : float, optional
        Size factor (1 = true size); default the largest that fits.
    tolerance : float
        Chord tolerance at the final size (m), default 0.05 mm.
    out : path, optional
        Folder for the outputs (created; files in it replaced only at the end).
    sheet : bool
        Keep the drawing's convex hull in the usable workspace too (default), so that it
        never encloses the base; False fits the path alone.
    content : Content, optional
        What of the file is drawn (layers, text, fills, pen width, outliers, crop, passes).
    progress : callable(str), optional
        Told what is happening (reading, ordering, fitting, streaming with its ETA; a
        message starting with a carriage return updates the last line).
    pen_lift : PenLift, optional
        A pen lift on a spare board output (:mod:`.pen`): raised on travel, its delay held
        at every pen change. Without one the travel moves are drawn too (the summary says so).
    resume : bool
        Go on with an interrupted run whose outputs are in ``out``: its planned strokes
        (``strokes.npz``) from the first one its summary does not count as completed.
    streamed : bool
        True (default): the plan is streamed and the trace written to a file, the tracking
        errors and trace.csv computed chunk by chunk (:mod:`.streamed`): the memory the run
        holds does not grow with its robot time; ``result.plan``, ``.trace``, ``.traced_xy``
        and ``.errors`` are memory-mapped. False: the whole plan and trace in memory (the
        same outputs; kept as the reference the streamed path is tested against).

    Raises
    ------
    DrawingError
        Unreadable, empty or undrawable file; does not fit; the drive cannot follow;
        unwritable ``out``.
    """
    from ..robot import Robot
    wall0 = time.perf_counter()
    tmp = _check_out(Path(out)) if out is not None else None
    scratch = None   # the streamed path's trace and columns (memory-mapped, removed at the end)
    try:
        robot = robot or Robot.default()
        resume_from = 0
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", DrawingWarning)
            if resume:
                drawing, strokes_m, tr, info, resume_from = _resume_state(dxf_path, out, content)
            else:
                drawing, strokes_m, tr, info = prepare(dxf_path, robot, tolerance, min_conditioning, rotation, scale,
                                                       true_size, sheet, progress=progress, content=content)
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
        if resume_from >= len(strokes_m):
            raise DrawingError(f"--resume: {out} holds a finished drawing ({resume_from} of {len(strokes_m)} strokes)")
        all_strokes = strokes_m
        strokes_m = strokes_m[resume_from:]
        plan = make_plan(robot, strokes_m, limits, min_conditioning=min_conditioning,
                         pen_delay=pen_lift.delay_s if pen_lift is not None else 0.0, streamed=streamed)
        if streamed:
            scratch = Path(tempfile.mkdtemp(prefix=".fivebar-draw.", dir=tmp.parent if tmp is not None else None))
        say = progress or (lambda msg: None)
        say(f"planned {plan.duration:.1f} s of robot time ({len(strokes_m)} strokes"
            + (f", resuming after {resume_from}" if resume_from else "") + ")")
        if controller is None:
            from .client import Trace
            if streamed:
                trace = _preview_trace(plan, scratch / "trace.bin")
            else:
                trace = Trace(t=plan.t.copy(), q=plan.q.copy(), volts=np.zeros_like(plan.q), controller="none (preview)")
        else:
            from .. import quarc
            from .client import stream
            if hil_module is None:
                quarc.configure(robot=robot)
            wall_s0 = time.perf_counter()

            def tick(k, n):
                el = time.perf_counter() - wall_s0
                eta = el * (n - k) / k
                bar = "#" * int(30 * k / n)
                say(f"\rdrawing [{bar:<30}] {100 * k / n:5.1f} % {k * plan.dt:7.1f} of {plan.duration:.1f} s, "
                    f"ETA {eta:5.1f} s")

            trace = stream(robot, plan, controller=controller, hil_module=hil_module, progress=tick,
                           pen_lift=pen_lift, trace_file=scratch / "trace.bin" if streamed else None)
            say(f"drew {trace.t[-1]:.1f} s of robot time in {time.perf_counter() - wall_s0:.1f} s")
        n = len(trace.t)
        if streamed:
            from .streamed import DrawnPlan, evaluate_streamed
            say("measuring the tracking errors" + (" and writing trace.csv" if tmp is not None else ""))
            ev = evaluate_streamed(robot, strokes_m, plan, trace, scratch,
                                   csv_path=tmp / "trace.csv" if tmp is not None else None)
            traced_xy, errors, gaps, travel = ev.traced_xy, ev.errors, ev.gaps, ev.travel
            max_err, rms_err = ev.max_error, ev.rms_error
            completed = ev.completed
            max_ff = plan.max_feedforward_volts_per_joint
            max_drive = ev.max_drive_volts
            plan = DrawnPlan(plan, ev)
        else:
            from .evaluate import tracking_errors
            traced_xy = robot.tool_position(trace.q)
            errors, gaps = tracking_errors(strokes_m, traced_xy, plan.pen[:n], plan.stroke[:n])
            drawn = errors[~np.isnan(errors)]
            seg = np.hypot(*np.diff(plan.xy, axis=0).T)
            travel = float(seg[plan.pen[1:] == 0].sum())
            max_err = float(drawn.max()) if drawn.size else None
            rms_err = float(np.sqrt(np.mean(drawn**2))) if drawn.size else None
            completed = _completed(plan, n)
            max_ff = np.abs(plan.volts_ff).max(axis=0)
            max_drive = np.abs(trace.volts).max(axis=0)
        pen_len = float(sum(_length(s) for s in strokes_m))
        summary = {
            "transform": tr.as_dict(),
            "max_tracking_error_mm": float(max_err * 1e3) if max_err is not None else None,
            "rms_tracking_error_mm": float(rms_err * 1e3) if rms_err is not None else None,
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
            "ordering": info["ordering"],
            "samples": int(n),
            "sample_rate_hz": float(1.0 / plan.dt),
            "max_feedforward_V": np.asarray(max_ff).tolist(),
            "rms_motor_torque_Nm": plan.rms_motor_torque.tolist(),
            "motor_nominal_torque_Nm": robot.parameters.motor_nominal_torque,
            "max_drive_V": np.asarray(max_drive).tolist(),
            "notes": plan.notes + drawing.notes,
            "not_drawn": dict(drawing.skipped),
            "layers_not_drawn": dict(drawing.layers_skipped),
            "outliers_not_drawn": dict(drawing.outliers),
            "hints": list(drawing.hints),
            "pen": ({"lift": pen_lift.as_dict(), "travel_drawn": False,
                     "note": f"pen lift on {pen_lift.kind} output {pen_lift.channel}: raised on travel, "
                             f"{pen_lift.delay_s:g} s held at each pen change"} if pen_lift is not None else
                    {"lift": None, "travel_drawn": True,
                     "note": "no pen lift configured: the travel moves are drawn too (pen 0 in trace.csv); "
                             "the ordering keeps them short"}),
            "resumed_from": int(resume_from),
            "completed_strokes": int(resume_from + completed),
            "total_strokes": len(all_strokes),
            "insunits": drawing.insunits,
            "source": str(dxf_path),
            "failure": trace.failure,
        }
        if tmp is not None:
            _save_strokes(tmp, all_strokes, tr, info, summary)
            say(f"traced in {time.perf_counter() - wall0:.1f} s; writing drawing.png"
                + (" and the drawing.gif animation" if gif else ""))
            _write_outputs(tmp, robot, strokes_m, plan, trace, traced_xy, summary, min_conditioning, gif, gif_frames,
                           plot=ev.plot if streamed else None)
        if streamed:
            _unlink_mapped([trace.path, *ev.files])  # the maps stay readable; nothing is left behind
        summary["wall_time_s"] = time.perf_counter() - wall0
        if tmp is not None:
            (tmp / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
            _commit(tmp, Path(out))
            tmp = None
        result = DrawResult(strokes_m=strokes_m, transform=tr, plan=plan, trace=trace, traced_xy=traced_xy,
                            errors=errors, summary=summary, out=Path(out) if out is not None else None)
        if trace.failure:
            where = f" (the trace so far is in {out})" if out is not None else ""
            done = summary["completed_strokes"]
            raise DrawingRunError(f"the drawing stopped: {trace.failure}{where}; {done} of {len(all_strokes)} "
                                  f"strokes completed: the same command with --resume draws the rest", result)
        return result
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        if scratch is not None:
            shutil.rmtree(scratch, ignore_errors=True)


def _save_strokes(folder, strokes_m, tr, info, summary):
    """strokes.npz: the planned strokes (m), the transform and the fit's details, for --resume."""
    meta = {"transform": tr.as_dict(), "info": {k: info[k] for k in ("chord_tolerance_m", "largest_scale", "ordering")},
            "source": summary["source"], "completed_strokes": summary["completed_strokes"]}
    lengths = np.array([len(s) for s in strokes_m], np.int64)
    np.savez_compressed(folder / "strokes.npz", points=np.concatenate(strokes_m), lengths=lengths,
                        meta=np.array(json.dumps(meta)))


def _resume_state(dxf_path, out, content):
    """(drawing, strokes_m, transform, info, completed strokes) of the interrupted run in ``out``."""
    if out is None:
        raise DrawingError("--resume needs --out: the folder of the interrupted run")
    try:
        data = np.load(Path(out) / "strokes.npz")
        meta = json.loads(str(data["meta"]))
        summary = json.loads((Path(out) / "summary.json").read_text())
    except (OSError, KeyError, ValueError) as exc:
        raise DrawingError(f"--resume: {out} holds no interrupted run to resume ({exc})") from None
    if Path(meta["source"]).resolve() != Path(dxf_path).resolve():
        raise DrawingError(f"--resume: {out} is a run of {meta['source']}, not of {dxf_path}")
    ends = np.cumsum(data["lengths"])
    strokes_m = np.split(data["points"], ends[:-1])
    drawing = read_dxf(dxf_path, **({} if content is None else dict(
        layers=content.layers, exclude_layers=content.exclude_layers, hidden_layers=content.hidden_layers,
        text=content.text, outlier_guard=content.outlier_guard, crop=content.crop)))
    t = meta["transform"]
    tr = Transform(t["scale"], t["rotation_rad"], tuple(t["offset_m"]))
    return drawing, strokes_m, tr, dict(meta["info"]), int(summary["completed_strokes"])


def _completed(plan, n_samples) -> int:
    """Strokes of the plan drawn to their end within the first ``n_samples`` samples."""
    st = plan.stroke
    if n_samples >= len(st):
        return int(st.max()) + 1 if (st >= 0).any() else 0
    last = np.full(int(st.max()) + 1, -1)
    drawn = st >= 0
    last[st[drawn]] = np.flatnonzero(drawn)          # the last sample of each stroke
    return int(np.count_nonzero((last >= 0) & (last < n_samples - 1)))


def _preview_trace(plan, path):
    """The kinematic preview's trace (the plan's set-points, no volts) of a streamed plan,
    written to ``path`` chunk by chunk and memory-mapped."""
    from .client import Trace
    with open(path, "wb") as fh:
        for k0, q, *_ in plan.chunks():
            rec = np.zeros((len(q), 5))
            rec[:, 0] = plan.dt * np.arange(k0, k0 + len(q))
            rec[:, 1:3] = q
            fh.write(rec.tobytes())
    rec = np.memmap(path, dtype=np.float64, mode="r", shape=(len(plan), 5))
    return Trace(t=rec[:, 0], q=rec[:, 1:3], volts=rec[:, 3:5], controller="none (preview)", path=Path(path))


def _unlink_mapped(paths):
    """Remove files that are memory-mapped (the maps stay valid where the system allows it)."""
    for p in paths:
        if p is None:
            continue
        try:
            os.unlink(p)
        except OSError:
            pass   # (a mapped file on Windows: removed with its folder at the end, or left in the temp dir)


class _Decimated:
    """The figures' samples of a plan's pen column (:mod:`.streamed`: every k-th) and its start pose."""

    def __init__(self, pen, q_start):
        self.pen, self.q = pen, np.asarray(q_start, float)[None]


def _write_outputs(folder, robot, strokes_m, plan, trace, traced_xy, summary, min_conditioning, gif, gif_frames,
                   plot=None):
    """trace.csv (unless ``plot`` is given: the streamed path wrote it), drawing.png and
    drawing.gif; ``plot``: the figures' samples of a streamed run (traced, q, pen)."""
    from .preview import save_animation, save_still
    n = len(trace.t)
    if plot is None:
        with open(folder / "trace.csv", "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(TRACE_COLUMNS)
            for k in range(n):
                w.writerow([f"{trace.t[k]:.6f}", f"{plan.xy[k, 0]:.9f}", f"{plan.xy[k, 1]:.9f}",
                            f"{traced_xy[k, 0]:.9f}", f"{traced_xy[k, 1]:.9f}", int(plan.pen[k])])
        q_plot = trace.q
    else:
        plan, traced_xy, q_plot = _Decimated(plot["pen"], plan.q_start), plot["traced"], plot["q"]
    if summary["max_tracking_error_mm"] is None:
        title = f"{Path(summary['source']).name}: nothing drawn ({summary['failure']})"
    else:
        title = (f"{Path(summary['source']).name}: max {summary['max_tracking_error_mm']:.2f} mm, "
                 f"rms {summary['rms_tracking_error_mm']:.2f} mm ({summary['controller']}), "
                 f"{summary['duration_s']:.1f} s")
    save_still(folder / "drawing.png", robot, strokes_m, plan, traced_xy, min_conditioning, title)
    if gif:
        save_animation(folder / "drawing.gif", robot, strokes_m, plan, q_plot, frames=gif_frames)
