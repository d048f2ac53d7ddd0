"""The `fivebar` command. Degrees and millimetres here, at the edge; SI everywhere inside.

    fivebar demo --out DIR        the main job (see `fivebar demo --help`)
    fivebar info [--robot FILE]   the description: every number with its unit and source, the models
    fivebar --version             the installed version
    fivebar fk PSI11 PSI21        tool point (mm) of active angles (deg)
    fivebar ik X Y                active and passive angles (deg) of a tool point (mm)
    fivebar fit-friction          fit the rig's friction to Table 15 (or --measurements), hold out Table 16

Every user error is one line on stderr, ``fivebar: error: ...``, and exit status 2: bad
arguments (argparse's usage text is replaced by that one line), a bad description file,
a point outside the workspace, an output path that cannot be written (checked before any
long work), an unknown model. Only a genuine bug ends in a traceback.

Optional subcommand modules (:data:`SUBCOMMAND_MODULES`) are imported when present; each
provides ``register(subparsers, common_parser)`` and adds its own commands.
"""
from __future__ import annotations

import argparse
import contextlib
import importlib
import inspect
import math
import os
import re
import sys
import tempfile
import warnings
from importlib import resources
from pathlib import Path

from .errors import ConfigurationError, FivebarError

__all__ = ["main", "build_parser", "UsageError", "finite_float", "output_dir", "output_file", "SUBCOMMAND_MODULES",
           "available_models"]

#: Modules that add subcommands when they are installed: each has register(subparsers, common_parser).
SUBCOMMAND_MODULES = ("fivebar.runtime.quarc.cli", "fivebar.runtime.drawing.cli", "fivebar.runtime.identification.cli",
                      "fivebar.runtime.viewer.cli")

#: Largest |angle| (deg) and |coordinate| (mm) the fk/ik commands accept.
MAX_ANGLE_DEG = 720.0
MAX_COORDINATE_MM = 1e5
#: --readout-time range (s): the error is averaged over the last 0.1 s before it.
READOUT_TIME_RANGE = (0.1, 60.0)


class UsageError(FivebarError, ValueError):
    """A command-line argument that cannot be used (one line on stderr, exit status 2)."""


# --- argument types and checks ------------------------------------------------------------

_UNIT_WORDS = {"deg": "in degrees", "mm": "in millimetres", "s": "in seconds"}


def finite_float(what: str, limit: float | None = None, unit: str = ""):
    """An argparse type: a finite float, |x| <= limit; refuses nan, inf and overflow (1e400).

    ``what`` names the argument in the type's name (argparse prefixes "argument <name>:").
    """
    words = _UNIT_WORDS.get(unit, unit and f"in {unit}")

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number {words}, got {text!r}") from None
        if not math.isfinite(value):
            overflow = "inf" not in text.lower() and "nan" not in text.lower()
            raise argparse.ArgumentTypeError(f"must be a finite number {words}, got {text!r}"
                                             + (" (beyond the float range)" if overflow else ""))
        if limit is not None and abs(value) > limit:
            raise argparse.ArgumentTypeError(f"must be within [-{limit:g}, {limit:g}] {unit}, got {text}")
        return value

    parse.__name__ = what  # argparse names the type in its messages
    return parse


def _readout_time(text: str) -> float:
    value = finite_float("--readout-time", unit="s")(text)
    lo, hi = READOUT_TIME_RANGE
    if not lo < value <= hi:
        raise argparse.ArgumentTypeError(f"must be in ({lo:g}, {hi:g}] s (the error is averaged over "
                                         f"the 0.1 s before it), got {text}")
    return value


def _probe_writable(folder: Path, option: str, target: Path) -> None:
    """Create and remove a temporary file in ``folder``: the only reliable test (root, read-only mounts)."""
    try:
        fd, name = tempfile.mkstemp(prefix=".fivebar-probe-", dir=folder)
    except OSError as exc:
        raise UsageError(f"{option} {target}: cannot write in {folder} ({exc.strerror or exc})") from None
    os.close(fd)
    os.unlink(name)


def output_dir(path, option: str = "--out") -> Path:
    """Make sure ``path`` is a folder fivebar can write in, creating it; before any long work.

    Raises UsageError naming the option when the path exists and is not a folder, when a
    parent is a file, or when the folder cannot be created or written.
    """
    if path is None or str(path).strip() == "":
        raise UsageError(f"{option} needs a folder name")
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise UsageError(f"{option} {path}: exists and is not a folder (give a new or existing folder)")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise UsageError(f"{option} {path}: {parent} is a file, not a folder")
            break
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"{option} {path}: cannot create the folder ({exc.strerror or exc})") from None
    _probe_writable(path, option, path)
    return path


def output_file(path, option: str = "--out") -> Path:
    """Make sure ``path`` can be written as a file (its folder exists and is writable); nothing is created."""
    if path is None or str(path).strip() == "":
        raise UsageError(f"{option} needs a file name")
    path = Path(path)
    if path.is_dir():
        raise UsageError(f"{option} {path}: is a folder; give a file name (e.g. {path / 'report.json'})")
    parent = path.parent
    if not parent.exists():
        raise UsageError(f"{option} {path}: the folder {parent} does not exist (create it first)")
    if not parent.is_dir():
        raise UsageError(f"{option} {path}: {parent} is a file, not a folder")
    if path.exists():
        try:
            with open(path, "ab"):
                pass
        except OSError as exc:
            raise UsageError(f"{option} {path}: cannot be written ({exc.strerror or exc})") from None
    else:
        _probe_writable(parent, option, path)
    return path


def available_models() -> list[str]:
    """Model variants present in fivebar.generated (``<variant>_model.py``)."""
    root = Path(str(resources.files("fivebar.generated")))
    return sorted(p.name[: -len("_model.py")] for p in root.glob("*_model.py"))


def _check_model(name: str) -> str:
    models = available_models()
    if name not in models:
        raise UsageError(f"--model {name!r} is not generated; available: {', '.join(models) or 'none'}")
    return name


def _accepts(fn, *names) -> bool:
    try:
        params = inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False
    return all(n in params for n in names)


def _robot(args):
    from .robot import Robot
    return Robot.from_file(args.robot, backend=args.backend, model=_check_model(args.model))


# --- commands -----------------------------------------------------------------------------

#: Parameters attribute of each description field other than ``section.key`` -> ``key``.
_FIELD_ATTRIBUTES = {"geometry.tool_offset": "b", "gravity.vector": ("gx", "gy"), "modes.working": "working"}
_LINK_ATTRIBUTES = {"mass": "m{}", "com": "a{}g", "inertia": "I{}"}


def field_value(p, key: str):
    """The validated value (SI) of description field ``key`` ("links.12.mass", ...)."""
    section, _, name = key.rpartition(".")
    if section.startswith("links."):
        return getattr(p, _LINK_ATTRIBUTES[name].format(section.split(".")[1]))
    if section == "limits":
        return p.joint_limits[("psi11", "psi21").index(name)]
    attr = _FIELD_ATTRIBUTES.get(key, name)
    return tuple(getattr(p, a) for a in attr) if isinstance(attr, tuple) else getattr(p, attr)


def _field_unit(key: str) -> str:
    from .description import _unit
    section, _, name = key.rpartition(".")
    try:
        unit = _unit(section, name)
        return "" if unit == "1" else unit  # dimensionless
    except (KeyError, TypeError):
        return ""


def _format_value(value) -> str:
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_format_value(v) for v in value) + "]"
    if isinstance(value, bool) or isinstance(value, int):
        return f"{value:+d}" if isinstance(value, int) and value in (-1, 1) else str(value)
    return f"{value:.6g}"


def cmd_info(args) -> int:
    robot = _robot(args)
    p = robot.parameters
    print(repr(robot))
    print(f"description: {p.source_path}")
    models = available_models()
    print(f"models: {', '.join(m + (' (in use)' if m == robot.model else '') for m in models)} "
          f"(--model; see README, Model variants)")
    print(f"backend: {robot.backend}" + (f" (compiled library {robot._backend.library_path})"
                                           if robot.backend == "c" else ""))
    limits = getattr(p, "joint_limits", None)
    if limits:
        from .units import rad_to_deg
        print("joint limits: " + ", ".join(f"{j} [{rad_to_deg(lo):.2f}, {rad_to_deg(hi):.2f}] deg"
                                           for j, (lo, hi) in zip(("psi11", "psi21"), limits)))
    print("every number (SI), its unit and its source:")
    for key, source in sorted(p.sources.items()):
        try:
            value = f"{_format_value(field_value(p, key))} {_field_unit(key)}".strip()
        except (AttributeError, KeyError, ValueError, TypeError, IndexError):
            value = "?"
        print(f"  {key:28s} {value:34s} {source}")
    return 0


# --- unit slips: say what was assumed and what was probably meant --------------------------

#: Below this (mm) in both coordinates a tool point is almost certainly metres.
METRES_HINT_MM = 1.0


def _looks_like_radians(angles_deg) -> bool:
    """Both angles within a turn in radians and not whole degrees: probably radians."""
    return all(abs(a) <= 2 * math.pi and a != int(a) for a in angles_deg)


def _radians_hint(psi11: float, psi21: float) -> str:
    return (f"fk takes degrees; if ({psi11:g}, {psi21:g}) are radians, that is "
            f"`fivebar fk {math.degrees(psi11):.3f} {math.degrees(psi21):.3f}`")


def _metres_hint(robot, x_mm: float, y_mm: float) -> str:
    """A hint when the point looks like metres (and the point in millimetres is reachable), else ''."""
    if max(abs(x_mm), abs(y_mm)) >= METRES_HINT_MM or (x_mm == 0 and y_mm == 0):
        return ""
    from .units import mm_to_m
    try:
        robot.inverse_kinematics(mm_to_m([x_mm * 1e3, y_mm * 1e3]))
    except ConfigurationError:
        return ""
    return (f"ik takes millimetres; ({x_mm:g}, {y_mm:g}) look like metres: did you mean "
            f"`fivebar ik {x_mm * 1e3:g} {y_mm * 1e3:g}`?")


def cmd_fk(args) -> int:
    from .units import deg_to_rad, m_to_mm, rad_to_deg
    robot = _robot(args)
    q = deg_to_rad([args.psi11, args.psi21])
    radians = _looks_like_radians((args.psi11, args.psi21))
    try:
        x, y = m_to_mm(robot.tool_position(q))
        qt = rad_to_deg(robot.full_coordinates(q))
    except ConfigurationError as exc:
        hint = f"; {_radians_hint(args.psi11, args.psi21)}" if radians else ""
        raise UsageError(f"({args.psi11:g}, {args.psi21:g}) deg: {exc.reason}{hint}") from None
    if radians:
        print(f"fivebar: warning: {_radians_hint(args.psi11, args.psi21)}", file=sys.stderr)
    print(f"tool x = {x:.3f} mm, y = {y:.3f} mm   (psi12 = {qt[2]:.3f} deg, psi22 = {qt[3]:.3f} deg)")
    return 0


#: fk(ik(p)) must give p back within this (mm), else the solution is another mode's.
IK_CHECK_TOL_MM = 1e-6


def cmd_ik(args) -> int:
    import numpy as np

    from .units import m_to_mm, mm_to_m, rad_to_deg
    robot = _robot(args)
    point = mm_to_m([args.x, args.y])
    where = f"({args.x:g}, {args.y:g}) mm"
    try:
        q = robot.inverse_kinematics(point, full=True)
        back = m_to_mm(robot.tool_position(q[:2]))
    except ConfigurationError as exc:
        hint = _metres_hint(robot, args.x, args.y)
        raise UsageError(f"{where}: {exc.reason} {robot.working_mode}" + (f"; {hint}" if hint else "")) from None
    miss = float(np.hypot(*(back - np.array([args.x, args.y]))))
    if not miss <= IK_CHECK_TOL_MM:
        raise UsageError(f"{where}: no configuration of working mode {robot.working_mode} and assembly mode "
                         f"{robot.assembly:+d} reaches it (the solution found is another mode's: its tool point is "
                         f"({back[0]:.3f}, {back[1]:.3f}) mm)")
    qt = rad_to_deg(q)
    print("psi11 = {:.3f} deg, psi21 = {:.3f} deg, psi12 = {:.3f} deg, psi22 = {:.3f} deg".format(*qt))
    return 0


def cmd_demo(args) -> int:
    from .demo import run_demo
    from .description import load_description
    _check_model(args.model)
    load_description(args.robot)  # a bad description fails now, not after the folder is made
    kwargs = {"backend": args.backend, "robot_file": args.robot}
    if _accepts(run_demo, "model"):
        kwargs["model"] = args.model
    elif args.model != "physical":
        raise UsageError("demo --model needs the newer fivebar.runtime.demo (run_demo(..., model=...)); "
                         "this installation runs the physical model only")
    out = output_dir(args.out)
    return run_demo(out, **kwargs)


def cmd_fit_friction(args) -> int:
    import json

    import numpy as np

    from . import identify
    out = output_file(args.out) if args.out is not None else None  # before the ~40 s fit
    newer = _accepts(identify.fit_friction, "measurements", "readout_time")
    fit_kwargs = {}
    if args.measurements is not None or args.readout_time is not None:
        if not newer or not hasattr(identify, "read_measurements"):
            option = "--measurements" if args.measurements is not None else "--readout-time"
            raise UsageError(f"fit-friction {option} needs the newer fivebar.runtime.identify "
                             "(fit_friction(measurements=, readout_time=)); update fivebar")
        if args.measurements is not None:
            fit_kwargs["measurements"] = identify.read_measurements(args.measurements)
        if args.readout_time is not None:
            fit_kwargs["readout_time"] = args.readout_time
    robot = _robot(args)
    fit = identify.fit_friction(robot, **fit_kwargs)
    hold = None
    if args.measurements is None:  # Table 16 is the holdout of Table 15 only
        hold_kwargs = {}
        if "readout_time" in fit_kwargs and _accepts(identify.holdout, "readout_time"):
            hold_kwargs["readout_time"] = fit_kwargs["readout_time"]
        hold = identify.holdout(robot, fit["coulomb"], fit["viscous"], fit["stiction"], **hold_kwargs)
    if hasattr(identify, "report"):
        report = identify.report(fit, hold)
    else:
        def plain(d):
            return {k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in d.items() if k != "seconds"}
        report = {"fit": plain(fit)}
        if hold is not None:
            report.update({"holdout_table16": plain(hold), "gravity_vertical_m_s2": [0.0, -9.81]})
    source = fit.get("source", "Table 15")
    print(f"friction fit ({source}): coulomb {np.round(fit['coulomb'], 4)} N m, breakaway {np.round(fit['stiction'], 4)} N m, "
          f"viscous {np.round(fit['viscous'], 5)} N m s/rad; rms {fit['rms_deg']:.3f} deg")
    for sp, got, want in zip(fit["setpoints_deg"], fit["simulated_deg"], fit["printed_deg"]):
        print(f"  {sp}: rig {np.round(got, 2).tolist()} deg, measured {np.asarray(want).tolist()}")
    if hold is not None:
        print(f"holdout (Table 16, vertical): rms {hold['rms_deg']:.3f} deg")
        for sp, got, want in zip(hold["setpoints_deg"], hold["simulated_deg"], hold["printed_deg"]):
            print(f"  {sp}: rig {np.round(got, 2).tolist()} deg, thesis {np.asarray(want).tolist()}")
    if out is not None:
        # Full precision: the rig's sticking makes the errors sensitive to the last digits.
        out.write_text(json.dumps(report, indent=1) + "\n")
        print(f"wrote {out}")
    return 0


# --- the parser ---------------------------------------------------------------------------

_NEGATIVE_NUMBER = re.compile(r"^-(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|inf(?:inity)?|nan)$", re.IGNORECASE)

class _Parser(argparse.ArgumentParser):
    """argparse with its errors as one line (no usage block): `fivebar <cmd>: error: ...`.

    Negative numbers in any float spelling (-1e-3, -.5, -inf) are arguments, not options.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


def version_text() -> str:
    """`fivebar --version`: the installed distribution's version, and Python's."""
    from importlib import metadata
    try:
        version = metadata.version("fivebar-codegen")
    except metadata.PackageNotFoundError:
        version = "(not installed: run from a source tree)"
    return f"fivebar {version} (fivebar-codegen, Python {sys.version.split()[0]})"


def _register_optional(sub, common) -> list[str]:
    """Import each optional subcommand module that is installed and let it register; notes on the missing."""
    notes = []
    for name in SUBCOMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            missing = exc.name or ""
            if missing and (name == missing or name.startswith(missing + ".")):
                continue  # not part of this installation
            label = name[len("fivebar.runtime."):-len(".cli")] if name.startswith("fivebar.runtime.") else name
            notes.append(f"{label} commands unavailable: they need the package {missing!r} "
                         f"(pip install {missing.split('.')[0]})")
            continue
        module.register(sub, common)
    return notes


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="fivebar", description="Five-bar parallel robot models, simulation and control.",
                     epilog="Errors: one line on stderr and exit status 2.")
    parser.add_argument("--version", action="version", version=version_text())
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--robot", type=Path, default=None, help="robot description TOML (default: the embedded Quanser 2-DOF)")
    common.add_argument("--backend", choices=("auto", "c", "numpy"), default="auto",
                        help="auto: the generated C, NumPy when no compiler (default: auto)")
    common.add_argument("--model", default="physical", help="model variant (default: physical; see `fivebar info`)")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND", parser_class=_Parser)
    p = sub.add_parser("demo", parents=[common], help="run the main job and write its results to --out")
    p.add_argument("--out", default="out/demo", help="output folder (created; checked before the run)")
    p.set_defaults(func=cmd_demo)
    p = sub.add_parser("fit-friction", parents=[common], help="fit the rig's joint friction to Table 15, check Table 16")
    p.add_argument("--out", default=None, help="write the report (JSON) here (its folder must exist; checked before the fit)")
    p.add_argument("--measurements", type=Path, default=None,
                   help="CSV of your own steady-state errors (psi11_setpoint_deg, psi21_setpoint_deg, err11_deg, err21_deg) "
                        "instead of Table 15")
    p.add_argument("--readout-time", type=_readout_time, default=None, metavar="S",
                   help="when the error is read, s after the step (default 1.5)")
    p.set_defaults(func=cmd_fit_friction)
    p = sub.add_parser("info", parents=[common], help="show the robot description and the sources of its numbers")
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("fk", parents=[common], help="forward kinematics: active angles (deg) -> tool (mm)")
    p.add_argument("psi11", type=finite_float("psi11", MAX_ANGLE_DEG, "deg"), help="deg")
    p.add_argument("psi21", type=finite_float("psi21", MAX_ANGLE_DEG, "deg"), help="deg")
    p.set_defaults(func=cmd_fk)
    p = sub.add_parser("ik", parents=[common], help="inverse kinematics: tool (mm) -> angles (deg)")
    p.add_argument("x", type=finite_float("x", MAX_COORDINATE_MM, "mm"), help="mm")
    p.add_argument("y", type=finite_float("y", MAX_COORDINATE_MM, "mm"), help="mm")
    p.set_defaults(func=cmd_ik)
    notes = _register_optional(sub, common)
    if notes:
        parser.epilog = (parser.epilog or "") + " " + " ".join(notes)
    return parser


def _one_line(text: str, limit: int = 2000) -> str:
    """Multi-line messages (a compiler's output) folded onto one line, cut at ``limit`` characters."""
    line = " | ".join(part.strip() for part in str(text).splitlines() if part.strip())
    return line if len(line) <= limit else line[: limit - 3] + "..."


def _what_to_do(exc) -> str:
    """For stale generated code: what to do in a checkout and in an installed package."""
    from .errors import StaleGeneratedCodeError
    if isinstance(exc, StaleGeneratedCodeError) and "reinstall" not in str(exc):
        return ("; in a checkout run `make regenerate`; an installed package whose generated code does not match its "
                "sources is damaged or mixed: reinstall it (pip install --force-reinstall fivebar-codegen)")
    return ""


@contextlib.contextmanager
def _one_line_warnings():
    """Warnings (e.g. the C backend falling back to NumPy) as `fivebar: warning: ...`."""
    original = warnings.formatwarning
    warnings.formatwarning = lambda message, *args, **kwargs: f"fivebar: warning: {_one_line(message)}\n"
    try:
        yield
    finally:
        warnings.formatwarning = original


def main(argv=None) -> int:
    with _one_line_warnings():
        try:
            args = build_parser().parse_args(argv)
        except SystemExit as exc:  # --help (0) or a usage error (2, already printed as one line)
            return exc.code if isinstance(exc.code, int) else 2
        try:
            return args.func(args)
        except FivebarError as exc:
            print(f"fivebar: error: {_one_line(exc)}{_what_to_do(exc)}", file=sys.stderr)
            return 2
        except OSError as exc:
            where = f"{exc.filename}: " if getattr(exc, "filename", None) else ""
            print(f"fivebar: error: {where}{_one_line(exc.strerror or exc)}", file=sys.stderr)
            return 2
        except KeyboardInterrupt:
            print("fivebar: interrupted", file=sys.stderr)
            return 130


if __name__ == "__main__":
    raise SystemExit(main())
