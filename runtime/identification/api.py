"""The two steps as functions (what `fivebar excite` and `fivebar identify` call).

    from fivebar.runtime.identification import excite, identify_log
    excite("run.csv", robot=Robot.from_file("mine.toml"))       # design, run, log
    data = identify_log("run.csv", "out/", robot=...)           # fit; identified.json/.toml, report

The rotor inertia apart (the lab's protocol): the same two steps on the drives with the
links taken off (a description without links, ``targets.detached``), then the assembled
fit with ``rotors=`` that run's identified.json.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from .excitation import design_excitation
from .experiment import read_log, run_excitation, write_log
from .fit import Identified, IdentificationError, identify, separate_rotor
from .output import write_outputs

__all__ = ["excite", "identify_log", "read_detached_fit", "MAX_TRACKING_ERROR"]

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


def read_detached_fit(path) -> Identified:
    """The drives' fit of an ``identified.json`` written with the links detached (``fivebar
    identify --links-detached``): rotor_1, rotor_2 (N^2 J_m per joint) and the friction, with
    their standard deviations, for :func:`~.fit.separate_rotor`."""
    import json
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
        q = data["quantities"]
        names = tuple(q)
        values = np.array([q[n]["value"] for n in names], float)
        std = np.array([q[n]["std"] for n in names], float)
        units = tuple(q[n]["unit"] for n in names)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise IdentificationError(f"{path}: not an identified.json of `fivebar identify` ({exc})") from None
    if names[:2] != ("rotor_1", "rotor_2") or not (np.all(np.isfinite(values)) and np.all(std >= 0)):
        raise IdentificationError(f"{path}: not a fit of the drives with the links detached (its quantities are "
                                  f"{', '.join(names)}; run `fivebar identify --links-detached` on a log of "
                                  "`fivebar excite --links-detached`)")
    nan2 = np.full(2, np.nan)
    return Identified(names, values, std, units, float(data.get("condition_number", np.nan)), nan2, nan2, nan2, 0, 0)


def identify_log(log_path, out, robot, rotors=None, **options) -> dict:
    """Identify from the log at ``log_path`` with the description ``robot``; write the
    outputs into the folder ``out``; returns the identified.json data. ``rotors``: an
    identified.json of the drives with the links detached (:func:`read_detached_fit`): the
    rotors are taken out of the assembled fit (:func:`~.fit.separate_rotor`)."""
    log = read_log(log_path)
    result = identify(log, robot, **options)
    if rotors is not None:
        result = separate_rotor(result, read_detached_fit(rotors), robot)
    Path(out).mkdir(parents=True, exist_ok=True)
    return write_outputs(result, robot, out, log_path)
