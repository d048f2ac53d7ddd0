"""The reduced model with drive and gearbox, linearised about an equilibrium pose.

    from fivebar.runtime import Robot
    from fivebar.runtime.linear import linearize
    robot = Robot.default()
    lin = linearize(robot, q0, viscous=robot.parameters.viscous)
    import control                       # python-control, optional
    sys = control.ss(*lin)               # A, B, C, D
    sys = lin.to_control()               # the same, with named states, inputs and outputs

The plant is the one the emulated rig (:class:`fivebar.runtime.rig.Rig`) integrates,
without its nonlinear friction and quantisation, per active joint i:

    (M(q) + N^2 Jm I) q'' + C(q, q') q' + G(q) + b q' = N tau_m,

with M, C, G the generated reduced model (eqs 5.69-5.72), N the gear ratio, Jm the rotor
inertia (motor side), b the viscous friction (joint side, only when given), and the motor
torque tau_m from the drive: ``"thesis"`` tau_m = V / K_tt (Table 9); ``"voltpaq"``
tau_m = k_t (g V - k_t N q') / R (amplifier gain g, back-EMF; no current limit).

Every pose q0 is an equilibrium at q' = 0 under the holding input u0 that cancels gravity
(N tau_m = G(q0)); zero without gravity. About it, with x = [q - q0; q'] and u the input
minus u0, C q' q' is second order and drops out:

    x' = A x + B u,   y = C x + D u,
    A = [[0, I], [-Mt^-1 K, -Mt^-1 (b + d)]],   B = [[0], [Mt^-1 N k_u]],   C = [I, 0],   D = 0,

Mt = M(q0) + N^2 Jm I (kg m^2), K = dG/dq at q0 (N m/rad, a fourth-order central
difference of the generated G), d the drive's back-EMF damping (N m s/rad, joint side),
k_u the motor torque per unit input (N m/V, or 1 for a motor-torque input).

State order: [psi11, psi21, dpsi11, dpsi21] (rad, rad, rad/s, rad/s), deviations from the
equilibrium. Inputs: [V11, V21] drive voltages (V), or motor torques (N m, motor side)
with ``input="motor_torque"``. Outputs: [psi11, psi21] (rad). Time in s.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import TYPE_CHECKING

import numpy as np

from fivebar.description import DEFAULT_DERIVATIVE_CUTOFF
from fivebar.generated import laws

if TYPE_CHECKING:  # (robot.py imports this module for Robot.linearize: no import at run time)
    from .robot import Robot

__all__ = ["LinearModel", "linearize", "gravity_stiffness", "pid_transfer", "pid_closed_loop", "held_joint_loop",
           "DRIVES", "INPUTS"]

DRIVES = ("thesis", "voltpaq")
INPUTS = ("volts", "motor_torque")
STATE_NAMES = ("psi11", "psi21", "dpsi11", "dpsi21")
OUTPUT_NAMES = ("psi11", "psi21")


@dataclass(frozen=True, eq=False)
class LinearModel:
    """State-space matrices of the linearised plant and what they were made from.

    Iterating yields ``A, B, C, D``, so ``control.ss(*lin)`` builds the system;
    :meth:`to_control` adds the names. Shapes: A (n, n), B (n, m), C (p, n), D (p, m).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    q0: np.ndarray            #: equilibrium pose (rad)
    u0: np.ndarray            #: holding input at q0 (V, or N m motor side)
    inertia: np.ndarray       #: Mt = M(q0) + N^2 Jm I, joint side (kg m^2), (2, 2)
    stiffness: np.ndarray     #: K = dG/dq at q0 (N m/rad), (2, 2)
    damping: np.ndarray       #: b + back-EMF damping, joint side (N m s/rad), (2, 2)
    input_gain: np.ndarray    #: joint torque per unit input, N k_u (N m/V or 1), (2,)
    drive: str
    input: str
    states: tuple = STATE_NAMES
    inputs: tuple = ("V11", "V21")
    outputs: tuple = OUTPUT_NAMES
    joints: tuple = field(default=(0, 1))

    def __iter__(self):
        return iter((self.A, self.B, self.C, self.D))

    def to_control(self, dt=None):
        """A ``control.StateSpace`` (python-control, optional dependency) with named signals.

        ``dt``: None for continuous time; a sample period (s) discretises by zero-order hold.
        """
        try:
            import control
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("to_control needs python-control: pip install control") from exc
        sys = control.ss(self.A, self.B, self.C, self.D, states=list(self.states), inputs=list(self.inputs),
                         outputs=list(self.outputs))
        return sys if dt is None else control.c2d(sys, dt, "zoh")

    def clamped(self, joint: int) -> "LinearModel":
        """Joint ``joint`` (0 = psi11) alone, the other held fixed: states [q_j, q_j'].

        Its transfer function is N k_u / (Mt_jj s^2 + (b + d)_jj s + K_jj).
        """
        if joint not in (0, 1):
            raise ValueError(f"joint must be 0 (psi11) or 1 (psi21), got {joint!r}")
        j = joint
        J, k, c, g = self.inertia[j, j], self.stiffness[j, j], self.damping[j, j], self.input_gain[j]
        A = np.array([[0.0, 1.0], [-k / J, -c / J]])
        B = np.array([[0.0], [g / J]])
        return LinearModel(A, B, np.array([[1.0, 0.0]]), np.zeros((1, 1)), self.q0, self.u0[j:j + 1],
                           np.array([[J]]), np.array([[k]]), np.array([[c]]), np.array([g]), self.drive, self.input,
                           (STATE_NAMES[j], STATE_NAMES[j + 2]), (self.inputs[j],), (OUTPUT_NAMES[j],), (j,))


def _pose(q) -> np.ndarray:
    try:
        q = np.asarray(q, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"q must be the pose [psi11, psi21] in rad, got {q!r}") from None
    if q.shape != (2,) or not np.all(np.isfinite(q)):
        raise ValueError(f"q must be one finite pose [psi11, psi21] in rad (shape (2,)), got {q!r}")
    return q


def _pair(value, name: str, unit: str) -> np.ndarray:
    arr = np.broadcast_to(np.asarray(value, dtype=np.float64), (2,)) if np.ndim(value) <= 1 else None
    if arr is None or not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise ValueError(f"{name} must be a finite value >= 0 ({unit}), or one per joint, got {value!r}")
    return np.array(arr)


def gravity_stiffness(robot: Robot, q0, step: float = 1e-3) -> np.ndarray:
    """K = dG/dq (N m/rad) at q0, (2, 2): K[i, j] = dG_i/dq_j, fourth-order central differences.

    The error is O(step^4) times G's fifth derivative: ~1e-12 relative for the default.
    """
    q0 = _pose(q0)
    offsets = np.array([-2.0, -1.0, 1.0, 2.0]) * step
    weights = np.array([1.0, -8.0, 8.0, -1.0]) / (12.0 * step)
    K = np.empty((2, 2))
    for j in range(2):
        qs = np.repeat(q0[None], 4, axis=0)
        qs[:, j] += offsets
        K[:, j] = weights @ robot.reduced_gravity(qs)
    return K


def linearize(robot: Robot, q, viscous=None, drive: str = "thesis", input: str = "volts", rotor_inertia=None,
              gear_ratio=None, torque_to_voltage=None, gravity_step: float = 1e-3) -> LinearModel:
    """Linearise the reduced model with drive and gearbox about the equilibrium pose ``q``.

    Parameters
    ----------
    robot : Robot
        Model (variant, gravity, modes) and description (drive constants).
    q : array (2,)
        Equilibrium pose [psi11, psi21] (rad); held at rest by the input ``u0``.
    viscous : float or array (2,), optional
        Joint-side viscous friction (N m s/rad); none when omitted. Pass
        ``robot.parameters.viscous`` for the fitted values the rig uses.
    drive : {"thesis", "voltpaq"}
        Volts to motor torque: V / K_tt (Table 9), or the VoltPAQ amplifier and DC motor
        (adds the back-EMF damping N^2 k_t^2 / R).
    input : {"volts", "motor_torque"}
        The input signals: drive voltages (V), or motor torques (N m, motor side; the
        drive is then bypassed and adds no damping).
    rotor_inertia : float or array (2,), optional
        Motor-side rotor inertia Jm (kg m^2); the description's by default. Reflected as N^2 Jm.
    gear_ratio, torque_to_voltage : float, optional
        N and K_tt (V/(N m)); the description's by default.

    Returns
    -------
    LinearModel
        ``A`` (4, 4), ``B`` (4, 2), ``C`` (2, 4), ``D`` (2, 2) and the equilibrium data;
        states [psi11, psi21, dpsi11, dpsi21] (rad, rad/s), inputs per ``input``,
        outputs [psi11, psi21] (rad).

    Raises
    ------
    ValueError
        For a bad pose, option or coefficient; the model's typed errors
        (ClosureError, SingularityError) for a pose outside the workspace or singular.
    """
    if not all(hasattr(robot, name) for name in ("reduced_terms", "reduced_inertia", "parameters", "full_coordinates")):
        raise TypeError(f"robot must be a fivebar Robot, got {type(robot).__name__}")
    if drive not in DRIVES:
        raise ValueError(f"drive must be one of {DRIVES}, got {drive!r}")
    if input not in INPUTS:
        raise ValueError(f"input must be one of {INPUTS}, got {input!r}")
    P = robot.parameters
    q0 = _pose(q)
    N = float(P.gear_ratio if gear_ratio is None else gear_ratio)
    ktt = float(P.torque_to_voltage if torque_to_voltage is None else torque_to_voltage)
    if not (np.isfinite(N) and N > 0 and np.isfinite(ktt) and ktt > 0):
        raise ValueError(f"gear_ratio and torque_to_voltage must be finite and > 0, got {N!r}, {ktt!r}")
    b = np.zeros(2) if viscous is None else _pair(viscous, "viscous", "N m s/rad, joint side")
    jm = _pair(P.rotor_inertia if rotor_inertia is None else rotor_inertia, "rotor_inertia", "kg m^2, motor side")

    Mt = robot.reduced_inertia(q0) + np.diag(N**2 * jm)
    G = robot.reduced_gravity(q0)
    K = gravity_stiffness(robot, q0, gravity_step)
    emf = np.zeros(2)
    if input == "motor_torque":
        ku = np.ones(2)
    elif drive == "thesis":
        ku = np.full(2, 1.0 / ktt)
    else:
        kt, R, g = P.motor_torque_constant, P.motor_resistance, P.amplifier_gain
        ku = np.full(2, kt * g / R)
        emf = np.full(2, N**2 * kt**2 / R)
    gain = N * ku
    damping = np.diag(b + emf)
    Minv = np.linalg.inv(Mt)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-Minv @ K, -Minv @ damping]])
    B = np.vstack([np.zeros((2, 2)), Minv @ np.diag(gain)])
    C = np.hstack([np.eye(2), np.zeros((2, 2))])
    D = np.zeros((2, 2))
    inputs = ("V11", "V21") if input == "volts" else ("tau_m11", "tau_m21")
    return LinearModel(A, B, C, D, q0, G / gain, Mt, K, damping, gain, drive, input, inputs=inputs)


# --- python-control helpers (optional dependency) ------------------------------------------

def _control():
    try:
        import control
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("this needs python-control: pip install control") from exc
    return control


def _alpha(dt: float, derivative_cutoff) -> float:
    return float(laws.filter_coefficient(math.inf if derivative_cutoff is None else derivative_cutoff, dt))


def pid_transfer(kp: float, ki: float, kd: float, dt: float, derivative_cutoff=DEFAULT_DERIVATIVE_CUTOFF, derivative=True):
    """The linear part of :class:`fivebar.runtime.control.PID` as a discrete transfer function.

    C(z) = kp + ki dt z / (z - 1) + kd alpha (z - 1) / (dt (z - (1 - alpha))), alpha =
    1 - exp(-2 pi derivative_cutoff dt) (1 for ``None``, the raw difference): error (rad)
    in, motor torque (N m) out, sample period ``dt`` (s). Saturation and anti-windup are
    not in it. ``derivative=False`` drops the derivative term.
    """
    control = _control()
    z = control.tf([1, 0], [1], dt)
    c = kp + ki * dt * z / (z - 1)
    if derivative and kd:
        a = _alpha(dt, derivative_cutoff)
        c = c + kd * a * (z - 1) / (dt * (z - (1 - a)))
    return c


def pid_closed_loop(lin: LinearModel, gains, dt: float, derivative_cutoff=DEFAULT_DERIVATIVE_CUTOFF):
    """Set-point (rad) to joint angles (rad) under the runtime's PID, per joint, discrete.

    ``lin`` must take motor torques (``input="motor_torque"``); ``gains`` = (kp, ki, kd),
    each (2,) or scalar, motor side. The plant is discretised by zero-order hold at
    ``dt``. The runtime's PID starts without a derivative kick, which for a set-point
    step from rest is the (filtered) derivative of -q; P and I act on the error. Per
    joint the controller states are the integral, the filtered derivative and the last
    angle; from rest (all zero) the loop reproduces the runtime's PID on the linear plant
    sample for sample (no saturation). Returns a discrete ``control.StateSpace`` with
    inputs [r11, r21] (rad) and outputs [psi11, psi21] (rad), deviations from lin.q0.
    """
    control = _control()
    if lin.input != "motor_torque" or len(lin.joints) != 2:
        raise ValueError("pid_closed_loop needs the two-joint model with input='motor_torque'")
    kp, ki, kd = (np.broadcast_to(np.asarray(g, float), (2,)) for g in gains)
    a = _alpha(dt, derivative_cutoff)
    plant = control.c2d(control.ss(lin.A, lin.B, lin.C, lin.D), dt, "zoh")
    Ad, Bd, Cd = plant.A, plant.B, plant.C
    # Controller states per joint i: [integral_i, d_i, y_i(previous)], in blocks.
    Ac, Br, By = np.zeros((6, 6)), np.zeros((6, 2)), np.zeros((6, 2))
    Cc, Dr, Dy = np.zeros((2, 6)), np.zeros((2, 2)), np.zeros((2, 2))
    for i in range(2):
        s = slice(3 * i, 3 * i + 3)
        Ac[s, s] = [[1.0, 0.0, 0.0], [0.0, 1.0 - a, a / dt], [0.0, 0.0, 0.0]]
        Br[s, i] = [dt, 0.0, 0.0]
        By[s, i] = [-dt, -a / dt, 1.0]
        Cc[i, s] = [ki[i], kd[i] * (1.0 - a), kd[i] * a / dt]
        Dr[i, i] = kp[i] + ki[i] * dt
        Dy[i, i] = -(kp[i] + ki[i] * dt) - kd[i] * a / dt
    A = np.block([[Ad + Bd @ Dy @ Cd, Bd @ Cc], [By @ Cd, Ac]])
    B = np.vstack([Bd @ Dr, Br])
    C = np.hstack([Cd, np.zeros((2, 6))])
    states = list(lin.states) + [f"{n}_{j}" for j in ("11", "21") for n in ("integral", "dfilt", "last")]
    return control.ss(A, B, C, np.zeros((2, 2)), dt, inputs=["r11", "r21"], outputs=list(lin.outputs), states=states)


def held_joint_loop(lin: LinearModel, joint: int, dt: float, hold_gains, derivative_cutoff=None):
    """Joint ``joint``'s open loop (its motor torque to its angle) with the other joint
    under its PID, as :func:`fivebar.runtime.tuning.ultimate_gain` holds it (raw
    difference). ``control.margin`` of it gives the sampled loop's ultimate gain: Kcr =
    the gain margin (N m/rad, motor side), Tcr = 2 pi / the phase-crossover frequency.
    """
    control = _control()
    if lin.input != "motor_torque" or len(lin.joints) != 2:
        raise ValueError("held_joint_loop needs the two-joint model with input='motor_torque'")
    if joint not in (0, 1):
        raise ValueError(f"joint must be 0 (psi11) or 1 (psi21), got {joint!r}")
    other = 1 - joint
    kp, ki, kd = (float(np.broadcast_to(np.asarray(g, float), (2,))[other]) for g in hold_gains)
    hold = control.ss(pid_transfer(kp, ki, kd, dt, derivative_cutoff))
    none = control.ss([], [], [], [[0.0]], dt)
    K = control.append(none, hold) if joint == 0 else control.append(hold, none)
    return control.feedback(lin.to_control(dt=dt), K)[joint, joint]
