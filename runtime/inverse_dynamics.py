"""The joint torque a motion needs, written once: the reduced model (M q'' + C q' + G), the
rotor inertia reflected through the gearbox (N^2 J_m q'') and the joint friction of the
description (viscous b q' + Coulomb tau_c times a given sign of q').

The drawing client's feed-forward (:func:`fivebar.runtime.drawing.trajectory.drive_torque`)
and the identification's design model of an excitation
(:func:`fivebar.runtime.identification.excitation.drive_torque_model`) are this function with
their own smoothing of the Coulomb sign. It is the inverse of what the rig integrates, without
the rig's sticking (a plan's torque, not a measurement).
"""
from __future__ import annotations

import numpy as np

__all__ = ["friction_feedforward", "needed_torque"]


def friction_feedforward(params, qd, coulomb_sign) -> np.ndarray:
    """Joint friction torque (n, 2) N m a motion at rates ``qd`` (n, 2) rad/s must overcome:
    b q' + tau_c ``coulomb_sign`` (the sign of q', or a smoothed one such as tanh(q' / band))."""
    return np.asarray(params.viscous) * np.asarray(qd, float) + np.asarray(params.coulomb) * coulomb_sign


def needed_torque(robot, q, qd, qdd, coulomb_sign=None) -> np.ndarray:
    """Joint torques (n, 2) N m for the motion q (n, 2) rad, q' (n, 2) rad/s, q'' (n, 2) rad/s^2:
    (M(q) + N^2 J_m I) q'' + C(q, q') q' + G(q), plus :func:`friction_feedforward` with
    ``coulomb_sign`` (n, 2) when one is given (None: no friction)."""
    P = robot.parameters
    M, bias = robot.reduced_terms(q, qd)
    M = M + (P.gear_ratio**2 * P.rotor_inertia) * np.eye(2)
    tau = np.einsum("...ij,...j->...i", M, qdd) + bias
    if coulomb_sign is not None:
        tau = tau + friction_feedforward(P, qd, coulomb_sign)
    return tau
