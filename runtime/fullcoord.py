"""Simulation in full coordinates: the free five-bar through its parallel singularity.

The reduced model (eq 5.72) cannot pass a Type-2 singularity (it divides by
det(d lambda / d q_p)), so the default simulators stop there with a typed error. Here the
state is the full q~ = [psi11, psi21, psi12, psi22] and its rates, the loop closure a
constraint with its multipliers (generated/<variant>_fullcoord.*, derive/fullcoord.py):

- classical RK4 on (q~, q~', w), q~'' and lambda from the index-1 system (regular at the
  singularity), w' = tau . [psi11', psi21'] the work of the joint torques;
- after every step, Gauss-Newton steps onto Phi(q~) = 0 until |Phi|_inf <= ``ptol`` and the
  least-squares projection onto A q~' = 0 until |A q~'|_inf <= ``vtol`` (both generated laws);
- certificates per run, over every step: the largest closure residual at position and
  velocity level of the accepted states (measured, not assumed), the largest energy
  imbalance |T + V - W - (T0 + V0)| and the most projection calls in a step;
- per logged sample the tool point and the assembly mode (the sign of
  sin(psi21 + psi22 - psi11 - psi12), the same definition as Robot's ``assembly``), and per
  run the instants where the mode changes (linear interpolation within the step).

Two engines run the same algorithm: the generated C loop (generated/<variant>_fullcoord_loop.c,
compiled into the same cache as the model, batches of runs in one call) for constant and
sampled torques, and the NumPy reference (any torque, also callables at the RK4 stages).

Per-run status: 0 ok, 2 singular (A lost rank: both chains stretched or folded), 4 a
non-finite state or torque, 6 a torque callable failed, 7 the projection did not converge
within ``max_newton`` calls. A failed run is frozen at its last good state; the result
is then :class:`SimulationError` with the log (a :class:`FullTrajectory`).
"""
from __future__ import annotations

import ctypes
import hashlib
import importlib
import os
import subprocess
import sys
import sysconfig
import tempfile
import warnings
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from .backend import _FMA_FLAGS, _cpu_identity, _current_hash, _install, _usable_cache, _verified, build_flags, find_compiler
from .engine import check_layout
from .errors import BackendError, FivebarError, ModelNotAvailableError, NonFiniteError, StaleGeneratedCodeError
from .provenance import FIX_CHECKOUT, FIX_INSTALLED, verify_generated
from .runs import SimulationError, check_step

__all__ = ["FullTrajectory", "SampledTorque", "simulate_full", "fullcoord_module", "parameters_of", "FULL_STATUS",
           "lane_width", "RigTerms",
           "LOG_WIDTH", "ENGINES", "CERTIFICATES", "FullCoordinateInputError", "ProjectionError"]

#: Per-run status codes of the full-coordinate simulation.
FULL_STATUS = {0: "ok", 2: "singular", 4: "nonfinite", 6: "torque_error", 7: "not_converged"}
#: Columns of one log row of the generated loop.
LOG_WIDTH = 18
ENGINES = ("auto", "c", "numpy")


@dataclass
class SampledTorque:
    """Joint torques held over sample periods (zero-order hold): ``values`` (n, ..., 2) N m,
    sample j acting on [j period, (j + 1) period); the last one holds beyond."""

    values: np.ndarray
    period: float


@dataclass
class FullTrajectory:
    """A full-coordinate run (SI units). Per logged sample (n): ``t`` (n,), ``qt`` and ``qtd``
    (n, ..., 4), ``lam`` (n, ..., 2) the closure force (N), ``tau`` (n, ..., 2) the applied
    torque (N m), ``work`` (n, ...) of the torques since t = 0 (J), ``kinetic``,
    ``potential`` (n, ...) (J), ``tool`` (n, ..., 2) (m), ``assembly_measure`` (n, ...)
    sin(psi21 + psi22 - psi11 - psi12), whose sign :attr:`assembly` is the mode (+1 or -1,
    Robot's convention; 0 exactly at the singularity). Per run: ``mode_changes`` (a list of arrays of
    instants, s, in batch order) and ``certificates`` (arrays of batch shape, see
    :data:`CERTIFICATES`); ``engine`` "c" or "numpy"."""

    t: np.ndarray
    qt: np.ndarray
    qtd: np.ndarray
    lam: np.ndarray
    tau: np.ndarray
    work: np.ndarray
    kinetic: np.ndarray
    potential: np.ndarray
    tool: np.ndarray
    assembly_measure: np.ndarray
    mode_changes: list
    certificates: dict
    engine: str
    status: np.ndarray = field(default=None)

    @property
    def q(self) -> np.ndarray:
        """Active angles [psi11, psi21] (rad)."""
        return self.qt[..., :2]

    @property
    def assembly(self) -> np.ndarray:
        return np.sign(self.assembly_measure).astype(np.int8)

    @property
    def energy_balance(self) -> np.ndarray:
        """T + V - W - (T0 + V0) per sample (J): zero for the exact motion."""
        e = self.kinetic + self.potential - self.work
        return e - e[:1]


#: The certificates of every result: name -> what it is.
CERTIFICATES = {
    "closure_position_max_m": "largest |Phi|_inf of the accepted states (m)",
    "closure_velocity_max_m_s": "largest |A q~'|_inf of the accepted states (m/s)",
    "energy_drift_max_J": "largest |T + V - W - (T0 + V0)| over the steps (J)",
    "projection_calls_max": "most projection calls in one step (position and velocity)",
}


# --- the generated code ------------------------------------------------------------------

@lru_cache(maxsize=None)
def fullcoord_module(model: str):
    """The generated NumPy module of the full-coordinate model, checked against the sources."""
    try:
        module = importlib.import_module(f"fivebar.generated.{model}_fullcoord")
    except ModuleNotFoundError:
        raise ModelNotAvailableError(f"model {model!r} has no generated full-coordinate module "
                                     f"(generated/{model}_fullcoord.py): {FIX_CHECKOUT}") from None
    if os.environ.get("FIVEBAR_SKIP_HASH_CHECK") != "1":
        if module.INPUTS_HASH != _current_hash():
            raise StaleGeneratedCodeError(
                f"generated/{model}_fullcoord.py was made from other sources: {FIX_CHECKOUT}; {FIX_INSTALLED}")
        verify_generated(f"{model}_fullcoord.py", current_hash=_current_hash())
    return module


def _abi():
    """generated/fullcoord_abi.py (the loop's structs, from derive/loop_abi.py), checked against the sources."""
    from fivebar.generated import fullcoord_abi
    if os.environ.get("FIVEBAR_SKIP_HASH_CHECK") != "1":
        if fullcoord_abi.INPUTS_HASH != _current_hash():
            raise StaleGeneratedCodeError(
                f"generated/fullcoord_abi.py was made from other sources: {FIX_CHECKOUT}; {FIX_INSTALLED}")
        verify_generated("fullcoord_abi.py", current_hash=_current_hash())
    return fullcoord_abi


def _sources(model: str) -> list[Path]:
    root = Path(str(resources.files("fivebar.generated")))
    return [root / f"{model}_fullcoord_loop.c", root / f"{model}_fullcoord.c", root / f"{model}_fullcoord.h"]


@lru_cache(maxsize=None)
def _library(model: str, required: bool):
    """The compiled full-coordinate loop (ctypes), built into the model's compile cache."""
    fullcoord_module(model)
    srcs = _sources(model)
    if os.environ.get("FIVEBAR_SKIP_HASH_CHECK") != "1":
        for src in srcs:
            verify_generated(src.name, current_hash=_current_hash())
    compiler = find_compiler()
    # Without FMA contraction: GCC contracts the vectorised lanes and the one-run path
    # differently, and the loop promises a batch across lanes is the serial runs bit for bit.
    flags = tuple(f for f in build_flags() if f not in _FMA_FLAGS)
    key = _build_key_for(srcs, compiler, flags)
    root = _usable_cache(required)
    target = root / f"{model}-fullcoord-{key[:24]}.so"
    sidecar = target.with_suffix(".json")
    if not (target.exists() and _verified(target, sidecar, key)):
        fd, tmp = tempfile.mkstemp(suffix=".so", prefix=f".{model}-fullcoord-", dir=root)
        os.close(fd)
        cmd = [compiler, *flags, "-I", str(srcs[0].parent), "-o", tmp, str(srcs[0]), "-lm"]
        try:
            proc = subprocess.run(cmd, capture_output=True, text=True)
            if proc.returncode != 0:
                raise BackendError(f"compiling {srcs[0].name} failed ({' '.join(cmd)}):\n{proc.stderr.strip()}")
            _install(Path(tmp), target, {"key": key, "model": f"{model}-fullcoord", "compiler": compiler,
                                         "flags": list(flags)})
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
    lib = ctypes.CDLL(str(target))
    prefix = f"fivebar_{model}_fullcoord"
    reported = getattr(lib, f"{prefix}_library_inputs_hash")
    reported.restype = ctypes.c_char_p
    if reported().decode() != fullcoord_module(model).INPUTS_HASH:
        raise BackendError(f"the compiled library {target} was built from other sources; delete it and retry")
    abi = _abi()
    check_layout(lib, prefix, abi)  # the structs as generated/fullcoord_abi.py declares them, or a BackendError
    fn = getattr(lib, f"{prefix}_simulate")
    fn.restype, fn.argtypes = abi.ENTRY_POINTS["simulate"]
    fn.library = lib
    lanes = getattr(lib, f"{prefix}_lanes")
    lanes.restype = ctypes.c_int
    fn.lanes = int(lanes())
    return fn


def lane_width(model: str = "physical") -> int:
    """How many runs the generated loop advances at once across its lanes (FIVEBAR_FULL_LANES)."""
    return _library(model, True).lanes


def _build_key_for(srcs, compiler, flags) -> str:
    """As the model library's key: the sources' hashes, the compiler, its flags, the ABI, the CPU."""
    digest = hashlib.sha256()
    for src in srcs:
        if not src.exists():
            raise StaleGeneratedCodeError(f"generated/{src.name} is missing: {FIX_CHECKOUT}; {FIX_INSTALLED}")
        digest.update(src.name.encode() + b"\0" + hashlib.sha256(src.read_bytes()).hexdigest().encode())
    digest.update(compiler.encode() + b"\0" + " ".join(flags).encode())
    digest.update((sysconfig.get_config_var("SOABI") or sys.platform).encode())
    if "-march=native" in flags:
        digest.update(_cpu_identity().encode())
    return digest.hexdigest()



@lru_cache(maxsize=None)
def _pk(model: str, p_physical: tuple) -> np.ndarray:
    return np.ascontiguousarray(fullcoord_module(model).extended_parameters(np.array(p_physical)), dtype=np.float64)


def parameters_of(robot) -> np.ndarray:
    """The extended parameter vector of the full-coordinate functions for ``robot``."""
    from .description import PARAMETER_ORDER
    return _pk(robot.model, tuple(float(v) for v in robot.parameters.vector(PARAMETER_ORDER)))


# --- inputs ---------------------------------------------------------------------------

class FullCoordinateInputError(FivebarError, ValueError):
    """An input of simulate_full that cannot be used (named, with what is allowed)."""


def _initial_state(robot, q0, qd0, qt0, qtd0):
    if qt0 is not None:
        if q0 is not None:
            raise FullCoordinateInputError("give either q0/qd0 (active) or qt0/qtd0 (full coordinates), not both")
        qt = np.asarray(qt0, dtype=float)
        qtd = np.zeros_like(qt) if qtd0 is None else np.asarray(qtd0, dtype=float)
        for name, a in (("qt0", qt), ("qtd0", qtd)):
            if a.ndim == 0 or a.shape[-1] != 4 or not np.all(np.isfinite(a)):
                raise FullCoordinateInputError(f"{name} must be finite with shape (..., 4) "
                                               f"([psi11, psi21, psi12, psi22] in rad, rad/s), got {a!r}")
        shape = np.broadcast_shapes(qt.shape, qtd.shape)
        return np.broadcast_to(qt, shape).copy(), np.broadcast_to(qtd, shape).copy()
    if q0 is None:
        raise FullCoordinateInputError("the initial state is missing: give q0 (active angles, rad) and qd0 "
                                       "(rad/s), or qt0 and qtd0 (full coordinates)")
    q = np.asarray(q0, dtype=float)
    qd = np.zeros_like(q) if qd0 is None else np.asarray(qd0, dtype=float)
    for name, a in (("q0", q), ("qd0", qd)):
        if a.ndim == 0 or a.shape[-1] != 2 or not np.all(np.isfinite(a)):
            raise FullCoordinateInputError(f"{name} must be finite with shape (..., 2) ([psi11, psi21] in rad, rad/s), "
                                           f"got {a!r}")
    shape = np.broadcast_shapes(q.shape, qd.shape)
    q, qd = np.broadcast_to(q, shape), np.broadcast_to(qd, shape)
    qt = robot.full_coordinates(q)  # in the robot's assembly mode; ClosureError outside the workspace
    # The passive rates from the active ones (gamma, eq 5.61): SingularityError at the singularity,
    # where they are not determined -- start there with qt0 and qtd0.
    qtd = np.einsum("...ij,...j->...i", robot.gamma(q), qd)
    return qt, qtd


def _torque_table(torque, batch, dt, steps):
    """(kind, table (B, n, 2), hold) for constant and sampled torques; ('callable', fn, None)."""
    B = int(np.prod(batch)) if batch else 1
    if torque is None:
        return "table", np.zeros((B, 1, 2)), steps + 1
    if callable(torque):
        return "callable", torque, None
    if isinstance(torque, SampledTorque):
        vals = np.asarray(torque.values, dtype=float)
        period = float(torque.period)
        if not (np.isfinite(period) and period > 0):
            raise FullCoordinateInputError(f"SampledTorque.period must be a positive number of seconds, got {torque.period!r}")
        hold = period / dt
        if abs(hold - round(hold)) > 1e-9 * max(1.0, hold) or round(hold) < 1:
            raise FullCoordinateInputError(f"SampledTorque.period ({period:g} s) must be a whole number of steps "
                                           f"dt = {dt:g} s")
        if vals.ndim < 2 or vals.shape[-1] != 2 or not np.all(np.isfinite(vals)):
            raise FullCoordinateInputError(f"SampledTorque.values must be finite with shape (n, ..., 2) N m, got shape "
                                           f"{vals.shape}")
        try:
            vals = np.broadcast_to(vals, (vals.shape[0],) + tuple(batch) + (2,))
        except ValueError:
            raise FullCoordinateInputError(f"SampledTorque.values (shape {vals.shape}) must broadcast against the "
                                           f"batch {tuple(batch)}") from None
        table = np.moveaxis(vals.reshape(vals.shape[0], B, 2), 0, 1)
        return "table", np.ascontiguousarray(table), int(round(hold))
    vals = np.asarray(torque, dtype=float)
    if vals.ndim == 0 or vals.shape[-1] != 2 or not np.all(np.isfinite(vals)):
        raise FullCoordinateInputError(f"torque must be None, finite (..., 2) N m, a SampledTorque or a callable "
                                       f"(t, qt, qtd) -> (..., 2); got {torque!r}")
    try:
        vals = np.broadcast_to(vals, tuple(batch) + (2,))
    except ValueError:
        raise FullCoordinateInputError(f"torque (shape {vals.shape}) must broadcast against the batch {tuple(batch)}") from None
    return "table", np.ascontiguousarray(vals.reshape(B, 1, 2)), steps + 1


# --- the NumPy reference ----------------------------------------------------------------

class _TorqueFailure(Exception):
    pass


@dataclass(frozen=True)
class RigTerms:
    """What the emulated rig adds to the free mechanism (runtime.fullrig): the drive law's
    constants ``drive`` by name, the arguments of laws.drive_torque and the fields of the C
    loop's sim_config: thesis (1: the thesis's relation, 0: amplifier and motor), N, ktt
    (V/(N m)), amp_gain, amp_limit (V), kt (N m/A), R (ohm); per run (B, 2): ``viscous``
    (N m s/rad), ``coulomb`` (N m) and ``reflected`` (N^2 J_m, kg m^2)."""

    drive: dict
    viscous: np.ndarray
    coulomb: np.ndarray
    reflected: np.ndarray


def _trig(q):
    """[cos, sin] of the four coordinates, interleaved (..., 8): the *_cs kernels' input."""
    cs = np.empty(q.shape[:-1] + (8,))
    cs[..., 0::2], cs[..., 1::2] = np.cos(q), np.sin(q)
    return cs


def _run_numpy(fc, pk, qt, qtd, kind, torque, hold, dt, steps, log_every, alpha, beta, ptol, vtol, max_newton,
               rig: RigTerms | None = None):
    """The same algorithm as generated/<variant>_fullcoord_loop.c, over a batch (B, 4) at once
    (NumPy's sin and cos instead of the loop's own: they agree to an ulp). ``kind`` "table":
    ``torque`` (B, n, 2) held ``hold`` steps a row -- torques, or with ``rig`` the DAC's
    volts, turned into joint torques at every stage by the drive and friction laws --;
    "callable": ``torque(t, qt, qtd)`` at every stage."""
    from fivebar.generated import laws
    B = qt.shape[0]
    n_log = steps // log_every + 1 + (steps % log_every != 0)
    log = np.zeros((B, n_log, LOG_WIDTH))
    cert = np.zeros((B, 4))
    status = np.zeros(B, dtype=np.int32)
    failed_at = np.full(B, -1, dtype=np.int64)
    crossings = [[] for _ in range(B)]
    alive = np.ones(B, dtype=bool)
    refl = np.zeros((B, 2)) if rig is None else np.broadcast_to(rig.reflected, (B, 2))

    def tau_at(k, t, q_, v_):
        if kind == "table":
            row = torque[:, min(k // hold, torque.shape[1] - 1), :]
            if rig is None:
                return row
            drive = laws.drive_torque(row, v_[:, :2], **rig.drive)
            return drive + laws.friction_torque(v_[:, :2], rig.viscous, rig.coulomb)
        try:
            return torque(t, q_, v_)
        except Exception as exc:  # a user's callable: its failure ends every run, the log is kept
            raise _TorqueFailure(exc) from exc

    def fail(bad, code, k):
        nonlocal alive
        bad = bad & alive
        status[bad] = np.broadcast_to(code, (B,))[bad]
        failed_at[bad] = k
        alive = alive & ~bad

    def stage(q_, v_, u, k):
        with np.errstate(all="ignore"):
            out, st = fc.dynamics_cs(_trig(q_), v_, u, refl, pk, alpha, beta)
        fail(st != 0, st, k)
        return out[:, :4], out[:, 4:]

    def project(q_, v_, k):
        """settle until the state is on both manifolds: as the C loop."""
        q_, v_ = q_.copy(), v_.copy()
        calls = np.zeros(B)
        meas = np.zeros((B, 9))
        todo = alive.copy()
        while np.any(todo):
            with np.errstate(all="ignore"):
                out, st = fc.settle(q_, v_, pk)
            calls += todo
            fail(todo & (st != 0), st, k)
            todo &= st == 0
            off = todo & (np.max(np.abs(out[:, 13:15]), axis=-1) > ptol)
            fail(off & (calls > max_newton), 7, k)
            off &= alive
            q_ = np.where(off[:, None], out[:, :4], q_)
            on = todo & ~off & alive
            v_ = np.where(on[:, None], out[:, 4:8], v_)
            meas = np.where(on[:, None], out[:, 8:17], meas)
            done = on & (np.max(np.abs(out[:, 15:17]), axis=-1) <= vtol)
            fail(on & ~done & (calls > max_newton), 7, k)
            todo = alive & (off | (on & ~done))
        # The rotors' kinetic energy (the rig's; 0 for the free mechanism), as the C loop adds it.
        meas[:, 0] = meas[:, 0] + 0.5 * (refl[:, 0] * v_[:, 0] * v_[:, 0] + refl[:, 1] * v_[:, 1] * v_[:, 1])
        return q_, v_, meas, calls

    li = 0
    k = 0
    torque_error = None
    try:
        qt, qtd, meas, calls = project(qt, qtd, 0)
        u = tau_at(0, 0.0, qt, qtd)
        acc1, lam = stage(qt, qtd, u, 0)
        work = np.zeros(B)
        e0 = meas[:, 0] + meas[:, 1]
        cert[:, 0] = np.max(np.abs(meas[:, 5:7]), axis=-1)
        cert[:, 1] = np.max(np.abs(meas[:, 7:9]), axis=-1)
        cert[:, 3] = calls
        last = np.concatenate([qt, qtd, np.where(alive[:, None], lam, 0.0), u, work[:, None], meas[:, :5]], axis=-1)
        for k in range(steps + 1):
            t = k * dt
            u = tau_at(k, t, qt, qtd)
            if k > 0:
                acc1, lam = stage(qt, qtd, u, k)
            row = np.concatenate([qt, qtd, lam, u, work[:, None], meas[:, :5]], axis=-1)
            last = np.where(alive[:, None], row, last)
            if k % log_every == 0 or k == steps:
                log[:, li] = last
                li += 1
            if k == steps or not np.any(alive):
                break
            h2 = dt / 2
            q2, v2 = qt + h2 * qtd, qtd + h2 * acc1
            u2 = tau_at(k, t + h2, q2, v2)
            acc2, _ = stage(q2, v2, u2, k)
            q3, v3 = qt + h2 * v2, qtd + h2 * acc2
            u3 = tau_at(k, t + h2, q3, v3)
            acc3, _ = stage(q3, v3, u3, k)
            q4, v4 = qt + dt * v3, qtd + dt * acc3
            u4 = tau_at(k, t + dt, q4, v4)
            acc4, _ = stage(q4, v4, u4, k)
            power = [uu[:, 0] * vv[:, 0] + uu[:, 1] * vv[:, 1] for uu, vv in ((u, qtd), (u2, v2), (u3, v3), (u4, v4))]
            wn = laws.rk4_combine(work, *power, dt)
            qn = laws.rk4_combine(qt, qtd, v2, v3, v4, dt)
            vn = laws.rk4_combine(qtd, acc1, acc2, acc3, acc4, dt)
            ok = alive[:, None]
            qn, vn, mn, calls = project(np.where(ok, qn, qt), np.where(ok, vn, qtd), k)
            ok = alive[:, None]
            qt, qtd = np.where(ok, qn, qt), np.where(ok, vn, qtd)
            work = np.where(alive, wn, work)
            new = np.where(alive, mn[:, 4], meas[:, 4])
            old = meas[:, 4]
            changed = alive & (((old < 0) & (new >= 0)) | ((old > 0) & (new <= 0)))
            for r in np.flatnonzero(changed):
                crossings[r].append((k + old[r] / (old[r] - new[r])) * dt)
            meas = np.where(ok, mn, meas)
            drift = np.abs(meas[:, 0] + meas[:, 1] - work - e0)
            for c, value in ((0, np.max(np.abs(meas[:, 5:7]), axis=-1)), (1, np.max(np.abs(meas[:, 7:9]), axis=-1)),
                             (2, drift), (3, calls)):
                cert[:, c] = np.where(alive, np.maximum(cert[:, c], value), cert[:, c])
    except _TorqueFailure as exc:
        fail(alive.copy(), 6, k)
        torque_error = exc.__cause__
    if li == 0:
        last = np.concatenate([qt, qtd, np.zeros((B, 4)), np.zeros((B, 1)), np.zeros((B, 5))], axis=-1)
    for j in range(li, n_log):  # rows after a failure repeat the last good state
        log[:, j] = last
    return log, cert, status, failed_at, [np.array(c) for c in crossings], torque_error


def _run_c(model, pk, qt, qtd, table, hold, dt, steps, log_every, alpha, beta, ptol, vtol, max_newton, required,
           rig: RigTerms | None = None, lanes: bool = True):
    fn = _library(model, required)
    B = qt.shape[0]
    n_log = steps // log_every + 1 + (steps % log_every != 0)
    qt = np.ascontiguousarray(qt, dtype=np.float64)
    qtd = np.ascontiguousarray(qtd, dtype=np.float64)
    table = np.ascontiguousarray(table, dtype=np.float64)
    log = np.empty((B, n_log, LOG_WIDTH))
    cert = np.empty((B, 4))
    status = np.empty(B, dtype=np.intc)
    failed_at = np.empty(B, dtype=np.int64)
    max_cross = 1024
    cross = np.zeros((B, max_cross))
    n_cross = np.zeros(B, dtype=np.int64)
    abi = _abi()
    cfg = abi.SimConfig(n_runs=B, lanes=int(bool(lanes)), rig=int(rig is not None), dt=dt, steps=steps,
                        log_every=log_every, alpha=alpha, beta=beta, ptol=ptol, vtol=vtol, max_newton=max_newton,
                        max_cross=max_cross, **({} if rig is None else rig.drive))
    io = abi.SimIo(pk=pk.ctypes.data, qt0=qt.ctypes.data, qtd0=qtd.ctypes.data, tab=table.ctypes.data,
                   n_tab=table.shape[1], hold=hold, log=log.ctypes.data, cert=cert.ctypes.data,
                   status=status.ctypes.data, failed_at=failed_at.ctypes.data, crossings=cross.ctypes.data,
                   n_cross=n_cross.ctypes.data)
    if rig is not None:
        keep = {name: np.ascontiguousarray(np.broadcast_to(getattr(rig, name), (B, 2)), dtype=np.float64)
                for name in ("viscous", "coulomb", "reflected")}
        for name, a in keep.items():
            setattr(io, name, a.ctypes.data)
    fn(ctypes.byref(cfg), ctypes.byref(io))
    crossings = [cross[r, :min(int(n_cross[r]), max_cross)].copy() for r in range(B)]
    if np.any(n_cross > max_cross):
        warnings.warn(f"fivebar: a run changed assembly mode {int(n_cross.max())} times; only the first {max_cross} "
                      "instants are kept", RuntimeWarning, stacklevel=3)
    return log, cert, status.astype(np.int32), failed_at, crossings, None


# --- the entry point ---------------------------------------------------------------------

def simulate_full(robot, q0=None, qd0=None, dt: float = 1e-4, steps: int = 0, torque=None, *, qt0=None, qtd0=None,
                  log_every: int = 1, engine: str = "auto", ptol: float = 1e-13, vtol: float = 1e-12,
                  max_newton: int = 8, alpha: float = 0.0, beta: float = 0.0, lanes: bool = True) -> FullTrajectory:
    """Integrate the free five-bar in full coordinates, through parallel singularities.

    Parameters
    ----------
    robot : Robot
        Its description (lengths, masses, gravity) and model variant; its assembly mode
        only places the start when it is given by active angles.
    q0, qd0 : array_like (..., 2)
        Initial active angles (rad) and rates (rad/s), in the robot's assembly mode (the
        passive rates from gamma: not at a singularity). Or ``qt0``, ``qtd0`` (..., 4):
        the full coordinates and rates (projected onto the constraints first).
    dt, steps : float, int
        RK4 step (s) and number of steps.
    torque : None, array_like (..., 2), SampledTorque, or callable(t, qt, qtd) -> (..., 2)
        Active joint torques (N m). A callable is evaluated at the RK4 stages (NumPy engine).
    log_every : int
        Keep every n-th step (and the last); certificates and mode changes cover every step.
    engine : "auto", "c" or "numpy"
        "auto": the generated C loop unless the torque is a callable or no compiler is found.
    ptol, vtol : float
        Projection tolerances: |Phi|_inf (m) and |A q~'|_inf (m/s) of every accepted state.
    max_newton : int
        Most projection steps per step and level before the run fails (status 7).
    alpha, beta : float
        Baumgarte gains (1/s) inside the dynamics; 0 (the default) with the projection.
    lanes : bool
        C engine, batches: advance :func:`lane_width` runs at a time across the lanes (the
        default; bit-identical to ``lanes=False``, one run after the other).

    Returns a :class:`FullTrajectory`; raises SimulationError (its ``log`` the
    FullTrajectory up to the failure) when a run fails.
    """
    dt, steps = check_step(dt, steps)
    if isinstance(log_every, bool) or int(log_every) != log_every or log_every < 1:
        raise FullCoordinateInputError(f"log_every must be a positive integer, got {log_every!r}")
    if engine not in ENGINES:
        raise FullCoordinateInputError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    for name, v, lo in (("ptol", ptol, 0.0), ("vtol", vtol, 0.0)):
        if not (np.isfinite(v) and v > lo):
            raise FullCoordinateInputError(f"{name} must be a positive tolerance, got {v!r}")
    if isinstance(max_newton, bool) or int(max_newton) != max_newton or not 1 <= max_newton <= 100:
        raise FullCoordinateInputError(f"max_newton must be an integer in [1, 100], got {max_newton!r}")
    for name, v in (("alpha", alpha), ("beta", beta)):
        if not (np.isfinite(v) and v >= 0):
            raise FullCoordinateInputError(f"{name} must be a non-negative gain in 1/s, got {v!r}")
    qt, qtd = _initial_state(robot, q0, qd0, qt0, qtd0)
    batch = qt.shape[:-1]
    B = int(np.prod(batch)) if batch else 1
    kind, table, hold = _torque_table(torque, batch, dt, steps)
    if kind == "callable":
        if engine == "c":
            raise FullCoordinateInputError("engine='c' takes constant or sampled torques (SampledTorque); a callable "
                                           "runs on engine='numpy' or 'auto'")
        table = _callable_adapter(table, batch)
    pk = parameters_of(robot)
    args = (dt, steps, int(log_every), float(alpha), float(beta), float(ptol), float(vtol), int(max_newton))
    used = "numpy"
    if kind == "table" and engine != "numpy":
        try:
            out = _run_c(robot.model, pk, qt.reshape(B, 4), qtd.reshape(B, 4), table, hold, *args,
                         required=engine == "c", lanes=lanes)
            used = "c"
        except BackendError as exc:
            if engine == "c":
                raise
            _warn_fallback(exc)
            out = None
    else:
        out = None
    if out is None:
        out = _run_numpy(fullcoord_module(robot.model), pk, qt.reshape(B, 4), qtd.reshape(B, 4), kind, table, hold,
                         *args)
    log, cert, status, failed_at, crossings, torque_error = out
    traj = _trajectory(log, cert, status, crossings, batch, dt, steps, int(log_every), used)
    if np.any(status != 0):
        r = int(np.flatnonzero(status)[0])
        code = int(status[r])
        t_fail = float(failed_at[r]) * dt
        if torque_error is not None:
            cause = torque_error
        else:
            cause = _status_error(code, log[r, -1, :4], r if batch else (), t_fail)
        if B == 1:  # one run: the log ends at its last good sample
            keep = traj.t <= t_fail + 1e-12 * dt
            traj = _cut(traj, keep)
        raise SimulationError(traj, cause, status.reshape(batch), failed_at.reshape(batch))
    return traj


_warned = False


def _warn_fallback(exc) -> None:
    global _warned
    if not _warned:
        warnings.warn(f"fivebar: the generated full-coordinate loop is unavailable, using the NumPy reference ({exc})",
                      RuntimeWarning, stacklevel=3)
        _warned = True


def _callable_adapter(fn, batch):
    def call(t, q_, v_):
        out = np.asarray(fn(t, q_.reshape(batch + (4,)), v_.reshape(batch + (4,))), dtype=float)
        if not np.all(np.isfinite(out)):
            raise NonFiniteError(q_[0], detail=f"the torque callable returned {out!r} at t = {t:.6g} s")
        return np.broadcast_to(out, batch + (2,)).reshape(-1, 2)
    return call


class ProjectionError(FivebarError, RuntimeError):
    """The projection onto the constraint manifolds did not converge within max_newton steps."""


def _status_error(code, configuration, index, t):
    from .errors import SingularityError
    if code == 2:
        return SingularityError(configuration[:2], () if index == () else (index,), 1,
                                f"at t = {t:.6g} s the closure Jacobian lost rank (both chains stretched or folded)")
    if code == 7:
        return ProjectionError(f"at t = {t:.6g} s the projection onto the loop closure did not converge "
                               f"(q~ = {np.array2string(configuration, precision=6)} rad); try a smaller dt")
    return NonFiniteError(configuration[:2], () if index == () else (index,), 1, f"at t = {t:.6g} s")


def _trajectory(log, cert, status, crossings, batch, dt, steps, log_every, engine) -> FullTrajectory:
    keep = list(range(0, steps + 1, log_every))
    if keep[-1] != steps:
        keep.append(steps)
    t = np.array(keep, dtype=float) * dt
    n = len(t)
    arr = np.moveaxis(log, 1, 0).reshape((n,) + tuple(batch) + (LOG_WIDTH,))
    certs = {name: cert[:, k].reshape(batch) for k, name in enumerate(CERTIFICATES)}
    return FullTrajectory(t=t, qt=arr[..., 0:4], qtd=arr[..., 4:8], lam=arr[..., 8:10], tau=arr[..., 10:12],
                          work=arr[..., 12], kinetic=arr[..., 13], potential=arr[..., 14], tool=arr[..., 15:17],
                          assembly_measure=arr[..., 17], mode_changes=crossings, certificates=certs, engine=engine,
                          status=status.reshape(batch))


def _cut(traj: FullTrajectory, keep) -> FullTrajectory:
    fields = {}
    for name in ("t", "qt", "qtd", "lam", "tau", "work", "kinetic", "potential", "tool", "assembly_measure"):
        fields[name] = getattr(traj, name)[keep]
    return FullTrajectory(**fields, mode_changes=traj.mode_changes, certificates=traj.certificates,
                          engine=traj.engine, status=traj.status)

