"""A newcomer's first hour, measured (`make first-run`): a fresh clone, `make demo` twice, `make test`.

    python3 bench/first_run.py [--out bench/first_run.json] [--workdir DIR]

Clones this repository into DIR (a new temporary folder by default), with an empty compile
cache (FIVEBAR_CACHE_DIR inside DIR) and pip's download cache as it is, then runs, niced
as a guest on a shared machine: `make demo` (the first run: creates .venv, installs, compiles
the C backend, runs the campaign and the drawing), `make demo` again (a later run), and
`make test`. Per run it records the wall time, the CPU time of the processes it started
(user + sys), the load average before and after and the exit status; and the machine. The
README's set-up times are rendered from this record (`make docs`). Only the standard
library is used: it runs before any venv exists.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RUNS = (("demo_first", ["make", "demo"]), ("demo_later", ["make", "demo"]), ("test", ["make", "test"]))


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _pip_cache_warm() -> bool:
    cache = Path(os.environ.get("PIP_CACHE_DIR") or Path.home() / ".cache" / "pip")
    return cache.is_dir() and any(cache.iterdir())


def timed(name: str, argv: list[str], cwd: Path, env: dict, log: Path) -> dict:
    """Run ``argv`` niced in ``cwd``, its output to ``log``; the measurements."""
    print(f"first-run: {name}: {' '.join(argv)} (log {log}) ...", file=sys.stderr, flush=True)
    load_before = os.getloadavg()[0]
    cpu0, t0 = _children_cpu(), time.perf_counter()
    with open(log, "w") as fh:
        rc = subprocess.call(["nice", "-n", "10", *argv], cwd=cwd, env=env, stdout=fh, stderr=subprocess.STDOUT)
    wall, cpu = time.perf_counter() - t0, _children_cpu() - cpu0
    result = {"command": " ".join(argv), "returncode": rc, "wall_s": round(wall, 1), "cpu_s": round(cpu, 1),
              "load_before": round(load_before, 2), "load_after": round(os.getloadavg()[0], 2)}
    print(f"first-run: {name}: {json.dumps(result)}", file=sys.stderr, flush=True)
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "first_run.json")
    parser.add_argument("--workdir", type=Path, default=None, help="where to clone (default: a new temporary folder)")
    parser.add_argument("--repo", default=str(ROOT), help="what to clone (default: this repository)")
    args = parser.parse_args(argv)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="fivebar-first-run-"))
    work.mkdir(parents=True, exist_ok=True)
    clone = work / "fivebar"
    if clone.exists():
        print(f"first-run: {clone} exists; give a new --workdir", file=sys.stderr)
        return 2
    subprocess.check_call(["git", "clone", "--quiet", args.repo, str(clone)])
    commit = subprocess.check_output(["git", "rev-parse", "HEAD"], cwd=clone, text=True).strip()
    env = dict(os.environ, FIVEBAR_CACHE_DIR=str(work / "compile-cache"))
    env.pop("VIRTUAL_ENV", None)
    warm = _pip_cache_warm()
    runs = {}
    for name, command in RUNS:
        runs[name] = timed(name, command, clone, env, work / f"{name}.log")
        if runs[name]["returncode"] != 0:
            break
    record = {
        "commit": commit,
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d"),
        "machine": {"cores": os.cpu_count(), "platform": f"{platform.system()} {platform.machine()}",
                    "python": platform.python_version()},
        "pip_cache_warm": warm,
        "compile_cache": "empty",
        "niced": 10,
        "runs": runs,
    }
    args.out.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    print(f"first-run: wrote {args.out}; the clone and its outputs are in {clone}", file=sys.stderr)
    return 0 if all(r["returncode"] == 0 for r in runs.values()) and len(runs) == len(RUNS) else 1


if __name__ == "__main__":
    raise SystemExit(main())
