"""Issue 21's figures (`make perf-record`): the single-call entry point, the batch paths over
threads, and the cold start with and without the install-time build -- each against its
alternative in the same process (or the same run), so that the record holds ratios that mean
something on a loaded machine; the load average is recorded beside every figure.

    python bench/run.py --only perf_single_call perf_batch perf_rig_threads perf_single_run perf_peers perf_fma perf_cold_start --out bench/perf.json
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

from fivebar.runtime import Robot

from run import _best_of  # noqa: E402  (bench/ is on the path: one best-of timer)


def _load() -> float:
    return round(os.getloadavg()[0], 2) if hasattr(os, "getloadavg") else None


def single_call() -> dict:
    """us per single-state Robot.forward_dynamics: the C entry point, the cffi path it replaced
    (the extension switched off on a second robot), and an empty Python call for scale."""
    fast = Robot.default(backend="c")
    slow = Robot.default(backend="c")
    for name in ("forward_dynamics", "tool_position", "reduced_inertia"):
        setattr(slow, f"_fc_{name}", None)
    q, qd, tau = np.radians([120.0, 60.0]), np.array([0.1, -0.2]), np.array([0.01, 0.0])
    # (the cffi API-mode module is built -O2 without -march=native: equal to rounding, not in every bit)
    assert np.allclose(fast.forward_dynamics(q, qd, tau), slow.forward_dynamics(q, qd, tau), rtol=1e-13, atol=0)
    n = 50_000

    def per_call(fn):
        return min(timeit.repeat(fn, number=n, repeat=7)) / n * 1e6

    def nothing(a, b, c):
        return None

    res = {"load_before": _load()}
    # interleaved, so both see the same load
    entry, cffi, empty = [], [], []
    for _ in range(3):
        entry.append(per_call(lambda: fast.forward_dynamics(q, qd, tau)))
        cffi.append(per_call(lambda: slow.forward_dynamics(q, qd, tau)))
        empty.append(per_call(lambda: nothing(q, qd, tau)))
    res.update(entry_point_us=round(min(entry), 3), cffi_path_us=round(min(cffi), 3),
               empty_python_call_us=round(min(empty), 3), load_after=_load())
    res["speedup_over_cffi"] = round(res["cffi_path_us"] / res["entry_point_us"], 2)
    res["entry_point_over_empty_call"] = round(res["entry_point_us"] / res["empty_python_call_us"], 2)
    res["target_us"] = 1.0
    res["ok"] = res["entry_point_us"] <= 1.0
    return res


def _states(n, seed=0):
    rng = np.random.default_rng(seed)
    robot = Robot.default(backend="c")
    pts = np.column_stack([rng.uniform(0.0, 0.08, n), rng.uniform(0.12, 0.20, n)])
    q = robot.inverse_kinematics(pts)
    return robot, q, rng.normal(size=q.shape), 0.01 * rng.normal(size=q.shape)


#: Calls per best-of in batch() (five rounds, interleaved).
REPEAT = 20


def batch() -> dict:
    """ns/state of Robot.forward_dynamics on 10^5 states: the raw kernel call, and the Robot
    method on 1 thread and on the default count, interleaved; the bytes compared."""
    n = 100_000
    robot, q, qd, tau = _states(n)
    fn = robot._backend.function("forward_dynamics")
    scal = robot._reduced_scalars()
    res = {"states": n, "threads_default": None, "load_before": _load()}
    from fivebar.runtime.threads import thread_count
    res["threads_default"] = thread_count()
    kernel, one, default, outs = [], [], [], {}
    # Best of 5 x 20 (a call is ~2 ms): on a shared VM the second core is free only at
    # moments, and 3 x 5 samples often caught none (two threads then measured as one).
    for _ in range(5):
        os.environ["FIVEBAR_THREADS"] = "1"
        kernel.append(_best_of(lambda: fn(q, qd, tau, robot._p, *scal), REPEAT))
        one.append(_best_of(lambda: robot.forward_dynamics(q, qd, tau), REPEAT))
        outs["1"] = robot.forward_dynamics(q, qd, tau)
        del os.environ["FIVEBAR_THREADS"]
        default.append(_best_of(lambda: robot.forward_dynamics(q, qd, tau), REPEAT))
        outs["default"] = robot.forward_dynamics(q, qd, tau)
    res.update(kernel_call_1_thread_ns=round(min(kernel) / n * 1e9, 1), robot_1_thread_ns=round(min(one) / n * 1e9, 1),
               robot_default_threads_ns=round(min(default) / n * 1e9, 1), load_after=_load())
    res["identical_across_threads"] = outs["1"].tobytes() == outs["default"].tobytes()
    res["robot_overhead_over_kernel"] = round(res["robot_1_thread_ns"] / res["kernel_call_1_thread_ns"], 3)
    res["thread_speedup"] = round(res["robot_1_thread_ns"] / res["robot_default_threads_ns"], 2)
    res["machine_two_thread_capacity"], bare = _two_thread_capacity(robot, q, qd, tau)
    res["bare_kernel_1_thread_ns"] = round(bare / n * 1e9, 1)  # the lanes kernel alone, no Python around it
    res["target_ns"] = 12
    res["ok"] = res["robot_default_threads_ns"] <= 12 and res["identical_across_threads"]
    return res


def _two_thread_capacity(robot, q, qd, tau) -> tuple:
    """What the machine gives two threads at this moment: the bare lanes kernel over the whole
    batch on one thread, against the same work twice over on two threads at once (no split,
    no pool, no Python between them), as 2 t1 / t2 -- 2.0 on two free cores, ~1.0 when the
    other core is taken. thread_speedup is to be read against it. Returns (that ratio, t1 in s)."""
    import ctypes
    import threading
    n = len(q)
    cfn = getattr(robot._backend._lib, f"fivebar_{robot.model}_forward_dynamics_lanes")
    cfn.restype = ctypes.c_long
    cfn.argtypes = [ctypes.c_long] + [ctypes.c_void_p] * 4 + [ctypes.c_double] * 2 + [ctypes.c_void_p] * 2
    a, tol = robot._reduced_scalars()
    bufs = [(np.empty((n, 2)), np.empty(n, dtype=np.intc)) for _ in range(2)]

    def work(k):
        out, st = bufs[k]
        cfn(n, q.ctypes.data, qd.ctypes.data, tau.ctypes.data, robot._p.ctypes.data, a, tol, out.ctypes.data,
            st.ctypes.data)

    def two():
        t = threading.Thread(target=work, args=(1,))
        t.start()
        work(0)
        t.join()

    one_t, two_t = [], []
    for _ in range(5):
        one_t.append(_best_of(lambda: work(0), REPEAT))
        two_t.append(_best_of(two, REPEAT))
    return round(2 * min(one_t) / min(two_t), 2), min(one_t)


def rig_threads() -> dict:
    """Per-run real-time factor of a batch of 64 thesis loops (3 s, PID 1 kHz, RK4 0.1 ms) with
    friction and without, on 1 thread and the default count, interleaved; the bytes compared."""
    from fivebar.runtime.control import PID
    from fivebar.runtime.experiment import run_on_rig
    from fivebar.runtime.rig import Rig
    from fivebar.runtime.threads import thread_count
    from fivebar.runtime.tuning import TABLE13_GAINS
    robot = Robot.default(backend="c")
    sps = np.tile(np.radians([[90, 90], [120, 60], [145, 35], [148, 32]]), (16, 1))
    res = {"runs": 64, "duration_s": 3.0, "threads_default": thread_count(), "load_before": _load()}
    for friction in (True, False):
        kw = {} if friction else {"coulomb": 0.0, "stiction": 0.0}
        label = "friction" if friction else "frictionless"
        times, logs = {"1": [], "default": []}, {}
        for _ in range(2):
            for threads in ("1", "default"):
                if threads == "1":
                    os.environ["FIVEBAR_THREADS"] = "1"
                t = time.perf_counter()
                traj = run_on_rig(Rig(robot, batch=(64,), substeps=10, **kw),
                                  PID(*(np.asarray(g, float) for g in TABLE13_GAINS), dt=1e-3), sps, 3.0)
                times[threads].append(time.perf_counter() - t)
                os.environ.pop("FIVEBAR_THREADS", None)
                logs[threads] = traj.q.tobytes() + traj.u.tobytes()
        for threads in ("1", "default"):
            res[f"{label}_{threads}_thread_per_run_rtf" if threads == "1" else f"{label}_default_threads_per_run_rtf"] = \
                round(3.0 * 64 / min(times[threads]), 1)
        res[f"{label}_identical_across_threads"] = logs["1"] == logs["default"]
        res[f"{label}_thread_speedup"] = round(min(times["1"]) / min(times["default"]), 2)
    res["load_after"] = _load()
    res["targets_per_run_rtf"] = {"friction": 2000, "frictionless": 600}
    res["targets_met"] = {k: res[f"{k}_default_threads_per_run_rtf"] >= v for k, v in res["targets_per_run_rtf"].items()}
    res["ok"] = all(res["targets_met"].values())
    return res


def single_run() -> dict:
    """Real-time factor of ONE thesis loop (3 s, PID 1 kHz, RK4 0.1 ms on the emulated rig) with
    friction and without, and of ideal_pid over 3 s at 0.1 ms (the latency-bound case: one
    state, no lanes to fill), best of 9 each, interleaved. Beside the wall clock, the same
    from the thread's CPU time (what the run cost, without the time a loaded VM gave to other
    sessions). The scalar loops take an RK4 stage's sin and cos by rotation from its step's
    start (templates/loop.c.j2, sincos_step): how far the single rig run then is from the same
    run inside a batch (the lanes evaluate sin and cos at every stage)."""
    from fivebar.runtime.control import PID
    from fivebar.runtime.experiment import ideal_pid, run_on_rig
    from fivebar.runtime.rig import Rig
    from fivebar.runtime.tuning import TABLE13_GAINS
    robot = Robot.default(backend="c")
    res = {"duration_s": 3.0, "substep_ms": 0.1, "load_before": _load()}
    gains = [np.asarray(g, float) for g in TABLE13_GAINS]
    kws = {"friction": {}, "frictionless": {"coulomb": 0.0, "stiction": 0.0}}
    runs = {}
    for label, kw in kws.items():
        def run(kw=kw):
            return run_on_rig(Rig(robot, substeps=10, **kw), PID(*gains, dt=1e-3), np.radians([120.0, 60.0]), 3.0)
        runs[label] = run
    q0, sp = np.asarray(robot.parameters.calibration_pose), np.radians([133.4, 41.7])
    runs["ideal_pid"] = lambda: ideal_pid(robot, q0, sp, TABLE13_GAINS, 3.0)
    wall = {label: [] for label in runs}
    cpu = {label: [] for label in runs}
    for _ in range(3):  # interleaved, so all see the same load
        for label, run in runs.items():
            for _ in range(3):
                t, c = time.perf_counter(), time.thread_time()
                run()
                cpu[label].append(time.thread_time() - c)
                wall[label].append(time.perf_counter() - t)
    for label in runs:
        res[f"{label}_real_time_factor"] = round(3.0 / min(wall[label]), 1)
        res[f"{label}_cpu_real_time_factor"] = round(3.0 / min(cpu[label]), 1)
    res["load_after"] = _load()
    for label, kw in kws.items():
        one = runs[label]()
        lanes = run_on_rig(Rig(robot, batch=(8,), substeps=10, **kw), PID(*(np.tile(g, (8, 1)) for g in gains), dt=1e-3),
                           np.tile(np.radians([120.0, 60.0]), (8, 1)), 3.0)
        res[f"{label}_single_vs_batch_max_abs_dq_rad"] = float(f"{np.abs(one.q - lanes.q[:, 0]).max():.3g}")
        res[f"{label}_single_vs_batch_max_abs_dqd_rad_s"] = float(f"{np.abs(one.qd - lanes.qd[:, 0]).max():.3g}")
    res["targets_real_time_factor"] = {"friction": 1000, "frictionless": 300, "ideal_pid": 270}
    res["targets_met"] = {k: res[f"{k}_real_time_factor"] >= v for k, v in res["targets_real_time_factor"].items()}
    res["ok"] = all(res["targets_met"].values())
    return res


_FIRST_USE = ("import time; t = time.perf_counter(); from fivebar.runtime import Robot; "
              "r = Robot.default(backend='c'); r.forward_dynamics([2.0, 1.0], [0.0, 0.0], [0.0, 0.0]); "
              "print(time.perf_counter() - t)")


def _first_use(env) -> float:
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", _FIRST_USE], env=env, check=True, capture_output=True, text=True)
    return time.perf_counter() - t


def cold_start() -> dict:
    """A fresh interpreter's first Robot.default(backend='c') plus one single call (wall s):
    with an empty cache and nothing prebuilt (it compiles), with the install-time build (the
    time of that build too), and warm (the cache filled)."""
    from fivebar.runtime import prebuilt
    res = {"load_before": _load()}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        env = dict(os.environ, FIVEBAR_QUIET="1", FIVEBAR_CACHE_DIR=str(tmp / "cache"),
                   FIVEBAR_PREBUILT_DIR=str(tmp / "none"))
        env.pop("FIVEBAR_SCALAR_BUILD", None)
        res["first_use_compiling_s"] = round(_first_use(env), 2)
        res["warm_cache_s"] = round(_first_use(env), 2)
        t = time.perf_counter()
        prebuilt.build_all(tmp / "prebuilt", models=["physical"])
        res["install_time_build_one_variant_s"] = round(time.perf_counter() - t, 1)
        env.update(FIVEBAR_CACHE_DIR=str(tmp / "cache2"), FIVEBAR_PREBUILT_DIR=str(tmp / "prebuilt"))
        res["first_use_prebuilt_s"] = round(_first_use(env), 2)
    res["load_after"] = _load()
    res["prebuilt_speedup"] = round(res["first_use_compiling_s"] / res["first_use_prebuilt_s"], 1)
    res["ok"] = res["first_use_prebuilt_s"] < res["first_use_compiling_s"]
    return res


def fma() -> dict:
    """The batch kernel of the default build (FMA contraction) against the unfused build
    (FIVEBAR_FMA=0), both libraries loaded in this process, interleaved: ns/state, and how far
    the results move."""
    import ctypes

    from fivebar.runtime import backend as bk
    n = 100_000
    robot, q, qd, tau = _states(n, seed=3)
    libs = {}
    for label, flag in (("unfused", "0"), ("fma", None)):
        if flag:
            os.environ["FIVEBAR_FMA"] = flag
        try:
            libs[label] = ctypes.CDLL(str(bk.compile_library(robot.model)))
        finally:
            os.environ.pop("FIVEBAR_FMA", None)
    res = {"states": n, "load_before": _load()}
    outs, times = {}, {"unfused": [], "fma": []}
    for label, lib in libs.items():
        fn = getattr(lib, f"fivebar_{robot.model}_forward_dynamics_lanes")
        fn.restype = ctypes.c_long
        fn.argtypes = [ctypes.c_long] + [ctypes.c_void_p] * 4 + [ctypes.c_double] * 2 + [ctypes.c_void_p] * 2
        libs[label] = fn
    a, tol = robot._reduced_scalars()
    for _ in range(5):
        for label, fn in libs.items():
            out, st = np.empty((n, 2)), np.empty(n, dtype=np.intc)
            call = lambda: fn(n, q.ctypes.data, qd.ctypes.data, tau.ctypes.data, robot._p.ctypes.data, a, tol,  # noqa: E731
                              out.ctypes.data, st.ctypes.data)
            times[label].append(_best_of(call, 3))
            outs[label] = out
    d = np.abs(outs["fma"] - outs["unfused"])
    res.update(unfused_ns=round(min(times["unfused"]) / n * 1e9, 1), fma_ns=round(min(times["fma"]) / n * 1e9, 1),
               max_abs_difference_rad_s2=float(f"{d.max():.3g}"),
               max_relative_difference=float(f"{(d / np.maximum(np.abs(outs['unfused']), 1e-300)).max():.3g}"),
               bit_equal_fraction=round(float((outs["fma"] == outs["unfused"]).mean()), 3), load_after=_load())
    res["fma_speedup"] = round(res["unfused_ns"] / res["fma_ns"], 2)
    # Lanes (batches) against the scalar function (single calls) of the default build, on the
    # first 2000 states: one call each through the C entry point.
    lanes = robot.forward_dynamics(q[:2000], qd[:2000], tau[:2000])
    scalar = np.array([robot.forward_dynamics(a, b, c) for a, b, c in zip(q[:2000], qd[:2000], tau[:2000])])
    d = np.abs(lanes - scalar)
    res["lanes_vs_scalar_max_abs_difference_rad_s2"] = float(f"{d.max():.3g}")
    res["lanes_vs_scalar_bit_equal_fraction"] = round(float((lanes == scalar).mean()), 3)
    res["max_abs_acceleration_rad_s2"] = float(f"{np.abs(outs['unfused']).max():.4g}")
    return res
