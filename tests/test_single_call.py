"""The lean single-state path (cffi, scalar C function) gives what the batch path gives,
and leaves every failure to the validating path (the same typed errors)."""
import numpy as np
import pytest

from fivebar.runtime import ClosureError, NonFiniteError, Robot


@pytest.fixture(scope="module")
def pair():
    return Robot.default(backend="c"), Robot.default(backend="numpy")


def test_single_states_equal_the_batch_and_numpy(pair, rng):
    rc, rn = pair
    pts = np.column_stack([rng.uniform(0.0, 0.08, 50), rng.uniform(0.12, 0.2, 50)])
    qs = rn.inverse_kinematics(pts)
    for q in qs:
        qd, tau = rng.normal(size=2), 0.01 * rng.normal(size=2)
        for args in ((q, qd, tau), (q.tolist(), tuple(qd), list(tau))):
            got = rc.forward_dynamics(*args)
            assert isinstance(got, np.ndarray) and got.shape == (2,)
            assert np.allclose(got, rn.forward_dynamics(q, qd, tau), rtol=1e-12, atol=1e-12)
        assert np.allclose(rc.tool_position(list(q)), rn.tool_position(q), atol=1e-15)
        assert rc.reduced_inertia(q).shape == (2, 2)
        assert np.allclose(rc.reduced_inertia(q), rn.reduced_inertia(q), rtol=1e-12)
    assert type(rc._fc_forward_dynamics).__name__ == "builtin_function_or_method", "the C entry point was not taken"


def test_without_the_entry_point_the_cffi_path_serves(rng):
    """The fallback when the extension cannot be built: the cffi single call, the same values."""
    rc, rn = Robot.default(backend="c"), Robot.default(backend="numpy")
    for name in ("forward_dynamics", "tool_position", "reduced_inertia"):
        setattr(rc, f"_fc_{name}", None)
    q = np.radians([120.0, 60.0])
    got = rc.forward_dynamics(q, [0.3, -0.1], [0.01, 0.0])
    assert np.allclose(got, rn.forward_dynamics(q, [0.3, -0.1], [0.01, 0.0]), rtol=1e-12, atol=1e-12)
    assert rc._single_fns, "the cffi path was not taken"


def test_single_state_failures_are_the_typed_errors(pair):
    rc, _ = pair
    with pytest.raises(ValueError, match="finite"):
        rc.forward_dynamics([np.nan, 1.0], [0, 0], [0, 0])
    with pytest.raises(NonFiniteError):
        rc.forward_dynamics([2.0, 1.0], [1e160, 1e160], [0.0, 0.0])
    qt = rc.full_coordinates(np.radians([120.0, 60.0]))
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 2\)"):
        rc.forward_dynamics([2.0, 1.0, 3.0], [0, 0], [0, 0])
    assert np.all(np.isfinite(qt))
    with pytest.raises(ClosureError):  # out of the workspace: the loop cannot close
        rc.forward_dynamics(np.radians([180.0, 0.0]), [0.0, 0.0], [0.0, 0.0])
    # bools and strings are not numbers on either path
    with pytest.raises(ValueError):
        rc.forward_dynamics(["a", 1.0], [0, 0], [0, 0])


# --- the METH_FASTCALL entry point (runtime/single_call.py) --------------------------------


def _states(rn, rng, n=40):
    pts = np.column_stack([rng.uniform(0.0, 0.08, n), rng.uniform(0.12, 0.2, n)])
    return rn.inverse_kinematics(pts), rng.normal(size=(n, 2)), 0.01 * rng.normal(size=(n, 2))


def test_entry_point_is_bit_identical_to_the_scalar_c_function(pair, rng):
    """The extension calls the generated scalar function itself: the same bits as calling that
    function in the -O3 -march=native library through cffi (ABI mode), state by state."""
    rc, rn = pair
    qs, qds, taus = _states(rn, rng)
    assert rc.forward_dynamics(qs[0], qds[0], taus[0]) is not None
    fd = rc._fc_forward_dynamics
    assert type(fd).__name__ == "builtin_function_or_method", "the C entry point was not loaded"
    ffi, lib = rc._backend._ffi, rc._backend._clib
    cfn = getattr(lib, f"fivebar_{rc.model}_forward_dynamics")
    p = ffi.cast("double *", rc._p.ctypes.data)
    for q, qd, tau in zip(qs, qds, taus):
        out = ffi.new("double[2]")
        assert cfn(list(q), list(qd), list(tau), p, float(rc.assembly), rc.singular_tol, out) == 0
        got = rc.forward_dynamics(q, qd, tau)
        assert got.dtype == np.float64 and got.shape == (2,)
        assert got.tobytes() == np.array(list(out)).tobytes()
        # and the NumPy reference agrees to rounding (a different formulation of the same sums)
        assert np.allclose(got, rn.forward_dynamics(q, qd, tau), rtol=1e-12, atol=1e-12)
        pos = rc.tool_position(q)
        assert pos.shape == (2,) and np.allclose(pos, rn.tool_position(q), atol=1e-15)
        M = rc.reduced_inertia(q)
        assert M.shape == (2, 2) and np.allclose(M, rn.reduced_inertia(q), rtol=1e-12)


def test_entry_point_declines_what_it_does_not_check(pair):
    """Anything but plain finite float64 states returns None, so the validating path decides."""
    rc, _ = pair
    rc.forward_dynamics(np.radians([120.0, 60.0]), np.zeros(2), np.zeros(2))
    fd = rc._fc_forward_dynamics
    q = np.radians([120.0, 60.0])
    z = np.zeros(2)
    p, a, tol = rc._p, rc.assembly, rc.singular_tol
    assert fd(q, z, z, p, a, tol) is not None
    assert fd(list(q), (0.0, 0.0), [0.0, 0.0], p, a, tol) is not None
    strided = np.zeros(4)[::2]
    assert np.array_equal(fd(q, strided, z, p, a, tol), fd(q, z, z, p, a, tol))
    declined = [
        (q.astype(np.float32), z, z), (q[None], z, z), (np.zeros(3), z, z), ([1, 2], z, z),
        (np.array([np.nan, 1.0]), z, z), (q, np.array([np.inf, 0.0]), z), (np.radians([800.0, 60.0]), z, z),
        (np.ma.masked_array(q), z, z), (q.astype(">f8"), z, z), (np.radians([180.0, 0.0]), z, z),  # no closure
        (q, [1e160, 1e160], z),  # overflow: status 4
    ]
    for args in declined:
        assert fd(*args, p, a, tol) is None, args
    assert fd(q, z, z, p[:-1], a, tol) is None
    assert fd(q, z, z, p, "1", tol) is None
    assert fd(q, z, z, p, a) is None


def test_numpy_robot_has_no_entry_point(pair):
    _, rn = pair
    assert rn._fc_forward_dynamics is None and rn._fc_tool_position is None
