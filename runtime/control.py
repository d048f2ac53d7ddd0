"""Controllers. They know angles, rates and torques -- nothing of the HIL API.

- :class:`PID`: independent joint PID, eq 6.7, discrete at the board's sample rate: the
  output is a *motor* torque u = Kp e + Ki integral(e) + Kd de/dt (N m), turned into volts
  with the torque-to-voltage constant (Table 9); the gearbox makes the joint torque
  N u = RV (Kp e + ...). Derivative on the error through a first-order filter; anti-windup
  by conditional integration while the output saturates.
- :class:`ModelBased`: PD plus gravity compensation, or computed torque, on the generated
  reduced model (the thesis's "future work").
- :class:`Registered`: any controller of the registry (derive/controllers.py, described in
  generated/controllers.py) by name -- the fast controllers: run_on_rig runs each of them in
  the generated C loop. :data:`REGISTERED` lists the names.
- :func:`joint_setpoint`: Cartesian set-points through the inverse kinematics (fig. 34).

All are batched: gains and set-points broadcast against a leading batch shape.
"""
from __future__ import annotations

import math

import numpy as np

from . import validation
from .errors import ArgumentError
from fivebar.description import DEFAULT_DERIVATIVE_CUTOFF, load_description
from fivebar.generated import controllers as registry
from fivebar.generated import laws

from .robot import Robot

__all__ = ["PID", "ModelBased", "Registered", "REGISTERED", "registered_name", "joint_setpoint", "DERIVATIVE_CUTOFF"]

#: Registered's keyword for each per-sample input of the registry's vocabulary
#: (generated/controllers.py SAMPLED): "ff" is given as ``feedforward=``.
SAMPLED_KEYWORDS = {"ff": "feedforward"}

#: The names of the registered (fast) controllers, a tuple of str in the order of their codes
#: (generated/controllers.py, printed from derive/controllers.py, where a new one is one
#: entry; each entry's doc, gains, state, needs and side are in
#: ``fivebar.generated.controllers.CONTROLLERS[name]``). ``Registered(name, dt, ...)`` builds
#: one; run_on_rig runs it in the generated C loop (scalar, or across lanes when model-free).
REGISTERED = tuple(registry.CONTROLLERS)

#: Cut-off (Hz) of the PID's derivative filter when neither the caller nor the description
#: gives one (the description's [control] derivative_cutoff).
DERIVATIVE_CUTOFF = DEFAULT_DERIVATIVE_CUTOFF
#: ``derivative_cutoff`` default: the description's (the embedded one, or the rig's robot's on a rig).
FROM_DESCRIPTION = "description"


def _default_drive() -> dict:
    """The embedded description's drive constants (read once)."""
    global _DEFAULT_DRIVE
    if _DEFAULT_DRIVE is None:
        P = load_description()
        _DEFAULT_DRIVE = {"torque_to_voltage": P.torque_to_voltage, "dac_range": P.dac_range,
                          "derivative_cutoff": P.derivative_cutoff}
    return _DEFAULT_DRIVE


_DEFAULT_DRIVE = None


_FILTER_COEFFICIENTS: dict = {}


def filter_coefficient(cutoff, dt) -> float:
    """laws.filter_coefficient (the generated law) for a cut-off (Hz) and a period (s), kept per
    (cutoff, dt) of Python numbers (every controller and run computes the same few). Other
    types (NumPy scalars, arrays) go to the law each time: their arithmetic may differ."""
    if type(cutoff) in (float, int) and type(dt) in (float, int):
        key = (cutoff, dt)
        alpha = _FILTER_COEFFICIENTS.get(key)
        if alpha is None:
            if len(_FILTER_COEFFICIENTS) >= 256:
                _FILTER_COEFFICIENTS.clear()
            alpha = _FILTER_COEFFICIENTS[key] = laws.filter_coefficient(cutoff, dt)
        return alpha
    return laws.filter_coefficient(cutoff, dt)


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
    torque_to_voltage : float, optional
        V per N m of motor torque (Table 9). Default: the embedded description's; when the
        controller runs on a rig (:func:`~fivebar.runtime.experiment.run_on_rig`) without
        one given, the rig's robot description's.
    v_limit : float, optional
        Output saturation (V); by default the DAC's range, chosen the same way.
    derivative_cutoff : float, None or "description"
        Cut-off (Hz) of the derivative filter; ``None`` for a raw difference; by default the
        description's (``[control] derivative_cutoff``, 200 Hz), chosen as the drive constants.
    """

    def __init__(self, kp, ki, kd, dt: float, torque_to_voltage: float | None = None, v_limit: float | None = None,
                 derivative_cutoff: float | None | str = FROM_DESCRIPTION):
        validation.controller_arguments("PID gains, motor side", dt=dt, kp=kp, ki=ki, kd=kd,
                                        torque_to_voltage=torque_to_voltage, v_limit=v_limit,
                                        derivative_cutoff=None if derivative_cutoff == FROM_DESCRIPTION else derivative_cutoff)
        self.kp, self.ki, self.kd = (np.asarray(g, float) for g in (kp, ki, kd))
        for name, g in (("kp", self.kp), ("ki", self.ki), ("kd", self.kd)):
            if not validation.all_finite_nonnegative(g):
                raise ValueError(f"{name} must be finite and >= 0, got {g}")
        if not dt > 0:
            raise ValueError(f"dt must be > 0 s, got {dt}")
        self._given = {"ktt": torque_to_voltage is not None, "v_limit": v_limit is not None,
                       "cutoff": not (isinstance(derivative_cutoff, str) and derivative_cutoff == FROM_DESCRIPTION)}
        default = _default_drive()
        self.dt = float(dt)
        self.ktt = float(default["torque_to_voltage"] if torque_to_voltage is None else torque_to_voltage)
        self.v_limit = float(default["dac_range"] if v_limit is None else v_limit)
        if not (math.isfinite(self.ktt) and self.ktt > 0 and math.isfinite(self.v_limit) and self.v_limit > 0):
            raise ValueError(f"torque_to_voltage and v_limit must be positive, got {self.ktt!r}, {self.v_limit!r}")
        self._set_cutoff(default["derivative_cutoff"] if not self._given["cutoff"] else derivative_cutoff)
        self.integral = None
        self.prev_error = None
        self.d_filtered = None

    def _set_cutoff(self, cutoff) -> None:
        if cutoff is not None and not (isinstance(cutoff, (int, float, np.floating, np.integer)) and cutoff > 0):
            raise ValueError(f"derivative_cutoff must be a positive number of Hz, None or {FROM_DESCRIPTION!r}, "
                             f"got {cutoff!r}")
        self.derivative_cutoff = None if cutoff is None else float(cutoff)
        self.alpha = float(filter_coefficient(math.inf if cutoff is None else cutoff, self.dt))

    def reset(self):
        self.integral = self.prev_error = self.d_filtered = None

    def bind(self, parameters) -> None:
        """Take the drive constants not given explicitly from a robot description
        (:class:`~fivebar.runtime.description.Parameters`): run_on_rig does this."""
        if not self._given["ktt"]:
            self.ktt = float(parameters.torque_to_voltage)
        if not self._given["v_limit"]:
            self.v_limit = float(parameters.dac_range)
        if not self._given["cutoff"]:
            self._set_cutoff(parameters.derivative_cutoff)

    def motor_torque(self, setpoint, q) -> np.ndarray:
        """Motor torque (N m) for the error setpoint - q (rad); updates the state."""
        e = np.asarray(setpoint, float) - np.asarray(q, float)
        if self.integral is None:
            self.integral = np.zeros_like(e)
            self.prev_error = e.copy()
            self.d_filtered = np.zeros_like(e)
        # The law (filtered derivative, conditional integration per joint) is generated
        # (derive/laws.py), the same as the C loop's and MATLAB's pid_step.
        u, self.integral, self.d_filtered = laws.pid_step(e, self.prev_error, self.integral, self.d_filtered, self.kp,
                                                          self.ki, self.kd, 0.0, self.dt, self.alpha,
                                                          self.v_limit / self.ktt)
        self.prev_error = e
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

    def __init__(self, robot: Robot, kp, kd, mode: str = "pd+g", gear_ratio: float | None = None,
                 torque_to_voltage: float | None = None, v_limit: float | None = None, rotor_inertia_reflected=0.0):
        validation.controller_arguments("model-based gains", robot=robot, mode=mode, kp=kp, kd=kd, gear_ratio=gear_ratio,
                                        torque_to_voltage=torque_to_voltage, v_limit=v_limit,
                                        rotor_inertia_reflected=rotor_inertia_reflected)
        if mode not in ("pd+g", "computed-torque"):
            raise ValueError(f"mode must be 'pd+g' or 'computed-torque', got {mode!r}")
        self.robot, self.mode = robot, mode
        self.kp, self.kd = np.asarray(kp, float), np.asarray(kd, float)
        P = robot.parameters  # drive constants default to the robot's own description
        self.N = float(P.gear_ratio if gear_ratio is None else gear_ratio)
        self.ktt = float(P.torque_to_voltage if torque_to_voltage is None else torque_to_voltage)
        self.v_limit = float(P.dac_range if v_limit is None else v_limit)
        self.reflected = np.asarray(rotor_inertia_reflected, float)

    def reset(self):
        pass

    def joint_torque(self, setpoint, q, qd) -> np.ndarray:
        e = np.asarray(setpoint, float) - q
        # The laws (derive/laws.py), the same as the generated loop's.
        if self.mode == "pd+g":
            return laws.pd_gravity(e, qd, self.kp, self.kd, self.robot.reduced_gravity(q))
        M, bias = self.robot.reduced_terms(q, qd)
        kp, kd = (np.broadcast_to(g, np.shape(e)) for g in (self.kp, self.kd))
        refl = np.broadcast_to(self.reflected, np.shape(e))
        tau = laws.computed_torque(e[..., 0], e[..., 1], qd[..., 0], qd[..., 1], kp[..., 0], kp[..., 1], kd[..., 0],
                                   kd[..., 1], M[..., 0, 0], M[..., 0, 1], M[..., 1, 0], M[..., 1, 1], refl[..., 0],
                                   refl[..., 1], bias[..., 0], bias[..., 1])
        return np.stack(tau, axis=-1)

    def volts(self, setpoint, q, qd) -> np.ndarray:
        return np.clip(self.joint_torque(setpoint, q, qd) / self.N * self.ktt, -self.v_limit, self.v_limit)


class Registered:
    """A registered controller (derive/controllers.py) by name (one of :data:`REGISTERED`).

    Parameters
    ----------
    name : str
        One of :data:`REGISTERED`.
    dt : float
        Sample period (s): the board's on a rig.
    robot : Robot, optional
        The model a controller that needs one evaluates (gravity, M and C q' + G) at the
        measured pose; its description gives the drive constants not given.
    gear_ratio, torque_to_voltage, v_limit, derivative_cutoff, rotor_inertia_reflected :
        As for :class:`PID` and :class:`ModelBased`; a rig's description gives the ones not
        given (run_on_rig binds them). Units: 1, V/(N m), V, Hz, kg m^2 (joint side, (..., 2)).
    feedforward : array (n, ..., 2), N m
        The per-sample feed-forward of a controller whose law reads one (``"pid+ff"``: a motor
        torque; generated/controllers.py lists it under "sampled"), required there and refused
        elsewhere: row min(k, n - 1) at the k-th sample since :meth:`reset` (a constant one is
        one row), each row broadcasting against the set-points' (..., 2).
    **gains : array (..., 2)
        The controller's gains by name (generated/controllers.py lists each one's), >= 0; the
        PIDs' on the motor side as :class:`PID`'s (N m/rad, N m/(rad s), N m s/rad), the
        model-based ones' as :class:`ModelBased`'s.

    The law is the generated one (generated/laws.py, the C loop's); the output, a motor torque
    or a joint torque (the entry's side), becomes volts through the gearbox and the
    torque-to-voltage constant, saturated at +-v_limit.

    Example: ``Registered("pid", dt=1e-3, kp=[1.7, 2.3], ki=[0.1, 0.1], kd=[0.1, 0.1])`` is
    :class:`PID` with Table 13's gains, and ``run_on_rig(rig, ctrl, setpoint, 1.0)`` runs it in
    C. A controller of one's own (any object with ``volts(setpoint, q[, qd])``) runs on the
    NumPy loop instead.
    """

    def __init__(self, name: str, dt: float, robot=None, gear_ratio: float | None = None,
                 torque_to_voltage: float | None = None, v_limit: float | None = None,
                 derivative_cutoff: float | None | str = FROM_DESCRIPTION, rotor_inertia_reflected=0.0,
                 feedforward=None, **gains):
        validation.choice(name, "name", REGISTERED)
        spec = registry.CONTROLLERS[name]
        given = {"ff": feedforward}
        for x, key in SAMPLED_KEYWORDS.items():
            if x in spec["sampled"] and given[x] is None:
                raise ArgumentError(key, f"the controller {name!r} reads a per-sample input ({registry.SAMPLED[x]}): "
                                         f"give {key}= (n, ..., 2), one row per sample (one row: constant)")
            if x not in spec["sampled"] and given[x] is not None:
                raise ArgumentError(key, f"the controller {name!r} takes no {key} (those that do: "
                                    f"{', '.join(n for n, c in registry.CONTROLLERS.items() if x in c['sampled'])})")
        if set(gains) != set(spec["gains"]):
            raise ArgumentError("gains", f"the controller {name!r} takes the gains {', '.join(spec['gains'])}, "
                                f"got {', '.join(sorted(gains)) or 'none'}")
        if spec["needs"] != "none" and robot is None:
            raise ArgumentError("robot", f"the controller {name!r} evaluates the model ({spec['needs']}): give robot=")
        cutoff_given = not (isinstance(derivative_cutoff, str) and derivative_cutoff == FROM_DESCRIPTION)
        validation.controller_arguments(f"{name} gains", robot=robot, dt=dt, torque_to_voltage=torque_to_voltage,
                                        v_limit=v_limit, gear_ratio=gear_ratio,
                                        derivative_cutoff=derivative_cutoff if cutoff_given else None,
                                        rotor_inertia_reflected=rotor_inertia_reflected)
        validation.nonnegative_gains(f"{name} gains", **gains)
        self.name, self.spec, self.robot, self.dt = name, spec, robot, float(dt)
        self.gains = {g: np.asarray(v, float) for g, v in gains.items()}
        for g, v in self.gains.items():  # also as attributes, as PID's (run_on_rig checks their shapes)
            setattr(self, g, v)
        self.reflected = np.asarray(rotor_inertia_reflected, float)
        #: The per-sample inputs (vocabulary name -> (n, ..., 2) array), e.g. {"ff": feedforward}.
        self.sampled = {}
        for x, value in given.items():
            if value is None:
                continue
            key = SAMPLED_KEYWORDS[x]
            arr = validation.real_array(value, key, f"{registry.SAMPLED[x]}, (n, ..., 2)", 2)
            if arr.ndim < 2 or arr.shape[0] < 1:
                raise ArgumentError(key, f"{key} must have shape (n, ..., 2) with n >= 1 rows, one per sample (a "
                                         f"constant one: one row), got shape {arr.shape}")
            self.sampled[x] = arr
        self.feedforward = self.sampled.get("ff")
        self._rows, self._sample = {}, 0
        self._given = {"ktt": torque_to_voltage is not None, "v_limit": v_limit is not None, "cutoff": cutoff_given,
                       "N": gear_ratio is not None}
        P = robot.parameters if robot is not None else None
        default = _default_drive()
        self.ktt = float(torque_to_voltage if torque_to_voltage is not None else
                         (P.torque_to_voltage if P is not None else default["torque_to_voltage"]))
        self.v_limit = float(v_limit if v_limit is not None else (P.dac_range if P is not None else default["dac_range"]))
        self.N = float(gear_ratio if gear_ratio is not None else
                       (P.gear_ratio if P is not None else load_description().gear_ratio))
        self._set_cutoff(derivative_cutoff if cutoff_given else
                         (P.derivative_cutoff if P is not None else default["derivative_cutoff"]))
        self.state = None

    def _set_cutoff(self, cutoff) -> None:
        self.derivative_cutoff = None if cutoff is None else float(cutoff)
        self.alpha = float(filter_coefficient(math.inf if cutoff is None else cutoff, self.dt))

    def reset(self):
        self.state = None
        self._sample = 0

    def sampled_rows(self, shape: tuple) -> dict:
        """The per-sample inputs for set-points of ``shape`` (batch + (2,)): name -> (n, *shape).

        Raises ShapeError when a row does not broadcast to ``shape``."""
        out = {}
        for x, arr in self.sampled.items():
            validation.agree(tuple(shape), f"the set-points' shape {tuple(shape)} (the rig's batch + (2,))",
                             **{f"{SAMPLED_KEYWORDS[x]} row": arr.shape[1:]})
            out[x] = np.broadcast_to(arr, (arr.shape[0],) + tuple(shape))
        return out

    def bind(self, parameters) -> None:
        """Take the drive constants not given from a robot description (run_on_rig does this)."""
        if not self._given["ktt"]:
            self.ktt = float(parameters.torque_to_voltage)
        if not self._given["v_limit"]:
            self.v_limit = float(parameters.dac_range)
        if not self._given["N"]:
            self.N = float(parameters.gear_ratio)
        if not self._given["cutoff"]:
            self._set_cutoff(parameters.derivative_cutoff)

    def output(self, setpoint, q, qd=None) -> np.ndarray:
        """The law's output (N m; a motor or a joint torque, see ``spec["side"]``); updates the state."""
        q = np.asarray(q, float)
        e = np.asarray(setpoint, float) - q
        qd = np.zeros_like(e) if qd is None else np.asarray(qd, float)
        spec = self.spec
        if self.state is None:
            self.state = {s: (e.copy() if init == "error" else np.zeros_like(e)) for s, init in spec["state"]}
            self._rows = self.sampled_rows(e.shape)
        vals = {"dt": self.dt, "alpha": self.alpha, "limit": self.v_limit / self.ktt, "N": self.N}
        per_joint = {"e": e, "rate": qd, "reflected": np.broadcast_to(self.reflected, e.shape), **self.state,
                     **{g: np.broadcast_to(v, e.shape) for g, v in self.gains.items()}}
        for x, rows in self._rows.items():  # the per-sample inputs of this sample: row min(k, n - 1)
            per_joint[x] = rows[min(self._sample, len(rows) - 1)]
        self._sample += 1
        if spec["needs"] == "gravity":
            per_joint["G"] = self.robot.reduced_gravity(q)
        elif spec["needs"] == "terms":
            M, bias = self.robot.reduced_terms(q, qd)
            vals.update(m00=M[..., 0, 0], m01=M[..., 0, 1], m10=M[..., 1, 0], m11=M[..., 1, 1])
            per_joint["bias"] = bias
        for base, arr in per_joint.items():
            vals[f"{base}0"], vals[f"{base}1"] = arr[..., 0], arr[..., 1]
        got = dict(zip(spec["outputs"], spec["law"](**{n: vals[n] for n in spec["inputs"]})))
        for s, _ in spec["state"]:
            self.state[s] = np.stack(np.broadcast_arrays(got[f"{s}_next0"], got[f"{s}_next1"]), axis=-1)
        return np.stack(np.broadcast_arrays(got["out0"], got["out1"]), axis=-1)

    def volts(self, setpoint, q, qd=None) -> np.ndarray:
        """Drive voltage (V), saturated at +-v_limit (qd: the rate estimate, rad/s)."""
        out = self.output(setpoint, q, qd)
        if self.spec["side"] == "motor":
            return np.clip(out * self.ktt, -self.v_limit, self.v_limit)
        return np.clip(out / self.N * self.ktt, -self.v_limit, self.v_limit)


def registered_name(controller) -> str | None:
    """The registry entry ``controller`` runs (PID: "pid", ModelBased: its mode's), else None."""
    if type(controller) is PID:
        return "pid"
    if type(controller) is ModelBased:
        return "pd+g" if controller.mode == "pd+g" else "computed torque"
    if type(controller) is Registered:
        return controller.name
    return None


def sampled_rows(controller, shape: tuple) -> dict:
    """The per-sample inputs of a registered controller (name -> (n, *shape)); {} for the others."""
    return controller.sampled_rows(shape) if type(controller) is Registered else {}


def registered_gains(controller) -> dict:
    """The gains of a PID, ModelBased or Registered controller by their registry names."""
    if type(controller) is Registered:
        return controller.gains
    return {g: getattr(controller, g) for g in registry.CONTROLLERS[registered_name(controller)]["gains"]}
