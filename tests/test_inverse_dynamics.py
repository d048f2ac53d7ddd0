"""runtime/inverse_dynamics.py: the joint torque a motion needs, written once (the drawing's
feed-forward and the identification's design model both call it)."""
import numpy as np

from fivebar.generated import laws
from fivebar.runtime import Robot
from fivebar.runtime.drawing import trajectory
from fivebar.runtime.identification import excitation
from fivebar.runtime.inverse_dynamics import friction_feedforward, needed_torque


def _motion(robot, n=64, seed=3):
    rng = np.random.default_rng(seed)
    q = robot.inverse_kinematics(np.column_stack([rng.uniform(0.0, 0.08, n), rng.uniform(0.12, 0.20, n)]))
    return q, rng.normal(0, 2.0, q.shape), rng.normal(0, 20.0, q.shape)


def test_the_model_part_inverts_forward_dynamics():
    """Without friction and the rotors, the torque fed to forward dynamics gives q'' back."""
    robot = Robot.default(backend="c")
    q, qd, qdd = _motion(robot)
    P = robot.parameters
    tau = needed_torque(robot, q, qd, qdd) - P.gear_ratio**2 * P.rotor_inertia * qdd
    assert np.allclose(robot.forward_dynamics(q, qd, tau), qdd, rtol=1e-9, atol=1e-9)


def test_the_friction_part_is_the_rigs_friction_law_reversed():
    """With the sign of q', the feed-forward is what the rig's friction law takes away."""
    P = Robot.default(backend="numpy").parameters
    qd = np.random.default_rng(5).normal(0, 1.0, (50, 2))
    rig_friction = laws.friction_torque(qd, np.asarray(P.viscous), np.asarray(P.coulomb))
    assert np.allclose(friction_feedforward(P, qd, np.sign(qd)), -rig_friction, rtol=0, atol=1e-15)


def test_the_drawing_and_the_identification_call_it():
    robot = Robot.default(backend="c")
    q, qd, qdd = _motion(robot, seed=7)
    assert np.array_equal(trajectory.drive_torque(robot, q, qd, qdd, rate_band=1e-2),
                          needed_torque(robot, q, qd, qdd, np.tanh(qd / 1e-2)))
    assert np.array_equal(excitation.drive_torque_model(robot, q, qd, qdd, smooth=False),
                          needed_torque(robot, q, qd, qdd, np.sign(qd)))
    assert not np.allclose(needed_torque(robot, q, qd, qdd, np.sign(qd)), needed_torque(robot, q, qd, qdd))
