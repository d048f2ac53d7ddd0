"""The single-run loops' sin and cos of an RK4 stage by rotation from the step's start
(templates/loop.c.j2, sincos_step): against sin and cos in 120-bit arithmetic (mpmath), the
fallback beyond |d| = 2^-5, and a single rig run against the same run in a batch (the lanes
evaluate sin and cos at every stage)."""
from __future__ import annotations

import ctypes

import mpmath
import numpy as np
import pytest

from fivebar.runtime import Robot
from fivebar.runtime.control import PID
from fivebar.runtime.experiment import run_on_rig
from fivebar.runtime.rig import Rig
from fivebar.runtime.tuning import TABLE13_GAINS


@pytest.fixture(scope="module")
def lib():
    return Robot.default(backend="c")._backend._lib


def _call(lib, name, *arrays, n):
    fn = getattr(lib, f"fivebar_physical_{name}")
    fn.restype = None
    fn.argtypes = [ctypes.c_long] + [ctypes.c_void_p] * 3
    s, c = np.empty(n), np.empty(n)
    fn(n, *(np.ascontiguousarray(a).ctypes.data for a in arrays), s.ctypes.data, c.ctypes.data)
    return s, c


def _step(lib, x0, d):
    return _call(lib, "loop_sincos_step", np.column_stack([x0, d]), n=len(x0))


def test_rotation_is_within_an_ulp_of_the_exact_values(lib):
    rng = np.random.default_rng(7)
    n = 3000
    x0 = rng.uniform(-4.0, 4.0, n)
    d = rng.uniform(-2.0**-5, 2.0**-5, n) * 10.0 ** rng.uniform(-7.0, 0.0, n)  # every scale of step
    s, c = _step(lib, x0, d)
    mpmath.mp.prec = 120
    exact = [(mpmath.sin(mpmath.mpf(a) + mpmath.mpf(b)), mpmath.cos(mpmath.mpf(a) + mpmath.mpf(b)))
             for a, b in zip(x0, d)]
    err_s = max(abs(float(e[0] - mpmath.mpf(v))) for e, v in zip(exact, s))
    err_c = max(abs(float(e[1] - mpmath.mpf(v))) for e, v in zip(exact, c))
    # Measured 1.6e-16 (0.73 ulp of 1): the start's sincos (< 1 ulp) and the rotation's rounding.
    assert err_s <= 2.0**-52 and err_c <= 2.0**-52, (err_s, err_c)
    # Not the loop's sincos of fl(x0 + d) itself (the rotation is its own evaluation).
    s_direct, _ = _call(lib, "loop_sincos", x0 + d, n=n)
    assert not np.array_equal(s, s_direct) and np.abs(s - s_direct).max() < 4e-16


def test_long_steps_and_nan_fall_back_to_sincos(lib):
    x0 = np.array([0.3, -2.0, 1.0, 1.0, 0.5])
    d = np.array([2.0**-5 * 1.0001, -0.5, 3.0, -40.0, np.nan])
    s, c = _step(lib, x0, d)
    s_direct, c_direct = _call(lib, "loop_sincos", x0 + d, n=len(x0))
    assert np.array_equal(s[:4], s_direct[:4]) and np.array_equal(c[:4], c_direct[:4])
    assert np.isnan(s[4]) and np.isnan(c[4])


@pytest.mark.parametrize("friction", [True, False])
def test_a_single_rig_run_stays_with_the_same_run_in_a_batch(friction):
    """3 s of the thesis's loop: the single run (scalar loop, rotated stages) and run 0 of a
    batch of 8 (lanes, sincos at every stage) apart by rounding only."""
    robot = Robot.default(backend="c")
    kw = {} if friction else {"coulomb": 0.0, "stiction": 0.0}
    gains = [np.asarray(g, float) for g in TABLE13_GAINS]
    one = run_on_rig(Rig(robot, substeps=10, **kw), PID(*gains, dt=1e-3), np.radians([120.0, 60.0]), 3.0)
    many = run_on_rig(Rig(robot, batch=(8,), substeps=10, **kw), PID(*(np.tile(g, (8, 1)) for g in gains), dt=1e-3),
                      np.tile(np.radians([120.0, 60.0]), (8, 1)), 3.0)
    assert np.abs(one.q - many.q[:, 0]).max() < 1e-13
    assert np.abs(one.qd - many.qd[:, 0]).max() < 1e-12
    assert np.abs(one.q[-1] - one.q[0]).max() > 0.1  # it moved
