"""The controller registry (derive/controllers.py): one entry per fast controller, every backend from it.

"pid+g" (the PID of eq 6.7 plus gravity feed-forward) exists only as a registry entry: these tests
run it through run_on_rig in NumPy and in C, and check what it is for (it holds a set-point under
gravity that the plain PID's steady state misses).
"""
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from fivebar.generated import controllers as registry
from fivebar.runtime import Robot
from fivebar.runtime.control import PID, REGISTERED, ModelBased, Registered
from fivebar.runtime.errors import ArgumentError
from fivebar.runtime.experiment import run_on_rig
from fivebar.runtime.rig import Rig

T10 = np.radians([133.4, 41.7])
SP = np.radians([[120.0, 60.0], [140.0, 45.0]])
#: Motor-side PID gains with little integral action: the plain PID's steady state under gravity
#: is then an offset of about G / (N kp) that the gravity feed-forward removes.
GAINS = dict(kp=[0.5, 0.5], ki=[0.2, 0.2], kd=[0.01, 0.01])


@pytest.fixture(scope="module")
def gravity_robot():
    return Robot.default(backend="c", gravity=(0.0, -9.81))


@pytest.fixture(scope="module")
def pid_g_runs(gravity_robot):
    """pid+g and the plain PID, 1 s at 1 kHz, on the C loop and the NumPy reference (no Coulomb
    friction nor sticking: the rig's own offset would hide the gravity's)."""
    out = {}
    for engine in ("c", "numpy"):
        for name in ("pid+g", "pid"):
            rig = Rig(gravity_robot, batch=(2,), q0=T10, engine=engine, coulomb=0.0, stiction=0.0)
            ctrl = Registered(name, dt=1e-3, robot=gravity_robot if name == "pid+g" else None, **GAINS)
            out[engine, name] = run_on_rig(rig, ctrl, SP, 1.0)
    return out


def test_the_new_controller_runs_the_same_in_numpy_and_c(pid_g_runs):
    a, b = pid_g_runs["c", "pid+g"], pid_g_runs["numpy", "pid+g"]
    assert a.q.shape == b.q.shape == (1001, 2, 2)
    assert np.abs(a.q - b.q).max() <= 1e-9
    assert np.abs(a.u - b.u).max() <= 1e-9
    # It is not the plain PID under another name.
    assert np.abs(a.u - pid_g_runs["c", "pid"].u).max() > 0.1


def test_gravity_feed_forward_holds_the_setpoint_the_plain_pid_misses(pid_g_runs, gravity_robot):
    err_g = np.abs(pid_g_runs["c", "pid+g"].q[-1] - SP)
    err_pid = np.abs(pid_g_runs["c", "pid"].q[-1] - SP)
    count = 2 * np.pi / Rig(gravity_robot).counts_per_rev
    # The plain PID sags under gravity (the offset G / (N kp), its slow integral not yet caught
    # up after 1 s): more than 2.5 encoder counts on every joint, 0.4 G / (N kp) at least ...
    sag = np.abs(gravity_robot.reduced_gravity(SP)) / (gravity_robot.parameters.gear_ratio * np.array(GAINS["kp"]))
    assert np.all(err_pid > 2.5 * count) and np.all(err_pid > 0.4 * sag)
    # ... the feed-forward cancels the gravity torque: within 1.5 counts (the encoder's
    # quantisation), and at least twice closer on every joint.
    assert err_g.max() < 1.5 * count
    assert np.all(2 * err_g < err_pid)


def test_registered_pid_and_model_based_are_the_classic_controllers(gravity_robot):
    """The registry's laws against the classic classes' (written on pid_step, pd_gravity,
    computed_torque directly): the same numbers, sample after sample."""
    rng = np.random.default_rng(5)
    pid = PID(**GAINS, dt=1e-3)
    reg = Registered("pid", dt=1e-3, **GAINS)
    for _ in range(50):
        q = T10 + rng.normal(0, 0.05, 2)
        assert np.array_equal(pid.volts(SP[0], q), reg.volts(SP[0], q))
    for mode, name, gains in (("pd+g", "pd+g", dict(kp=[85.0, 115.0], kd=[2.0, 2.0])),
                              ("computed-torque", "computed torque", dict(kp=[400.0, 400.0], kd=[40.0, 40.0]))):
        mb = ModelBased(gravity_robot, mode=mode, **gains)
        reg = Registered(name, dt=1e-3, robot=gravity_robot, **gains)
        q, qd = T10 + rng.normal(0, 0.05, (3, 2)), rng.normal(0, 0.5, (3, 2))
        assert np.allclose(mb.volts(SP[0], q, qd), reg.volts(SP[0], q, qd), rtol=1e-14, atol=1e-15)


def test_a_model_free_registered_controller_batch_runs_in_the_lanes_like_one_run_at_a_time(robot):
    sp = np.radians([[120, 60], [145, 35], [90, 90], [133, 40], [100, 80]])
    out = {}
    for lanes in (True, False):
        rig = Rig(robot, batch=(5,), engine="c")
        rig._engine.lanes = lanes
        out[lanes] = run_on_rig(rig, Registered("pid", dt=1e-3, kp=[1.7, 2.3], ki=[5.0, 5.0], kd=[0.1, 0.1]), sp, 0.3)
    assert np.abs(out[True].q - out[False].q).max() <= 1e-12


def test_bad_registered_controllers_are_refused_by_name(gravity_robot):
    with pytest.raises(ArgumentError, match="must be one of"):
        Registered("lqr", dt=1e-3, kp=[1, 1])
    with pytest.raises(ArgumentError, match="takes the gains kp, ki, kd"):
        Registered("pid+g", dt=1e-3, robot=gravity_robot, kp=[1, 1], kd=[0, 0])
    with pytest.raises(ArgumentError, match="robot="):
        Registered("pid+g", dt=1e-3, **GAINS)
    with pytest.raises(ArgumentError):
        Registered("pid", dt=1e-3, kp=[-1, 1], ki=[0, 0], kd=[0, 0])
    rig = Rig(gravity_robot, batch=(2,), engine="c")
    with pytest.raises(ArgumentError, match="period"):
        run_on_rig(rig, Registered("pid+g", dt=2e-3, robot=gravity_robot, **GAINS), SP, 0.01)
    with pytest.raises(ArgumentError, match="kp"):
        run_on_rig(rig, Registered("pid+g", dt=1e-3, robot=gravity_robot, **dict(GAINS, kp=np.ones((3, 2)))), SP, 0.01)


def test_the_new_controller_is_one_definition(gravity_robot):
    """The measure of the README's #15 section: the files of the sources (derive/, templates/,
    runtime/) that name "pid+g" -- a registered controller touches one definition (its entry in
    derive/controllers.py), the rest is generated (generated/controllers.py, laws, the C loop)."""
    assert set(REGISTERED) >= {"pid", "pd+g", "computed torque", "pid+g"}
    roots = {d: Path(str(resources.files(f"fivebar.{d}"))) for d in ("derive", "templates", "runtime", "generated")}
    touching = sorted(f"{d}/{p.relative_to(root)}" for d, root in roots.items() if d != "generated"
                      for p in root.rglob("*") if p.is_file() and p.suffix in (".py", ".j2")
                      and "pid+g" in p.read_text())
    assert touching == ["derive/controllers.py"], touching
    loop = (roots["generated"] / "physical_loop.c").read_text()
    assert "ctrl == 3" in loop and "fivebar_physical_law_ctrl_pid_gravity(" in loop
    assert registry.CONTROLLERS["pid+g"]["needs"] == "gravity" and registry.CONTROLLERS["pid+g"]["code"] == 3


# --- "pid+ff": the PID of eq 6.7 plus a per-sample feed-forward (the drawing's controller) -------

def _ff_series(n, B, dt=1e-3):
    """A motor-torque feed-forward (n, B, 2) N m that differs per run, joint and sample."""
    t = dt * np.arange(n)[:, None, None]
    r = np.arange(B)[None, :, None]
    j = np.array([1.0, -0.7])[None, None, :]
    return 0.03 * j * np.sin(2 * np.pi * (1.0 + 0.5 * r) * t) + 0.005 * r


@pytest.fixture(scope="module")
def pid_ff_runs(robot):
    """pid+ff with a per-run, per-sample feed-forward, 0.5 s on the default rig (friction with
    sticking), on the C loop and the NumPy reference; and "pid" beside it."""
    n, B = 501, 2
    sp = SP[None] + np.radians(3.0) * np.sin(np.linspace(0, np.pi, n))[:, None, None]
    ff = _ff_series(n, B)
    out = {}
    for engine in ("c", "numpy"):
        rig = Rig(robot, batch=(B,), q0=T10, engine=engine)
        out[engine] = run_on_rig(rig, Registered("pid+ff", dt=1e-3, feedforward=ff, **GAINS), sp, 0.5)
    rig = Rig(robot, batch=(B,), q0=T10, engine="c")
    out["pid"] = run_on_rig(rig, Registered("pid", dt=1e-3, **GAINS), sp, 0.5)
    rig = Rig(robot, batch=(B,), q0=T10, engine="c")
    out["zero ff"] = run_on_rig(rig, Registered("pid+ff", dt=1e-3, feedforward=np.zeros((1, 2)), **GAINS), sp, 0.5)
    return out


def test_pid_ff_runs_the_same_in_numpy_and_c(pid_ff_runs):
    a, b = pid_ff_runs["c"], pid_ff_runs["numpy"]
    assert a.q.shape == b.q.shape == (501, 2, 2)
    assert np.abs(a.q - b.q).max() <= 1e-9
    assert np.abs(a.u - b.u).max() <= 1e-9
    # The feed-forward reaches the volts: not the plain PID ...
    assert np.abs(a.u - pid_ff_runs["pid"].u).max() > 0.05
    # ... which it is, to the bit, with a zero feed-forward (the same law plus 0).
    np.testing.assert_array_equal(pid_ff_runs["zero ff"].u, pid_ff_runs["pid"].u)
    np.testing.assert_array_equal(pid_ff_runs["zero ff"].q, pid_ff_runs["pid"].q)


def test_pid_ff_volts_are_the_pid_plus_the_feed_forward_at_the_first_sample(robot):
    """At sample 0 the error is 0 (set-point at the start pose): the PID adds nothing and the DAC
    puts out ff K_tt, in C and in NumPy, per run."""
    ff = _ff_series(5, 2) + 0.05
    ktt = robot.parameters.torque_to_voltage
    for engine in ("c", "numpy"):
        rig = Rig(robot, batch=(2,), q0=T10, engine=engine)
        traj = run_on_rig(rig, Registered("pid+ff", dt=1e-3, feedforward=ff, **GAINS), np.broadcast_to(T10, (2, 2)),
                          0.004)
        dac = 20.0 / 4096  # the 12-bit DAC's step over +-10 V
        assert np.abs(traj.u[0] - ff[0] * ktt).max() <= dac, engine


def test_pid_ff_in_the_lanes_and_threads_is_one_run_at_a_time(robot):
    """16 runs (two lane-aligned groups, one per thread, each with its copy of the feed-forward's
    columns) against the scalar loop, run by run."""
    B, n = 16, 301
    rng = np.random.default_rng(3)
    sp = T10 + rng.normal(0, 0.05, (B, 2))
    ff = _ff_series(n, B)
    out = {}
    for lanes, threads in ((True, 2), (False, 1)):
        rig = Rig(robot, batch=(B,), q0=T10, engine="c")
        rig._engine.lanes, rig._engine.threads = lanes, threads
        out[lanes] = run_on_rig(rig, Registered("pid+ff", dt=1e-3, feedforward=ff, kp=[1.7, 2.3], ki=[5.0, 5.0],
                                                kd=[0.1, 0.1]), sp, 0.3)
    assert np.abs(out[True].q - out[False].q).max() <= 1e-12
    assert np.abs(out[True].u - out[False].u).max() <= 1e-12
    # Each run saw its own column: swapping two runs' feed-forward changes their volts.
    assert np.abs(out[True].u[:, 0] - out[True].u[:, 9]).max() > 0.01


def test_bad_feed_forwards_are_refused_by_name(robot):
    with pytest.raises(ArgumentError, match="feedforward="):
        Registered("pid+ff", dt=1e-3, **GAINS)
    with pytest.raises(ArgumentError, match="takes no feedforward"):
        Registered("pid", dt=1e-3, feedforward=np.zeros((3, 2)), **GAINS)
    with pytest.raises(ArgumentError, match=r"\(n, \.\.\., 2\)"):
        Registered("pid+ff", dt=1e-3, feedforward=[0.1, 0.2], **GAINS)
    with pytest.raises(ArgumentError, match="finite"):
        Registered("pid+ff", dt=1e-3, feedforward=[[np.nan, 0.2]], **GAINS)
    for engine in ("c", "numpy"):
        rig = Rig(robot, batch=(2,), engine=engine)
        with pytest.raises(ArgumentError, match="feedforward row"):
            run_on_rig(rig, Registered("pid+ff", dt=1e-3, feedforward=np.zeros((4, 3, 2)), **GAINS), SP, 0.01)


def test_the_fast_controllers_are_exported_by_name():
    import fivebar.runtime as runtime
    assert runtime.Registered is Registered and runtime.REGISTERED == REGISTERED
    assert {"Registered", "REGISTERED"} <= set(runtime.__all__)
    assert REGISTERED == tuple(registry.CONTROLLERS) and "pid+ff" in REGISTERED
    assert [registry.CONTROLLERS[n]["code"] for n in REGISTERED] == list(range(len(REGISTERED)))
    assert registry.CONTROLLERS["pid+ff"]["sampled"] == ("ff",) and registry.CONTROLLERS["pid"]["sampled"] == ()
    for text in (Registered.__doc__, runtime.__doc__):
        assert "feedforward" in text and "(..., 2)" in text
