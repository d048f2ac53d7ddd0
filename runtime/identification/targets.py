"""The identification targets, measured: ``python -m fivebar.runtime.identification.targets --out F``.

An emulated rig whose description differs from the nominal one by 10-50 % in the masses,
one inertia, the rotor inertia and the friction (plausible friction, well below the
drive) is excited for 20 s at 1 kHz through the emulated Q4 board, with the rig's DAC
(12 bit) and encoder (4096 counts/rev) quantisation, and identified from the nominal
description. Then: a second, held-out excitation is run on the true rig and, closed loop
with the same controller, on rigs simulating the identified and the nominal descriptions;
the encoder readings are compared. The same for the vertical mounting (gravity -9.81 m/s^2
along the base's y axis, in the plane: eleven base parameters). Coverage: five more runs
(two 'real' robots, three excitation seeds, the true rig's start pose a fraction of a
count off the calibration pose) -- how often the stated intervals hold the truth.
The rotor inertia apart: the drives excited with the links detached (the emulated rig of
the description without links, 10 s), N^2 J_m and friction per joint identified, then
taken out of the assembled fit. Finally near-ideal sensors (24-bit DAC, 2^33 counts/rev), identified with the sampled
formulation (no filter; eighth-order stencils, Numerov-weighted regressor) and, for
comparison, with the filtered one.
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

__all__ = ["nominal_and_truth", "measure", "true_values", "IDEAL_COUNTS_PER_REV", "detached", "rotor_protocol"]

#: The near-ideal encoder (counts per joint revolution; the client unwraps the card's 24-bit
#: counters). The sampled formulation's error is the encoder's quantisation: with 2^30 counts
#: the worst parameter is off by 4e-6, 2^32 1e-6, 2^33 3e-7 (docs/identification.md).
IDEAL_COUNTS_PER_REV = 2**33


#: The 'real' robots of the coverage runs: factors on the nominal masses, I23 and rotor
#: inertia (10-50 % off), and their friction (viscous, Coulomb, breakaway per joint).
TRUTHS = (
    dict(m12=1.30, m13=0.80, m22=1.40, m23=1.20, I23=1.25, rotor_inertia=1.30,
         viscous=(0.013, 0.009), coulomb=(0.065, 0.045), stiction=(0.080, 0.055)),
    dict(m12=0.85, m13=1.25, m22=0.75, m23=1.45, I23=0.80, rotor_inertia=0.70,
         viscous=(0.008, 0.015), coulomb=(0.040, 0.075), stiction=(0.050, 0.090)),
)


def nominal_and_truth(base=None, variant: int = 0, gravity=(0.0, 0.0)):
    """(nominal, truth) Parameters: the embedded robot with plausible friction, and a 'real'
    one differing by 10-50 % in masses, I23, rotor inertia, viscous and Coulomb friction
    (``variant`` picks one of :data:`TRUTHS`); both with ``gravity`` (gx, gy) m/s^2."""
    from ..description import load_description
    P = base or load_description()
    nominal = dataclasses.replace(P, viscous=(0.010, 0.012), coulomb=(0.050, 0.060), stiction=(0.060, 0.070),
                                  gx=float(gravity[0]), gy=float(gravity[1]))
    n = nominal
    f = TRUTHS[variant]
    truth = dataclasses.replace(n, **{k: getattr(n, k) * f[k] for k in ("m12", "m13", "m22", "m23", "I23",
                                                                        "rotor_inertia")},
                                viscous=f["viscous"], coulomb=f["coulomb"], stiction=f["stiction"])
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


def _scenario(nominal, truth, seed: int, iterations: int, q0_offset_counts=(0.0, 0.0), holdout_run: bool = True,
              say=lambda line: None) -> dict:
    """One identification run: design (from ``nominal``), excite the emulated ``truth``,
    identify; with ``holdout_run`` also the held-out trajectory replayed on the true,
    identified and nominal rigs. ``q0_offset_counts``: the true rig's start pose off the
    calibration pose by this fraction of a count (where its quantisation falls)."""
    from .. import quarc
    from ..robot import Robot
    from .excitation import design_excitation
    from .experiment import run_excitation
    from .fit import identify
    from .output import to_description
    rn, rt = Robot(nominal, backend="auto"), Robot(truth, backend="auto")
    ex = design_excitation(rn, iterations=iterations, seed=seed)
    q0 = np.asarray(nominal.calibration_pose, float) + np.asarray(q0_offset_counts) * 2 * np.pi / nominal.counts_per_rev
    quarc.configure(robot=rt, timing="lockstep", q0=q0)
    log = run_excitation(rn, ex)
    from .api import MAX_TRACKING_ERROR
    if log.meta.get("failure") or log.meta["max_tracking_error_rad"] > MAX_TRACKING_ERROR:
        # What `fivebar excite` refuses (a stop, or a description far from the robot).
        raise RuntimeError(f"the targets' excitation (seed {seed}) failed: {log.meta['failure'] or 'tracking error'} "
                           f"{log.meta['max_tracking_error_rad']:.3f} rad")
    result = identify(log, rn)
    out = {"seed": seed, "q0_offset_counts": list(map(float, q0_offset_counts)),
           "condition_number_design": ex.condition_number, "condition_number_fit": result.condition_number,
           "samples": len(log.t), "fit_rows": result.rows, "residual_rms_nm": result.residual_rms.tolist(),
           "holdout_rms_nm": result.holdout_rms.tolist(), "parameters": _compare(result, true_values(rt)),
           "_result": result}
    say(f"targets: identified (seed {seed}, {rn.parameters.gy:+g} m/s^2 gravity)")
    if holdout_run:
        # Held-out trajectory: true rig, identified description, nominal description.
        ident, _ = to_description(result, rn)
        ex2 = design_excitation(rn, iterations=0, seed=seed + 1)
        runs = {}
        for name, plant in (("truth", truth), ("identified", ident), ("nominal", nominal)):
            quarc.configure(robot=Robot(plant, backend="auto"), timing="lockstep")
            runs[name] = run_excitation(rn, ex2).counts
        out["holdout_trajectory_counts_rms"] = {
            name: float(np.sqrt(np.mean((runs[name] - runs["truth"]) ** 2))) for name in ("identified", "nominal")}
        out["holdout_trajectory_counts_max"] = {
            name: int(np.abs(runs[name] - runs["truth"]).max()) for name in ("identified", "nominal")}
    quarc.configure()
    return out


def detached(parameters):
    """The description with the links taken off (every link's mass and inertia zero): the drives alone."""
    return dataclasses.replace(parameters, **{f"{k}{link}": 0.0 for k in ("m", "I") for link in ("12", "13", "22", "23")})


def rotor_protocol(nominal, truth, assembled, iterations: int = 150, duration: float = 10.0) -> dict:
    """The lab's way to the rotor inertia: excite the drives with the links detached (here: the
    emulated rig of the description without links), identify N^2 J_m and the friction per
    joint, then take the rotors out of the assembled fit ``assembled`` (fit.separate_rotor)."""
    from .. import quarc
    from ..robot import Robot
    from .excitation import design_excitation
    from .experiment import run_excitation
    from .fit import identify, separate_rotor
    from .output import to_description
    rn, rt = Robot(nominal, backend="auto"), Robot(truth, backend="auto")
    dn, dt = Robot(detached(nominal), backend="auto"), Robot(detached(truth), backend="auto")
    ex = design_excitation(dn, duration=duration, iterations=iterations, seed=0)
    quarc.configure(robot=dt, timing="lockstep")
    log = run_excitation(dn, ex)
    quarc.configure()
    res = identify(log, dn)
    P = truth
    n2j = P.gear_ratio**2 * P.rotor_inertia
    tv_d = {"rotor_1": n2j, "rotor_2": n2j, "viscous_1": P.viscous[0], "viscous_2": P.viscous[1],
            "coulomb_1": P.coulomb[0], "coulomb_2": P.coulomb[1]}
    sep = separate_rotor(assembled, res, rn)
    tv = true_values(rt)
    tv["zz12R"], tv["zz22R"] = tv.pop("zz12R+rotor") - n2j, tv.pop("zz22R+rotor") - n2j
    desc, _ = to_description(sep, rn)
    return {"duration_s": duration, "condition_number_design": ex.condition_number,
            "condition_number_fit": res.condition_number, "detached": _compare(res, tv_d),
            "separated": _compare(sep, tv),
            "rotor_inertia": {"identified": sep.settings["rotor_inertia_fixed_kg_m2"], "truth": P.rotor_inertia,
                              "nominal": nominal.rotor_inertia, "in_description": desc.rotor_inertia,
                              "relative_error": sep.settings["rotor_inertia_fixed_kg_m2"] / P.rotor_inertia - 1}}


def coverage_summary(runs) -> dict:
    """How often the stated intervals cover the truth over ``runs`` (each a _scenario dict)."""
    z = np.array([abs(v["z"]) for r in runs for v in r["parameters"].values()])
    return {"runs": len(runs), "cases": int(z.size), "within_2_sigma": int(np.sum(z <= 2)),
            "within_3_sigma": int(np.sum(z <= 3)), "max_abs_z": float(z.max()),
            "rms_z": float(np.sqrt(np.mean(z**2)))}


#: The coverage runs of the record: (truth variant, excitation seed, start-pose offset in counts).
COVERAGE_RUNS = ((0, 1, (0.3, -0.2)), (0, 2, (-0.4, 0.1)), (1, 0, (0.2, 0.4)), (1, 1, (-0.1, -0.3)),
                 (1, 2, (0.45, -0.45)))


def measure(iterations: int = 150, ideal: bool = True, vertical: bool = True, coverage: bool = True,
            rotor: bool = True, progress=None) -> dict:
    """Run the scenarios of the module docstring; a JSON-ready record."""
    from .. import quarc
    from ..identify import VERTICAL_GRAVITY
    from ..robot import Robot
    from .excitation import design_excitation
    from .experiment import run_excitation
    from .fit import identify

    say = progress or (lambda line: None)
    start = time.perf_counter()
    nominal, truth = nominal_and_truth()
    main = _scenario(nominal, truth, 0, iterations, say=say)
    assembled = main.pop("_result")
    record = {"scenario": __doc__.split("\n\n")[1].replace("\n", " ")}
    record.update({k: v for k, v in main.items() if k not in ("parameters", "seed", "q0_offset_counts")})
    record["quantised"] = main["parameters"]
    say(f"targets: horizontal ({time.perf_counter() - start:.1f} s)")
    if vertical:
        vn, vt = nominal_and_truth(gravity=VERTICAL_GRAVITY)
        record["vertical"] = _scenario(vn, vt, 0, iterations, say=say)
        record["vertical"].pop("_result")
        record["vertical"]["gravity_m_s2"] = list(VERTICAL_GRAVITY)
        say(f"targets: vertical ({time.perf_counter() - start:.1f} s)")
    if coverage:
        runs = [main] + ([record["vertical"]] if vertical else [])
        extra = []
        for variant, seed, off in COVERAGE_RUNS:
            vn, vt = nominal_and_truth(variant=variant)
            r = _scenario(vn, vt, seed, iterations, q0_offset_counts=off, holdout_run=False)
            r["truth_variant"] = variant
            r.pop("_result")
            extra.append(r)
            say(f"targets: coverage run {len(extra)}/{len(COVERAGE_RUNS)} ({time.perf_counter() - start:.1f} s)")
        record["coverage_runs"] = [{k: r[k] for k in ("truth_variant", "seed", "q0_offset_counts")} |
                                   {"z": {n: v["z"] for n, v in r["parameters"].items()},
                                    "relative_error": {n: v["relative_error"] for n, v in r["parameters"].items()}}
                                   for r in extra]
        record["coverage"] = coverage_summary(runs + extra)
    if rotor:
        record["rotor_protocol"] = rotor_protocol(nominal, truth, assembled, iterations=iterations)
        say(f"targets: rotor with the links detached ({time.perf_counter() - start:.1f} s)")
    if ideal:
        fine = dict(counts_per_rev=IDEAL_COUNTS_PER_REV, dac_bits=24)
        rn_i = Robot(dataclasses.replace(nominal, **fine), backend="auto")
        rt_i = Robot(dataclasses.replace(truth, **fine), backend="auto")
        ex = design_excitation(rn_i, iterations=iterations, seed=0)
        quarc.configure(robot=rt_i, timing="lockstep")
        log_i = run_excitation(rn_i, ex)
        tv_i = true_values(rt_i)
        res_i = identify(log_i, rn_i, method="sampled", cutoff=None)
        record["ideal"] = _compare(res_i, tv_i)
        # The same log through the filtered formulation (the previous record's settings):
        # what the sampled formulation removes.
        record["ideal_filtered_method"] = _compare(
            identify(log_i, rn_i, cutoff=30.0, reach_periods=3.0, raw_acceleration=True, systematic=False), tv_i)
        record["ideal_counts_per_rev"] = IDEAL_COUNTS_PER_REV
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
