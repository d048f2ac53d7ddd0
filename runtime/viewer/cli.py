"""`fivebar view --out view.html [--robot F] [--run FILE]...`: write the viewer page.

A ``--run`` may be a folder: every run file in it is added (``make demo``'s rig and model
logs, ``ideal_simulation.csv``, and ``drawing/trace.csv`` one level down).
"""
from __future__ import annotations

from pathlib import Path

from ..cli import UsageError, output_file

__all__ = ["register", "cmd_view", "runs_in_folder"]

#: Files of a folder (make demo's output) that are added for a --run FOLDER, in this order.
FOLDER_PATTERNS = ("rig_*.csv", "model_*.csv", "ideal_simulation.csv", "trace.csv", "*/trace.csv")


def runs_in_folder(folder: Path) -> list[Path]:
    found: list[Path] = []
    for pattern in FOLDER_PATTERNS:
        found += [p for p in sorted(folder.glob(pattern)) if p not in found]
    return found


def cmd_view(args) -> int:
    from ..cli import _robot
    from .page import Viewer
    out = output_file(args.out)
    if args.screenshot is not None:
        output_file(args.screenshot, "--screenshot")
        from .browser import find_chromium
        if find_chromium() is None:
            raise UsageError("--screenshot needs Chromium (apt-get install chromium, or set FIVEBAR_CHROMIUM)")
    if out.suffix.lower() not in (".html", ".htm"):
        raise UsageError(f"--out {args.out}: the page is an HTML file (name it .html)")
    paths: list[Path] = []
    for r in args.run or []:
        p = Path(r)
        if p.is_dir():
            inside = runs_in_folder(p)
            if not inside:
                raise UsageError(f"--run {r}: the folder holds no run file ({', '.join(FOLDER_PATTERNS)})")
            paths += inside
        elif not p.is_file():
            raise UsageError(f"--run {r}: no such file or folder")
        else:
            paths.append(p)
    robot = _robot(args)
    viewer = Viewer(robot, title=args.title)
    for p in paths:
        viewer.add(p)
    viewer.save(out)
    size = out.stat().st_size
    print(f"wrote {out} ({size / 1e6:.2f} MB, {len(viewer.runs)} run{'s' if len(viewer.runs) != 1 else ''}): "
          "open it in a browser (no server needed)")
    if args.screenshot is not None:
        from .browser import screenshot
        screenshot(out, args.screenshot, run=args.screenshot_run, zoom_steps=args.screenshot_zoom)
        print(f"wrote {args.screenshot}")
    return 0


def register(sub, common) -> None:
    p = sub.add_parser("view", parents=[common], help="write an interactive viewer page (one self-contained HTML file)")
    p.add_argument("--out", default="view.html", help="the HTML file to write (default: view.html; its folder must exist)")
    p.add_argument("--run", action="append", metavar="FILE",
                   help="a run to play back: a rig/model/HIL log (CSV or .npz with t and psi11/psi21 columns), a "
                        "drawing's trace.csv, or a folder of them (e.g. make demo's out/demo); repeatable")
    p.add_argument("--title", default=None, help="the page's title")
    p.add_argument("--screenshot", type=Path, default=None, metavar="PNG",
                   help="also write a PNG of the page as headless Chromium draws it (needs chromium, websocket-client)")
    p.add_argument("--screenshot-run", default=None, metavar="NAME",
                   help="show the first run whose name contains NAME in the screenshot (e.g. trace)")
    p.add_argument("--screenshot-zoom", type=int, default=0, metavar="N", help="wheel steps of zoom into that run")
    p.set_defaults(func=cmd_view)
