"""The `fivebar` command. Degrees and millimetres here, at the edge; SI everywhere inside.

    fivebar demo --out DIR        the main job (see `fivebar demo --help`)
    fivebar info [--robot FILE]   the description, with the source of every number
    fivebar fk PSI11 PSI21        tool point (mm) of active angles (deg)
    fivebar ik X Y                active and passive angles (deg) of a tool point (mm)
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


from .errors import FivebarError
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
    x, y = m_to_mm(robot.tool_position(q))
    qt = rad_to_deg(robot.full_coordinates(q))
    print(f"tool x = {x:.3f} mm, y = {y:.3f} mm   (psi12 = {qt[2]:.3f} deg, psi22 = {qt[3]:.3f} deg)")
    return 0


def cmd_ik(args) -> int:
    robot = _robot(args)
    qt = rad_to_deg(robot.inverse_kinematics(mm_to_m([args.x, args.y]), full=True))
    print("psi11 = {:.3f} deg, psi21 = {:.3f} deg, psi12 = {:.3f} deg, psi22 = {:.3f} deg".format(*qt))
    return 0


def cmd_demo(args) -> int:
    from .demo import run_demo
    return run_demo(Path(args.out), backend=args.backend, robot_file=args.robot)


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
