"""fivebar benchmarks (`make bench`): figures printed and written to a JSON file.

Measured here, never in the unit tests:
- regeneration: wall time of a full `python -m fivebar.derive.regenerate` (target <= 60 s);
- batch forward dynamics: ns per state on 10^5 states, C and NumPy (target C <= 300 ns);
further benchmarks register themselves in BENCHMARKS.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from fivebar.runtime import Robot

BENCHMARKS = {}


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


@benchmark
def regenerate():
    """Wall time of a full regeneration into a scratch folder."""
    with tempfile.TemporaryDirectory() as out:
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "fivebar.derive.regenerate", "--out", out, "--quiet"], check=True)
        seconds = time.perf_counter() - t
    return {"seconds": round(seconds, 2), "target_seconds": 60, "ok": seconds <= 60}


@benchmark
def forward_dynamics_batch():
    """ns/state of Robot.forward_dynamics on 10^5 workspace states (best of 7)."""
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
    result["target_c_ns_per_state"] = 300
    result["ok"] = result["c_ns_per_state"] <= 300
    return result


@benchmark
def closed_loop_real_time_factor():
    """Simulated seconds per wall second: a 3 s, 1 kHz PID run on the emulated rig (one rig)."""
    from fivebar.runtime.control import PID
    from fivebar.runtime.experiment import run_on_rig
    from fivebar.runtime.rig import Rig
    from fivebar.runtime.tuning import TABLE13_GAINS
    result = {}
    for backend in ("c", "numpy"):
        robot = Robot.default(backend=backend)
        rig = Rig(robot)
        pid = PID(*(np.asarray(g, float) for g in TABLE13_GAINS), dt=1e-3)
        t = time.perf_counter()
        run_on_rig(rig, pid, np.radians([120.0, 60.0]), 3.0)
        result[f"{backend}_real_time_factor"] = round(3.0 / (time.perf_counter() - t), 2)
    return result


@benchmark
def tuning_time():
    """Wall time of Ziegler-Nichols (both joints) plus the ITAE fine tuning of the demo (target 60 s)."""
    from fivebar.runtime.tuning import fine_tune, ultimate_gain
    robot = Robot.default(backend="c")
    pose = np.radians([133.4, 41.7])
    t = time.perf_counter()
    for j in (0, 1):
        ultimate_gain(robot, j, pose)
    zn = time.perf_counter() - t
    ft = fine_tune(robot, robot.parameters.calibration_pose, pose, duration=0.8, maxiter=10, popsize=5, progress=False)
    total = time.perf_counter() - t
    return {"ziegler_nichols_seconds": round(zn, 1), "fine_tune_seconds": round(ft["seconds"], 1),
            "total_seconds": round(total, 1), "target_seconds": 60, "ok": total <= 60}


@benchmark
def ideal_rk4_stability_limit():
    """Largest RK4 step (ms) at which the ideal Table 13 loop stays bounded (Table 10 step)."""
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
        except (SimulationError, FloatingPointError, ValueError):
            ok = False
        stable.append((dt, ok))
    limit = max((dt for dt, ok in stable if ok), default=0.0)
    return {"steps_ms": {f"{dt * 1e3:g}": ok for dt, ok in stable}, "largest_stable_step_ms": limit * 1e3,
            "default_step_ms": DEFAULT_IDEAL_STEP * 1e3, "margin": round(limit / DEFAULT_IDEAL_STEP, 1),
            "ok": limit >= 5 * DEFAULT_IDEAL_STEP}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("bench/results.json"))
    parser.add_argument("--only", nargs="*", help="run only these benchmarks")
    args = parser.parse_args(argv)
    names = args.only or list(BENCHMARKS)
    results = {}
    for name in names:
        print(f"bench {name} ...", file=sys.stderr, flush=True)
        results[name] = BENCHMARKS[name]()
        print(f"  {json.dumps(results[name])}", file=sys.stderr, flush=True)
    previous = json.loads(args.out.read_text()) if args.out.exists() else {}
    previous.setdefault("results", {}).update(results)
    previous["machine"] = {"cores": os.cpu_count(), "python": platform.python_version(),
                           "numpy": np.__version__, "platform": platform.platform()}
    args.out.write_text(json.dumps(previous, indent=2, sort_keys=True) + "\n")
    print(f"wrote {args.out}", file=sys.stderr)
    return 0 if all(r.get("ok", True) for r in results.values()) else 1


if __name__ == "__main__":
    raise SystemExit(main())
