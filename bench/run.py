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
        seconds = _best_of(lambda: robot.forward_dynamics(q, qd, tau), 7)
        result[f"{backend}_ns_per_state"] = round(seconds / n * 1e9, 1)
    result["target_c_ns_per_state"] = 300
    result["ok"] = result["c_ns_per_state"] <= 300
    return result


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
