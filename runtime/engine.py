"""The generated closed loop behind the Python API (``generated/<variant>_loop.c``).

:class:`Rig`, :func:`~fivebar.runtime.experiment.run_on_rig`,
:func:`~fivebar.runtime.experiment.ideal_pid` and :func:`~fivebar.runtime.simulate.rk4` keep
their shape; with the C backend they hand plain arrays to one call of the generated loop,
which advances every run of the batch over the whole duration and returns the log and a
status per run. The NumPy implementations in those modules are the reference the tests hold
this to. Status codes become the typed errors of the reference (SimulationError with the log).
"""
from __future__ import annotations

import ctypes

import numpy as np

from fivebar.contract import STATUS

from .errors import STATUS_ERRORS, NonFiniteError
from .simulate import (ENERGY_ATOL, ENERGY_RTOL, SimulationError, StepRejectedError, Trajectory, log_steps,
                       single_run_log)

__all__ = ["c_loop_engine", "c_rig_engine", "LoopEngine", "CRigEngine"]

_D = ctypes.c_double
_L = ctypes.c_long
_I = ctypes.c_int
_P = ctypes.c_void_p


def _ptr(a: np.ndarray) -> int:
    return a.ctypes.data


def _c64(a, shape=None) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if shape is not None:
        a = np.broadcast_to(a, shape)
    return np.ascontiguousarray(a)


class LoopEngine:
    """The loop functions of one robot's C library."""

    def __init__(self, robot):
        backend = robot._backend
        self.robot = robot
        prefix = f"fivebar_{robot.model}"
        lib = backend._lib
        self._ideal = getattr(lib, f"{prefix}_ideal_run")
        self._ideal.restype = _L
        self._ideal.argtypes = [_L, _P, _D, _D, _I, _I, _D, _D, _L, _L, _L, _P, _P, _P, _P, _P, _P, _P,
                                _I, _D, _D, _P, _P, _P, _P, _P, _P]
        self._rig_step = getattr(lib, f"{prefix}_rig_step")
        self._rig_step.restype = None
        self._rig_step.argtypes = [_L, _P, _D, _D, _I, _D, _D, _D, _D, _D, _D, _D, _I, _P, _D, _I, _L,
                                   _P, _P, _P, _P, _P, _P, _P, _P, _P, _P]
        run_args = ([_L, _P, _D, _D, _I, _D, _D, _D, _D, _D, _D, _D, _I, _P, _D, _I, _D, _D, _D, _D]
                    + [_P] * 11 + [_I, _P, _P, _P, _D, _D, _D, _D, _P, _D, _D, _L, _L, _P] + [_P] * 5)
        # Rig.step is called once per sample by HIL clients: through cffi when it is there
        # (far cheaper per call than ctypes for 27 arguments).
        self._rig_step_ffi = None
        ffi = getattr(backend, "_ffi", None)
        if ffi is not None:
            ffi.cdef(f"void {prefix}_rig_step(long, const double *, double, double, int, double, double, double, double, "
                     "double, double, double, int, const double *, double, int, long, double *, double *, double *, "
                     "const double *, const double *, const double *, const double *, const double *, int *, long *);",
                     override=True)
            self._ffi = ffi
            self._rig_step_ffi = getattr(ffi.dlopen(str(backend.library_path)), f"{prefix}_rig_step")
        self._rig_run = getattr(lib, f"{prefix}_rig_run")
        self._rig_run.restype = _L
        self._rig_run.argtypes = run_args
        # The same loop across lanes of runs (PID only): what batches use.
        self._rig_run_lanes = getattr(lib, f"{prefix}_rig_run_lanes")
        self._rig_run_lanes.restype = _L
        self._rig_run_lanes.argtypes = run_args

    # --- simulate.rk4 / ideal_pid ------------------------------------------------------

    def _integrate(self, q0, qd0, sp, kp, ki, kd, tau0, ideal, N, dt, steps, log_every):
        robot = self.robot
        shape = np.broadcast_shapes(np.shape(q0), np.shape(qd0), np.shape(sp), np.shape(kp), np.shape(tau0))
        batch = shape[:-1]
        B = int(np.prod(batch, dtype=np.int64)) if batch else 1
        arrs = [_c64(a, shape).reshape(B, 2) for a in (q0, qd0, sp, kp, ki, kd, tau0)]
        keep = log_steps(steps, log_every)
        n_log = len(keep)
        q_log = np.empty((n_log, B, 2))
        qd_log = np.empty_like(q_log)
        tau_log = np.empty_like(q_log)
        status = np.zeros(B, dtype=np.intc)
        failed_at = np.zeros(B, dtype=np.int64)
        last_row = np.zeros(B, dtype=np.int64)
        gravity_on = int(tuple(robot.gravity) != (0.0, 0.0))
        self._ideal(B, _ptr(robot._p), float(robot.assembly), robot.singular_tol, gravity_on, int(ideal), float(N),
                    float(dt), int(steps), int(log_every), n_log, *(_ptr(a) for a in arrs), 1, ENERGY_ATOL,
                    ENERGY_RTOL, _ptr(q_log), _ptr(qd_log), _ptr(tau_log), _ptr(status), _ptr(failed_at),
                    _ptr(last_row))
        t_log = np.array(keep, dtype=float) * dt
        q_log, qd_log, tau_log = (a.reshape((n_log,) + shape) for a in (q_log, qd_log, tau_log))
        if not status.any():
            return Trajectory(t_log, q_log, qd_log, tau_log)
        n = int(last_row.max()) + 1 if status.all() else n_log
        status_b = status.reshape(batch)
        failed_b = failed_at.reshape(batch)
        logs = [t_log[:n], q_log[:n], qd_log[:n], tau_log[:n]]
        if B == 1:
            frozen = (q_log[-1].reshape(shape), qd_log[-1].reshape(shape), np.zeros(shape))
            logs = single_run_log(logs, int(failed_at[0]), dt, frozen)
        first = int(np.argmax(status != 0))
        cause = _status_error(int(status[first]), arrs[0][first] if int(status[first]) != STATUS["step_rejected"] else q_log[0].reshape(B, 2)[first],
                              first, batch, failed_at[first], dt)
        raise SimulationError(Trajectory(*logs), cause, status_b, failed_b)

    def free(self, q0, qd0, tau, dt, steps, log_every):
        z = np.zeros(2)
        return self._integrate(q0, qd0, z, z, z, z, tau, False, 1.0, dt, steps, log_every)

    def ideal(self, q0, sp, gains, dt, steps, log_every):
        kp, ki, kd = gains
        N = self.robot.parameters.gear_ratio
        return self._integrate(q0, np.zeros(np.shape(q0)), sp, kp, ki, kd, np.zeros(2), True, N, dt, steps, log_every)


def _status_error(code, configuration, index, batch, step, dt):
    where = tuple(int(i) for i in np.unravel_index(index, batch)) if batch else ()
    if code == STATUS["step_rejected"]:
        return StepRejectedError(step * dt, float("nan"), float("nan"), configuration)
    return STATUS_ERRORS.get(code, NonFiniteError)(configuration, where, 1,
                                                   f"in the step from t = {step * dt:.6g} s (initial state shown)")


class CRigEngine:
    """Rig.step and run_on_rig in the generated loop, for one :class:`~fivebar.runtime.rig.Rig`."""

    #: Batches of PID runs go through the lanes (vectorised across runs); False forces the
    #: scalar loop (the tests compare the two).
    lanes = True

    def __init__(self, rig, loop: LoopEngine):
        self.rig = rig
        self.loop = loop

    def _config(self):
        rig, robot = self.rig, self.rig.robot
        limits = np.zeros(4) if rig.joint_limits is None else np.ascontiguousarray(rig.joint_limits, dtype=float).ravel()
        self._limits = limits
        return (_ptr(robot._p), float(robot.assembly), rig.stop_margin, 0 if rig.drive == "thesis" else 1,
                float(rig.N), float(rig.ktt), float(rig.amp_gain), float(rig.amp_limit), float(rig.kt), float(rig.R),
                float(rig.rest_rate), int(rig.joint_limits is not None), _ptr(limits), rig.sample_rate, rig.substeps)

    def _state(self):
        rig = self.rig
        B = int(np.prod(rig.batch, dtype=np.int64)) if rig.batch else 1
        st = {name: np.ascontiguousarray(getattr(rig, name), dtype=np.float64).reshape(B, 2).copy()
              for name in ("q", "qd", "q_safe", "volts", "viscous", "coulomb", "stiction", "reflected", "zero")}
        st["stuck"] = np.ascontiguousarray(rig.stuck, dtype=np.intc).reshape(B, 2).copy()
        st["stop_hits"] = np.ascontiguousarray(rig.stop_hits, dtype=np.int64).reshape(B).copy()
        return B, st

    def _store(self, st):
        rig = self.rig
        shape = rig.batch + (2,)
        rig.q = st["q"].reshape(shape)
        rig.qd = st["qd"].reshape(shape)
        rig.q_safe = st["q_safe"].reshape(shape)
        rig.stuck = st["stuck"].reshape(shape).astype(bool)
        rig.stop_hits = st["stop_hits"].reshape(rig.batch)

    _FIELDS = ("q", "qd", "q_safe", "volts", "viscous", "coulomb", "stiction", "reflected")

    @staticmethod
    def _settings(rig) -> tuple:
        """Everything else the C call takes: a change rebuilds the cached argument list."""
        return (rig.sample_rate, rig.substeps, rig.drive, rig.stop_margin, rig.N, rig.ktt, rig.amp_gain, rig.amp_limit,
                rig.kt, rig.R, rig.rest_rate, id(rig.joint_limits), id(rig.robot._p), rig.robot.assembly)

    def step(self, n_samples: int) -> None:
        """n samples in place on the rig's own arrays (no copies when they are already
        contiguous float64, which the rig keeps them). The argument list is reused while the
        rig's arrays and settings are the same objects as at the last call."""
        rig = self.rig
        objs = tuple(getattr(rig, name) for name in self._FIELDS)
        # Identity, not equality, of the arrays (the cache keeps them alive, so ids are not reused).
        key = tuple(id(o) for o in objs) + self._settings(rig)
        cached = getattr(self, "_step_args", None)
        if cached is None or cached[0] != key:
            arrays = []
            for name, a in zip(self._FIELDS, objs):
                if type(a) is not np.ndarray or a.dtype != np.float64 or not a.flags.c_contiguous or not a.flags.writeable:
                    a = np.ascontiguousarray(a, dtype=np.float64).copy()
                    setattr(rig, name, a)
                arrays.append(a)
            hits = rig.stop_hits
            if type(hits) is not np.ndarray or hits.dtype != np.int64 or not hits.flags.c_contiguous:
                hits = np.ascontiguousarray(hits, dtype=np.int64).reshape(rig.batch).copy()
                rig.stop_hits = hits
            B = int(np.prod(rig.batch, dtype=np.int64)) if rig.batch else 1
            objs = tuple(getattr(rig, name) for name in self._FIELDS)
            key = tuple(id(o) for o in objs) + self._settings(rig)
            stuck = np.zeros(rig.batch + (2,), dtype=np.intc)
            head = (B,) + self._config()
            if self.loop._rig_step_ffi is not None:
                ffi = self.loop._ffi
                cast = ffi.cast
                head = tuple(cast("double *", v) if i in (1, 13) else v for i, v in enumerate(head))
                ptrs = tuple(cast("double *", a.ctypes.data) for a in arrays)
                tail = (cast("int *", stuck.ctypes.data), cast("long *", hits.ctypes.data))
                fn = self.loop._rig_step_ffi
            else:
                ptrs = tuple(a.ctypes.data for a in arrays)
                tail = (stuck.ctypes.data, hits.ctypes.data)
                fn = self.loop._rig_step
            cached = (key, head, ptrs, stuck, hits, tail, fn, arrays + [self._limits, rig.robot._p])  # kept alive
            self._step_args = cached
        _, head, ptrs, stuck, hits, tail, fn, _keep = cached
        if hits is not rig.stop_hits:
            self._step_args = None
            return self.step(n_samples)
        stuck[...] = rig.stuck
        fn(*head, int(n_samples), *ptrs, *tail)
        rig.stuck = stuck != 0
        rig.t += n_samples / rig.sample_rate

    def stepper(self):
        """``step(n)`` bound to the rig's present arrays and settings (for the HIL plant, which owns
        its rig and changes neither; ~4 us a call instead of ~15). Rebind after any change."""
        self.step(0)
        _, head, ptrs, stuck, hits, tail, fn, _keep = self._step_args
        rig = self.rig

        def step(n: int) -> None:
            stuck[...] = rig.stuck
            fn(*head, n, *ptrs, *tail)
            rig.stuck = stuck != 0
            rig.t += n / rig.sample_rate
        return step

    def supports(self, controller) -> bool:
        """True for the controllers the generated loop implements, on this rig's robot."""
        from .control import PID, ModelBased
        if type(controller) is PID:
            return True
        if type(controller) is ModelBased:
            other = controller.robot
            return (other.model == self.rig.robot.model and np.array_equal(other._p, self.rig.robot._p)
                    and other.assembly == self.rig.robot.assembly)
        return False

    def run(self, controller, setpoint, n: int, velocity_cutoff: float) -> Trajectory:
        from .control import PID
        rig = self.rig
        B, st = self._state()
        shape = rig.batch + (2,)
        dt = 1.0 / rig.sample_rate
        sp = np.asarray(setpoint, dtype=np.float64)
        if sp.shape == shape:
            sp = sp[None]
        n_sp = sp.shape[0]
        sp = np.ascontiguousarray(np.broadcast_to(sp, (n_sp,) + shape)).reshape(n_sp, B, 2)
        if isinstance(controller, PID):
            ctrl = 0
            kp, ki, kd = (_c64(g, shape).reshape(B, 2) for g in (controller.kp, controller.ki, controller.kd))
            alpha, c_ktt, c_N, v_limit = controller.alpha, controller.ktt, 1.0, controller.v_limit
            refl = np.zeros((B, 2))
            tol = rig.robot.singular_tol
        else:
            ctrl = 1 if controller.mode == "pd+g" else 2
            kp, kd = (_c64(g, shape).reshape(B, 2) for g in (controller.kp, controller.kd))
            ki = np.zeros((B, 2))
            alpha, c_ktt, c_N, v_limit = 1.0, controller.ktt, controller.N, controller.v_limit
            refl = _c64(controller.reflected, shape).reshape(B, 2)
            tol = controller.robot.singular_tol
        velocity_alpha = 1.0 - np.exp(-2 * np.pi * velocity_cutoff * dt)
        q_log = np.empty((n + 1, B, 2))
        qd_log = np.empty_like(q_log)
        u_log = np.empty_like(q_log)
        status = np.zeros(B, dtype=np.intc)
        failed_at = np.zeros(B, dtype=np.int64)
        controller.reset()
        fn = self.loop._rig_run_lanes if (ctrl == 0 and B > 1 and self.lanes) else self.loop._rig_run
        fn(B, *self._config(), rig.dac_lsb, float(rig.dac_codes[0]), float(rig.dac_codes[1]),
                           float(rig.counts_per_rev),
                           *(_ptr(st[k]) for k in ("q", "qd", "q_safe", "volts", "viscous", "coulomb", "stiction",
                                                   "reflected", "stuck", "stop_hits", "zero")),
                           ctrl, _ptr(kp), _ptr(ki), _ptr(kd), float(alpha), float(c_ktt), float(c_N), float(v_limit),
                           _ptr(refl), float(tol), float(velocity_alpha), int(n), int(n_sp), _ptr(sp),
                           _ptr(q_log), _ptr(qd_log), _ptr(u_log), _ptr(status), _ptr(failed_at))
        self._store(st)
        rig.volts = st["volts"].reshape(shape)
        rig.t += n * dt
        t = np.arange(n + 1) * dt
        traj = Trajectory(t, q_log.reshape((n + 1,) + shape), qd_log.reshape((n + 1,) + shape),
                          u_log.reshape((n + 1,) + shape))
        if status.any():
            from .errors import ConfigurationError
            first = int(np.argmax(status != 0))
            k = int(failed_at[first])
            where = tuple(int(i) for i in np.unravel_index(first, rig.batch)) if rig.batch else ()
            cause = ConfigurationError(traj.q[(k,) + where], where, int(np.count_nonzero(status)),
                                       f"the model-based controller could not evaluate the model at sample {k}")
            if B == 1:
                traj = Trajectory(t[: k + 1], traj.q[: k + 1], traj.qd[: k + 1], traj.u[: k + 1])
            raise SimulationError(traj, cause, status.reshape(rig.batch), failed_at.reshape(rig.batch))
        return traj


_LOOPS: dict = {}


def c_loop_engine(robot):
    """The generated loop for ``robot`` (C backend), or None when it cannot be had."""
    if robot.backend != "c":
        return None
    key = robot.model
    if key not in _LOOPS:
        _LOOPS[key] = LoopEngine(robot)
    engine = _LOOPS[key]
    if engine.robot is not robot:
        # Same library, another robot (parameters, modes): a light copy bound to it.
        clone = object.__new__(LoopEngine)
        clone.__dict__.update(engine.__dict__)
        clone.robot = robot
        return clone
    return engine


def c_rig_engine(rig, required: bool = False):
    """A CRigEngine for ``rig`` when its robot runs on the C backend (else None)."""
    loop = c_loop_engine(rig.robot)
    if loop is None:
        if required:
            from .errors import BackendError
            raise BackendError("engine='c' needs a robot on the C backend (Robot(..., backend='c'))")
        return None
    return CRigEngine(rig, loop)
