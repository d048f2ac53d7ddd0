"""``fivebar excite`` and ``fivebar identify`` (registered by fivebar.runtime.cli)."""
from __future__ import annotations

from pathlib import Path

__all__ = ["register"]


def register(subparsers, common_parser) -> None:
    p = subparsers.add_parser("excite", parents=[common_parser],
                              help="design an optimal excitation, run it through the HIL board, log the raw I/O")
    p.add_argument("--out", type=Path, required=True, help="the log (CSV: t, volts_1, volts_2, counts_1, counts_2; "
                                                           "a JSON sidecar beside it)")
    p.add_argument("--duration", type=float, default=20.0, help="seconds of excitation (default 20)")
    p.add_argument("--board", choices=("q4", "q8_usb", "q2_usb"), default="q4", help="the HIL board (default q4)")
    p.add_argument("--emulate", type=Path, default=None,
                   help="description the emulated board simulates (default: --robot): the 'real' robot")
    p.add_argument("--seed", type=int, default=0, help="seed of the excitation search (default 0)")
    p.add_argument("--links-detached", action="store_true",
                   help="the drives alone, the links taken off (every link's mass and inertia 0; the emulated robot "
                        "too): the run that measures the rotor inertia, for `fivebar identify --rotors`")
    p.set_defaults(func=cmd_excite)
    p = subparsers.add_parser("identify", parents=[common_parser],
                              help="identify the robot from a log: identified.json, identified.toml, report")
    p.add_argument("log", type=Path, help="a log written by `fivebar excite` (or recorded alike)")
    p.add_argument("--out", type=Path, required=True, help="output folder")
    p.add_argument("--method", choices=("filtered", "sampled"), default="filtered",
                   help="filtered (default: zero-phase filter on the angles, for coarse encoders) or sampled (the "
                        "sample-exact formulation for fine encoders, no filter on the angles)")
    p.add_argument("--cutoff", type=float, default=None,
                   help="zero-phase filter cut-off, Hz (default 14 with --method filtered, none with sampled)")
    p.add_argument("--holdout", type=float, default=0.2, help="fraction of the log kept out of the fit (default 0.2)")
    p.add_argument("--links-detached", action="store_true",
                   help="the log is of the drives alone (`fivebar excite --links-detached`): identify N^2 J_m and the "
                        "friction per joint")
    p.add_argument("--rotors", type=Path, default=None,
                   help="identified.json of a --links-detached run: take the rotors out of this assembled fit, so the "
                        "rotor inertia and zz12R, zz22R are identified apart")
    p.set_defaults(func=cmd_identify)


def _robot(args, path=None):
    from ..cli import _check_model
    from ..robot import Robot
    robot = Robot.from_file(path if path is not None else args.robot, backend=args.backend,
                            model=_check_model(args.model))
    if getattr(args, "links_detached", False):
        from .targets import detached
        robot = Robot(detached(robot.parameters), backend=args.backend, model=robot.model)
    return robot


def cmd_excite(args) -> int:
    import math

    from ..cli import UsageError, output_file
    if not (math.isfinite(args.duration) and 0 < args.duration <= 600):
        raise UsageError(f"--duration must be in (0, 600] s, got {args.duration!r}")
    out = output_file(args.out)
    robot = _robot(args)
    emulated = _robot(args, args.emulate) if args.emulate is not None else None
    from .api import excite
    ex, log = excite(out, robot, emulated=emulated, duration=args.duration, board=args.board, seed=args.seed)
    print(f"condition number {ex.condition_number:.3g} (goal <= 100); {len(log.t)} samples at "
          f"{log.meta['sample_rate_hz']:g} Hz on the {args.board} board -> {out}")
    return 0


def cmd_identify(args) -> int:
    from ..cli import UsageError, output_dir
    if args.rotors is not None and args.links_detached:
        raise UsageError("--rotors takes the rotors out of an assembled fit; with --links-detached there is none")
    if args.rotors is not None and not args.rotors.is_file():
        raise UsageError(f"--rotors {args.rotors}: no such file (an identified.json of `fivebar identify "
                         "--links-detached`)")
    out = output_dir(args.out)
    robot = _robot(args)
    from .api import identify_log
    from .fit import DEFAULT_CUTOFF
    cutoff = args.cutoff if args.cutoff is not None else (DEFAULT_CUTOFF if args.method == "filtered" else None)
    data = identify_log(args.log, out, robot, rotors=args.rotors, cutoff=cutoff, holdout=args.holdout,
                        method=args.method)
    print(f"condition number {data['condition_number']:.3g}; residual RMS "
          f"{', '.join(f'{v:.3g}' for v in data['residual_rms_nm'])} N m; hold-out RMS "
          f"{', '.join(f'{v:.3g}' for v in data['holdout_rms_nm'])} N m")
    for name, q in data["quantities"].items():
        print(f"  {name:14s} {q['value']: .6g} +- {q['std']:.2g} {q['unit']}")
    if "description_failure" in data:
        print(f"no identified.toml: {data['description_failure']}")
    print(f"wrote {out / 'identified.json'}" + (f", {out / 'identified.toml'}" if "description_failure" not in data else "")
          + f", {out / 'report.md'}")
    return 0
