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
import math

import numpy as np

from fivebar.contract import STATUS

from fivebar.generated import controllers as registry
from fivebar.generated import laws
from fivebar.generated import loop_abi as ABI

from .control import PID, filter_coefficient, registered_gains, registered_name, sampled_rows
from .threads import LANE_ALIGN, run_groups, thread_count
from .errors import STATUS_ERRORS, BackendError, ConfigurationError, NonFiniteError
from .runs import ENERGY_ATOL, ENERGY_RTOL, SimulationError, StepRejectedError, Trajectory, single_run_log

__all__ = ["c_loop_engine", "c_rig_engine", "LoopEngine", "CRigEngine"]

def _ptr(a: np.ndarray) -> int:
    return a.ctypes.data


_CHAR = ctypes.c_char


def _any_failed(status: np.ndarray) -> bool:
    """Whether a run's status array holds a failure: a list's any() for a few runs (no NumPy
    reduction's overhead), the array's own for many."""
    return any(status.tolist()) if status.size <= 16 else bool(status.any())


def _addr(a: np.ndarray) -> int:
    """The address of a C-contiguous array's data: through the buffer protocol for a writeable,
    non-empty one (~1 us a call instead of the ~2 us of ``a.ctypes.data``), else ctypes."""
    try:
        return ctypes.addressof(_CHAR.from_buffer(a))
    except (TypeError, ValueError, BufferError):  # read-only, empty or not contiguous
        return a.ctypes.data


def _rows(base: int, n: int, row: int):
    """The addresses of n consecutive rows of ``row`` bytes from ``base`` (all ``base`` for an empty batch)."""
    return range(base, base + n * row, row) if row else (base,) * n


def _log_grid(steps: int, log_every: int) -> np.ndarray:
    """runs.log_steps as an int64 array (the same steps), without a list of every row."""
    every = steps // log_every + 1
    if steps % log_every == 0:
        return np.arange(0, steps + 1, log_every, dtype=np.int64)
    keep = np.empty(every + 1, dtype=np.int64)  # and the last step, off the grid
    keep[:every] = np.arange(0, steps + 1, log_every, dtype=np.int64)
    keep[every] = steps
    return keep


def _c64(a, shape=None) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if shape is not None:
        a = np.broadcast_to(a, shape)
    return np.ascontiguousarray(a)


def _layout_labels(abi=ABI) -> list[str]:
    labels = []
    for name, struct in abi.STRUCTS.items():
        labels.append(f"sizeof {name}")
        labels += [f"{name}.{field}" for field in abi.FIELD_ORDER[name]]
    return labels


def check_layout(lib, prefix: str, abi=ABI) -> None:
    """Refuse a library whose loop structs differ from generated/loop_abi.py (BackendError):
    the sizes and offsets it reports against the ones the declaration gives here. ``abi``:
    another loop's generated declaration (generated/fullcoord_abi.py)."""
    module = f"generated/{abi.__name__.rsplit('.', 1)[-1]}.py"
    fn = getattr(lib, f"{prefix}_loop_layout", None)
    if fn is None:
        raise BackendError(f"the compiled library has no {prefix}_loop_layout: it was not made from the "
                           "generated loop of these sources")
    fn.restype = ctypes.c_long
    fn.argtypes = [ctypes.c_void_p, ctypes.c_long]
    try:
        want = abi.layout()
    except AttributeError as exc:  # a field of the list without its declaration
        raise BackendError(f"{module} does not declare every field of the loop's structs ({exc}): "
                           "run `make regenerate`") from None
    buf = (ctypes.c_long * len(want))()
    n = int(fn(buf, len(want)))
    got = list(buf)
    if n != len(want) or got != want:
        labels = _layout_labels(abi)
        k = next((i for i, (g, w) in enumerate(zip(got, want)) if g != w), min(n, len(want)))
        what = f"{labels[k]}: library {got[k]}, declared {want[k]}" if k < len(want) else f"{n} entries, declared {len(want)}"
        raise BackendError(f"the compiled loop's struct layout differs from {module} ({what}): "
                           "the library and the declaration were not made from the same field list "
                           "(derive/loop_abi.py); run `make regenerate` and clear the compile cache")


#: Config structs already built, by everything they hold (read-only to the C loop, so runs
#: with the same settings share one): key -> (struct, the parameter vector it points into).
_CONFIGS: dict = {}
_MAX_CONFIGS = 256


def _cached_config(key, build, p):
    """The config struct for ``key`` (``build()`` the first time). ``key`` names ``p`` by id;
    the cache holds ``p``, so that id is not reused while the entry lives."""
    try:
        hit = _CONFIGS.get(key)
    except TypeError:  # a setting that is not hashable (an array put on the rig by hand): no sharing
        return build()
    if hit is None:
        if len(_CONFIGS) >= _MAX_CONFIGS:
            _CONFIGS.clear()
        hit = _CONFIGS[key] = (build(), p)
    return hit[0]


def _ideal_config(robot, ideal: bool, N: float, dt: float, steps: int, log_every: int, n_log: int):
    """The ideal loop's ideal_config struct (shared between calls with the same settings)."""
    p = robot._p
    gravity_on = int(tuple(robot.gravity) != (0.0, 0.0))
    assembly, tol = float(robot.assembly), float(robot.singular_tol)
    key = ("ideal", id(p), assembly, tol, gravity_on, ideal, N, dt, steps, log_every, n_log)
    return _cached_config(key, lambda: ABI.IdealConfig(
        p=_ptr(p), assembly=assembly, tol=tol, gravity_on=gravity_on, ideal=int(ideal), N=N, dt=dt, steps=steps,
        log_every=log_every, n_log=n_log, guard=1, energy_atol=ENERGY_ATOL, energy_rtol=ENERGY_RTOL), p)


class LoopEngine:
    """The loop functions of one robot's C library (each takes a few struct pointers)."""

    def __init__(self, robot):
        backend = robot._backend
        self.robot = robot
        prefix = f"fivebar_{robot.model}"
        lib = backend._lib
        check_layout(lib, prefix)
        fns = {}
        for name, (restype, argtypes) in ABI.ENTRY_POINTS.items():
            fn = getattr(lib, f"{prefix}_{name}")
            fn.restype, fn.argtypes = restype, argtypes
            fns[name] = fn
        self._ideal, self._rig_step, self._rig_run = fns["ideal_run"], fns["rig_step"], fns["rig_run"]
        # The same loop across lanes of runs (PID only): what batches use.
        self._rig_run_lanes = fns["rig_run_lanes"]
        # Rig.step is called once per sample by HIL clients: through cffi when it is there
        # (cheaper per call than ctypes).
        self._rig_step_ffi = None
        self._ffi = None
        ffi = getattr(backend, "_ffi", None)
        if ffi is not None:
            ffi.cdef(ABI.CDEF.format(prefix=prefix), override=True)
            self._ffi = ffi
            self._rig_step_ffi = getattr(ffi.dlopen(str(backend.library_path)), f"{prefix}_rig_step")

    # --- simulate.rk4 / ideal_pid ------------------------------------------------------

    def _integrate(self, q0, qd0, sp, kp, ki, kd, tau0, ideal, N, dt, steps, log_every):
        robot = self.robot
        shapes = [a.shape if type(a) is np.ndarray else np.shape(a) for a in (q0, qd0, sp, kp, tau0)]
        shape = shapes[0] if shapes.count(shapes[0]) == len(shapes) else np.broadcast_shapes(*shapes)
        batch = shape[:-1]
        B = int(np.prod(batch, dtype=np.int64)) if batch else 1
        # The seven per-run inputs in one block of doubles (ideal_io's order q0 .. tau0), each
        # broadcast into its row: one address for all.
        inputs = np.empty((7,) + shape)
        for row, a in zip(inputs, (q0, qd0, sp, kp, ki, kd, tau0)):
            row[...] = a
        arrs = inputs.reshape(7, B, 2)
        keep = _log_grid(steps, log_every)
        n_log = len(keep)
        logs = [np.empty((n_log, B, 2)) for _ in range(3)]
        q_log, qd_log, tau_log = logs
        # status (int), then failed_at and last_row (int64): zeroed, one address each kind
        status = np.zeros(B, dtype=np.intc)
        ints = np.zeros((2, B), dtype=np.int64)
        failed_at, last_row = ints[0], ints[1]
        cfg = _ideal_config(robot, bool(ideal), float(N), float(dt), int(steps), int(log_every), n_log)
        base, row = _addr(inputs), B * 16
        ib = _addr(ints)
        io = ABI.IdealIo(*_rows(base, 7, row), *(_addr(a) for a in logs), _addr(status), ib, ib + B * 8)
        self._ideal(B, ctypes.byref(cfg), ctypes.byref(io))
        t_log = keep * dt
        q_log, qd_log, tau_log = (a.reshape((n_log,) + shape) for a in (q_log, qd_log, tau_log))
        if not _any_failed(status):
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
    #: Threads for a batch of runs (lane-aligned groups of runs, runtime/threads.py): None is
    #: FIVEBAR_THREADS, else the cores; the results are the same bits for any count.
    threads = None

    def __init__(self, rig, loop: LoopEngine):
        self.rig = rig
        self.loop = loop

    def _config(self):
        """The rig's settings as the loop's rig_config struct (it points at the robot's parameters)."""
        rig, robot = self.rig, self.rig.robot
        limits = (0.0,) * 4 if rig.joint_limits is None else tuple(np.asarray(rig.joint_limits, dtype=float).ravel())
        return ABI.RigConfig(p=_ptr(robot._p), assembly=float(robot.assembly), stop_margin=rig.stop_margin,
                             drive=0 if rig.drive == "thesis" else 1, N=float(rig.N), ktt=float(rig.ktt),
                             amp_gain=float(rig.amp_gain), amp_limit=float(rig.amp_limit), kt=float(rig.kt),
                             R=float(rig.R), rest_rate=float(rig.rest_rate), has_limits=int(rig.joint_limits is not None),
                             limits=limits, sample_rate=rig.sample_rate, substeps=rig.substeps,
                             dac_lsb=rig.dac_lsb, dac_code_lo=float(rig.dac_codes[0]),
                             dac_code_hi=float(rig.dac_codes[1]), cpr=float(rig.counts_per_rev))

    def _shared_config(self):
        """:meth:`_config`, shared by the runs of every rig with the same settings (the C loop only
        reads it): built once per settings."""
        rig = self.rig
        lim = rig.joint_limits
        key = ("rig", id(rig.robot._p), rig.robot.assembly, rig.stop_margin, rig.drive, rig.N, rig.ktt, rig.amp_gain,
               rig.amp_limit, rig.kt, rig.R, rig.rest_rate, None if lim is None else lim.tobytes(), rig.sample_rate,
               rig.substeps, rig.dac_lsb, rig.dac_codes, rig.counts_per_rev)
        return _cached_config(key, self._config, rig.robot._p)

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
            zero = np.ascontiguousarray(rig.zero, dtype=np.float64)
            cfg = self._config()
            io = ABI.RigIo(*(a.ctypes.data for a in arrays), zero.ctypes.data, stuck.ctypes.data, hits.ctypes.data)
            if self.loop._rig_step_ffi is not None:
                cast = self.loop._ffi.cast
                head = (B, cast("void *", ctypes.addressof(cfg)), cast("void *", ctypes.addressof(io)))
                fn = self.loop._rig_step_ffi
            else:
                head = (B, ctypes.byref(cfg), ctypes.byref(io))
                fn = self.loop._rig_step
            cached = (key, head, stuck, hits, fn, (arrays, zero, cfg, io, rig.robot._p))  # kept alive
            self._step_args = cached
        _, head, stuck, hits, fn, _keep = cached
        if hits is not rig.stop_hits:
            self._step_args = None
            return self.step(n_samples)
        stuck[...] = rig.stuck
        fn(*head, int(n_samples))
        rig.stuck = stuck != 0
        rig.t += n_samples / rig.sample_rate

    def stepper(self):
        """``step(n)`` bound to the rig's present arrays and settings (for the HIL plant, which owns
        its rig and changes neither; ~4 us a call instead of ~15). Rebind after any change."""
        self.step(0)
        _, head, stuck, hits, fn, _keep = self._step_args
        rig = self.rig

        def step(n: int) -> None:
            stuck[...] = rig.stuck
            fn(*head, n)
            rig.stuck = stuck != 0
            rig.t += n / rig.sample_rate
        step.keep_alive = _keep  # the structs and arrays the pointers in ``head`` point into
        return step

    def supports(self, controller) -> bool:
        """True for the registered controllers (PID, ModelBased, control.Registered: the generated
        loop implements each), a model-based one on this rig's robot."""
        name = registered_name(controller)
        if name is None:
            return False
        other = getattr(controller, "robot", None)
        if registry.CONTROLLERS[name]["needs"] == "none" or other is None:
            return True
        return (other.model == self.rig.robot.model and np.array_equal(other._p, self.rig.robot._p)
                and other.assembly == self.rig.robot.assembly)

    #: The rig's per-run arrays in rig_io's order (generated/loop_abi.py FIELD_ORDER), the
    #: doubles of them; then "stuck" (int) and "stop_hits" (int64).
    _STATE_DOUBLES = ABI.FIELD_ORDER["rig_io"][:-2]
    assert _STATE_DOUBLES[:4] == ("q", "qd", "q_safe", "volts")  # the rows the rig takes back

    def run(self, controller, setpoint, n: int, velocity_cutoff: float, log_every: int = 1) -> Trajectory:
        rig = self.rig
        shape = rig.batch + (2,)
        B = math.prod(rig.batch)
        dt = 1.0 / rig.sample_rate
        sp = np.asarray(setpoint, dtype=np.float64)
        if sp.shape == shape:
            sp = sp[None]
        n_sp = sp.shape[0]
        # The registry entry (generated/controllers.py) and its fields of the controller struct.
        spec = registry.CONTROLLERS[registered_name(controller)]
        given = registered_gains(controller)
        # Every per-run array of doubles the loop reads, in one block (one address): the rig's
        # state and friction (rig_io's order), the gains (registry.GAINS, 0 where the law has
        # none), the controller's reflected inertia, the set-point rows; each broadcast into
        # its rows (run_on_rig has checked that it broadcasts to the rig's batch).
        names = self._STATE_DOUBLES
        n_state, n_gains = len(names), len(registry.GAINS)
        block = np.empty((n_state + n_gains + 1 + n_sp,) + shape)
        for row, name in zip(block, names):
            row[...] = getattr(rig, name)
        for row, g in zip(block[n_state:], registry.GAINS):
            row[...] = given[g] if g in given else 0.0
        block[n_state + n_gains] = getattr(controller, "reflected", 0.0)
        block[n_state + n_gains + 1:] = sp
        # stuck and status (int), stop_hits and failed_at (int64): one block of each kind
        small = np.empty(3 * B, dtype=np.intc)
        stuck = small[:2 * B].reshape(shape)
        stuck[...] = rig.stuck
        status = small[2 * B:]
        status[...] = 0
        wide = np.empty((2, B), dtype=np.int64)
        hits, failed_at = wide[0].reshape(rig.batch), wide[1]
        hits[...] = rig.stop_hits
        failed_at[...] = 0
        # The registry's per-sample inputs (e.g. the feed-forward ff): (n_x, B, 2) each, fields x and n_x.
        sampled = {x: np.ascontiguousarray(a, dtype=np.float64).reshape(len(a), B, 2)
                   for x, a in sampled_rows(controller, shape).items()}
        model = getattr(controller, "robot", None)
        tol = (model if model is not None else rig.robot).singular_tol
        velocity_alpha = float(filter_coefficient(velocity_cutoff, dt))
        keep = _log_grid(n, log_every)
        n_log = len(keep)
        log_shape = (n_log,) + shape
        q_log, qd_log, u_log = np.empty(log_shape), np.empty(log_shape), np.empty(log_shape)
        controller.reset()
        fn = self.loop._rig_run_lanes if (spec["needs"] == "none" and B > 1 and self.lanes) else self.loop._rig_run
        cfg = self._shared_config()
        base, row, sb, wb = _addr(block), B * 16, _addr(small), _addr(wide)
        io = ABI.RigIo(*_rows(base, n_state, row), sb, wb)
        at = base + n_state * row
        ctl = ABI.Controller(ctrl=spec["code"], **dict(zip(registry.GAINS, _rows(at, n_gains, row))),
                             alpha=float(getattr(controller, "alpha", 1.0)), c_ktt=float(controller.ktt),
                             c_N=1.0 if type(controller) is PID else float(controller.N),
                             v_limit=float(controller.v_limit), ctrl_reflected=base + (n_state + n_gains) * row,
                             singular_tol=float(tol), velocity_alpha=velocity_alpha,
                             **{x: _ptr(a) for x, a in sampled.items()}, **{f"n_{x}": len(a) for x, a in sampled.items()})
        record = ABI.RunLog(n=int(n), n_sp=int(n_sp), log_every=int(log_every), n_log=n_log,
                            sp=base + (n_state + n_gains + 1) * row, q_log=_addr(q_log), qd_log=_addr(qd_log),
                            u_log=_addr(u_log), status=sb + 2 * B * small.itemsize, failed_at=wb + B * 8)
        if fn is self.loop._rig_run_lanes and B >= 2 * LANE_ALIGN and thread_count(self.threads) > 1:
            flat = block.reshape(len(block), B, 2)
            st = dict(zip(names, flat))
            st["stuck"], st["stop_hits"] = small[:2 * B].reshape(B, 2), wide[0]
            _run_lane_groups(fn, B, cfg, st, ctl, record, dict(zip(registry.GAINS, flat[n_state:])),
                             flat[n_state + n_gains], flat[n_state + n_gains + 1:],
                             tuple(a.reshape(n_log, B, 2) for a in (q_log, qd_log, u_log)), status, failed_at,
                             n_log, self.threads, sampled)
        else:
            fn(B, ctypes.byref(cfg), ctypes.byref(io), ctypes.byref(ctl), ctypes.byref(record))
        # The rig keeps its rows of the block (views, no copies).
        rig.q, rig.qd, rig.q_safe, rig.volts = block[0], block[1], block[2], block[3]
        rig.stuck = stuck.astype(bool)
        rig.stop_hits = hits
        rig.t += n * dt
        t = keep * dt
        traj = Trajectory(t, q_log, qd_log, u_log)
        if _any_failed(status):
            first = int(np.argmax(status != 0))
            k = int(failed_at[first])
            where = tuple(int(i) for i in np.unravel_index(first, rig.batch)) if rig.batch else ()
            upto = int(np.count_nonzero(keep <= k))  # the rows of the samples up to the failed one
            cause = ConfigurationError(traj.q[(upto - 1,) + where], where, int(np.count_nonzero(status)),
                                       f"the model-based controller could not evaluate the model at sample {k}")
            if B == 1:
                traj = Trajectory(t[:upto], traj.q[:upto], traj.qd[:upto], traj.u[:upto])
            raise SimulationError(traj, cause, status.reshape(rig.batch), failed_at.reshape(rig.batch))
        return traj


def _copy_struct(struct):
    """A copy of a ctypes struct, every field of the one field list carried over."""
    copy = type(struct)()
    ctypes.memmove(ctypes.addressof(copy), ctypes.addressof(struct), ctypes.sizeof(struct))
    return copy


def _run_lane_groups(fn, B, cfg, st, ctl, record, gains, refl, sp, logs, status, failed_at, n_log, threads,
                     sampled=None):
    """rig_run_lanes over lane-aligned groups of the B runs, one group per thread (ctypes
    releases the GIL). The per-run arrays are passed at their group's offset; the set-points
    and the logs (time-major: (n_sp | n_log, B, 2)) are per group and copied in / out."""

    def group(s, e):
        g_sp = np.ascontiguousarray(sp[:, s:e])
        g_logs = [np.empty((n_log, e - s, 2)) for _ in logs]
        io = ABI.RigIo(*(st[k][s:e].ctypes.data for k in ABI.FIELD_ORDER["rig_io"]))
        c, rec = _copy_struct(ctl), _copy_struct(record)
        for g, a in gains.items():
            setattr(c, g, a[s:e].ctypes.data)
        c.ctrl_reflected = refl[s:e].ctypes.data
        g_sampled = {x: np.ascontiguousarray(a[:, s:e]) for x, a in (sampled or {}).items()}  # as the set-points
        for x, a in g_sampled.items():
            setattr(c, x, _ptr(a))
        rec.sp, rec.q_log, rec.qd_log, rec.u_log = (_ptr(a) for a in (g_sp, *g_logs))
        rec.status, rec.failed_at = status[s:e].ctypes.data, failed_at[s:e].ctypes.data
        fn(e - s, ctypes.byref(cfg), ctypes.byref(io), ctypes.byref(c), ctypes.byref(rec))
        for full, part in zip(logs, g_logs):
            full[:, s:e] = part

    run_groups(group, B, threads, min_per_thread=LANE_ALIGN)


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
            raise BackendError("engine='c' needs a robot on the C backend (Robot(..., backend='c'))")
        return None
    return CRigEngine(rig, loop)
