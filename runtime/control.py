"""Controllers. They know angles, rates and torques -- nothing of the HIL API.

- :class:`PID`: independent joint PID, eq 6.7, discrete at the board's sample rate: the
  output is a *motor* torque u = Kp e + Ki integral(e) + Kd de/dt (N m), turned into volts
  with the torque-to-voltage constant (Table 9); the gearbox makes the joint torque
  N u = RV (Kp e + ...). Derivative on the error through a first-order filter; anti-windup
  by conditional integration while the output saturates.
- :class:`ModelBased`: PD plus gravity compensation, or computed torque, on the generated
  reduced model (the thesis's "future work").
- :func:`joint_setpoint`: Cartesian set-points through the inverse kinematics (fig. 34).

All are batched: gains and set-points broadcast against a leading batch shape.
"""
from __future__ import annotations

import numpy as np

from .robot import Robot

__all__ = ["PID", "ModelBased", "joint_setpoint"]


def joint_setpoint(robot: Robot, tool_point) -> np.ndarray:
    """Tool point (m) -> active joint set-point (rad) in the robot's working mode."""
    return robot.inverse_kinematics(tool_point)


class PID:
    """Discrete PID per active joint; output in volts for the drive (and motor torque).

    Parameters
    ----------
    kp, ki, kd : array (..., 2)
        Gains on the joint error in rad: N m/rad, N m/(rad s), N m s/rad (motor side).
    dt : float
        Sample period (s).
    torque_to_voltage : float
        V per N m of motor torque (Table 9).
    v_limit : float
        Output saturation (V), the DAC's range.
    derivative_cutoff : float
        Cut-off (Hz) of the derivative filter; ``None`` for a raw difference.
    """

    def __init__(self, kp, ki, kd, dt: float, torque_to_voltage: float = 98.7745, v_limit: float = 10.0,
                 derivative_cutoff: float | None = 200.0):
        self.kp, self.ki, self.kd = (np.asarray(g, float) for g in (kp, ki, kd))
        for name, g in (("kp", self.kp), ("ki", self.ki), ("kd", self.kd)):
            if np.any(~np.isfinite(g)) or np.any(g < 0):
                raise ValueError(f"{name} must be finite and >= 0, got {g}")
        if not dt > 0:
            raise ValueError(f"dt must be > 0 s, got {dt}")
        self.dt, self.ktt, self.v_limit = float(dt), float(torque_to_voltage), float(v_limit)
        self.alpha = 1.0 if derivative_cutoff is None else 1.0 - np.exp(-2 * np.pi * derivative_cutoff * dt)
        self.integral = None
        self.prev_error = None
        self.d_filtered = None

    def reset(self):
        self.integral = self.prev_error = self.d_filtered = None

    def motor_torque(self, setpoint, q) -> np.ndarray:
        """Motor torque (N m) for the error setpoint - q (rad); updates the state."""
        e = np.asarray(setpoint, float) - np.asarray(q, float)
        if self.integral is None:
            self.integral = np.zeros_like(e)
            self.prev_error = e.copy()
            self.d_filtered = np.zeros_like(e)
        raw_d = (e - self.prev_error) / self.dt
        self.d_filtered = self.d_filtered + self.alpha * (raw_d - self.d_filtered)
        self.prev_error = e
        trial = self.integral + e * self.dt
        u = self.kp * e + self.ki * trial + self.kd * self.d_filtered
        limit = self.v_limit / self.ktt
        # Conditional integration: do not integrate further into saturation.
        winding = (np.abs(u) > limit) & (np.sign(e) == np.sign(u))
        self.integral = np.where(winding, self.integral, trial)
        u = self.kp * e + self.ki * self.integral + self.kd * self.d_filtered
        return u

    def volts(self, setpoint, q) -> np.ndarray:
        """Drive voltage (V), saturated at +-v_limit."""
        return np.clip(self.motor_torque(setpoint, q) * self.ktt, -self.v_limit, self.v_limit)


class ModelBased:
    """PD plus gravity compensation (``mode="pd+g"``) or computed torque (``"computed-torque"``).

    Joint-side torque tau = G(q) + Kp e - Kd q' (pd+g), or
    tau = M (Kp e - Kd q') + C q' + G (computed torque, Kp and Kd in 1/s^2 and 1/s).
    ``rotor_inertia_reflected`` (kg m^2, joint side) is added to M when known.
    """

    def __init__(self, robot: Robot, kp, kd, mode: str = "pd+g", gear_ratio: float = 50.0,
                 torque_to_voltage: float = 98.7745, v_limit: float = 10.0, rotor_inertia_reflected=0.0):
        if mode not in ("pd+g", "computed-torque"):
            raise ValueError(f"mode must be 'pd+g' or 'computed-torque', got {mode!r}")
        self.robot, self.mode = robot, mode
        self.kp, self.kd = np.asarray(kp, float), np.asarray(kd, float)
        self.N, self.ktt, self.v_limit = gear_ratio, torque_to_voltage, v_limit
        self.reflected = np.asarray(rotor_inertia_reflected, float)

    def reset(self):
        pass

    def joint_torque(self, setpoint, q, qd) -> np.ndarray:
        e = np.asarray(setpoint, float) - q
        if self.mode == "pd+g":
            return self.robot.reduced_gravity(q) + self.kp * e - self.kd * qd
        M, bias = self.robot.reduced_terms(q, qd)
        M = M + self.reflected[..., :, None] * np.eye(2) if self.reflected.ndim else M + self.reflected * np.eye(2)
        return np.einsum("...ij,...j->...i", M, self.kp * e - self.kd * qd) + bias

    def volts(self, setpoint, q, qd) -> np.ndarray:
        return np.clip(self.joint_torque(setpoint, q, qd) / self.N * self.ktt, -self.v_limit, self.v_limit)
