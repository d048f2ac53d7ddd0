"""Robot, the controllers and the shared checks (runtime/validation.py) under misuse.

Every case is one typed error (a FivebarError, and a ValueError) naming the argument and what
is allowed -- never NumPy's broadcasting message, its ComplexWarning, a NaN, an inf or a value
computed at a masked entry's fill value -- and the same answer on the C and NumPy backends.
"""
import warnings

import numpy as np
import pytest

from fivebar.runtime import NonFiniteError, Robot
from fivebar.runtime import validation
from fivebar.runtime.control import PID, ModelBased
from fivebar.runtime.errors import ArgumentError, FivebarError, RunTooLargeError, ShapeError

BACKENDS = ("c", "numpy")
Q = [2.0, 1.0]  # rad, in the workspace
X = [0.05, 0.17]  # m, reachable


@pytest.fixture(scope="module")
def robots():
    return {b: Robot.default(backend=b) for b in BACKENDS}


@pytest.fixture(autouse=True)
def numpy_warnings_are_errors():
    """A NumPy warning (ComplexWarning, overflow, ...) escaping a call fails the test."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


def refused(cls, call, *fragments):
    with pytest.raises(cls) as info:
        call()
    assert isinstance(info.value, FivebarError)
    for f in fragments:
        assert f in str(info.value), f"{f!r} not in {str(info.value)!r}"
    return info.value


# --- shapes ------------------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("method, args, names", [
    ("forward_dynamics", (np.ones((3, 2)), np.zeros((4, 2)), np.zeros((3, 2))), ("q (3, 2)", "qd (4, 2)", "tau (3, 2)")),
    ("reduced_terms", (np.ones((3, 2)), np.zeros((4, 2))), ("q (3, 2)", "qd (4, 2)")),
    ("reduced_coriolis", (np.ones((2, 3, 2)), np.zeros((3, 3, 2))), ("q (2, 3, 2)", "qd (3, 3, 2)")),
    ("gamma_dot_qd", (np.ones((3, 2)), np.zeros((4, 2))), ("q (3, 2)", "qd (4, 2)")),
    ("kinetic_energy", (np.ones((3, 2)), np.zeros((4, 2))), ("q (3, 2)", "qd (4, 2)")),
])
def test_mismatched_batches_name_both_arguments(robots, backend, method, args, names):
    err = refused(ShapeError, lambda: getattr(robots[backend], method)(*args), *names)
    assert "do not agree" in str(err) and "broadcast" not in type(err).__name__


@pytest.mark.parametrize("backend", BACKENDS)
def test_broadcasting_batches_still_work(robots, backend):
    r = robots[backend]
    q = r.inverse_kinematics(np.array([X, [0.04, 0.18]]))
    out = r.forward_dynamics(q, [0.0, 0.0], np.zeros((1, 2)))
    assert out.shape == (2, 2) and np.all(np.isfinite(out))


@pytest.mark.parametrize("call, shape", [
    (lambda r: r.forward_dynamics(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2))), (0, 2)),
    (lambda r: r.reduced_inertia(np.zeros((0, 3, 2))), (0, 3, 2, 2)),
    (lambda r: r.inverse_kinematics(np.zeros((0, 2))), (0, 2)),
    (lambda r: r.inverse_kinematics(np.zeros((0, 2)), full=True, masked=True), (0, 4)),
    (lambda r: r.tool_position(np.zeros((0, 2)), masked=True), (0, 2)),
    (lambda r: r.kinetic_energy(np.zeros((0, 2)), np.zeros((0, 2))), (0,)),
    (lambda r: r.full_inertia(np.zeros((2, 0, 4))), (2, 0, 4, 4)),
])
def test_empty_batches_return_empty_results_on_both_backends(robots, call, shape):
    for backend in BACKENDS:
        assert call(robots[backend]).shape == shape, backend


# --- values ------------------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("call, fragment", [
    (lambda r: r.tool_position(np.array([2.0 + 1e-9j, 1.0])), "q must be real"),
    (lambda r: r.forward_dynamics(Q, [0.0, 0.0], np.array([0.1j, 0.0])), "tau must be real"),
    (lambda r: r.inverse_kinematics(np.array(X, dtype=complex)), "p must be real"),
    (lambda r: r.reduced_inertia([2.0 + 0j, 1.0]), "q must be real"),  # a complex scalar in a list
    (lambda r: r.tool_position(["2.0", "1.0"]), "q must be an array of numbers"),
    (lambda r: r.tool_position([[2.0, 1.0], [3.0]]), "q must be an array of numbers"),
    (lambda r: r.tool_position(None), "q must be an array of numbers"),
])
def test_complex_and_non_numeric_inputs_are_refused_by_name(robots, backend, call, fragment):
    refused(ArgumentError, lambda: call(robots[backend]), fragment)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_masked_ik_result_is_never_evaluated_at_its_fill_value(robots, backend):
    r = robots[backend]
    points = np.array([X, [5.0, 5.0], [0.04, 0.18]])  # the middle one is out of reach
    q = r.inverse_kinematics(points, masked=True)
    assert q.mask[1].all() and not q.mask[[0, 2]].any()
    # Without masked=True: refused, naming the masked entries (not the tool point at q = 0).
    refused(ArgumentError, lambda: r.tool_position(q), "q has 2 masked entries", "masked=True")
    refused(ArgumentError, lambda: r.forward_dynamics(q, [0, 0], [0, 0]), "q has 2 masked entries")
    # With masked=True: the masked state stays masked, the others map back onto their points.
    back = r.tool_position(q, masked=True)
    assert back.mask[1].all() and not back.mask[[0, 2]].any()
    np.testing.assert_allclose(back[[0, 2]].data, points[[0, 2]], atol=1e-12)
    # q = 0 is in this robot's workspace: evaluated there it would not have been masked.
    assert not np.ma.getmaskarray(r.tool_position(np.zeros((1, 2)), masked=True)).any()
    # A masked tool point stays masked through the inverse kinematics too.
    p = np.ma.masked_array(points[[0, 2]], mask=[[False, False], [True, False]])
    res = r.inverse_kinematics(p, masked=True)
    assert res.mask[1].all() and not res.mask[0].any()


@pytest.mark.parametrize("backend", BACKENDS)
def test_kinetic_energy_overflow_is_a_typed_error(robots, backend):
    r = robots[backend]
    assert np.isfinite(r.kinetic_energy(Q, [1e3, 1e3]))
    err = refused(NonFiniteError, lambda: r.kinetic_energy(Q, [1e200, -1e200]), "kinetic energy", "overflows")
    np.testing.assert_array_equal(err.configuration, [1e200, -1e200])
    err = refused(NonFiniteError, lambda: r.kinetic_energy(np.array([Q, Q]), np.array([[1.0, 1.0], [1e160, 0.0]])))
    assert err.index == (1,)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("tol", [1e-300, 1e-12, 5e-6, 0.0, -1e-4, 1.0, float("nan"), True, "1e-4", 1e-4j])
def test_singular_tol_below_the_floor_is_refused_on_every_backend(backend, tol):
    refused(ArgumentError, lambda: Robot.default(backend=backend, singular_tol=tol), "singular_tol must be in [1e-05, 1)")


def _toward_the_singularity(robot, psi11=np.radians(150.0), lo=np.radians(-35.5), hi=np.radians(-35.3)):
    """States approaching the closure boundary (there links 13 and 23 align) from inside the
    workspace, 1e-3 rad down to 1e-14 rad from it: |sin| from about 2e-2 down to 1e-7."""
    fn = robot._backend.function("passive_angles")
    inside = fn(np.array([psi11, lo]), robot._p, 1.0)[1] == 0
    assert inside != (fn(np.array([psi11, hi]), robot._p, 1.0)[1] == 0)
    a, b = (lo, hi) if inside else (hi, lo)  # a inside, b outside
    for _ in range(60):
        m = 0.5 * (a + b)
        if fn(np.array([psi11, m]), robot._p, 1.0)[1] == 0:
            a = m
        else:
            b = m
    d = np.logspace(-3, -14, 111) * np.sign(a - b)
    return np.stack([np.full(d.size, psi11), a + d], -1)


def test_at_the_floor_both_backends_refuse_the_same_states_and_agree_on_the_rest():
    a, b = (Robot.default(backend=k, singular_tol=validation.SINGULAR_TOL_MIN) for k in BACKENDS)
    q = _toward_the_singularity(a)
    outs = []
    for r in (a, b):
        fn = r._backend.function("forward_dynamics")
        outs.append(fn(q, np.ones_like(q), np.full_like(q, 0.1), r._p, 1.0, r.singular_tol))
    (oa, sa), (ob, sb) = outs
    assert np.array_equal(sa, sb)
    assert np.any(sa == 0) and np.any(sa == 2)  # some refused as singular, some evaluated
    ok = sa == 0
    # One-ulp differences of sin/cos amplified by ~1/sin^2 (validation.SINGULAR_TOL_MIN): 3e-5 at worst.
    np.testing.assert_allclose(oa[ok], ob[ok], rtol=3e-5)
    for state, status in zip(q, sa):  # the public calls refuse exactly those
        for r in (a, b):
            if status:
                with pytest.raises(FivebarError):
                    r.forward_dynamics(state, [1.0, 1.0], [0.1, 0.1])
            else:
                assert np.all(np.isfinite(r.forward_dynamics(state, [1.0, 1.0], [0.1, 0.1])))


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("mode, fragment", [
    ((0, 1), "working_mode[0] must be +1 or -1, got 0"), ((1, 2), "working_mode[1] must be +1 or -1, got 2"),
    ((True, 1), "working_mode[0] must be +1 or -1, got True"), (1, "working_mode must be a pair of signs"),
    ((1, 1, 1), "working_mode must be a pair of signs"), ("+-", "working_mode must be a pair of signs"),
    ((np.array([1, 1]), 1), "working_mode[0] must be +1 or -1"),
])
def test_a_working_mode_given_to_the_inverse_kinematics_is_a_pair_of_signs(robots, backend, mode, fragment):
    refused(ArgumentError, lambda: robots[backend].inverse_kinematics(X, working_mode=mode), fragment)


# --- controllers ---------------------------------------------------------------------------

@pytest.mark.parametrize("kwargs, fragment", [
    (dict(kp=np.inf, kd=1.0), "kp must be finite and >= 0"),
    (dict(kp=-1.0, kd=1.0), "kp must be finite and >= 0"),
    (dict(kp=[1.0, np.nan], kd=1.0), "kp must be finite and >= 0"),
    (dict(kp=1.0, kd=-1.0), "kd must be finite and >= 0"),
    (dict(kp=1.0 + 2j, kd=1.0), "kp must be real"),
    (dict(kp=np.ones((3, 2)), kd=np.ones((4, 2))), "kp (3, 2), kd (4, 2)"),
    (dict(kp=np.ones(3), kd=1.0), "kp must be a scalar or of shape (..., 2)"),
    (dict(kp=1.0, kd=1.0, gear_ratio=0.0), "gear_ratio must be a finite number > 0"),
    (dict(kp=1.0, kd=1.0, torque_to_voltage=np.inf), "torque_to_voltage must be a finite number > 0"),
    (dict(kp=1.0, kd=1.0, v_limit=-5.0), "v_limit must be a finite number > 0"),
    (dict(kp=1.0, kd=1.0, rotor_inertia_reflected=-1e-3), "rotor_inertia_reflected must be finite and >= 0"),
])
def test_model_based_gains_are_refused_by_name(robot, kwargs, fragment):
    refused(ArgumentError, lambda: ModelBased(robot, **kwargs), fragment)


def test_model_based_needs_a_robot():
    refused(ArgumentError, lambda: ModelBased("robot", 1.0, 1.0), "robot must be a fivebar Robot")


@pytest.mark.parametrize("kwargs, fragment", [
    (dict(kp=[1.0, 1.0], ki=0, kd=0, dt=np.inf), "dt must be a finite number > 0"),
    (dict(kp=[1.0, 1.0], ki=0, kd=0, dt=0.0), "dt must be a finite number > 0"),
    (dict(kp=[1.0, 1.0], ki=0, kd=0, dt=True), "dt must be a finite number > 0"),
    (dict(kp=[1.0, 1j], ki=0, kd=0, dt=1e-3), "kp must be real"),
    (dict(kp=[1.0, 1.0], ki=[np.inf, 0], kd=0, dt=1e-3), "ki must be finite and >= 0"),
    (dict(kp=np.ones((3, 2)), ki=np.ones((4, 2)), kd=0, dt=1e-3), "kp (3, 2), ki (4, 2)"),
    (dict(kp=1.0, ki=0, kd=0, dt=1e-3, torque_to_voltage=1j), "torque_to_voltage must be a finite number > 0"),
    (dict(kp=1.0, ki=0, kd=0, dt=1e-3, derivative_cutoff=-1.0), "derivative_cutoff must be a finite number > 0"),
])
def test_pid_arguments_are_refused_by_name(kwargs, fragment):
    refused(ArgumentError, lambda: PID(**kwargs), fragment)


# --- the shared checks themselves ------------------------------------------------------------

@pytest.mark.parametrize("batch", [(2.5,), (True,), (-1,), (0,), ("3",), 3, "3", (np.inf,)])
def test_batch_shapes_are_whole_numbers(batch):
    refused(ArgumentError, lambda: validation.batch_shape(batch), "batch must be a tuple")


def test_batch_shapes_accept_numpy_and_integral_sizes():
    assert validation.batch_shape((np.int64(3), 2.0)) == (3, 2)
    assert validation.batch_shape(()) == ()


def test_the_memory_estimate_is_the_log_arrays_it_describes():
    """run_bytes counts what a log holds: a time row and the float64 arrays of batch + (2,)."""
    t = np.empty(101)
    logs = [np.empty((101, 3, 4, 2)) for _ in range(4)]
    assert validation.run_bytes(101, (3, 4), 4) == t.nbytes + sum(a.nbytes for a in logs)
    assert validation.log_rows(10, 1) == len(range(0, 11, 1))
    assert validation.log_rows(10, 3) == len(list(range(0, 11, 3)) + [10])  # 0 3 6 9 and the last
    assert validation.log_rows(9, 3) == len(range(0, 10, 3))


def test_a_run_is_refused_just_above_the_budget_and_accepted_just_below(monkeypatch):
    need = validation.run_bytes(1001, (10,), 4)
    monkeypatch.setattr(validation, "MEMORY_BUDGET", int(need))
    validation.check_run_size("test", 1001, (10,), 4, "advice")  # exactly fits
    monkeypatch.setattr(validation, "MEMORY_BUDGET", int(need) - 1)
    err = refused(RunTooLargeError, lambda: validation.check_run_size("test", 1001, (10,), 4, "do this", steps=1000),
                  "test: the log of this run needs 649 kB", "more than the 649 kB of memory available; do this",
                  "log_every >= 2 fits")
    assert err.needed == need and err.available == need - 1


# --- a battery: every option of every entry point, given nonsense ------------------------------

NONSENSE = [1j, "x", None, np.nan, np.inf, -1, True, [], object(), 2.5, 0, 1e300, -1e300]


def _entry_points():
    from fivebar.runtime.experiment import ideal_pid, run_on_rig
    from fivebar.runtime.rig import Rig
    from fivebar.runtime.simulate import rk4
    from fivebar.runtime.tuning import TABLE13_GAINS as G
    t10 = np.radians([133.4, 41.7])
    return {
        "Rig": (lambda r, **k: Rig(r, **k),
                dict(batch=(), q0=t10, drive="thesis", viscous=None, coulomb=None, stiction=None, rotor_inertia=None,
                     substeps=2, sample_rate=None, counts_per_rev=None, encoder_side="joint", stop_margin=0.05,
                     engine="auto")),
        "PID": (lambda r, **k: PID(**k),
                dict(kp=G[0], ki=G[1], kd=G[2], dt=1e-3, torque_to_voltage=None, v_limit=None, derivative_cutoff=200.0)),
        "ModelBased": (lambda r, **k: ModelBased(r, **k),
                       dict(kp=1.0, kd=1.0, mode="pd+g", gear_ratio=None, torque_to_voltage=None, v_limit=None,
                            rotor_inertia_reflected=0.0)),
        "rk4": (lambda r, **k: rk4(r, **k), dict(q0=t10, qd0=[0, 0], dt=1e-4, steps=10, torque=None, log_every=1)),
        "ideal_pid": (lambda r, **k: ideal_pid(r, **k),
                      dict(q0=t10, setpoint=t10, gains=G, duration=0.01, dt=1e-4, method="rk4", log_every=10)),
        "run_on_rig": (lambda r, **k: run_on_rig(Rig(r, q0=t10), **k),
                       dict(controller=PID(*G, dt=1e-3), setpoint=t10, duration=0.01, velocity_cutoff=50.0)),
        "Robot": (lambda r, **k: Robot.default(**k),
                  dict(backend="c", model="physical", assembly=None, working_mode=None, singular_tol=1e-4)),
    }


# Values that are legitimate for an option (None for an optional one, 0 for a rate of zero, ...).
ACCEPTED = {("Rig", "q0", None), ("Rig", "coulomb", 2.5), ("Rig", "coulomb", 1e300), ("Rig", "sample_rate", 2.5),
            ("Rig", "sample_rate", 1e300), ("Rig", "viscous", None), ("Rig", "coulomb", None), ("Rig", "stiction", None),
            ("Rig", "rotor_inertia", None), ("Rig", "sample_rate", None), ("Rig", "counts_per_rev", None),
            ("Rig", "viscous", 0), ("Rig", "coulomb", 0), ("Rig", "rotor_inertia", 0), ("Rig", "viscous", 2.5),
            ("Rig", "rotor_inertia", 2.5), ("Rig", "viscous", 1e300), ("Rig", "rotor_inertia", 1e300),
            ("Rig", "stiction", 2.5), ("Rig", "stiction", 1e300), ("Rig", "coulomb", 2.5 * 0),
            ("PID", "torque_to_voltage", None), ("PID", "v_limit", None), ("PID", "derivative_cutoff", None),
            ("PID", "kp", 0), ("PID", "ki", 0), ("PID", "kd", 0), ("PID", "kp", 2.5), ("PID", "ki", 2.5),
            ("PID", "kd", 2.5), ("PID", "kp", 1e300), ("PID", "ki", 1e300), ("PID", "kd", 1e300),
            ("PID", "dt", 2.5), ("PID", "dt", 1e300), ("PID", "torque_to_voltage", 2.5), ("PID", "v_limit", 2.5),
            ("PID", "torque_to_voltage", 1e300), ("PID", "v_limit", 1e300), ("PID", "derivative_cutoff", 2.5),
            ("PID", "derivative_cutoff", 1e300),
            ("ModelBased", "gear_ratio", None), ("ModelBased", "torque_to_voltage", None), ("ModelBased", "v_limit", None),
            ("ModelBased", "kp", 0), ("ModelBased", "kd", 0), ("ModelBased", "kp", 2.5), ("ModelBased", "kd", 2.5),
            ("ModelBased", "kp", 1e300), ("ModelBased", "kd", 1e300), ("ModelBased", "rotor_inertia_reflected", 0),
            ("ModelBased", "rotor_inertia_reflected", 2.5), ("ModelBased", "rotor_inertia_reflected", 1e300),
            ("ModelBased", "gear_ratio", 2.5), ("ModelBased", "gear_ratio", 1e300),
            ("ModelBased", "torque_to_voltage", 2.5), ("ModelBased", "torque_to_voltage", 1e300),
            ("ModelBased", "v_limit", 2.5), ("ModelBased", "v_limit", 1e300),
            ("rk4", "torque", None), ("rk4", "torque", 0), ("rk4", "torque", 2.5), ("rk4", "torque", -1),
            ("rk4", "torque", 1e300), ("rk4", "torque", -1e300), ("rk4", "steps", 0), ("rk4", "log_every", 1e300),
            ("rk4", "dt", 2.5), ("rk4", "dt", 1e300), ("ideal_pid", "dt", 1e300), ("ideal_pid", "duration", 2.5),
            ("run_on_rig", "duration", 2.5),
            ("ideal_pid", "duration", 0), ("ideal_pid", "log_every", 1e300), ("ideal_pid", "dt", 2.5),
            ("run_on_rig", "duration", 0), ("run_on_rig", "velocity_cutoff", 2.5),
            ("run_on_rig", "velocity_cutoff", 1e300),
            ("run_on_rig", "velocity_cutoff", None),  # None: the description's [control] velocity_cutoff
            ("Robot", "assembly", None), ("Robot", "working_mode", None), ("Robot", "assembly", -1)}


@pytest.mark.parametrize("entry", ["Rig", "PID", "ModelBased", "rk4", "ideal_pid", "run_on_rig", "Robot"])
def test_every_option_given_nonsense_is_a_typed_error(robots, entry):
    """Each option of each entry point, given each value of NONSENSE: accepted (a legitimate
    value, listed) or a FivebarError -- never a TypeError, a raw ValueError or a NumPy message."""
    r = robots["c"]
    call, options = _entry_points()[entry]
    raw = []
    for name in options:
        for bad in NONSENSE:
            kwargs = dict(options, **{name: bad})
            try:
                call(r, **kwargs)
            except FivebarError as exc:
                assert name in str(exc) or name in getattr(exc, "argument", "") or entry in ("rk4", "ideal_pid"), \
                    (entry, name, bad, str(exc))
                continue
            except Exception as exc:  # noqa: BLE001 - what the test is looking for
                raw.append(f"{entry}({name}={bad!r}): {type(exc).__name__}: {exc}")
                continue
            try:
                accepted = (entry, name, bad) in ACCEPTED
            except TypeError:  # an unhashable value: only an empty list as a batch shape (= ()) is one
                accepted = (entry, name, repr(bad)) == ("Rig", "batch", "[]")
            if not accepted:
                raw.append(f"{entry}({name}={bad!r}) was accepted")
    assert not raw, "\n".join(raw)


def test_the_suggested_log_every_is_the_smallest_that_fits(monkeypatch):
    """For every small run and budget: the log_every the refusal names fits, one less does not
    (the rows counted as simulate.log_steps keeps them)."""
    from fivebar.runtime.simulate import log_steps
    for steps in range(1, 120):
        for budget_rows in range(2, 30):
            monkeypatch.setattr(validation, "MEMORY_BUDGET", int(validation.run_bytes(budget_rows, (3,), 4)))
            if len(log_steps(steps, 1)) <= budget_rows:
                continue
            with pytest.raises(RunTooLargeError) as info:
                validation.check_run_size("t", validation.log_rows(steps, 1), (3,), 4, "", steps=steps)
            k = int(str(info.value).split("log_every >= ")[1].split(" ")[0])
            assert len(log_steps(steps, k)) <= budget_rows
            assert k == 1 or len(log_steps(steps, k - 1)) > budget_rows
