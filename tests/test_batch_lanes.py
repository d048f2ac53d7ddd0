"""The batch forward dynamics across lanes (templates/batch_lanes.c.j2) against the scalar C
function, state by state: the same status for every kind of failure (the first failed check
wins, as in the scalar function's early returns) and the same q'' where it succeeds, in full
and short lane groups."""
import ctypes

import numpy as np
import pytest

from fivebar.runtime.backend import load_backend

from reference import sample_states

MODELS = ("physical", "thesis")


def _kernel(backend, model, suffix):
    fn = getattr(backend._lib, f"fivebar_{model}_forward_dynamics_{suffix}")
    fn.restype = ctypes.c_long
    fn.argtypes = [ctypes.c_long] + [ctypes.c_void_p] * 4 + [ctypes.c_double] * 2 + [ctypes.c_void_p] * 2
    return fn


def _run(fn, q, qd, tau, p, assembly, tol):
    q, qd, tau = (np.ascontiguousarray(a, dtype=np.float64) for a in (q, qd, tau))
    out = np.full(q.shape, -7.0)
    status = np.full(len(q), -1, dtype=np.intc)
    failed = fn(len(q), q.ctypes.data, qd.ctypes.data, tau.ctypes.data, p.ctypes.data, assembly, tol,
                out.ctypes.data, status.ctypes.data)
    return out, status, failed


def _hostile_batch(robot, rng):
    """Good states with, in between, every failure the scalar function reports: a NaN or an
    infinity in each input, no closure, a singular pose, rates that overflow."""
    q, qd, tau = sample_states(robot, 40, rng)
    q, qd, tau = q.copy(), qd.copy(), tau.copy()
    q[1, 0] = np.nan
    q[2, 1] = np.inf
    qd[3, 0] = -np.inf
    qd[4, 1] = np.nan
    tau[5, 0] = np.inf
    tau[6, 1] = np.nan
    q[7] = [np.pi, 0.0]            # the two distal links cannot meet: no closure (1)
    qd[8] = [1e200, 0.0]           # the products overflow: non-finite result (4)
    q[9] = [np.nan, np.pi]         # non-finite input before no closure: 4, not 1
    q[10], qd[10] = [np.pi, 0.0], [np.inf, 0.0]  # no closure, but the input check comes first: 4
    return q, qd, tau


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("n", [40, 37, 3])  # full groups of 8, a short last group, one short group only
def test_lanes_give_the_scalar_functions_status_and_result(robot, model, n):
    backend = load_backend("c", model)
    lanes, scalar = _kernel(backend, model, "lanes"), _kernel(backend, model, "batch")
    p = robot._p if model == robot.model else np.ascontiguousarray(
        backend.module.extended_parameters(robot.parameters.vector()))
    q, qd, tau = _hostile_batch(robot, np.random.default_rng(3))
    rows = slice(-n, None) if n < 11 else slice(0, n)  # (3: the last, good states only)
    q, qd, tau = q[rows], qd[rows], tau[rows]
    for tol in (1e-4, 0.5):  # 0.5: poses near the parallel singularity fail (2)
        out_l, st_l, failed_l = _run(lanes, q, qd, tau, p, robot.assembly, tol)
        out_s, st_s, failed_s = _run(scalar, q, qd, tau, p, robot.assembly, tol)
        assert st_l.tolist() == st_s.tolist()
        assert failed_l == failed_s == np.count_nonzero(st_s)
        ok = st_s == 0
        np.testing.assert_allclose(out_l[ok], out_s[ok], rtol=1e-12, atol=1e-12)
        if n >= 11:
            assert {0, 1, 4} <= set(st_s.tolist())
        if tol == 0.5:
            assert 2 in st_s.tolist() or n < 11


def test_the_first_failed_check_wins(robot):
    """A state failing several checks reports the first one, as the scalar function's early return."""
    backend = load_backend("c", robot.model)
    lanes = _kernel(backend, robot.model, "lanes")
    q = np.array([[np.pi, 0.0], [np.pi, 0.0], [np.nan, 0.0]])
    qd = np.array([[0.0, 0.0], [0.0, np.nan], [1e200, 0.0]])
    tau = np.zeros((3, 2))
    out, status, failed = _run(lanes, q, qd, tau, robot._p, robot.assembly, 1e-4)
    assert status.tolist() == [1, 4, 4] and failed == 3


@pytest.mark.parametrize("n", [37, 5])
def test_the_beyond_count_is_the_number_of_entries_of_q_beyond_the_limit(robot, n):
    """The kernel's degrees-hint count (made on the groups it loads) against NumPy's, with
    entries beyond in full and short groups, on either sign, and a NaN that does not count."""
    backend = load_backend("c", robot.model)
    fn = getattr(backend._lib, f"fivebar_{robot.model}_forward_dynamics_lanes_beyond")
    fn.restype = ctypes.c_long
    fn.argtypes = [ctypes.c_long] + [ctypes.c_void_p] * 4 + [ctypes.c_double] * 2 + [ctypes.c_void_p] * 2 + \
        [ctypes.c_double, ctypes.c_void_p]
    q, qd, tau = (np.ascontiguousarray(a) for a in sample_states(robot, n, np.random.default_rng(5)))
    q[n - 1, 1], q[0, 0], q[n // 2, 1], q[1, 1] = 40.0, -13.0, np.nan, 12.0
    limit = 12.5
    out, status, far = np.empty_like(q), np.empty(n, dtype=np.intc), ctypes.c_long(-1)
    failed = fn(n, q.ctypes.data, qd.ctypes.data, tau.ctypes.data, robot._p.ctypes.data, robot.assembly, 1e-4,
                out.ctypes.data, status.ctypes.data, limit, ctypes.addressof(far))
    assert far.value == np.count_nonzero(np.abs(q[np.isfinite(q)]) > limit) == 2
    assert failed == np.count_nonzero(status) >= 1  # (the NaN state)
