"""The identification targets, measured: ``python -m fivebar.runtime.identification.targets --out F``.

An emulated rig whose description differs from the nominal one by 10-50 % in the masses,
one inertia, the rotor inertia and the friction (plausible friction, well below the
drive) is excited for 20 s at 1 kHz through the emulated Q4 board, with the rig's DAC
(12 bit) and encoder (4096 counts/rev) quantisation, and identified from the nominal
description. Then: a second, held-out excitation is run on the true rig and, closed loop
with the same controller, on rigs simulating the identified and the nominal descriptions;
the encoder readings are compared. Finally the same with near-ideal sensors (24-bit DAC,
2^24 counts/rev; cut-off 30 Hz, accelerations from the raw angles, three filter periods
clear of each joint's reversals).
tests/test_identification.py asserts on the same function; docs/identification.md and the
README quote the committed record docs/identification_targets.json.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

import numpy as np

__all__ = ["nominal_and_truth", "measure", "true_values"]


def nominal_and_truth(base=None):
    """(nominal, truth) Parameters: the embedded robot with plausible friction, and a 'real'
    one differing by 10-50 % in masses, I23, rotor inertia, viscous and Coulomb friction."""
    from ..description import load_description
    P = base or load_description()
    nominal = dataclasses.replace(P, viscous=(0.010, 0.012), coulomb=(0.050, 0.060), stiction=(0.060, 0.070))
    n = nominal
    truth = dataclasses.replace(n, m12=n.m12 * 1.30, m13=n.m13 * 0.80, m22=n.m22 * 1.40, m23=n.m23 * 1.20,
                                I23=n.I23 * 1.25, rotor_inertia=n.rotor_inertia * 1.30,
                                viscous=(0.013, 0.009), coulomb=(0.065, 0.045), stiction=(0.080, 0.055))
    return nominal, truth


def true_values(robot_truth) -> dict:
    """The identified quantities' true values for a truth robot."""
    P = robot_truth.parameters
    tb = dict(zip(robot_truth.base_parameter_names, robot_truth.base_parameters().tolist()))
    n2j = P.gear_ratio**2 * P.rotor_inertia
    tb["zz12R+rotor"] = tb.pop("zz12R") + n2j
    tb["zz22R+rotor"] = tb.pop("zz22R") + n2j
    tb.update(viscous_1=P.viscous[0], viscous_2=P.viscous[1], coulomb_1=P.coulomb[0], coulomb_2=P.coulomb[1])
    return tb


def _compare(result, truth: dict) -> dict:
    out = {}
    for n, v, s in zip(result.names, result.values, result.std):
        t = truth[n]
        out[n] = {"value": float(v), "std": float(s), "truth": float(t),
                  "relative_error": float((v - t) / abs(t)) if t else None,
                  "absolute_error": float(v - t), "z": float((v - t) / s) if s > 0 else None}
    return out


def measure(iterations: int = 150, ideal: bool = True, progress=None) -> dict:
    """Run the scenario of the module docstring; a JSON-ready record."""
    from .. import quarc
    from ..robot import Robot
    from .excitation import design_excitation
    from .experiment import run_excitation
    from .fit import identify
    from .output import to_description

    say = progress or (lambda line: None)
    start = time.perf_counter()
    nominal, truth = nominal_and_truth()
    rn, rt = Robot(nominal, backend="auto"), Robot(truth, backend="auto")
    ex = design_excitation(rn, iterations=iterations, progress=say)
    quarc.configure(robot=rt, timing="lockstep")
    log = run_excitation(rn, ex)
    result = identify(log, rn)
    tv = true_values(rt)
    record = {"scenario": __doc__.split("\n\n")[1].replace("\n", " "),
              "condition_number_design": ex.condition_number, "condition_number_fit": result.condition_number,
              "samples": len(log.t), "fit_rows": result.rows, "residual_rms_nm": result.residual_rms.tolist(),
              "holdout_rms_nm": result.holdout_rms.tolist(), "quantised": _compare(result, tv)}
    say(f"targets: identified ({time.perf_counter() - start:.1f} s)")
    # Held-out trajectory: true rig, identified description, nominal description.
    ident, _ = to_description(result, rn)
    ex2 = design_excitation(rn, iterations=0, seed=1)
    runs = {}
    for name, plant in (("truth", truth), ("identified", ident), ("nominal", nominal)):
        quarc.configure(robot=Robot(plant, backend="auto"), timing="lockstep")
        runs[name] = run_excitation(rn, ex2).counts
    record["holdout_trajectory_counts_rms"] = {
        name: float(np.sqrt(np.mean((runs[name] - runs["truth"]) ** 2))) for name in ("identified", "nominal")}
    record["holdout_trajectory_counts_max"] = {
        name: int(np.abs(runs[name] - runs["truth"]).max()) for name in ("identified", "nominal")}
    say(f"targets: held-out trajectory ({time.perf_counter() - start:.1f} s)")
    if ideal:
        fine = dict(counts_per_rev=2**24, dac_bits=24)
        rn_i = Robot(dataclasses.replace(nominal, **fine), backend="auto")
        rt_i = Robot(dataclasses.replace(truth, **fine), backend="auto")
        quarc.configure(robot=rt_i, timing="lockstep")
        log_i = run_excitation(rn_i, ex)
        res_i = identify(log_i, rn_i, cutoff=30.0, reach_periods=3.0, raw_acceleration=True)
        record["ideal"] = _compare(res_i, true_values(rt_i))
        say(f"targets: ideal sensors ({time.perf_counter() - start:.1f} s)")
    quarc.configure()
    record["seconds"] = time.perf_counter() - start
    return record


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m fivebar.runtime.identification.targets",
                                     description="Measure the identification targets; write a JSON record.")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    import os
    import platform
    record = measure(progress=lambda line: print(line, file=sys.stderr, flush=True))
    record["machine"] = {"cores": os.cpu_count(), "load_average": os.getloadavg()[0], "python": platform.python_version()}
    args.out.write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
