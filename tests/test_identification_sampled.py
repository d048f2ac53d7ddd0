"""The sample-exact formulation (fit.sampled_regressor) against the emulated rig's own integration.

With held voltages the sampled angles lie on a curve whose q'' jumps at every sample
edge; fit.py's sampled formulation (eighth-order stencils, Numerov-weighted regressor,
torque (u_k-1 + u_k) / 2) matches them to O(h^4). Checked here against the rig's RK4 (an
independent integration of the same model, exact at the samples to 1e-10) on a short
excitation with a 2^33 counts/rev encoder: the equation error, and the identified values.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from fivebar.runtime import Robot, quarc
from fivebar.runtime.identification.excitation import design_excitation, identification_columns
from fivebar.runtime.identification.experiment import run_excitation
from fivebar.runtime.identification.fit import (STENCIL_REACH, _clear_rows, identify, parameter_names,
                                                sample_derivatives, sampled_regressor)
from fivebar.runtime.identification.targets import IDEAL_COUNTS_PER_REV, nominal_and_truth, true_values
from fivebar.runtime.rig import Rig


@pytest.fixture(scope="module")
def fine_run():
    fine = dict(counts_per_rev=IDEAL_COUNTS_PER_REV, dac_bits=24)
    nominal, truth = (dataclasses.replace(p, **fine) for p in nominal_and_truth())
    rn, rt = Robot(nominal, backend="auto"), Robot(truth, backend="auto")
    ex = design_excitation(rn, duration=9.0, iterations=0, seed=3)
    quarc.configure(robot=rt, timing="lockstep")
    try:
        log = run_excitation(rn, ex)
    finally:
        quarc.configure()
    assert log.meta["failure"] is None
    # The exact angles at the samples: the same volts replayed on a fresh rig.
    rig = Rig(rt)
    q = np.empty((len(log.t), 2))
    for k in range(len(log.t)):
        q[k] = rig.q
        rig.write_volts(log.volts[k].copy())
        rig.step(1)
    counts = np.floor((q - q[0]) * IDEAL_COUNTS_PER_REV / (2 * np.pi) + 0.5)
    assert np.array_equal(counts, log.counts)  # the replay is the logged run
    return rn, rt, log, q


def test_the_sampled_regressor_matches_the_held_voltages_torque(fine_run):
    rn, rt, log, q = fine_run
    P = rn.parameters
    h = 1.0 / P.sample_rate
    u = P.gear_ratio * log.volts / P.torque_to_voltage
    tau = u.copy()
    tau[1:] = 0.5 * (u[1:] + u[:-1])
    tv = true_values(rt)
    beta = np.array([tv[n] for n in parameter_names(rn)])
    qd, qdd = sample_derivatives(q, h)
    rows = _clear_rows(q, qd, np.zeros(len(q), bool), 0.05, STENCIL_REACH)
    W = identification_columns(rn, q, qd, qdd)
    D2 = np.zeros_like(q)
    D2[1:-1] = (q[2:] - 2 * q[1:-1] + q[:-2]) / h**2
    W0 = identification_columns(rn, q, np.gradient(q, h, axis=0), D2)

    def rms(X, j):
        m = rows[:, j]
        return np.sqrt(np.mean((X[m, j] @ beta - tau[m, j]) ** 2) / np.mean(tau[m, j] ** 2))

    for j in range(2):
        exact = rms(sampled_regressor(W), j)
        # The sample-exact claim: equation error below 3e-7 of the torque (measured 6e-8 to 1e-7) ...
        assert exact < 3e-7, (j, exact)
        # ... where the regressor at the samples (no Numerov weights) is off at O(h^2), and so is
        # the usual pairing of the second difference with np.gradient's q' (2e-6 to 2e-5).
        assert rms(W, j) > 10 * exact, (j, rms(W, j), exact)
        assert rms(W0, j) > 10 * exact, (j, rms(W0, j), exact)


def test_ideal_sensors_identify_within_1e_6_in_the_record():
    """The committed record's ideal-sensor run (20 s, make identification-record)."""
    import json
    from pathlib import Path
    rec = json.loads((Path(__file__).resolve().parents[1] / "docs" / "identification_targets.json").read_text())
    assert rec["ideal_counts_per_rev"] == IDEAL_COUNTS_PER_REV
    for n, v in rec["ideal"].items():
        err = v["relative_error"] if v["relative_error"] is not None else v["absolute_error"]
        assert abs(err) <= 1e-6, (n, v)


def test_ideal_sensors_identify_within_3e_6_from_9_seconds(fine_run):
    """Live, on a 9 s log (the record's 20 s reach 1e-6): what is left is the encoder's
    quantisation at 2^33 counts/rev, which halves with each bit."""
    rn, rt, log, _ = fine_run
    tv = true_values(rt)
    res = identify(log, rn, method="sampled", cutoff=None)
    worst = {}
    for n, v, s in zip(res.names, res.values, res.std):
        err = (v - tv[n]) / abs(tv[n]) if tv[n] else v - tv[n]
        worst[n] = err
        assert abs(v - tv[n]) <= 3 * s, (n, v, tv[n], s)
    assert max(abs(e) for e in worst.values()) <= 3e-6, worst
    # The filtered formulation on the same log is far from it.
    old = identify(log, rn, cutoff=30.0, reach_periods=3.0, raw_acceleration=True, systematic=False)
    assert max(abs(v - tv[n]) / abs(tv[n]) for n, v in zip(old.names, old.values) if tv[n]) > 1e-5
