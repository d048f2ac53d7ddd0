"""``fivebar draw FILE.dxf --out DIR``: millimetres and degrees here, SI inside.

The lead wires it into fivebar.runtime.cli with ``register(subparsers, common)``.
"""
from __future__ import annotations

import argparse
import math
import sys
import warnings
from pathlib import Path

__all__ = ["register", "cmd_draw", "main"]


def _rotation(text):
    if text in ("auto", "best"):
        return text
    try:
        return math.radians(float(text))
    except ValueError:
        raise argparse.ArgumentTypeError(f"rotation must be degrees, 'best' or 'auto', got {text!r}") from None


def _names(text):
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise argparse.ArgumentTypeError(f"expected comma-separated layer names, got {text!r}")
    return names


def _pen_lift(text):
    from .dxf import DrawingError
    from .pen import parse_pen_lift
    try:
        return parse_pen_lift(text)
    except DrawingError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _box(text):
    try:
        box = tuple(float(v) for v in text.split(","))
    except ValueError:
        box = ()
    if len(box) != 4 or not all(math.isfinite(v) for v in box) or box[2] <= box[0] or box[3] <= box[1]:
        raise argparse.ArgumentTypeError(f"crop must be X0,Y0,X1,Y1 (drawing units, X1 > X0, Y1 > Y0), got {text!r}")
    return box


def register(subparsers, common_parser) -> None:
    """Add ``draw`` to the fivebar command's subparsers."""
    from .defaults import CONTROLLERS, DEFAULT_ACCEL, DEFAULT_CONDITIONING, DEFAULT_PEN_WIDTH, DEFAULT_SPEED
    p = subparsers.add_parser("draw", parents=[common_parser],
                              help="draw a DXF file on the emulated rig (fit, plan, stream; figures and trace)")
    p.add_argument("dxf", type=Path, help="the DXF drawing")
    p.add_argument("--out", type=Path, required=True, help="output folder (summary.json, trace.csv, drawing.png, drawing.gif)")
    p.add_argument("--speed", type=float, default=DEFAULT_SPEED * 1e3,
                   help=f"tool speed, mm/s (default {DEFAULT_SPEED * 1e3:g})")
    p.add_argument("--accel", type=float, default=DEFAULT_ACCEL * 1e3,
                   help=f"tool acceleration, mm/s^2 (default {DEFAULT_ACCEL * 1e3:g})")
    p.add_argument("--controller", choices=CONTROLLERS + ("none",), default="pid+ff",
                   help="pid+ff (default: PID + model and friction feedforward), pid (Table 13), computed-torque, "
                        "none (kinematic preview only)")
    p.add_argument("--margin", type=float, default=DEFAULT_CONDITIONING,
                   help=f"singularity margin: smallest |sin| of the singular angles (default {DEFAULT_CONDITIONING:g})")
    p.add_argument("--rotation", type=_rotation, default="best",
                   help="rotate the drawing: degrees; 'best' (default: of 0/90/180/270 deg the one traced best, "
                        "within 5%% of the largest fit and farthest from the singularities; upright unless another "
                        "is clearly better); 'auto' (largest fit of 24 angles)")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--scale", type=float, default=None,
                      help="size factor: 1 = true size from $INSUNITS (unitless: 1 unit = 1 mm); default: the largest that fits")
    size.add_argument("--true-size", action="store_true", help="draw at the size $INSUNITS gives (refused when unitless)")
    p.add_argument("--tolerance", type=float, default=0.05, help="chord tolerance at the final size, mm (default 0.05)")
    p.add_argument("--no-sheet", action="store_true",
                   help="fit the path alone (default: its convex hull, the sheet, must be usable too)")
    p.add_argument("--no-gif", action="store_true", help="skip the animation")
    p.add_argument("--preview", action="store_true",
                   help="no robot: plan only; the planned drawing, its duration and the fit (drawing.png and a "
                        "sketch in the terminal)")
    p.add_argument("--pen-lift", type=_pen_lift, default=None, metavar="digital:CH[:DELAY] | pwm:CH[:DELAY[:UP:DOWN]]",
                   help="a pen lift on a spare board output: raised on travel, lowered on strokes, DELAY s "
                        "(default 0.15) held at each change; without one the travel moves are drawn too")
    p.add_argument("--resume", action="store_true",
                   help="go on with the interrupted run in --out, from its first stroke not completed")
    what = p.add_argument_group("what is drawn")
    what.add_argument("--layers", type=_names, default=None,
                      help="only these layers (comma-separated names or shell patterns, case-insensitive)")
    what.add_argument("--exclude-layers", type=_names, default=None, help="leave these layers out (as --layers)")
    what.add_argument("--hidden-layers", action="store_true",
                      help="also draw layers that are OFF, frozen or not plotted (default: left out, reported)")
    what.add_argument("--passes", choices=("layer", "color"), default=None,
                      help="draw each layer / colour as its own pass (ordered within the pass)")
    what.add_argument("--no-text", action="store_true", help="leave text out (default: single-stroke font)")
    what.add_argument("--fill", action="store_true",
                      help="fill HATCH / SOLID / TRACE areas with parallel strokes --pen-width apart (outlines always)")
    what.add_argument("--pen-width", type=float, default=DEFAULT_PEN_WIDTH * 1e3,
                      help=f"pen width, mm: fill spacing and dot size (default {DEFAULT_PEN_WIDTH * 1e3:g})")
    what.add_argument("--keep-outliers", action="store_true",
                      help="draw entities far from the rest too (default: left out and reported, so that they "
                           "do not decide the scale)")
    what.add_argument("--crop", type=_box, default=None, metavar="X0,Y0,X1,Y1",
                      help="draw only what lies in this box (drawing units; curves clipped)")
    p.set_defaults(func=cmd_draw)


def _progress(message):
    """Steps and the streaming progress on a terminal's stderr (a redirected stderr keeps
    only warnings and the one-line error)."""
    if sys.stderr.isatty():
        end = "\r" if message.startswith("\r") else "\n"
        print(f"  {message.lstrip(chr(13))}", end=end, file=sys.stderr, flush=True)


def cmd_draw(args) -> int:
    from ..errors import FivebarError
    from ..robot import Robot
    from .api import Content, DrawingRunError, draw
    from .dxf import DrawingWarning
    try:
        content = Content(layers=args.layers, exclude_layers=args.exclude_layers, hidden_layers=args.hidden_layers,
                          text=not args.no_text, fill=args.fill, pen_width=args.pen_width * 1e-3,
                          outlier_guard=not args.keep_outliers, crop=args.crop, passes=args.passes)
        robot = Robot.from_file(args.robot, backend=args.backend, model=args.model)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", DrawingWarning)
            result = draw(args.dxf, out=args.out, robot=robot, speed=args.speed * 1e-3, accel=args.accel * 1e-3,
                          controller=None if args.controller == "none" or args.preview else args.controller,
                          min_conditioning=args.margin, rotation=args.rotation, scale=args.scale,
                          true_size=args.true_size, tolerance=args.tolerance * 1e-3,
                          gif=not (args.no_gif or args.preview), pen_lift=args.pen_lift, resume=args.resume,
                          sheet=not args.no_sheet, content=content, progress=_progress)
        for w in caught:
            print(f"fivebar: warning: {w.message}", file=sys.stderr)
    except DrawingRunError as exc:
        print(f"fivebar: error: {exc}", file=sys.stderr)
        return 1
    except (FivebarError, ValueError) as exc:
        print(f"fivebar: error: {exc}", file=sys.stderr)
        return 2
    s = result.summary
    t = s["transform"]
    print(f"{args.dxf}: {s['strokes']} strokes, {s['path_length_m'] * 1e3:.1f} mm drawn + "
          f"{s['travel_length_m'] * 1e3:.1f} mm travel in {s['duration_s']:.2f} s; scale {t['scale']:.6g} m/unit, "
          f"rotation {math.degrees(t['rotation_rad']):.1f} deg, offset ({t['offset_m'][0] * 1e3:.1f}, "
          f"{t['offset_m'][1] * 1e3:.1f}) mm")
    o = s["ordering"]
    print(f"travel {o['travel_planned_m'] * 1e3:.1f} mm after ordering ({o['travel_file_order_m'] * 1e3:.1f} mm in the "
          f"file's order); {s['pen']['note']}")
    if args.preview:
        from .preview import terminal_sketch
        print(terminal_sketch(result.strokes_m, result.plan))
        print(f"preview: {s['duration_s']:.1f} s of robot time estimated ({s['duration_s'] / 60:.1f} min) at "
              f"{s['limits']['speed_m_s'] * 1e3:.1f} mm/s; nothing was drawn")
    elif s["max_tracking_error_mm"] is not None:
        print(f"traced path ({s['controller']}): max {s['max_tracking_error_mm']:.3f} mm, "
              f"rms {s['rms_tracking_error_mm']:.3f} mm from the drawing")
    for note in s["notes"]:
        print(f"  {note}")
    print(f"wrote {args.out}/summary.json, trace.csv, drawing.png, strokes.npz"
          + ("" if args.no_gif or args.preview else ", drawing.gif"))
    return 0


def main(argv=None) -> int:
    """Stand-alone entry, the arguments of ``fivebar`` (``main(["draw", FILE, ...])``)."""
    from ..cli import main as fivebar_main
    return fivebar_main(list(sys.argv[1:] if argv is None else argv))


if __name__ == "__main__":
    raise SystemExit(main())
