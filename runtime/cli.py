"""The `fivebar` command. Degrees and millimetres here, at the edge; SI everywhere inside.

    fivebar demo --out DIR        the main job (see `fivebar demo --help`)
    fivebar info [--robot FILE]   the description, with the source of every number
    fivebar fk PSI11 PSI21        tool point (mm) of active angles (deg)
    fivebar ik X Y                active and passive angles (deg) of a tool point (mm)
    fivebar fit-friction          fit the rig's friction to Table 15, hold out Table 16
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


from .errors import ConfigurationError, FivebarError
from .robot import Robot
from .units import deg_to_rad, m_to_mm, mm_to_m, rad_to_deg


def _robot(args) -> Robot:
    return Robot.from_file(args.robot, backend=args.backend, model=args.model)


def cmd_info(args) -> int:
    robot = _robot(args)
    p = robot.parameters
    print(repr(robot))
    print(f"description: {p.source_path}")
    for key, source in sorted(p.sources.items()):
        print(f"  {key:28s} {source}")
    return 0


def cmd_fk(args) -> int:
    robot = _robot(args)
    q = deg_to_rad([args.psi11, args.psi21])
    try:
        x, y = m_to_mm(robot.tool_position(q))
    except ConfigurationError as exc:
        print(f"fivebar: error: ({args.psi11:g}, {args.psi21:g}) deg: {exc.reason}", file=sys.stderr)
        return 2
    qt = rad_to_deg(robot.full_coordinates(q))
    print(f"tool x = {x:.3f} mm, y = {y:.3f} mm   (psi12 = {qt[2]:.3f} deg, psi22 = {qt[3]:.3f} deg)")
    return 0


def cmd_ik(args) -> int:
    robot = _robot(args)
    try:
        qt = rad_to_deg(robot.inverse_kinematics(mm_to_m([args.x, args.y]), full=True))
    except ConfigurationError as exc:
        print(f"fivebar: error: ({args.x:g}, {args.y:g}) mm: {exc.reason} {robot.working_mode}", file=sys.stderr)
        return 2
    print("psi11 = {:.3f} deg, psi21 = {:.3f} deg, psi12 = {:.3f} deg, psi22 = {:.3f} deg".format(*qt))
    return 0


def cmd_demo(args) -> int:
    from .demo import run_demo
    return run_demo(Path(args.out), backend=args.backend, robot_file=args.robot)


def cmd_fit_friction(args) -> int:
    import json

    import numpy as np

    from .identify import fit_friction, holdout
    robot = _robot(args)
    fit = fit_friction(robot)
    hold = holdout(robot, fit["coulomb"], fit["viscous"], fit["stiction"])
    # Full precision: the rig's sticking makes the errors sensitive to the last digits.
    report = {"fit": {k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in fit.items() if k != "seconds"},
              "holdout_table16": {k: (v.tolist() if hasattr(v, "tolist") else v) for k, v in hold.items()},
              "gravity_vertical_m_s2": [0.0, -9.81]}
    print(f"friction fit (Table 15): coulomb {np.round(fit['coulomb'], 4)} N m, breakaway {np.round(fit['stiction'], 4)} N m, "
          f"viscous {np.round(fit['viscous'], 5)} N m s/rad; rms {fit['rms_deg']:.3f} deg")
    for sp, got, want in zip(fit["setpoints_deg"], fit["simulated_deg"], fit["printed_deg"]):
        print(f"  {sp}: rig {got.round(2).tolist()} deg, thesis {want.tolist()}")
    print(f"holdout (Table 16, vertical): rms {hold['rms_deg']:.3f} deg")
    for sp, got, want in zip(hold["setpoints_deg"], hold["simulated_deg"], hold["printed_deg"]):
        print(f"  {sp}: rig {got.round(2).tolist()} deg, thesis {want.tolist()}")
    if args.out:
        Path(args.out).write_text(json.dumps(report, indent=1) + "\n")
        print(f"wrote {args.out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="fivebar", description="Five-bar parallel robot models, simulation and control.")
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--robot", type=Path, default=None, help="robot description TOML (default: the embedded Quanser 2-DOF)")
    common.add_argument("--backend", choices=("auto", "c", "numpy"), default="auto")
    common.add_argument("--model", default="physical", help="model variant (default: physical)")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("demo", parents=[common], help="run the main job and write its results to --out")
    p.add_argument("--out", default="out/demo", help="output folder (created)")
    p.set_defaults(func=cmd_demo)
    p = sub.add_parser("fit-friction", parents=[common], help="fit the rig's joint friction to Table 15, check Table 16")
    p.add_argument("--out", default=None, help="write the report (JSON) here")
    p.set_defaults(func=cmd_fit_friction)
    p = sub.add_parser("info", parents=[common], help="show the robot description and the sources of its numbers")
    p.set_defaults(func=cmd_info)
    p = sub.add_parser("fk", parents=[common], help="forward kinematics: active angles (deg) -> tool (mm)")
    p.add_argument("psi11", type=float)
    p.add_argument("psi21", type=float)
    p.set_defaults(func=cmd_fk)
    p = sub.add_parser("ik", parents=[common], help="inverse kinematics: tool (mm) -> angles (deg)")
    p.add_argument("x", type=float)
    p.add_argument("y", type=float)
    p.set_defaults(func=cmd_ik)
    return parser


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except FivebarError as exc:
        print(f"fivebar: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())


__all__ = ["main", "build_parser"]
