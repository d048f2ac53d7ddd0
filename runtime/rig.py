"""The emulated rig: DAC -> drive -> motor -> 1:50 gearbox -> the five-bar; encoders back.

Everything physical here, nothing of the HIL API (that is :mod:`fivebar.runtime.quarc`).
The rig is batched: ``batch`` independent copies (different gains, set-points or friction)
advance together, which is what makes tuning sweeps and friction fits fast.

Chain, per joint i (channel 0 <-> joint 11, channel 1 <-> joint 21):

- DAC: the written voltage is clamped to +-dac_range and quantised to dac_bits (a NaN or
  infinite voltage is refused with :class:`~fivebar.runtime.errors.NonFiniteError`);
- drive ``"thesis"`` (default): motor torque = volts / K_tt (Table 9), the relation the
  thesis's control law assumes; drive ``"voltpaq"``: a VoltPAQ-X2 (gain 3, +-24 V) and a DC
  motor, i = (V - k_t N q') / R, motor torque = k_t i (back-EMF damps the joint);
- gearbox: joint torque = N * motor torque, rotor inertia reflected as N^2 J_m;
- joint friction: viscous b q' and Coulomb tau_c while sliding; sticking with breakaway
  torque tau_s >= tau_c (a joint at rest stays at rest while the torque that would move
  it is below tau_s);
- mechanical stops: the mechanism cannot be driven into its parallel singularity (links 13
  and 23 aligned): g(q) = |sin(angle between them)| >= ``stop_margin`` is a unilateral
  constraint (derive/laws.py rig_impact, rig_slide, rig_settle): an inelastic impact removes
  only the rate into the stop, in the mass metric; pushed into it the robot slides along it
  (one degree of freedom, the joints' friction projected on it: it can stop and hold the
  slide); pulled off, it leaves; the pose is kept on g >= stop_margin. Joint ranges from the
  description (``[limits]``), when it gives them, are stops per joint: a joint that reaches
  its limit stays there, at rest, while pushed (the other joint taking the stop's reaction
  in the mass metric). A rig therefore never fails for configuration reasons; ``stop_hits``
  counts the substeps spent at a stop;
- encoders: counts_per_rev per joint revolution, zero at the pose the rig starts in
  (the calibration pose of Table 14 by default), positive along positive psi.

Between two samples the voltages are held (zero-order hold) and the mechanism is
integrated with RK4 over ``substeps`` steps, the passive joints recomputed from the
active ones at every evaluation (fig. 38).

With the C backend :meth:`Rig.step` runs in the generated closed loop
(``generated/<variant>_loop.c``); this module's NumPy implementation is the reference the
tests hold it to (``engine="numpy"``).
"""
from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field

import numpy as np

from fivebar.contract import STOP_MARGIN  # |sin| at which the mechanism meets its stop
from fivebar.generated import laws

from . import validation
from .engine import c_rig_engine
from .errors import STATUS_ERRORS, NonFiniteError, SingularityError
from .robot import Robot

__all__ = ["Rig", "RigLog", "STOP_MARGIN", "REST_RATE"]

#: Joints slower than this (rad/s) count as at rest for sticking.
REST_RATE = 1e-3

#: Rigs built before, per robot: key (_template_key) -> (the robot's parameters and backend then,
#: the rig's attributes but the robot's own and the engine). Bounded; gone with the robot.
_TEMPLATES: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
_MAX_TEMPLATES = 64
#: The attributes of a rig that are the robot's (set from it on a copy, never kept).
_ROBOTS_OWN = ("robot", "_p", "_engine")
#: What a kept rig's attributes may be: immutable values, arrays (copied for each rig) and the
#: backend's functions; a rig with anything else is not kept.
_KEEPABLE = (type(None), bool, int, float, str, tuple, np.ndarray, np.floating, np.integer)


class _NotKeyable(Exception):
    pass


def _value_key(v):
    """An argument as part of a template key: its type with it (1, 1.0 and True differ; so do
    0.0 and -0.0, by their hex), for None, strings, Python numbers and tuples of them."""
    t = type(v)
    if v is None or t is str or t is int or t is bool:
        return (t, v)
    if t is float:
        return (t, v.hex())
    if t is tuple:
        return (t, tuple(_value_key(x) for x in v))
    raise _NotKeyable


def _template_key(cls, robot, *args):
    """The key of a rig's arguments and the robot's state it reads (parameter vector, modes),
    or None when an argument is not a plain value (an array, a list: such rigs are built each time)."""
    if validation.MEMORY_BUDGET is not None:
        return None
    try:
        return (cls, tuple(_value_key(a) for a in args), id(robot._backend), robot._p.tobytes(),
                _value_key(robot.assembly), _value_key(robot.singular_tol), id(robot.parameters))
    except _NotKeyable:
        return None


def _keep_template(rig, key) -> None:
    state = {k: v for k, v in rig.__dict__.items() if k not in _ROBOTS_OWN}
    if not all(isinstance(v, _KEEPABLE) or callable(v) for v in state.values()):
        return
    _remember(_TEMPLATES, rig.robot, key, (rig.robot.parameters, rig.robot._backend,
                                            {k: v.copy() if type(v) is np.ndarray else v for k, v in state.items()}),
              _MAX_TEMPLATES)


def _remember(cache, robot, key, value, limit: int) -> None:
    """cache[robot][key] = value, the robot's entries cleared first when ``limit`` are held."""
    known = cache.setdefault(robot, {})
    if len(known) >= limit:
        known.clear()
    known[key] = value


#: Start poses found in the workspace, per robot: key (backend, parameters, assembly, stop
#: margin, poses) -> the backend (see Rig._check_start). Bounded; gone with the robot.
_CLEAR_STARTS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
_MAX_CLEAR_STARTS = 64


@dataclass
class RigLog:
    """Sampled history: t (n,), q, qd, volts (n, *batch, 2); column names in ``columns``."""

    t: list = field(default_factory=list)
    q: list = field(default_factory=list)
    qd: list = field(default_factory=list)
    volts: list = field(default_factory=list)
    columns = ("t_s", "psi11_rad", "psi21_rad", "dpsi11_rad_s", "dpsi21_rad_s", "v0_V", "v1_V")

    def arrays(self):
        return np.array(self.t), np.array(self.q), np.array(self.qd), np.array(self.volts)


def _nonnegative(value, shape, name):
    arr = np.array(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(shape, arr)
    elif arr.shape != shape:
        arr = np.broadcast_to(arr, shape).copy()
    if not validation.all_finite_nonnegative(arr):
        raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    return arr


class Rig:
    """A batch of emulated five-bar rigs.

    Parameters
    ----------
    robot : Robot
        Model (its parameters carry the rig's defaults, see robots/quanser_2dof.toml).
    batch : tuple
        Batch shape (() for one rig).
    q0 : array (..., 2), optional
        Start pose (rad); the calibration pose by default. Encoders read zero there.
    drive : {"thesis", "voltpaq"}
    viscous, coulomb, stiction : array (..., 2), optional
        Joint-side friction (N m s/rad, N m, N m breakaway >= coulomb); the description's
        by default.
    rotor_inertia : float or array (..., 2), optional
        Motor-side rotor inertia (kg m^2).
    substeps : int
        RK4 steps per sample.
    counts_per_rev : int, optional
        Encoder counts per revolution of the shaft it sits on (the description's by default).
    encoder_side : {"joint", "motor"}
        Where the encoders sit; on the motor they count N times as many per joint turn.
    stop_margin : float
        |sin(angle between links 13 and 23)| of the stop before the parallel singularity.
    engine : {"auto", "c", "numpy"}
        "auto" steps in the generated C loop when the robot uses the C backend.
    """

    def __init__(self, robot: Robot, batch=(), q0=None, drive: str = "thesis", viscous=None, coulomb=None,
                 stiction=None, rotor_inertia=None, substeps: int = 2, sample_rate=None, counts_per_rev=None,
                 encoder_side: str = "joint", stop_margin: float = STOP_MARGIN, engine: str = "auto"):
        if not isinstance(robot, Robot):
            raise TypeError(f"robot must be a fivebar Robot, got {type(robot).__name__}")
        key = _template_key(type(self), robot, batch, q0, drive, viscous, coulomb, stiction, rotor_inertia, substeps, sample_rate,
                            counts_per_rev, encoder_side, stop_margin, engine)
        if key is not None and self._from_template(robot, key, engine):
            return
        batch = validation.rig_arguments(batch, robot, q0, drive, engine, encoder_side, substeps, sample_rate, counts_per_rev,
                                         stop_margin, viscous=viscous, coulomb=coulomb, stiction=stiction,
                                         rotor_inertia=rotor_inertia)
        if drive not in ("thesis", "voltpaq"):
            raise ValueError(f"drive must be 'thesis' or 'voltpaq', got {drive!r}")
        if engine not in ("auto", "c", "numpy"):
            raise ValueError(f"engine must be 'auto', 'c' or 'numpy', got {engine!r}")
        P = robot.parameters
        self.robot = robot
        self._terms_raw = robot._backend.function("reduced_terms")
        self._measure_raw = robot._backend.function("singularity_measure")
        self._p = robot._p
        try:
            self.batch = tuple(int(b) for b in batch)
        except TypeError:
            raise ValueError(f"batch must be a tuple of sizes, got {batch!r}") from None
        if any(b < 1 for b in self.batch):
            raise ValueError(f"batch sizes must be >= 1, got {batch!r}")
        shape = self.batch + (2,)
        self.drive = drive
        self.N = P.gear_ratio
        self.ktt = P.torque_to_voltage
        rate = P.sample_rate if sample_rate is None else sample_rate
        if not (math.isfinite(rate) and rate > 0):
            raise ValueError(f"sample_rate must be a positive number of Hz, got {sample_rate!r}")
        self.sample_rate = float(rate)
        if encoder_side not in ("joint", "motor"):
            raise ValueError(f"encoder_side must be 'joint' or 'motor', got {encoder_side!r}")
        cpr = P.counts_per_rev if counts_per_rev is None else counts_per_rev
        if isinstance(cpr, bool) or int(cpr) != cpr or cpr < 1:
            raise ValueError(f"counts_per_rev must be a positive whole number, got {counts_per_rev!r}")
        # An encoder on the motor shaft turns N times per joint revolution.
        self.counts_per_rev = int(round(int(cpr) * (P.gear_ratio if encoder_side == "motor" else 1)))
        self.encoder_side = encoder_side
        self.viscous = _nonnegative(P.viscous if viscous is None else viscous, shape, "viscous")
        self.coulomb = _nonnegative(P.coulomb if coulomb is None else coulomb, shape, "coulomb")
        stic = getattr(P, "stiction", None) if stiction is None else stiction
        self.stiction = _nonnegative(self.coulomb if stic is None else stic, shape, "stiction")
        if stiction is None and coulomb is not None:
            # Coulomb given alone: breakaway at least Coulomb (no stiction of its own).
            self.stiction = np.maximum(self.stiction, self.coulomb)
        if not validation.all_finite_nonnegative(self.stiction - self.coulomb):
            raise ValueError("stiction (breakaway torque) must be >= coulomb for every joint, got "
                             f"stiction {self.stiction.tolist()} and coulomb {self.coulomb.tolist()} N m")
        jm = P.rotor_inertia if rotor_inertia is None else rotor_inertia
        self.reflected = self.N**2 * _nonnegative(jm, shape, "rotor_inertia")
        if isinstance(substeps, bool) or int(substeps) != substeps or substeps < 1:
            raise ValueError(f"substeps must be a positive integer, got {substeps!r}")
        self.substeps = int(substeps)
        if not (math.isfinite(stop_margin) and robot.singular_tol <= stop_margin < 1):
            raise ValueError(f"stop_margin must be in [singular_tol, 1), got {stop_margin!r}")
        self.stop_margin = float(stop_margin)
        self.dac_bits = int(P.dac_bits)
        self.dac_range = P.dac_range  # sets dac_lsb and dac_codes
        self.amp_gain, self.amp_limit = P.amplifier_gain, P.amplifier_limit
        self.kt, self.R = P.motor_torque_constant, P.motor_resistance
        limits = getattr(P, "joint_limits", None)
        self.joint_limits = None if limits is None else np.asarray(limits, float).reshape(2, 2)
        start = P.calibration_pose if q0 is None else q0
        start = np.asarray(start, float)
        if start.shape[-1:] != (2,) or not validation.all_finite(start):
            raise ValueError(f"q0 must be finite active angles (..., 2) in rad, got {q0!r}")
        self.q = start.copy() if start.shape == shape else np.broadcast_to(start, shape).copy()
        self._check_start()
        self.qd = np.zeros(shape)
        self.zero = self.q.copy()
        self.q_safe = self.q.copy()  # the last pose known clear of the stop (a failed contact returns there)
        self.volts = np.zeros(shape)
        self.gravity_on = (P.gx, P.gy) != (0.0, 0.0)
        self.t = 0.0
        self.stuck = np.zeros(shape, dtype=bool)
        self.rest_rate = REST_RATE
        self.stop_hits = np.zeros(self.batch, dtype=np.int64)
        self._engine = None
        if engine == "c" or (engine == "auto" and robot.backend == "c"):
            self._engine = c_rig_engine(self, required=(engine == "c"))
        if key is not None:
            _keep_template(self, key)

    def _from_template(self, robot, key, engine) -> bool:
        """Become a copy of the rig built before from the same robot and arguments (see
        _template_key): its settings, fresh copies of its arrays, the robot's own parameter
        vector, a new engine. False when there is none."""
        entry = _TEMPLATES.get(robot, {}).get(key)
        if entry is None or entry[0] is not robot.parameters or entry[1] is not robot._backend:
            return False
        state = entry[2]
        # The one check that depends on the moment (the memory there is now), as rig_arguments makes it.
        validation.check_run_size("Rig", 1, state["batch"], 16, "make the batch smaller", "batch",
                                  noun="the state of this batch of rigs")
        self.__dict__.update({k: v.copy() if type(v) is np.ndarray else v for k, v in state.items()})
        self.robot, self._p, self._engine = robot, robot._p, None
        if engine == "c" or (engine == "auto" and robot.backend == "c"):
            self._engine = c_rig_engine(self, required=(engine == "c"))
        return True

    def _check_start(self):
        """Refuse a start pose outside the workspace, at the stop or outside the joint ranges.

        A pose found clear is remembered per robot (with the model's parameters, assembly mode,
        stop margin and pose as the key), so rigs built again at the same start skip the model
        evaluation; a refused one is evaluated every time (and raises)."""
        robot = self.robot
        key = (id(robot._backend), self._p.tobytes(), float(robot.assembly), float(self.stop_margin), self.q.shape,
               self.q.tobytes())
        known = _CLEAR_STARTS.get(robot)
        # The entry holds the backend it names by id (so that id cannot be another's meanwhile).
        if known is None or known.get(key) is not robot._backend:
            self._check_workspace()
            _remember(_CLEAR_STARTS, robot, key, robot._backend, _MAX_CLEAR_STARTS)
        if self.joint_limits is not None:
            lo, hi = self.joint_limits[:, 0], self.joint_limits[:, 1]
            if np.any((self.q < lo) | (self.q > hi)):
                raise ValueError(f"the rig's start pose {self.q.tolist()} rad lies outside the joint limits "
                                 f"{self.joint_limits.tolist()} rad")

    def _check_workspace(self):
        """The start pose in the workspace with |sin| >= stop_margin, else the typed error of the first bad rig."""
        out, status = self._terms_raw(self.q, np.zeros_like(self.q), self._p, float(self.robot.assembly), self.stop_margin)
        bad = (status != 0) | ~np.isfinite(out).all(axis=-1)
        if np.any(bad):
            first = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
            cls = STATUS_ERRORS.get(int(np.asarray(status)[first]), SingularityError)
            raise cls(self.q[first], first, int(np.count_nonzero(bad)),
                      f"the rig's start pose q0 must lie in the workspace with |sin| >= stop_margin = {self.stop_margin:g}")

    @property
    def dac_range(self) -> float:
        """The DAC's output range (V): +-dac_range in 2^dac_bits codes."""
        return self._dac_range

    @dac_range.setter
    def dac_range(self, value: float) -> None:
        if not (np.isfinite(value) and value > 0):
            raise ValueError(f"dac_range must be a positive number of volts, got {value!r}")
        self._dac_range = float(value)
        # Bipolar offset-binary DAC: code 0 is 0 V, LSB = 2 range / 2^bits.
        self.dac_lsb = 2 * self._dac_range / 2**self.dac_bits
        self.dac_codes = (-(2 ** (self.dac_bits - 1)), 2 ** (self.dac_bits - 1) - 1)

    @property
    def engine(self) -> str:
        """Where :meth:`step` runs: "c" (the generated loop) or "numpy" (this module)."""
        return "numpy" if self._engine is None else "c"

    # --- I/O -------------------------------------------------------------------------

    def write_volts(self, volts) -> np.ndarray:
        """DAC: clamp to the range, quantise; returns what the DAC really outputs (V)."""
        if not self.batch and type(volts) is np.ndarray and volts.shape == (2,):
            # One rig, two channels (the HIL board's call): plain floats, no temporaries.
            a, b = float(volts[0]), float(volts[1])
            if math.isfinite(a) and math.isfinite(b):
                lo, hi, lsb = self.dac_codes[0], self.dac_codes[1], self.dac_lsb
                out = self.volts if type(self.volts) is np.ndarray and self.volts.shape == (2,) else np.zeros(2)
                out[0] = min(max(round(a / lsb), lo), hi) * lsb
                out[1] = min(max(round(b / lsb), lo), hi) * lsb
                self.volts = out
                return out
        v = np.broadcast_to(validation.fit(volts, self.q.shape, "volts", "DAC voltages in V",
                                           f"the rig's batch {self.batch}", finite=False), self.q.shape)
        if not np.all(np.isfinite(v)):
            bad = np.argwhere(~np.isfinite(v))[0]
            raise NonFiniteError(v[tuple(bad[:-1])], tuple(int(i) for i in bad[:-1]),
                                 detail="the DAC takes finite volts only")
        self.volts = np.clip(np.round(v / self.dac_lsb), *self.dac_codes) * self.dac_lsb
        return self.volts

    def encoder_counts(self) -> np.ndarray:
        """Encoder counts (int64) since the start pose, per joint (``counts_per_rev`` per joint turn)."""
        q, z = self.q, self.zero
        if not self.batch and type(q) is np.ndarray and q.shape == (2,) and math.isfinite(q[0] + q[1]):
            # One rig (the HIL board's call): the same arithmetic on plain floats, no temporaries.
            c, tp = self.counts_per_rev, 2 * np.pi
            return np.array([math.floor((q[0] - z[0]) * c / tp + 0.5), math.floor((q[1] - z[1]) * c / tp + 0.5)],
                            dtype=np.int64)
        return np.floor((self.q - self.zero) * self.counts_per_rev / (2 * np.pi) + 0.5).astype(np.int64)

    def counts_to_angles(self, counts) -> np.ndarray:
        """Encoder counts -> absolute active angles (rad)."""
        return self.zero + np.asarray(counts, float) * (2 * np.pi / self.counts_per_rev)

    def set_encoder_zero(self, counts_now) -> None:
        """Make the current pose read ``counts_now``."""
        self.zero = self.q - np.asarray(counts_now, float) * (2 * np.pi / self.counts_per_rev)

    # --- physics ---------------------------------------------------------------------

    def _motor_torque_joint_side(self, qd):
        # The drive law (derive/laws.py), the same as the generated loop's.
        return laws.drive_torque(self.volts, qd, 1.0 if self.drive == "thesis" else 0.0, self.N, self.ktt,
                                 self.amp_gain, self.amp_limit, self.kt, self.R)

    def _law_config(self) -> dict:
        """The settings of the substep program (generated/laws.py RIG_CONFIG)."""
        lim = self.joint_limits
        lo0, hi0, lo1, hi1 = (0.0,) * 4 if lim is None else (float(lim[0, 0]), float(lim[0, 1]), float(lim[1, 0]),
                                                             float(lim[1, 1]))
        return {"p": self._p, "assembly": float(self.robot.assembly), "stop_margin": self.stop_margin,
                "thesis": 1.0 if self.drive == "thesis" else 0.0, "N": self.N, "ktt": self.ktt, "amp_gain": self.amp_gain,
                "amp_limit": self.amp_limit, "kt": self.kt, "R": self.R, "rest_rate": self.rest_rate,
                "has_limits": 0.0 if lim is None else 1.0, "lo0": lo0, "hi0": hi0, "lo1": lo1, "hi1": hi1,
                "h": 1.0 / (self.sample_rate * self.substeps)}

    def _law_state(self) -> dict:
        """The rig's arrays as the program's state (per joint, flags as 0.0 / 1.0)."""
        shape = self.batch + (2,)
        pairs = {"q": self.q, "v": self.qd, "qs": self.q_safe, "stuck": self.stuck, "volts": self.volts,
                 "visc": self.viscous, "coul": self.coulomb, "stic": self.stiction, "refl": self.reflected}
        s = {}
        for name, arr in pairs.items():
            arr = np.broadcast_to(np.asarray(arr, dtype=float), shape)
            s[f"{name}0"], s[f"{name}1"] = arr[..., 0].copy(), arr[..., 1].copy()
        for name in ("crossed0", "crossed1", "slow0", "slow1", "contact"):
            s[name] = np.zeros(self.batch)
        s["hits"] = np.asarray(self.stop_hits, dtype=float).copy()
        return s

    def _law_store(self, s: dict) -> None:
        self.q = np.stack([s["q0"], s["q1"]], axis=-1)
        self.qd = np.stack([s["v0"], s["v1"]], axis=-1)
        self.q_safe = np.stack([s["qs0"], s["qs1"]], axis=-1)
        self.stuck = np.stack([s["stuck0"], s["stuck1"]], axis=-1) > 0.5
        self.stop_hits = np.asarray(s["hits"]).astype(np.int64)

    def _accel(self, q, qd, stuck):
        """q'' (..., 2) and what it was made of: (acc, M, drive, bias, ok) -- the law rig_accel
        (derive/laws.py) at (q, qd) with the joints ``stuck`` held.

        ``ok`` is False where the model could not be evaluated clear of the stop (or the
        state is not finite); acc is 0 there.
        """
        with np.errstate(all="ignore"):
            out, status = self._terms_raw(q, qd, self._p, float(self.robot.assembly), self.stop_margin)
            shape = np.broadcast_shapes(np.shape(q), np.shape(qd), np.shape(self.volts))
            qd = np.broadcast_to(qd, shape)
            st = np.asarray(stuck, dtype=float)
            a0, a1, ok, m01, m10, dr0, dr1, b0, b1 = laws.rig_accel(
                *(out[..., i] for i in range(6)), np.asarray(status, float), self.volts[..., 0], self.volts[..., 1],
                qd[..., 0], qd[..., 1], 1.0 if self.drive == "thesis" else 0.0, self.N, self.ktt, self.amp_gain,
                self.amp_limit, self.kt, self.R, self.viscous[..., 0], self.viscous[..., 1], self.coulomb[..., 0],
                self.coulomb[..., 1], self.reflected[..., 0], self.reflected[..., 1], st[..., 0], st[..., 1])
            good = ok > 0.5
            terms = np.where(((status == 0) & np.isfinite(out).all(axis=-1))[..., None], out, 0.0)
            M = terms[..., :4].reshape(terms.shape[:-1] + (2, 2)) + self.reflected[..., :, None] * np.eye(2)
        return (np.stack([a0, a1], -1), M, np.stack([dr0, dr1], -1), np.stack([b0, b1], -1), good)

    def _sample(self, c: dict, s: dict) -> None:
        """One sample: the substeps of the program (generated/laws.py rig_*, the same blocks
        as the C loop's), the voltages held. The breakaway decision only where it can change
        something (without a slow joint or any breakaway torque it is nostick, exactly); once
        every joint is stuck the rest of the sample repeats itself (same volts) and is skipped."""
        s["crossed0"][...] = 0.0
        s["crossed1"][...] = 0.0
        any_stiction = bool(np.any(self.stiction > 0))
        with np.errstate(all="ignore"):
            for _ in range(self.substeps):
                laws.rig_slow(c, s)
                if any_stiction and np.any((s["slow0"] > 0.5) | (s["slow1"] > 0.5)):
                    laws.rig_stick(c, s, self._terms_raw)
                else:
                    laws.rig_nostick(c, s)
                laws.rig_rk4(c, s, self._terms_raw)
                if np.any(s["contact"] > 0.5):
                    laws.rig_contact(c, s, self._terms_raw, self._measure_raw)
                if np.all((s["stuck0"] > 0.5) & (s["stuck1"] > 0.5)):
                    break

    def stepper(self):
        """A lean ``step(n)`` bound to the rig's present arrays and settings (see CRigEngine.stepper)."""
        return self.step if self._engine is None else self._engine.stepper()

    def step(self, n_samples: int = 1) -> None:
        """Advance by n samples (1/sample_rate each) under the voltages last written."""
        if isinstance(n_samples, bool) or int(n_samples) != n_samples or n_samples < 0:
            raise ValueError(f"n_samples must be a non-negative integer, got {n_samples!r}")
        if self._engine is not None:
            self._engine.step(int(n_samples))
            return
        if not n_samples:
            return
        c, s = self._law_config(), self._law_state()
        for _ in range(int(n_samples)):
            self._sample(c, s)
            self.t += 1.0 / self.sample_rate
        self._law_store(s)
