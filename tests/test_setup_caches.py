"""What the setup of a run keeps between runs (runtime/rig.py templates and start poses,
runtime/engine.py config structs, control.filter_coefficient) is never shared wrongly: rigs
and runs built alternately with different settings give, bit for bit, what each gives on a
robot of its own (where nothing was kept yet), every rig owns its arrays, and the refusals
stay what they were."""
import numpy as np
import pytest

from fivebar.runtime import ArgumentError, Robot, validation
from fivebar.runtime.control import PID
from fivebar.runtime.errors import RunTooLargeError
from fivebar.runtime.experiment import ideal_pid, run_on_rig
from fivebar.runtime.rig import Rig
from fivebar.runtime.tuning import TABLE13_GAINS

GAINS = [np.asarray(g, float) for g in TABLE13_GAINS]
Q = np.radians([120.0, 60.0])
SETTINGS = {
    "friction": dict(substeps=10),
    "frictionless": dict(substeps=10, coulomb=0.0, stiction=0.0),
    "voltpaq": dict(substeps=4, drive="voltpaq", viscous=0.002),
    "slow board": dict(substeps=3, sample_rate=500.0, stop_margin=0.08),
    "from a pose": dict(substeps=5, q0=(2.2, 0.9)),
    # toward the stop (set-point (175, 5) deg): two runs that differ in the stop margin alone
    "into the stop": dict(substeps=10, setpoint=np.radians([175.0, 5.0])),
    "into a wider stop": dict(substeps=10, setpoint=np.radians([175.0, 5.0]), stop_margin=0.3),
}


def _run(robot, settings):
    settings = dict(settings)
    setpoint = settings.pop("setpoint", Q)
    rig = Rig(robot, **settings)
    traj = run_on_rig(rig, PID(*GAINS, dt=1.0 / rig.sample_rate), setpoint, 0.3)
    return np.concatenate([traj.t, traj.q.ravel(), traj.qd.ravel(), traj.u.ravel(), rig.q, rig.qd,
                           np.asarray(rig.stop_hits, float).ravel()])


def _same_bits(a, b):
    return a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.fixture(scope="module")
def alone():
    """Each setting's run on a robot of its own (new robot: no template, start pose or config kept)."""
    return {name: _run(Robot.default(backend="c"), s) for name, s in SETTINGS.items()}


def test_rigs_built_alternately_give_what_each_gives_alone(alone):
    robot = Robot.default(backend="c")
    for name in ["friction", "frictionless", "friction", "voltpaq", "slow board", "frictionless", "from a pose",
                 "into the stop", "into a wider stop", "voltpaq", "friction", "into the stop", "slow board"]:
        assert _same_bits(_run(robot, SETTINGS[name]), alone[name]), name
    # The settings do make a difference (else the test above could not fail).
    assert not _same_bits(alone["friction"], alone["frictionless"])
    assert not _same_bits(alone["friction"], alone["slow board"])
    assert not _same_bits(alone["into the stop"], alone["into a wider stop"])


def test_a_rig_built_again_owns_fresh_arrays_at_its_start():
    robot = Robot.default(backend="c")
    first = Rig(robot, substeps=10)
    run_on_rig(first, PID(*GAINS, dt=1e-3), Q, 0.2)
    first.viscous[...] = 5.0
    second = Rig(robot, substeps=10)
    assert second.t == 0.0 and np.array_equal(second.q, robot.parameters.calibration_pose)
    assert not np.any(second.qd) and not np.any(second.volts) and not np.any(second.stuck)
    assert np.array_equal(second.viscous, np.broadcast_to(robot.parameters.viscous, (2,)))
    for name in ("q", "qd", "q_safe", "volts", "viscous", "coulomb", "stiction", "reflected", "zero", "stuck"):
        assert not np.shares_memory(getattr(first, name), getattr(second, name)), name
    assert second._p is robot._p and second.robot is robot and second._engine.rig is second


def test_keys_tell_apart_what_compares_equal():
    robot = Robot.default(backend="c")
    plus, minus = Rig(robot, coulomb=0.0, stiction=0.0), Rig(robot, coulomb=-0.0, stiction=0.0)
    assert not np.signbit(plus.coulomb).any() and np.signbit(minus.coulomb).all()
    Rig(robot, substeps=1)
    with pytest.raises(ArgumentError, match="substeps"):
        Rig(robot, substeps=True)
    assert Rig(robot, substeps=2.0).substeps == 2


def test_the_memory_check_is_made_for_a_rig_built_again(monkeypatch):
    robot = Robot.default(backend="c")
    Rig(robot, batch=(4,), substeps=10)
    monkeypatch.setattr(validation, "MEMORY_BUDGET", 100)
    with pytest.raises(RunTooLargeError):
        Rig(robot, batch=(4,), substeps=10)


def test_ideal_runs_alternately_give_what_each_gives_alone():
    q0, sp = np.radians([150.0, 30.0]), np.radians([133.4, 41.7])
    cases = [dict(duration=0.2), dict(duration=0.2, dt=5e-5), dict(duration=0.3, log_every=7)]

    def ideal(robot, case):
        traj = ideal_pid(robot, q0, sp, TABLE13_GAINS, **case)
        return np.concatenate([traj.t, traj.q.ravel(), traj.qd.ravel(), traj.u.ravel()])

    alone = [ideal(Robot.default(backend="c"), c) for c in cases]
    robot = Robot.default(backend="c")
    for i in [0, 1, 0, 2, 1, 2]:
        assert _same_bits(ideal(robot, cases[i]), alone[i]), cases[i]


def test_the_engines_log_grid_is_the_log_steps_list():
    """engine._log_grid (an int64 arange, no list of every row) keeps the steps runs.log_steps lists."""
    from fivebar.runtime.engine import _log_grid
    from fivebar.runtime.runs import log_steps
    for steps in list(range(0, 40)) + [2999, 3000, 30000]:
        for every in (1, 2, 3, 7, 10, 64, 40000):
            grid = _log_grid(steps, every)
            assert grid.dtype == np.int64 and grid.tolist() == log_steps(steps, every), (steps, every)
