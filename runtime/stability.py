"""Discrete-time stability of the rig's PID loop, linearised about a rest pose.

The emulated rig (:class:`fivebar.runtime.rig.Rig`) under :class:`fivebar.runtime.control.PID`
at the board's sample rate, with the dry friction (Coulomb, breakaway) removed and
everything else linearised about a pose q* at rest:

- plant, joint side: (M(q*) + N^2 J_m I) dq'' + B dq' + K_g dq = N u, with M the
  reduced inertia (eq 5.72), J_m the rotor inertia, B the viscous friction, K_g = dG/dq
  the gravity stiffness (zero when horizontal; the Coriolis terms vanish at rest) and u
  the motor torque;
- zero-order hold: u is held over each sample period T = 1 / sample_rate, the plant
  discretised exactly (matrix exponential);
- the controller exactly as ``PID.motor_torque``: e_k = -dq_k, integral I_k = I_{k-1} +
  T e_k, filtered derivative d_k = d_{k-1} + alpha ((e_k - e_{k-1}) / T - d_{k-1}),
  u_k = Kp e_k + Ki I_k + Kd d_k (no saturation: the linear loop).

The closed loop is a 10-state linear map z_{k+1} = A_cl z_k; :func:`spectral_radius` is
max |eig(A_cl)|. Above 1 the loop without dry friction diverges from any disturbance (on
the rig: a limit cycle at the DAC's +-10 V); a loop that only settles on the rig because
friction sticks it is "stable only through friction".
"""
from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

from fivebar.description import DEFAULT_DERIVATIVE_CUTOFF
from fivebar.generated import laws

from .robot import Robot

__all__ = ["plant_matrices", "closed_loop_matrix", "spectral_radius", "loop_stability"]


def plant_matrices(robot: Robot, pose, rotor_inertia=None, viscous=None, gravity_step=1e-6):
    """(M_joint (2, 2) kg m^2, B (2, 2) N m s/rad, K_g (2, 2) N m/rad) at ``pose`` (rad).

    M_joint = reduced inertia + N^2 J_m I; B = diag(viscous); K_g = dG/dq by central
    differences (zero for a horizontal robot). Defaults from the robot's description.
    """
    P = robot.parameters
    q = np.asarray(pose, float)
    jm = P.rotor_inertia if rotor_inertia is None else rotor_inertia
    b = np.broadcast_to(np.asarray(P.viscous if viscous is None else viscous, float), (2,))
    M = np.asarray(robot.reduced_inertia(q), float) + P.gear_ratio**2 * np.diag(np.broadcast_to(jm, (2,)))
    K = np.zeros((2, 2))
    if (P.gx, P.gy) != (0.0, 0.0):
        for j in range(2):
            dq = np.zeros(2)
            dq[j] = gravity_step
            K[:, j] = (np.asarray(robot.reduced_gravity(q + dq)) - np.asarray(robot.reduced_gravity(q - dq))) / (2 * gravity_step)
    return M, np.diag(b), K


def closed_loop_matrix(M, B, K, gains, sample_period, gear_ratio, derivative_cutoff=DEFAULT_DERIVATIVE_CUTOFF):
    """The 10 x 10 map of (dq, dq', e_prev, d, I) over one sample period.

    M, B, K (2, 2) joint side (see :func:`plant_matrices`); gains = (kp, ki, kd), each (2,),
    motor side as PID; sample_period T (s); derivative_cutoff (Hz) as PID (None: raw
    difference).
    """
    T, N = float(sample_period), float(gear_ratio)
    kp, ki, kd = (np.diag(np.broadcast_to(np.asarray(g, float), (2,))) for g in gains)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -Minv @ B]])
    Bc = np.vstack([np.zeros((2, 2)), Minv * N])
    aug = np.zeros((6, 6))
    aug[:4, :4], aug[:4, 4:] = A * T, Bc * T
    E = expm(aug)
    Ad, Bd = E[:4, :4], E[:4, 4:]
    alpha = float(laws.filter_coefficient(math.inf if derivative_cutoff is None else derivative_cutoff, T))
    I2, Z = np.eye(2), np.zeros((2, 2))
    # Rows map z = (x (4), e_prev (2), d (2), I (2)) to the sample's e, d and I.
    e_row = np.hstack([-I2, Z, Z, Z, Z])
    d_row = np.hstack([-alpha / T * I2, Z, -alpha / T * I2, (1 - alpha) * I2, Z])
    i_row = np.hstack([-T * I2, Z, Z, Z, I2])
    u_row = kp @ e_row + kd @ d_row + ki @ i_row
    x_next = np.hstack([Ad, np.zeros((4, 6))]) + Bd @ u_row
    return np.vstack([x_next, e_row, d_row, i_row])


def spectral_radius(robot: Robot, pose, gains, sample_rate=None, rotor_inertia=None, viscous=None,
                    derivative_cutoff=DEFAULT_DERIVATIVE_CUTOFF) -> float:
    """max |z| of the linearised 1/sample_rate PID loop at ``pose`` (rad); < 1 is stable."""
    P = robot.parameters
    M, B, K = plant_matrices(robot, pose, rotor_inertia, viscous)
    A = closed_loop_matrix(M, B, K, gains, 1.0 / float(sample_rate or P.sample_rate), P.gear_ratio, derivative_cutoff)
    return float(np.abs(np.linalg.eigvals(A)).max())


def loop_stability(robot: Robot, poses, gain_sets: dict, **kwargs) -> list[dict]:
    """Spectral radius of every (pose, gain set): a list of
    ``{pose_deg, gains, spectral_radius, stable_without_friction}``.

    poses: (P, 2) rad; gain_sets: name -> (kp, ki, kd). "Without friction" means without
    the dry friction (Coulomb and breakaway); the viscous friction is kept.
    """
    from .units import rad_to_deg
    out = []
    for pose in np.asarray(poses, float):
        for name, gains in gain_sets.items():
            rho = spectral_radius(robot, pose, gains, **kwargs)
            out.append({"pose_deg": [round(float(v), 3) for v in rad_to_deg(pose)], "gains": name,
                        # 6 significant digits: 0.99996 (stable) must not print as 1.0
                        "spectral_radius": float(f"{rho:.6g}"), "stable_without_friction": bool(rho < 1.0)})
    return out
