"""The emulated rig: DAC -> drive -> motor -> 1:50 gearbox -> the five-bar; encoders back.

Everything physical here, nothing of the HIL API (that is :mod:`fivebar.runtime.quarc`).
The rig is batched: ``batch`` independent copies (different gains, set-points or friction)
advance together, which is what makes tuning sweeps and friction fits fast.

Chain, per joint i (channel 0 <-> joint 11, channel 1 <-> joint 21):

- DAC: the written voltage is clamped to +-dac_range and quantised to dac_bits;
- drive ``"thesis"`` (default): motor torque = volts / K_tt (Table 9), the relation the
  thesis's control law assumes; drive ``"voltpaq"``: a VoltPAQ-X2 (gain 3, +-24 V) and a DC
  motor, i = (V - k_t N q') / R, motor torque = k_t i (back-EMF damps the joint);
- gearbox: joint torque = N * motor torque, rotor inertia reflected as N^2 J_m;
- joint friction: viscous b q' and Coulomb tau_c while sliding; sticking with breakaway
  torque tau_s >= tau_c (a joint at rest stays at rest while the torque that would move
  it is below tau_s);
- encoders: counts_per_rev per joint revolution, zero at the pose the rig starts in
  (the calibration pose of Table 14 by default), positive along positive psi.

Between two samples the voltages are held (zero-order hold) and the mechanism is
integrated with RK4 over ``substeps`` steps, the passive joints recomputed from the
active ones at every evaluation (fig. 38).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .robot import Robot

__all__ = ["Rig", "RigLog"]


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
    """

    def __init__(self, robot: Robot, batch=(), q0=None, drive: str = "thesis", viscous=None, coulomb=None,
                 stiction=None, rotor_inertia=None, substeps: int = 2, sample_rate=None, counts_per_rev=None,
                 encoder_side: str = "joint"):
        if drive not in ("thesis", "voltpaq"):
            raise ValueError(f"drive must be 'thesis' or 'voltpaq', got {drive!r}")
        P = robot.parameters
        self.robot = robot
        self._terms = robot.fast("reduced_terms")
        self.batch = tuple(batch)
        shape = self.batch + (2,)
        self.drive = drive
        self.N = P.gear_ratio
        self.ktt = P.torque_to_voltage
        self.sample_rate = float(sample_rate or P.sample_rate)
        if encoder_side not in ("joint", "motor"):
            raise ValueError(f"encoder_side must be 'joint' or 'motor', got {encoder_side!r}")
        # An encoder on the motor shaft turns N times per joint revolution.
        per_joint_rev = int(counts_per_rev or P.counts_per_rev) * (P.gear_ratio if encoder_side == "motor" else 1)
        self.counts_per_rev = int(round(per_joint_rev))
        self.encoder_side = encoder_side
        self.viscous = np.broadcast_to(np.asarray(P.viscous if viscous is None else viscous, float), shape).copy()
        self.coulomb = np.broadcast_to(np.asarray(P.coulomb if coulomb is None else coulomb, float), shape).copy()
        stic = getattr(P, "stiction", None) if stiction is None else stiction
        self.stiction = np.maximum(np.broadcast_to(np.asarray(self.coulomb if stic is None else stic, float), shape),
                                   self.coulomb).copy()
        jm = P.rotor_inertia if rotor_inertia is None else rotor_inertia
        self.reflected = self.N**2 * np.broadcast_to(np.asarray(jm, float), shape).copy()
        if np.any(self.viscous < 0) or np.any(self.coulomb < 0) or np.any(self.reflected < 0):
            raise ValueError("friction coefficients and rotor inertia must be >= 0")
        if int(substeps) != substeps or substeps < 1:
            raise ValueError(f"substeps must be a positive integer, got {substeps!r}")
        self.substeps = int(substeps)
        self.dac_range = P.dac_range
        # Bipolar offset-binary DAC: code 0 is 0 V, LSB = 2 range / 2^bits.
        self.dac_lsb = 2 * P.dac_range / 2**P.dac_bits
        self.dac_codes = (-(2 ** (P.dac_bits - 1)), 2 ** (P.dac_bits - 1) - 1)
        self.amp_gain, self.amp_limit = P.amplifier_gain, P.amplifier_limit
        self.kt, self.R = P.motor_torque_constant, P.motor_resistance
        start = P.calibration_pose if q0 is None else q0
        self.q = np.broadcast_to(np.asarray(start, float), shape).copy()
        robot.full_coordinates(self.q)  # refuse a start pose outside the workspace now
        self.qd = np.zeros(shape)
        self.zero = self.q.copy()
        self.volts = np.zeros(shape)
        self.gravity_on = (P.gx, P.gy) != (0.0, 0.0)
        self.t = 0.0
        self.stuck = np.zeros(shape, dtype=bool)
        self.rest_rate = 1e-3  # rad/s: slower than this counts as at rest for sticking

    # --- I/O -------------------------------------------------------------------------

    def write_volts(self, volts) -> np.ndarray:
        """DAC: clamp to the range, quantise; returns what the DAC really outputs (V)."""
        v = np.broadcast_to(np.asarray(volts, float), self.q.shape)
        self.volts = np.clip(np.round(v / self.dac_lsb), *self.dac_codes) * self.dac_lsb
        return self.volts

    def encoder_counts(self) -> np.ndarray:
        """Encoder counts (int64) since the start pose, per joint (``counts_per_rev`` per joint turn)."""
        return np.floor((self.q - self.zero) * self.counts_per_rev / (2 * np.pi) + 0.5).astype(np.int64)

    def counts_to_angles(self, counts) -> np.ndarray:
        """Encoder counts -> absolute active angles (rad)."""
        return self.zero + np.asarray(counts, float) * (2 * np.pi / self.counts_per_rev)

    def set_encoder_zero(self, counts_now) -> None:
        """Make the current pose read ``counts_now``."""
        self.zero = self.q - np.asarray(counts_now, float) * (2 * np.pi / self.counts_per_rev)

    # --- physics ---------------------------------------------------------------------

    def _motor_torque_joint_side(self, qd):
        if self.drive == "thesis":
            return self.N * self.volts / self.ktt
        v_amp = np.clip(self.amp_gain * self.volts, -self.amp_limit, self.amp_limit)
        current = (v_amp - self.kt * self.N * qd) / self.R
        return self.N * self.kt * current

    def _accel(self, q, qd, stuck):
        terms = self._terms(q, qd)
        M = terms[..., :4].reshape(terms.shape[:-1] + (2, 2))
        bias = terms[..., 4:]
        M = M + self.reflected[..., :, None] * np.eye(2)
        drive = self._motor_torque_joint_side(qd)
        free_f = -self.viscous * qd - self.coulomb * np.sign(qd)
        rhs = drive + free_f - bias
        det = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] * M[..., 1, 0]
        a0 = (M[..., 1, 1] * rhs[..., 0] - M[..., 0, 1] * rhs[..., 1]) / det
        a1 = (M[..., 0, 0] * rhs[..., 1] - M[..., 1, 0] * rhs[..., 0]) / det
        acc = np.stack([a0, a1], axis=-1)
        if np.any(stuck):
            # A stuck joint has q'' = 0; the other obeys its own row: M_ff q''_f = rhs_f.
            only0, only1 = stuck[..., 0] & ~stuck[..., 1], stuck[..., 1] & ~stuck[..., 0]
            both = stuck[..., 0] & stuck[..., 1]
            acc = np.where(only0[..., None], np.stack([np.zeros_like(a0), rhs[..., 1] / M[..., 1, 1]], -1), acc)
            acc = np.where(only1[..., None], np.stack([rhs[..., 0] / M[..., 0, 0], np.zeros_like(a0)], -1), acc)
            acc = np.where(both[..., None], 0.0, acc)
        return acc, M, drive, bias

    def _update_sticking(self, crossed):
        """Karnopp-style sticking: a joint at rest (or whose rate just crossed zero) stays
        at rest while the friction needed to hold it is within tau_c."""
        if not np.any(self.stiction > 0):
            self.stuck[...] = False
            return
        slow = (np.abs(self.qd) < self.rest_rate) | crossed | self.stuck
        if not np.any(slow):
            self.stuck[...] = False
            return
        # What friction must cancel to hold each joint still (the other joint free).
        acc_free, M, drive, bias = self._accel(self.q, np.where(slow, 0.0, self.qd), np.zeros_like(self.stuck))
        other = np.stack([M[..., 0, 1] * acc_free[..., 1], M[..., 1, 0] * acc_free[..., 0]], -1)
        need = drive - bias - other
        self.stuck = slow & (np.abs(need) <= self.stiction)
        self.qd = np.where(self.stuck, 0.0, self.qd)

    def step(self, n_samples: int = 1) -> None:
        """Advance by n samples (1/sample_rate each) under the voltages last written."""
        h = 1.0 / (self.sample_rate * self.substeps)
        for _ in range(int(n_samples)):
            crossed = np.zeros_like(self.stuck)
            for _ in range(self.substeps):
                self._update_sticking(crossed)
                st = self.stuck
                q, v = self.q, self.qd
                a1 = self._accel(q, v, st)[0]
                a2 = self._accel(q + h / 2 * v, v + h / 2 * a1, st)[0]
                a3 = self._accel(q + h / 2 * (v + h / 2 * a1), v + h / 2 * a2, st)[0]
                a4 = self._accel(q + h * (v + h / 2 * a2), v + h * a3, st)[0]
                self.q = q + h / 6 * (v + 2 * (v + h / 2 * a1) + 2 * (v + h / 2 * a2) + (v + h * a3))
                self.qd = v + h / 6 * (a1 + 2 * a2 + 2 * a3 + a4)
                crossed = (np.sign(self.qd) != np.sign(v)) & (v != 0)
            self.t += 1.0 / self.sample_rate
