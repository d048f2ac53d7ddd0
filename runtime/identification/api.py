"""The two steps as functions (what `fivebar excite` and `fivebar identify` call).

    from fivebar.runtime.identification import excite, identify_log
    excite("run.csv", robot=Robot.from_file("mine.toml"))       # design, run, log
    data = identify_log("run.csv", "out/", robot=...)           # fit; identified.json/.toml, report
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

from .excitation import design_excitation
from .experiment import read_log, run_excitation, write_log
from .fit import identify
from .output import write_outputs

__all__ = ["excite", "identify_log", "MAX_TRACKING_ERROR"]

#: An excitation run whose tracking error exceeds this (rad) is refused (LogError).
MAX_TRACKING_ERROR = 0.2


def _say(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


def excite(out, robot, emulated=None, duration: float = 20.0, board: str = "q4", seed: int = 0, hil_module=None,
           progress=_say, **design):
    """Design an excitation for ``robot`` (the nominal description), run it through the HIL
    board and write the log ``out`` (CSV) and its sidecar. ``emulated``: the Robot the
    emulated board simulates (default: ``robot``); ignored with a real ``hil_module``.
    Returns (excitation, log)."""
    ex = design_excitation(robot, duration=duration, seed=seed, progress=progress, **design)
    if hil_module is None:
        from .. import quarc
        quarc.configure(robot=emulated or robot, timing="lockstep")
    log = run_excitation(robot, ex, board=board, hil_module=hil_module, progress=progress)
    write_log(out, log, robot)
    worst = log.meta.get("max_tracking_error_rad", 0.0)
    if worst > MAX_TRACKING_ERROR and not log.meta.get("failure"):
        log.meta["failure"] = (f"the robot did not follow the excitation: tracking error {math.degrees(worst):.1f} deg "
                               f"at t = {log.meta['max_tracking_error_at_s']:.3f} s (more than "
                               f"{math.degrees(MAX_TRACKING_ERROR):g} deg: a stop, or a description far from the robot)")
    if log.meta.get("failure"):
        from .experiment import LogError
        raise LogError(f"the excitation stopped early ({log.meta['failure']}); the log up to there is in {out}")
    return ex, log


def identify_log(log_path, out, robot, **options) -> dict:
    """Identify from the log at ``log_path`` with the description ``robot``; write the
    outputs into the folder ``out``; returns the identified.json data."""
    log = read_log(log_path)
    result = identify(log, robot, **options)
    Path(out).mkdir(parents=True, exist_ok=True)
    return write_outputs(result, robot, out, log_path)
