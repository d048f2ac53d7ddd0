"""The emulated rig without its stops: DAC -> drive -> gearbox -> the five-bar in full coordinates.

:class:`fivebar.runtime.rig.Rig` integrates the reduced model (eq 5.72), which divides by the
parallel-singularity determinant; its stop keeps the mechanism clear of the singularity.
:class:`FullRig` is the same chain around the full-coordinate dynamics (derive/fullcoord.py),
which is regular there, so the mechanism can be driven through it:

- DAC: volts clamped to +-dac_range and quantised to dac_bits (as Rig.write_volts);
- drive: the drive law of derive/laws.py (the thesis's relation or the VoltPAQ amplifier
  and motor), joint side through the gearbox, evaluated at every RK4 stage at the stage's
  joint rate (back EMF);
- gearbox: the rotor inertia reflected as N^2 J_m on the active diagonal of M~;
- friction: viscous and Coulomb while sliding (derive/laws.py friction_torque) at every
  stage. Sticking (the breakaway torque of Rig) is not modelled here: a joint at rest
  feels no Coulomb torque (sign(0) = 0) and is not held;
- encoders: counts_per_rev per joint turn, zero at the start pose (as Rig);
- no stops: the only failures are those of the mechanism itself (SimulationError: A lost
  rank, the projection did not converge, a non-finite state), never a silent clamp.

Between samples the volts are held and the mechanism is integrated with ``substeps`` RK4
steps with projection (the loop of generated/<variant>_fullcoord_loop.c in its rig mode;
``engine="numpy"`` the reference in :mod:`fivebar.runtime.fullcoord`, which tests hold it
to). Per sample it keeps the full state, the assembly measure, the torque and the volts;
certificates: closure residuals over every step, the energy balance (T with the rotors +
V - the work of drive and friction) at every sample, and the instants of mode changes.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import FivebarError, NonFiniteError
from ..fullcoord import (CERTIFICATES, FullCoordinateInputError, RigTerms, _initial_state, _library, _run_c, _run_numpy,
                         _status_error, _trajectory, fullcoord_module, parameters_of)
from ..runs import SimulationError

__all__ = ["FullRig", "FullRigLog"]


class FullRigLog:
    """Per sample (n): ``t`` (n,), ``qt``, ``qtd`` (n, *batch, 4), ``volts``, ``tau`` (n, *batch, 2)
    (the DAC's output held over the sample, and the joint torque drive + friction at its
    start), ``assembly_measure`` (n, *batch), ``energy_balance`` (n, *batch) J."""

    def __init__(self):
        self.t, self.qt, self.qtd, self.volts, self.tau, self.assembly_measure, self.energy_balance = ([] for _ in range(7))

    def arrays(self) -> dict:
        return {k: np.array(getattr(self, k)) for k in
                ("t", "qt", "qtd", "volts", "tau", "assembly_measure", "energy_balance")}


class FullRig:
    """A batch of emulated five-bar rigs in full coordinates, without stops.

    Parameters
    ----------
    robot : Robot
        Model and rig constants (robots/quanser_2dof.toml); its gravity is the mounting's.
    q0, qd0 : array (..., 2), optional
        Start pose (rad) and rates in the robot's assembly mode; or ``qt0``, ``qtd0`` (..., 4)
        in full coordinates (on or at the singularity). The calibration pose by default.
    drive : {"thesis", "voltpaq"}
    viscous, coulomb, rotor_inertia : optional
        Joint-side friction (N m s/rad, N m) and motor-side rotor inertia (kg m^2), per rig
        and joint; the description's by default.
    substeps : int
        RK4 steps per sample (10: 0.1 ms at 1 kHz).
    engine : {"auto", "c", "numpy"}
    lanes : bool
        C engine: a batch of rigs advances across the loop's lanes (bit-identical to one after
        the other, ``lanes=False``).
    """

    def __init__(self, robot, q0=None, qd0=None, *, qt0=None, qtd0=None, drive: str = "thesis", viscous=None,
                 coulomb=None, rotor_inertia=None, substeps: int = 10, sample_rate=None, counts_per_rev=None,
                 engine: str = "auto", ptol: float = 1e-13, vtol: float = 1e-12, max_newton: int = 8,
                 lanes: bool = True):
        P = robot.parameters
        if drive not in ("thesis", "voltpaq"):
            raise FullCoordinateInputError(f"drive must be 'thesis' or 'voltpaq', got {drive!r}")
        if engine not in ("auto", "c", "numpy"):
            raise FullCoordinateInputError(f"engine must be 'auto', 'c' or 'numpy', got {engine!r}")
        if isinstance(substeps, bool) or int(substeps) != substeps or not 1 <= substeps <= 10000:
            raise FullCoordinateInputError(f"substeps must be a whole number in [1, 10000], got {substeps!r}")
        if q0 is None and qt0 is None:
            q0 = P.calibration_pose
        qt, qtd = _initial_state(robot, q0, qd0, qt0, qtd0)
        self.robot, self.batch = robot, qt.shape[:-1]
        self.qt, self.qtd = qt, qtd
        B = int(np.prod(self.batch)) if self.batch else 1
        shape = self.batch + (2,)

        def per_joint(value, default, name):
            arr = np.asarray(default if value is None else value, dtype=float)
            try:
                arr = np.broadcast_to(arr, shape).copy()
            except ValueError:
                raise FullCoordinateInputError(f"{name} (shape {arr.shape}) must broadcast against the rig's batch "
                                               f"{self.batch} and its 2 joints") from None
            if not np.all(np.isfinite(arr)) or np.any(arr < 0):
                raise FullCoordinateInputError(f"{name} must be finite and >= 0 per rig and joint, got {value!r}")
            return arr

        self.N, self.ktt = float(P.gear_ratio), float(P.torque_to_voltage)
        self.viscous = per_joint(viscous, P.viscous, "viscous")
        self.coulomb = per_joint(coulomb, P.coulomb, "coulomb")
        self.reflected = self.N ** 2 * per_joint(rotor_inertia, P.rotor_inertia, "rotor_inertia")
        self.drive = drive
        self._terms = RigTerms(
            drive=dict(thesis=1.0 if drive == "thesis" else 0.0, N=self.N, ktt=self.ktt,
                       amp_gain=float(P.amplifier_gain), amp_limit=float(P.amplifier_limit),
                       kt=float(P.motor_torque_constant), R=float(P.motor_resistance)),
            viscous=self.viscous.reshape(B, 2), coulomb=self.coulomb.reshape(B, 2),
            reflected=self.reflected.reshape(B, 2))
        self.sample_rate = float(P.sample_rate if sample_rate is None else sample_rate)
        if not (math.isfinite(self.sample_rate) and self.sample_rate > 0):
            raise FullCoordinateInputError(f"sample_rate must be a positive number of Hz, got {sample_rate!r}")
        self.substeps = int(substeps)
        cpr = P.counts_per_rev if counts_per_rev is None else counts_per_rev
        if isinstance(cpr, bool) or int(cpr) != cpr or cpr < 1:
            raise FullCoordinateInputError(f"counts_per_rev must be a positive whole number, got {counts_per_rev!r}")
        self.counts_per_rev = int(cpr)
        self.dac_bits, self.dac_range = int(P.dac_bits), float(P.dac_range)
        self.dac_lsb = 2 * self.dac_range / 2 ** self.dac_bits
        self.dac_codes = (-(2 ** (self.dac_bits - 1)), 2 ** (self.dac_bits - 1) - 1)
        self.volts = np.zeros(shape)
        self.zero = self.qt[..., :2].copy()
        self.t = 0.0
        self._tol = (float(ptol), float(vtol), int(max_newton))
        self._lanes = bool(lanes)
        self._pk = parameters_of(robot)
        self._engine = "numpy"
        if engine != "numpy":
            try:
                _library(robot.model, engine == "c")
                self._engine = "c"
            except FivebarError:
                if engine == "c":
                    raise
        self.log = FullRigLog()
        self.mode_changes = [[] for _ in range(B)]
        self.certificates = {name: np.zeros(B) for name in CERTIFICATES}
        self._work = np.zeros(B)
        self._e0 = None

    @property
    def engine(self) -> str:
        return self._engine

    # --- the board's side: DAC and encoders (as Rig) -------------------------------------

    def write_volts(self, volts) -> np.ndarray:
        """DAC: clamp to +-dac_range, quantise to dac_bits; returns what the DAC outputs (V)."""
        v = np.asarray(volts, dtype=float)
        try:
            v = np.broadcast_to(v, self.volts.shape)
        except ValueError:
            raise FullCoordinateInputError(f"volts (shape {v.shape}) must broadcast against {self.volts.shape}") from None
        if not np.all(np.isfinite(v)):
            raise NonFiniteError(v, (), 1, "the DAC takes finite volts only")
        self.volts = np.clip(np.round(v / self.dac_lsb), *self.dac_codes) * self.dac_lsb
        return self.volts

    def encoder_counts(self) -> np.ndarray:
        """Encoder counts (int64) since the start pose, per active joint."""
        return np.floor((self.qt[..., :2] - self.zero) * self.counts_per_rev / (2 * np.pi) + 0.5).astype(np.int64)

    def counts_to_angles(self, counts) -> np.ndarray:
        return self.zero + np.asarray(counts, float) * (2 * np.pi / self.counts_per_rev)

    # --- physics -----------------------------------------------------------------------

    def step(self, n_samples: int = 1) -> None:
        """Advance by n samples under the volts last written (zero-order hold)."""
        if isinstance(n_samples, bool) or int(n_samples) != n_samples or n_samples < 0:
            raise FullCoordinateInputError(f"n_samples must be a non-negative integer, got {n_samples!r}")
        n = int(n_samples)
        if n == 0:
            return
        B = self._terms.viscous.shape[0]
        steps = n * self.substeps
        dt = 1.0 / (self.sample_rate * self.substeps)
        table = np.ascontiguousarray(self.volts.reshape(B, 1, 2))
        ptol, vtol, max_newton = self._tol
        args = (dt, steps, self.substeps, 0.0, 0.0, ptol, vtol, max_newton)
        qt, qtd = self.qt.reshape(B, 4), self.qtd.reshape(B, 4)
        if self._engine == "c":
            out = _run_c(self.robot.model, self._pk, qt, qtd, table, steps + 1, *args, required=True, rig=self._terms,
                         lanes=self._lanes)
        else:
            out = _run_numpy(fullcoord_module(self.robot.model), self._pk, qt, qtd, "table", table, steps + 1, *args,
                             rig=self._terms)
        log, cert, status, failed_at, crossings, _ = out
        traj = _trajectory(log, cert, status, crossings, (B,), dt, steps, self.substeps, self._engine)
        # The energy balance over the rig's whole run: the work of drive and friction so far.
        total = traj.kinetic + traj.potential - (self._work + traj.work)
        if self._e0 is None:
            self._e0 = total[0].copy()
        balance = total - self._e0
        for name in ("closure_position_max_m", "closure_velocity_max_m_s", "projection_calls_max"):
            self.certificates[name] = np.maximum(self.certificates[name], traj.certificates[name])
        self.certificates["energy_drift_max_J"] = np.maximum(self.certificates["energy_drift_max_J"],
                                                             np.max(np.abs(balance), axis=0))
        for r in range(B):
            self.mode_changes[r].extend(float(self.t + x) for x in crossings[r])
        bshape = self.batch
        for i in range(1, n + 1):
            self.log.t.append(self.t + i / self.sample_rate)
            self.log.qt.append(traj.qt[i].reshape(bshape + (4,)))
            self.log.qtd.append(traj.qtd[i].reshape(bshape + (4,)))
            self.log.volts.append(self.volts.copy())
            self.log.tau.append(traj.tau[i - 1].reshape(bshape + (2,)))
            self.log.assembly_measure.append(traj.assembly_measure[i].reshape(bshape))
            self.log.energy_balance.append(balance[i].reshape(bshape))
        self.qt = traj.qt[-1].reshape(bshape + (4,)).copy()
        self.qtd = traj.qtd[-1].reshape(bshape + (4,)).copy()
        self._work = self._work + traj.work[-1]
        if np.any(status != 0):
            r = int(np.flatnonzero(status)[0])
            t_fail = self.t + float(failed_at[r]) * dt
            raise SimulationError(traj, _status_error(int(status[r]), log[r, -1, :4], r if bshape else (), t_fail),
                                  status.reshape(bshape), failed_at.reshape(bshape))
        self.t += n / self.sample_rate

    @property
    def assembly(self) -> np.ndarray:
        """The assembly mode now (+1 / -1; Robot's convention)."""
        q = self.qt
        return np.sign(np.sin(q[..., 1] + q[..., 3] - q[..., 0] - q[..., 2])).astype(np.int8)
