"""A newcomer's first hour, measured (`make first-run`): a fresh clone, `make demo` twice, `make test`;
and `make test` alone on a second fresh clone (its install included).

    python3 bench/first_run.py [--out bench/first_run.json] [--workdir DIR] [--only test_fresh]

Clones this repository into DIR (a new temporary folder by default), with an empty compile
cache (FIVEBAR_CACHE_DIR inside DIR) and pip's download cache as it is, then runs, niced
as a guest on a shared machine: `make demo` (the first run: creates .venv, installs, compiles
the C backend, runs the campaign and the drawing), `make demo` again (a later run), and
`make test`. Then a second clone (its own empty compile cache) runs `make test` as its first
command: the venv, the install and the compiles included (`test_fresh`; issue 15 asks for at
most 5 minutes of it on an idle 2-core machine). Per run it records the wall time, the CPU
time of the processes it started (user + sys), the load average before and after, the exit
status, the commit and whether pip's download cache was warm; and the machine. ``--only``
runs the named runs alone and keeps the record's other runs. The README's set-up times are
rendered from this record (`make docs`). Only the standard library is used: it runs before
any venv exists.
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
#: (name, command, clone): the runs of one clone follow each other in it; test_fresh has its own.
RUNS = (("demo_first", ["make", "demo"], "fivebar"), ("demo_later", ["make", "demo"], "fivebar"),
        ("test", ["make", "test"], "fivebar"), ("test_fresh", ["make", "test"], "fivebar-test"))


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
    text = log.read_text(errors="replace")
    if "pip install" in text:  # where the install took its packages from (pip's own lines)
        result["pip_packages_downloaded"] = text.count("\nDownloading ") + text.count("\n  Downloading ")
        result["pip_packages_from_local_files"] = text.count("\nProcessing /")
        result["pip_packages_from_pip_cache"] = text.count("\n  Using cached ")
    print(f"first-run: {name}: {json.dumps(result)}", file=sys.stderr, flush=True)
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "first_run.json")
    parser.add_argument("--workdir", type=Path, default=None, help="where to clone (default: a new temporary folder)")
    parser.add_argument("--repo", default=str(ROOT), help="what to clone (default: this repository)")
    parser.add_argument("--only", nargs="+", choices=[name for name, _, _ in RUNS], default=None,
                        help="run these alone; the record's other runs are kept")
    args = parser.parse_args(argv)
    work = args.workdir or Path(tempfile.mkdtemp(prefix="fivebar-first-run-"))
    work.mkdir(parents=True, exist_ok=True)
    wanted = [run for run in RUNS if args.only is None or run[0] in args.only]
    clones = {}
    for folder in dict.fromkeys(clone for _, _, clone in wanted):
        clone = work / folder
        if clone.exists():
            print(f"first-run: {clone} exists; give a new --workdir", file=sys.stderr)
            return 2
        subprocess.check_call(["git", "clone", "--quiet", args.repo, str(clone)])
        clones[folder] = clone
    commit = subprocess.check_output(["git", "rev-parse", "HEAD"], cwd=next(iter(clones.values())), text=True).strip()
    env = dict(os.environ)
    env.pop("VIRTUAL_ENV", None)
    runs, failed = {}, set()
    for name, command, folder in wanted:
        if folder in failed:
            continue
        warm = _pip_cache_warm()
        env["FIVEBAR_CACHE_DIR"] = str(work / f"compile-cache-{folder}")
        runs[name] = dict(timed(name, command, clones[folder], env, work / f"{name}.log"), commit=commit,
                          pip_cache_warm=warm)
        if runs[name]["returncode"] != 0:
            failed.add(folder)
    record = json.loads(args.out.read_text()) if args.only and args.out.exists() else {"runs": {}}
    for kept in record["runs"].values():  # the runs kept say which commit and day they measured
        kept.setdefault("commit", record.get("commit"))
        kept.setdefault("date", record.get("date"))
    record["runs"].update({name: dict(run, date=datetime.now(timezone.utc).strftime("%Y-%m-%d"))
                           for name, run in runs.items()})
    record.update({
        "commit": commit,
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d"),
        "machine": {"cores": os.cpu_count(), "platform": f"{platform.system()} {platform.machine()}",
                    "python": platform.python_version()},
        "compile_cache": "empty",
        "niced": 10,
    })
    record.setdefault("pip_cache_warm", runs[wanted[0][0]]["pip_cache_warm"] if wanted[0][0] in runs else False)
    args.out.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
    print(f"first-run: wrote {args.out}; the clones and their outputs are in {work}", file=sys.stderr)
    return 0 if not failed and len(runs) == len(wanted) else 1


if __name__ == "__main__":
    raise SystemExit(main())
