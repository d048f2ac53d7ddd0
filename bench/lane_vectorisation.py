"""Which of the rig's lane loops GCC vectorises (issue 15): compiles a generated loop with the
C backend's flags plus -fopt-info-vec-all and counts the lane loops (``for (l = 0; l < FB_L``
or ``< m``, from the rig's first lane function to the end of rig_run_lanes) reported
"loop vectorized" (at any inlined copy).

    python bench/lane_vectorisation.py [--source generated/thesis_loop.c] [--out bench/lane_vectorisation.json]

Writes the counts and each loop's first line and verdict. The compiler's version is part of
the record: another GCC vectorises differently.
"""
from __future__ import annotations

import argparse
import collections
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FLAGS = ["-std=c99", "-O3", "-fno-math-errno", "-fno-trapping-math", "-march=native", "-fPIC"]


def measure(source: Path) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        log = subprocess.run(["gcc", *FLAGS, "-c", source.name, "-o", str(Path(tmp) / "x.o"), "-fopt-info-vec-all"],
                             capture_output=True, text=True, cwd=source.parent).stderr.splitlines()
    src = source.read_text().splitlines()
    start = next(i for i, line in enumerate(src)
                 if re.search(r"void \w+_rig_(accel|slow)_lanes\(", line) or re.search(r"\w+_rig_accel_lanes\($", line))
    loops = [i + 1 for i, line in enumerate(src) if i > start and re.search(r"for \(l = 0; l < (FB_L|m); \+\+l\)", line)]
    vec = collections.defaultdict(bool)
    why = collections.defaultdict(set)
    for line in log:
        m = re.match(rf"{re.escape(source.name)}:(\d+):\d+: (optimized|missed): (.*)", line)
        if m and m.group(2) == "optimized" and "loop vectorized" in m.group(3):
            vec[int(m.group(1))] = True
        elif m and "not vectorized" in m.group(3):
            why[int(m.group(1))].add(m.group(3).split(":", 1)[-1].strip()[:80])
    rows = [{"line": n, "code": src[n - 1].strip()[:70], "vectorised": vec[n], "why_not": sorted(why[n])[:2]}
            for n in loops]
    gcc = subprocess.run(["gcc", "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    return {"source": source.name, "compiler": gcc, "flags": FLAGS, "lane_loops": len(rows),
            "vectorised": sum(r["vectorised"] for r in rows), "loops": rows}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--source", type=Path, default=ROOT / "generated" / "thesis_loop.c")
    ap.add_argument("--out", type=Path, default=ROOT / "bench" / "lane_vectorisation.json")
    ap.add_argument("--before", type=Path, help="the same loop of an earlier commit, recorded beside it")
    ap.add_argument("--before-commit", default="")
    args = ap.parse_args(argv)
    record = {"after": measure(args.source.resolve())}
    if args.before:
        record["before"] = dict(measure(args.before.resolve()), commit=args.before_commit)
    args.out.write_text(json.dumps(record, indent=1) + "\n")
    for key, r in record.items():
        print(f"{key}: {r['vectorised']} of {r['lane_loops']} lane loops vectorised ({r['compiler']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
