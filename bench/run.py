"""fivebar benchmarks (`make bench`): what users run, timed, with targets; results to a file.

    python bench/run.py [--out out/bench/results.json] [--only NAME ...] [--quick]

Measured here, never in the unit tests (issue 8's targets in brackets):

- ``thesis_loop_rig``: the thesis's loop -- 3 s, PID at 1 kHz, RK4 at 0.1 ms, the emulated
  rig with friction and sticking -- one run and a batch of 64 [>= 300x real time for one
  run, >= 1000x per run for 64];
- ``thesis_loop_ideal``: ``ideal_pid`` over 3 s at 0.1 ms [>= 300x];
- ``thesis_loop_hil``: the same PID through the emulated HIL board in lockstep and auto, one
  ``task_read_encoder`` and one ``write_analog`` per sample [>= 50x, runs identical];
- ``forward_dynamics_batch`` [C <= 30 ns/state], ``single_call`` [<= 3 us],
  ``operations`` (after CSE, from generated/opcount.md) [<= 200], ``regenerate`` [<= 5 s],
  ``tuning_time`` (Ziegler-Nichols on both joints and the ITAE fine tuning of the demo)
  [<= 5 s], ``ideal_rk4_stability_limit``, ``drawing`` (20 s of robot time [<= 10 s]; the
  31,751-line sheet ordered [<= 10 s, the same order twice]; 3 min of robot time through
  the emulated board [>= 10x real time, memory bounded]; ``fivebar draw``'s own peak memory,
  30 s vs 3 min, ``cli_peak_growth_MB`` [bounded]),
  ``viewer_frames`` (the viewer page in headless Chromium) [interaction frames <= 16 ms];
- ``hil_timing``: the emulated HIL board's clock (bench/hil.py): call latency [p99 <= 0.2 ms],
  a 1 kHz reader over 60 s at rest and at a stop [1.00x], -111 counts, lockstep [>= 50x];
- ``pydy_peer``: the same five-bar in PyDy (bench/pydy_peer.py; pip install pydy cython),
  its accelerations checked to agree before timing, side by side as ratios.

Wall-clock figures on a shared machine move with its load: every result records the load
average at its start; compare ratios taken within one run.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the peer and drawing benchmarks beside this file

from fivebar.runtime import Robot  # noqa: E402

BENCHMARKS = {}
ROOT = Path(__file__).resolve().parent.parent


def benchmark(fn):
    BENCHMARKS[fn.__name__] = fn
    return fn


def _best_of(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def _thesis_pid(dt=1e-3):
    from fivebar.runtime.control import PID
    from fivebar.runtime.tuning import TABLE13_GAINS
    return PID(*(np.asarray(g, float) for g in TABLE13_GAINS), dt=dt)


@benchmark
def thesis_loop_rig():
    """Real-time factor of the thesis's loop on the emulated rig (substeps of 0.1 ms).

    Once both joints of a run stick (the rig stops short of its set-point, Table 15's
    errors), the rest of each sample repeats itself and is skipped -- exactly; the
    frictionless figure is the loop's cost without that."""
    from fivebar.runtime.experiment import run_on_rig
    from fivebar.runtime.rig import Rig
    robot = Robot.default(backend="c")
    sps = np.radians([[90, 90], [120, 60], [145, 35], [148, 32]])
    result = {"duration_s": 3.0, "substep_ms": 0.1, "sample_rate_hz": 1000.0}
    for batch in (1, 64):
        sp = np.radians([120.0, 60.0]) if batch == 1 else np.tile(sps, (batch // 4, 1))

        def run(b=batch, s=sp):
            run_on_rig(Rig(robot, batch=() if b == 1 else (b,), substeps=10), _thesis_pid(), s, 3.0)

        seconds = _best_of(run, 3)
        result[f"batch_{batch}_per_run_real_time_factor"] = round(3.0 * batch / seconds, 1)
    # The same without dry friction (no sticking phases to skip): the raw cost of the loop.
    def frictionless():
        run_on_rig(Rig(robot, substeps=10, coulomb=0.0, stiction=0.0), _thesis_pid(), np.radians([120.0, 60.0]), 3.0)

    result["frictionless_one_run_real_time_factor"] = round(3.0 / _best_of(frictionless, 3), 1)
    ref = Rig(Robot.default(backend="numpy"), substeps=10, engine="numpy")
    t = time.perf_counter()
    run_on_rig(ref, _thesis_pid(), np.radians([120.0, 60.0]), 0.3)
    result["numpy_reference_real_time_factor"] = round(0.3 / (time.perf_counter() - t), 2)
    result["target_one_run"], result["target_per_run_of_64"] = 300, 1000
    result["ok"] = (result["batch_1_per_run_real_time_factor"] >= 300
                    and result["batch_64_per_run_real_time_factor"] >= 1000)
    return result


@benchmark
def thesis_loop_ideal():
    """Real-time factor of ideal_pid (Table 13, calibration pose to Table 10) over 3 s at 0.1 ms."""
    from fivebar.runtime.experiment import ideal_pid
    from fivebar.runtime.tuning import TABLE13_GAINS
    robot = Robot.default(backend="c")
    q0, sp = np.asarray(robot.parameters.calibration_pose), np.radians([133.4, 41.7])
    seconds = _best_of(lambda: ideal_pid(robot, q0, sp, TABLE13_GAINS, 3.0), 3)
    factor = round(3.0 / seconds, 1)
    return {"real_time_factor": factor, "target": 300, "ok": factor >= 300}


@benchmark
def thesis_loop_hil():
    """The thesis's PID through the emulated Q4 (fivebar.runtime.quarc.timing.thesis_loop: one
    task_read_encoder and one write_analog per 1 kHz sample, the rig's RK4 at 0.1 ms), in
    lockstep and in auto, best of 5 runs each [>= 50x real time], every run's counts identical."""
    from fivebar.runtime.quarc import timing
    samples = 3000
    rows = {mode: timing.lockstep(samples, 5, mode) for mode in ("lockstep", "auto")}
    result = {"samples": samples, "substeps": timing.THESIS_SUBSTEPS, "target": 50}
    for mode, row in rows.items():
        prefix = "" if mode == "lockstep" else "auto_"
        result[prefix + "real_time_factor"] = row["real_time_factor_wall"]
        result[prefix + "real_time_factor_cpu"] = row["real_time_factor_cpu"]
        result[prefix + "us_per_sample"] = row["us_per_sample_wall"]
    result["identical_runs"] = all(row["identical_runs"] for row in rows.values())
    result["ok"] = result["identical_runs"] and all(row["real_time_factor_wall"] >= 50 for row in rows.values())
    return result


@benchmark
def forward_dynamics_batch():
    """ns/state of Robot.forward_dynamics on 10^5 workspace states (best of 7), C and NumPy."""
    rng = np.random.default_rng(0)
    n = 100_000
    result = {"states": n}
    for backend in ("c", "numpy"):
        robot = Robot.default(backend=backend)
        pts = np.column_stack([rng.uniform(0.0, 0.08, n), rng.uniform(0.12, 0.20, n)])
        q = robot.inverse_kinematics(pts)
        qd = rng.normal(size=q.shape)
        tau = 0.01 * rng.normal(size=q.shape)
        robot.forward_dynamics(q, qd, tau)
        seconds = _best_of(lambda r=robot, a=q, b=qd, c=tau: r.forward_dynamics(a, b, c), 7)
        result[f"{backend}_ns_per_state"] = round(seconds / n * 1e9, 1)
    result["target_c_ns_per_state"] = 30
    result["ok"] = result["c_ns_per_state"] <= 30
    return result


@benchmark
def regressor_batch():
    """ns/state of Robot.regressor (the base regressor, generated C) on 10^5 workspace states (best of 7)."""
    rng = np.random.default_rng(0)
    n = 100_000
    robot = Robot.default(backend="c")
    q = robot.inverse_kinematics(np.column_stack([rng.uniform(0.0, 0.08, n), rng.uniform(0.12, 0.20, n)]))
    qd, qdd = rng.normal(size=q.shape), 10 * rng.normal(size=q.shape)
    robot.regressor(q, qd, qdd)
    seconds = _best_of(lambda: robot.regressor(q, qd, qdd), 7)
    result = {"states": n, "c_ns_per_state": round(seconds / n * 1e9, 1), "target_c_ns_per_state": 100}
    result["ok"] = result["c_ns_per_state"] <= 100
    return result


@benchmark
def single_call():
    """us per single-state Robot.forward_dynamics call from Python (inputs validated), C backend."""
    import timeit
    robot = Robot.default(backend="c")
    q, qd, tau = np.radians([120.0, 60.0]), np.array([0.1, -0.2]), np.array([0.01, 0.0])
    robot.forward_dynamics(q, qd, tau)
    n = 50_000
    us = min(timeit.repeat(lambda: robot.forward_dynamics(q, qd, tau), number=n, repeat=7)) / n * 1e6
    return {"us_per_call": round(us, 2), "target_us": 3, "ok": us <= 3}


@benchmark
def operations():
    """Operations per state after CSE (generated/opcount.md), before and after the staging."""
    text = (ROOT / "generated" / "opcount.md").read_text()
    row = re.search(r"\| physical \| `forward_dynamics` \|([^\n]*)", text)
    numbers = [int(x) for x in re.findall(r"\d+", row.group(1))] if row else []
    result = {"row": row.group(0) if row else None}
    if numbers:
        result["forward_dynamics_after_cse"] = min(numbers[:4]) if len(numbers) >= 4 else numbers[-1]
    result["target"] = 200
    result["ok"] = bool(numbers) and result["forward_dynamics_after_cse"] <= 200
    return result


@benchmark
def regenerate():
    """Wall time of a full regeneration into a scratch folder (best of 3), with the default
    worker processes (one per variant on the 2 cores) and with FIVEBAR_REGEN_JOBS=1; the CPU
    seconds (user + system, the workers included) of each best run: on a shared machine the
    wall time moves with the load, the CPU time much less, and the ratio of the two runs
    says what the workers gave."""
    import resource

    def once(jobs):
        env = dict(os.environ) if jobs is None else dict(os.environ, FIVEBAR_REGEN_JOBS=str(jobs))
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        with tempfile.TemporaryDirectory() as out:
            subprocess.run([sys.executable, "-m", "fivebar.derive.regenerate", "--out", out, "--quiet"],
                           check=True, env=env)
        wall = time.perf_counter() - t
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        return wall, cpu

    def best(jobs):
        return min(once(jobs) for _ in range(3))

    seconds, cpu = best(None)
    seconds_1, cpu_1 = best(1)
    return {"seconds": round(seconds, 2), "cpu_seconds": round(cpu, 2),
            "one_job_seconds": round(seconds_1, 2), "one_job_cpu_seconds": round(cpu_1, 2),
            "speedup_over_one_job": round(seconds_1 / seconds, 2), "target_seconds": 5, "ok": seconds <= 5}


@benchmark
def tuning_time():
    """Wall time of Ziegler-Nichols (both joints) plus the ITAE fine tuning of the demo."""
    from fivebar.runtime.tuning import fine_tune, ultimate_gain
    robot = Robot.default(backend="c")
    pose = np.radians([133.4, 41.7])
    t = time.perf_counter()
    for j in (0, 1):
        ultimate_gain(robot, j, pose)
    zn = time.perf_counter() - t
    ft = fine_tune(robot, robot.parameters.calibration_pose, pose, duration=0.8, maxiter=10, popsize=5, progress=False)
    total = time.perf_counter() - t
    return {"ziegler_nichols_seconds": round(zn, 2), "fine_tune_seconds": round(ft["seconds"], 2),
            "total_seconds": round(total, 2), "target_seconds": 5, "ok": total <= 5}


@benchmark
def ideal_rk4_stability_limit():
    """Largest RK4 step (ms) at which the ideal Table 13 loop runs (Table 10 step); beyond it
    the step guard stops the run (SimulationError) instead of returning NaN."""
    from fivebar.runtime.experiment import DEFAULT_IDEAL_STEP, ideal_pid
    from fivebar.runtime.simulate import SimulationError
    from fivebar.runtime.tuning import TABLE13_GAINS
    robot = Robot.default(backend="c")
    q0 = np.asarray(robot.parameters.calibration_pose)
    sp = np.radians([133.4, 41.7])
    stable = []
    for dt in (2.5e-4, 5e-4, 6e-4, 7e-4, 8e-4, 9e-4, 1e-3, 1.5e-3):
        try:
            tr = ideal_pid(robot, q0, sp, TABLE13_GAINS, duration=0.5, dt=dt, log_every=1)
            ok = bool(np.all(np.isfinite(tr.q)) and np.abs(tr.q[-1] - sp).max() < 0.05)
        except SimulationError:
            ok = False
        stable.append((dt, ok))
    limit = max((dt for dt, ok in stable if ok), default=0.0)
    return {"steps_ms": {f"{dt * 1e3:g}": ok for dt, ok in stable}, "largest_stable_step_ms": limit * 1e3,
            "default_step_ms": DEFAULT_IDEAL_STEP * 1e3, "margin": round(limit / DEFAULT_IDEAL_STEP, 1),
            "ok": limit >= 5 * DEFAULT_IDEAL_STEP}


@benchmark
def drawing():
    """`fivebar draw` of ~20 s of robot time, the 31,751-line sheet's order, 3 min streamed, the CLI's
    peak memory for 30 s vs 3 min (bench/drawing.py)."""
    from drawing import bench_drawing
    return bench_drawing()


@benchmark
def viewer_frames():
    """The viewer page in headless Chromium: interaction frames <= 16 ms (bench/viewer.py)."""
    from viewer import bench_viewer
    return bench_viewer()


@benchmark
def hil_timing():
    """The emulated HIL board's clock (bench/hil.py): latency, 60 s pacing, -111 counts, lockstep."""
    import hil
    rec = hil.measure()
    return {**rec, "ok": all(rec["ok"].values())}


@benchmark
def pydy_peer():
    """The same five-bar in PyDy (Kane's method, Cython rhs), checked to agree, then timed; ratios."""
    import importlib.util
    if importlib.util.find_spec("pydy") is None:
        return {"skipped": "pydy not installed (pip install -e '.[bench]')"}
    import pydy_peer as peer
    robot = Robot.default(backend="c")
    result = peer.bench(robot)
    result.update(peer.side_by_side(robot, result))
    return result


@benchmark
def crossing():
    """The full-coordinate loop through the parallel singularity, 3 s at 0.1 ms (bench/crossing.py) [>= 100x]."""
    from crossing import bench_crossing
    return bench_crossing()


@benchmark
def perf_single_call():
    """The single-call C entry point against the cffi path it replaced, same process (bench/perf.py) [<= 1 us]."""
    from perf import single_call as measure
    return measure()


@benchmark
def perf_batch():
    """Robot.forward_dynamics on 10^5 states: kernel, 1 thread, default threads (bench/perf.py) [<= 12 ns/state]."""
    from perf import batch as measure
    return measure()


@benchmark
def perf_rig_threads():
    """Batch of 64 thesis loops, per-run real-time factor on 1 and the default threads (bench/perf.py) [>= 2000x, 600x]."""
    from perf import rig_threads as measure
    return measure()


@benchmark
def perf_single_run():
    """One thesis loop on the emulated rig, with friction and without: real-time factor (bench/perf.py) [>= 1000x, 300x]."""
    from perf import single_run as measure
    return measure()


@benchmark
def perf_peers():
    """Pinocchio's and MuJoCo's five-bar beside fivebar, same process: agreement, then us per state
    (bench/pinocchio_peer.py, bench/mujoco_peer.py; pip install pin mujoco)."""
    import importlib
    robot = Robot.default(backend="c")
    out = {}
    for name, module in (("pinocchio", "pinocchio_peer"), ("mujoco", "mujoco_peer")):
        try:
            importlib.import_module("pinocchio" if name == "pinocchio" else "mujoco")
        except ImportError:
            out[name] = {"skipped": f"{name} is not installed (pip install pin mujoco)"}
            continue
        out[name] = importlib.import_module(module).bench(robot)
    out["ok"] = all(r.get("agree", True) for r in out.values() if isinstance(r, dict))
    return out


@benchmark
def perf_fma():
    """The batch kernel of the default build (FMA contraction) against the unfused one (FIVEBAR_FMA=0), one process (bench/perf.py)."""
    from perf import fma as measure
    return measure()


@benchmark
def perf_cold_start():
    """First use in a fresh interpreter: compiling, prebuilt at install, warm (bench/perf.py)."""
    from perf import cold_start as measure
    return measure()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("out/bench/results.json"))
    parser.add_argument("--only", nargs="*", help="run only these benchmarks")
    parser.add_argument("--check", action="store_true",
                        help="exit 1 when a benchmark misses its target (make bench-check); without it the run "
                             "reports the misses and exits 0 (a busy machine is not an error)")
    args = parser.parse_args(argv)
    names = args.only or list(BENCHMARKS)
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        print(f"bench: unknown benchmark(s) {', '.join(unknown)}; known: {', '.join(BENCHMARKS)}", file=sys.stderr)
        return 2
    results = {}
    for name in names:
        print(f"bench {name} ...", file=sys.stderr, flush=True)
        load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
        results[name] = BENCHMARKS[name]()
        results[name]["load_average_at_start"] = None if load is None else round(load, 2)
        print(f"  {json.dumps(results[name])}", file=sys.stderr, flush=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    previous = json.loads(args.out.read_text()) if args.out.exists() else {}
    previous.setdefault("results", {}).update(results)
    previous["machine"] = {"cores": os.cpu_count(), "python": platform.python_version(),
                           "numpy": np.__version__, "platform": platform.platform()}
    args.out.write_text(json.dumps(previous, indent=2, sort_keys=True) + "\n")
    print(f"wrote {args.out}", file=sys.stderr)
    return report_targets(results, args.check)


def missed_targets(results: dict) -> list[str]:
    """The benchmarks whose result says ``ok: false`` (or ``meets_target: false``)."""
    return [name for name, r in results.items() if r.get("ok", r.get("meets_target", True)) is False]


def report_targets(results: dict, check: bool) -> int:
    """Say which targets were missed and at what load; the exit status: 1 only with ``check``."""
    missed = missed_targets(results)
    if not missed:
        print(f"bench: every target met ({len(results)} benchmarks)", file=sys.stderr)
        return 0
    loads = ", ".join(f"{n} at load {results[n].get('load_average_at_start')}" for n in missed)
    cores = os.cpu_count()
    if check:
        print(f"bench: target missed: {loads} ({cores} cores)", file=sys.stderr)
        return 1
    print(f"bench: target missed: {loads} ({cores} cores) -- wall-clock figures move with the machine's load; "
          "`make bench-check` fails on a miss", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
