"""The simulators, the rig and run_on_rig under misuse: shapes, sizes, values, one meaning per engine.

Each bad call is refused before any work starts (the integrators and the generated loop are
replaced by functions that fail the test), by one typed error naming the argument(s), their
shapes and what is allowed; refused runs say how much memory they need and what to change.
"""
import warnings

import numpy as np
import pytest

from fivebar.runtime import Robot
from fivebar.runtime import engine as engine_module
from fivebar.runtime import experiment, simulate, validation
from fivebar.runtime.control import PID, ModelBased
from fivebar.runtime.errors import ArgumentError, FivebarError, RunTooLargeError, ShapeError
from fivebar.runtime.experiment import ideal_pid, run_on_rig
from fivebar.runtime.rig import Rig
from fivebar.runtime.simulate import rk4
from fivebar.runtime.tuning import TABLE13_GAINS

BACKENDS = ("c", "numpy")
CAL = np.radians([150.0, 30.0])
T10 = np.radians([133.4, 41.7])
G = TABLE13_GAINS
GIB = 2**30


@pytest.fixture(scope="module")
def robots():
    return {b: Robot.default(backend=b) for b in BACKENDS}


@pytest.fixture
def no_work(monkeypatch):
    """Any integration or generated-loop call fails the test: refusals must come first."""
    def never(*args, **kwargs):
        raise AssertionError("the run started although its arguments were bad")
    monkeypatch.setattr(simulate, "integrate", never)
    monkeypatch.setattr(experiment, "integrate", never)
    monkeypatch.setattr(experiment, "_ideal_solve_ivp", never)
    monkeypatch.setattr(engine_module.LoopEngine, "_integrate", never)
    monkeypatch.setattr(engine_module.CRigEngine, "run", never)
    monkeypatch.setattr(Rig, "step", never)
    # A fixed budget: the messages (and what is refused) do not depend on the machine.
    monkeypatch.setattr(validation, "MEMORY_BUDGET", 8 * GIB)


@pytest.fixture(autouse=True)
def numpy_warnings_are_errors():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        yield


def refused(cls, call, *fragments):
    with pytest.raises(cls) as info:
        call()
    assert isinstance(info.value, FivebarError) and isinstance(info.value, ValueError)
    for f in fragments:
        assert f in str(info.value), f"{f!r} not in {str(info.value)!r}"
    return info.value


# --- shapes ------------------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("kwargs, fragment", [
    (dict(q0=np.tile(T10, (4, 1))), "q0 (4, 2) does not fit the rig's batch (3,)"),
    (dict(viscous=np.zeros((4, 2))), "viscous (4, 2) does not fit the rig's batch (3,)"),
    (dict(coulomb=np.zeros((4, 1))), "coulomb (4, 1) does not fit"),
    (dict(stiction=np.zeros((2, 3, 2))), "stiction (2, 3, 2) does not fit"),
    (dict(rotor_inertia=np.zeros(3)), "rotor_inertia (3,) does not fit"),
    (dict(q0=T10 + 1j), "q0 must be real"),
])
def test_rig_per_rig_arguments_must_fit_its_batch(robots, backend, kwargs, fragment):
    refused(ArgumentError, lambda: Rig(robots[backend], batch=(3,), **kwargs), fragment)


@pytest.mark.parametrize("batch", [(2.5,), (True,), (0,), (-2,), ("3",), 3])
def test_rig_batch_is_whole_sizes(robots, batch):
    refused(ArgumentError, lambda: Rig(robots["numpy"], batch=batch), "batch must be a tuple")


def test_rig_batch_of_integral_floats_is_accepted(robots):
    assert Rig(robots["numpy"], batch=(2.0,)).q.shape == (2, 2)


@pytest.fixture(scope="module")
def rigs(robots):
    return {b: Rig(robots[b], batch=(3,), q0=T10) for b in BACKENDS}


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("controller, setpoint, fragment", [
    (lambda: PID(*G, dt=1e-3), np.tile(T10, (4, 1)), "setpoint (4, 2) does not fit the rig's batch (3,)"),
    (lambda: PID(*G, dt=1e-3), np.tile(T10, (11, 4, 1)), "setpoint (11, 4, 2) does not fit a set-point series"),
    (lambda: PID(np.ones((4, 2)), *G[1:], dt=1e-3), T10, "controller.kp (4, 2) does not fit the rig's batch (3,)"),
    (lambda: PID(G[0], np.ones((4, 2)), G[2], dt=1e-3), T10, "controller.ki (4, 2)"),
    (lambda: PID(*G, dt=1e-3), T10 + 1j, "setpoint must be real"),
    (lambda: PID(*G, dt=1e-3), [T10[0], np.nan], "setpoint must be finite"),
])
def test_run_on_rig_refuses_set_points_and_gains_of_another_batch(robots, rigs, no_work, backend, controller, setpoint,
                                                                   fragment):
    refused(ShapeError if "fit" in fragment else ArgumentError,
            lambda: run_on_rig(rigs[backend], controller(), setpoint, 0.01), fragment)


@pytest.mark.parametrize("backend", BACKENDS)
def test_run_on_rig_refuses_model_based_gains_of_another_batch(robots, rigs, no_work, backend):
    mb = ModelBased(robots[backend], kp=np.ones((4, 2)), kd=1.0)
    refused(ShapeError, lambda: run_on_rig(rigs[backend], mb, T10, 0.01), "controller.kp (4, 2)")


@pytest.mark.parametrize("backend", BACKENDS)
def test_run_on_rig_refuses_what_is_not_a_rig_or_a_controller(robots, rigs, no_work, backend):
    refused(ArgumentError, lambda: run_on_rig("rig", PID(*G, dt=1e-3), T10, 0.01), "rig must be a fivebar Rig")
    refused(ArgumentError, lambda: run_on_rig(rigs[backend], object(), T10, 0.01), "controller must have a volts")


@pytest.mark.parametrize("backend", BACKENDS)
def test_write_volts_of_another_batch_is_refused(rigs, backend):
    refused(ShapeError, lambda: rigs[backend].write_volts(np.zeros((4, 2))), "volts (4, 2) does not fit the rig's batch (3,)")
    refused(ArgumentError, lambda: rigs[backend].write_volts(np.zeros((3, 2)) + 1j), "volts must be real")


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("call, names", [
    (lambda r: ideal_pid(r, np.tile(CAL, (3, 1)), np.tile(T10, (4, 1)), G, 0.01), ("q0 (3, 2)", "setpoint (4, 2)")),
    (lambda r: ideal_pid(r, np.tile(CAL, (3, 1)), T10, (np.ones((4, 2)), *G[1:]), 0.01), ("q0 (3, 2)", "kp (4, 2)")),
    (lambda r: ideal_pid(r, CAL, T10, (G[0], np.ones((3, 2)), np.ones((4, 2))), 0.01), ("ki (3, 2)", "kd (4, 2)")),
    (lambda r: ideal_pid(r, np.tile(CAL, (3, 1)), np.tile(T10, (2, 1)), G, 0.01, method="solve_ivp"),
     ("q0 (3, 2)", "setpoint (2, 2)")),
    (lambda r: rk4(r, np.tile(CAL, (3, 1)), np.zeros((4, 2)), 1e-4, 10), ("q0 (3, 2)", "qd0 (4, 2)")),
    (lambda r: rk4(r, np.tile(CAL, (3, 1)), [0, 0], 1e-4, 10, torque=np.zeros((4, 2))), ("q0 (3, 2)", "torque (4, 2)")),
])
def test_simulators_name_both_mismatched_arguments(robots, no_work, backend, call, names):
    refused(ShapeError, lambda: call(robots[backend]), *names, "do not agree")


# --- sizes -------------------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
def test_a_rig_run_whose_log_cannot_fit_is_refused_at_once(robots, no_work, backend):
    """The issue's case: a million rigs for 1 s (1001 samples x 4 logs x 10^6 x 2 doubles)."""
    big = Rig(robots[backend], batch=(10**6,), q0=T10, engine="numpy")  # (the C rig is the same object)
    err = refused(RunTooLargeError, lambda: run_on_rig(big, PID(*G, dt=1e-3), T10, 1.0),
                  "run_on_rig: the log of this run needs 64.1 GB (1001 samples x 1000000 runs x 4 arrays",
                  "more than the 8.59 GB of memory available", "shorten the run (duration), or split the batch")
    assert err.needed == validation.run_bytes(1001, (10**6,), 4) and err.available == 8 * GIB
    assert err.argument == "duration"


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("call, fragments", [
    (lambda r, rig: run_on_rig(rig, PID(*G, dt=1e-3), T10, 1e9), ("needs 72 TB (1e+12 samples",)),
    (lambda r, rig: ideal_pid(r, CAL, T10, G, 1e9), ("ideal_pid: the log of this run needs", "log_every >= ")),
    (lambda r, rig: ideal_pid(r, CAL, T10, G, 1.0, dt=1e-300), ("duration / dt = 1e+300 steps is beyond",)),
    (lambda r, rig: ideal_pid(r, CAL, T10, G, 1e300, dt=1e-4), ("steps is beyond what a run can take",)),
    (lambda r, rig: rk4(r, CAL, [0, 0], 1e-4, 10**13), ("rk4: the log of this run needs 720 TB", "log_every >= ")),
    (lambda r, rig: rk4(r, CAL, [0, 0], 1e-4, 2**60, log_every=2**50), ("steps must be a whole number >= 0 and <= 9.007e+15",)),
    (lambda r, rig: rk4(r, np.tile(CAL, (10**4, 1)), [0, 0], 1e-4, 10**5), ("needs 64 GB", "log_every >= 8")),
])
def test_runs_that_cannot_fit_are_refused_before_they_start(robots, rigs, no_work, backend, call, fragments):
    refused(ArgumentError, lambda: call(robots[backend], Rig(robots[backend], q0=T10)), *fragments)


def test_the_suggested_log_every_fits(robots, monkeypatch):
    """The log_every the refusal suggests makes the same run fit (and one less does not)."""
    monkeypatch.setattr(validation, "MEMORY_BUDGET", int(validation.run_bytes(100, (4,), 4)))
    r = robots["numpy"]
    err = refused(RunTooLargeError, lambda: rk4(r, np.tile(CAL, (4, 1)), [0, 0], 1e-5, 300))
    k = int(str(err).split("log_every >= ")[1].split(" ")[0])
    traj = rk4(r, np.tile(CAL, (4, 1)), [0, 0], 1e-5, 300, log_every=k)
    assert traj.q.shape[1:] == (4, 2) and len(traj.t) <= 100
    assert k == 4  # ceil(300 / 99): 76 rows; log_every 3 keeps 101
    refused(RunTooLargeError, lambda: rk4(r, np.tile(CAL, (4, 1)), [0, 0], 1e-5, 300, log_every=k - 1))


def test_a_rig_batch_whose_state_cannot_fit_is_refused(robots, no_work):
    refused(RunTooLargeError, lambda: Rig(robots["numpy"], batch=(10**12,)),
            "Rig: the state of this batch of rigs needs 256 TB", "make the batch smaller")


# --- values ------------------------------------------------------------------------------

@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("log_every, method", [(-1, "rk4"), (0, "rk4"), (True, "rk4"), (2.5, "rk4"), ("10", "rk4"),
                                               (-1, "solve_ivp"), (True, "solve_ivp")])
def test_ideal_pid_log_every_is_a_whole_number(robots, no_work, backend, log_every, method):
    refused(ArgumentError, lambda: ideal_pid(robots[backend], CAL, T10, G, 0.01, log_every=log_every, method=method),
            "log_every must be a whole number >= 1")


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("kwargs, fragment", [
    (dict(log_every=-1), "log_every must be a whole number >= 1"),
    (dict(log_every=True), "log_every must be a whole number >= 1"),
    (dict(dt=np.inf), "dt must be a finite number > 0"),
    (dict(dt=-1e-4), "dt must be a finite number > 0"),
    (dict(steps=-1), "steps must be a whole number >= 0"),
    (dict(steps=2.5), "steps must be a whole number >= 0"),
    (dict(qd0=[0.0, 1j]), "qd0 must be real"),
    (dict(torque=[0.0, 1j]), "torque must be real"),
    (dict(torque=[0.0, np.inf]), "torque must be finite"),
])
def test_rk4_arguments_are_refused_by_name(robots, no_work, backend, kwargs, fragment):
    args = dict(q0=CAL, qd0=[0.0, 0.0], dt=1e-4, steps=10) | kwargs
    refused(ArgumentError, lambda: rk4(robots[backend], **args), fragment)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("gains, fragment", [
    ((np.inf, 0.1, 0.1), "kp must be finite and >= 0"),
    (((1.7, 2.3), (-0.1, 0.1), (0.1, 0.1)), "ki must be finite and >= 0"),
    (((1.7, 2.3j), (0.1, 0.1), (0.1, 0.1)), "kp must be real"),
    (((1.7, 2.3), (0.1, 0.1)), "gains must be (kp, ki, kd)"),
])
def test_ideal_pid_gains_are_refused_by_name(robots, no_work, backend, gains, fragment):
    refused(ArgumentError, lambda: ideal_pid(robots[backend], CAL, T10, gains, 0.01), fragment)


@pytest.mark.parametrize("backend", BACKENDS)
def test_model_based_nonsense_gains_never_run(robots, backend):
    for kp in (np.inf, -1.0, np.nan):
        refused(ArgumentError, lambda: ModelBased(robots[backend], kp=kp, kd=1.0), "kp must be finite and >= 0")


# --- one meaning in every engine -----------------------------------------------------------

@pytest.mark.parametrize("engine", ["c", "numpy"])
@pytest.mark.parametrize("dt", [0.01, 2e-3, 5e-4, 1e-3 * (1 + 1e-6)])
def test_a_pid_period_that_is_not_the_boards_is_refused_by_every_engine(robots, no_work, engine, dt):
    """The issue's case: PID(dt=0.01) on a 1 kHz rig ended 0.5 deg apart in C and NumPy."""
    rig = Rig(robots["c"], q0=CAL, engine=engine)
    refused(ArgumentError, lambda: run_on_rig(rig, PID(*G, dt=dt), T10, 0.05),
            f"dt = {dt:g} s is not the rig's sample period 0.001 s (1000 Hz)", "dt=1/rig.sample_rate")


def test_a_pid_at_the_boards_period_gives_the_same_run_in_both_engines(robots):
    out = {}
    for engine in ("c", "numpy"):
        rig = Rig(robots["c"], q0=CAL, engine=engine, sample_rate=500.0)
        out[engine] = run_on_rig(rig, PID(*G, dt=1.0 / 500.0), T10, 0.1)
    assert np.abs(out["c"].q - out["numpy"].q).max() <= 1e-9
    assert np.abs(out["c"].q[-1] - CAL).max() > np.radians(1.0)  # it moved


@pytest.mark.parametrize("call", [
    lambda r: rk4(r, np.zeros((0, 2)), np.zeros((0, 2)), 1e-4, 10),
    lambda r: rk4(r, np.zeros((0, 2)), np.zeros((0, 2)), 1e-4, 10, torque=lambda t, q, qd: np.zeros_like(q)),
    lambda r: ideal_pid(r, np.zeros((0, 2)), T10, G, 0.01, log_every=3),
    lambda r: ideal_pid(r, np.zeros((0, 2)), T10, G, 0.01, method="solve_ivp"),
])
def test_empty_batches_give_the_same_empty_run_on_both_backends(robots, call):
    runs = {b: call(robots[b]) for b in BACKENDS}
    for b, traj in runs.items():
        assert traj.q.shape[1:] == (0, 2) and traj.qd.shape == traj.q.shape, b
    np.testing.assert_array_equal(runs["c"].t, runs["numpy"].t)
    assert len(runs["c"].t) > 1  # the time grid is kept
