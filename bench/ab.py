"""Issue #15's floors on this machine: main against the commit the issue measured, side by side.

    python bench/ab.py [--base 0d283c1] [--rounds 3] [--out bench/ab_issue15.json]   # measure (make bench-ab)
    python bench/ab.py --render            # rewrite README.md's block from the record
    python bench/ab.py --check             # exit 1 when README.md's block differs (make check-perf-doc)

Issue #15 asks that ``make bench``'s figures stay "at least where they are" (rig one run
540–970x, batch of 64 1250–2290x per run, ideal 270–323x, C batch 19–21 ns/state). Those
figures were taken on the machine of the day; wall-clock figures move with the machine and
its load, so the comparison that means something is the two commits on the same machine,
at the same time. This script checks the base commit out into ``out/ab/`` (a git worktree),
and runs *each commit's own* ``bench/run.py --only thesis_loop_rig thesis_loop_ideal
forward_dynamics_batch`` in alternating processes (base, main, base, main, ...), each
importing its own ``fivebar`` (the base through a directory of links on PYTHONPATH). Per
figure the best of the rounds is kept, with the load average around every process; the
ratio main / base is the figure that travels.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RECORD = ROOT / "bench" / "ab_issue15.json"
README = ROOT / "README.md"
BEGIN = "<!-- ab-issue15:begin (rendered by `python bench/ab.py --render` from bench/ab_issue15.json; do not edit) -->"
END = "<!-- ab-issue15:end -->"
#: The last commit before issue #15 was filed: its bench/results.json holds the issue's figures.
BASE = "0d283c1"
BENCHMARKS = ("thesis_loop_rig", "thesis_loop_ideal", "forward_dynamics_batch")
#: (label, benchmark, key, the issue's floor, larger is better)
FIGURES = (
    ("rig, one run with friction (x real time)", "thesis_loop_rig", "batch_1_per_run_real_time_factor", "540–970", True),
    ("rig, frictionless one run (x real time)", "thesis_loop_rig", "frictionless_one_run_real_time_factor", "—", True),
    ("rig, per run of a batch of 64 (x real time)", "thesis_loop_rig", "batch_64_per_run_real_time_factor", "1250–2290", True),
    ("`ideal_pid` (x real time)", "thesis_loop_ideal", "real_time_factor", "270–323", True),
    ("C batch forward dynamics (ns/state)", "forward_dynamics_batch", "c_ns_per_state", "19–21", False),
)


def _git(*args: str) -> str:
    return subprocess.run(["git", "-C", str(ROOT), *args], check=True, capture_output=True, text=True).stdout.strip()


def _checkout(base: str) -> tuple[Path, Path]:
    """The base commit's worktree under out/ab/ and a directory whose ``fivebar`` is it."""
    sha = _git("rev-parse", "--verify", f"{base}^{{commit}}")
    tree = ROOT / "out" / "ab" / f"tree-{sha[:12]}"
    if not (tree / "bench" / "run.py").exists():
        tree.parent.mkdir(parents=True, exist_ok=True)
        print(f"ab: checking out {sha[:12]} into {tree.relative_to(ROOT)}", file=sys.stderr)
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--force", "--detach", str(tree), sha],
                       check=True, capture_output=True, text=True)
    farm = ROOT / "out" / "ab" / f"path-{sha[:12]}" / "fivebar"
    if farm.parent.exists():
        shutil.rmtree(farm.parent)
    farm.mkdir(parents=True)
    # The installed package maps fivebar.<sub> to the top-level folders; mirror that layout.
    for entry in (tree / "fivebar").iterdir():
        (farm / entry.name).symlink_to(entry)
    for sub in ("runtime", "derive", "generated", "robots", "templates"):
        if (tree / sub).exists() and not (farm / sub).exists():
            (farm / sub).symlink_to(tree / sub)
    return tree, farm.parent


def _load() -> float:
    return round(os.getloadavg()[0], 2)


def _run(tree: Path, pythonpath: Path | None, label: str) -> dict:
    """One process of ``tree``'s bench/run.py on BENCHMARKS; its results and the load around it."""
    env = dict(os.environ)
    if pythonpath is not None:
        env["PYTHONPATH"] = str(pythonpath) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "r.json"
        before = _load()
        print(f"ab: {label}: bench/run.py --only {' '.join(BENCHMARKS)} (load {before})", file=sys.stderr, flush=True)
        proc = subprocess.run([sys.executable, str(tree / "bench" / "run.py"), "--only", *BENCHMARKS, "--out", str(out)],
                              env=env, cwd=str(tree), capture_output=True, text=True)
        if proc.returncode not in (0, 1) or not out.exists():  # 1: a target missed, still a result
            raise SystemExit(f"ab: {label}'s bench failed (exit {proc.returncode}):\n{proc.stderr[-2000:]}")
        results = json.loads(out.read_text())["results"]
    return {"load_before": before, "load_after": _load(), "results": results}


def measure(base: str, rounds: int) -> dict:
    tree, path = _checkout(base)
    sides = {"base": (tree, path), "main": (ROOT, None)}
    runs = {"base": [], "main": []}
    for r in range(rounds):
        for side, (t, p) in sides.items():
            runs[side].append(_run(t, p, f"round {r + 1}/{rounds}, {side}"))
    figures = []
    for label, bench, key, floor, larger in FIGURES:
        vals = {s: [run["results"][bench][key] for run in runs[s] if key in run["results"].get(bench, {})]
                for s in runs}
        if not vals["base"] or not vals["main"]:
            continue
        pick = max if larger else min
        b, m = pick(vals["base"]), pick(vals["main"])
        ratio = m / b if larger else b / m  # > 1: main is faster
        figures.append({"figure": label, "benchmark": bench, "key": key, "issue_floor": floor,
                        "base_best": b, "main_best": m, "base_all": vals["base"], "main_all": vals["main"],
                        "main_over_base_speed": round(ratio, 3)})
    return {
        "what": "each commit's own bench/run.py, alternating processes, best of the rounds per figure",
        "base_commit": _git("rev-parse", base), "main_commit": _git("rev-parse", "HEAD"),
        "rounds": rounds, "machine": {"cores": os.cpu_count(), "platform": platform.platform(),
                                      "python": platform.python_version()},
        "loads": {s: [(run["load_before"], run["load_after"]) for run in runs[s]] for s in runs},
        "figures": figures,
    }


def _g(x: float) -> str:
    return f"{x:.0f}" if abs(x) >= 100 else f"{x:.3g}"


def render(record: dict) -> str:
    loads = [x for pair in sum(record["loads"].values(), []) for x in pair]
    head = (f"Issue #15's floors, measured against the commit the issue measured ({record['base_commit'][:7]}) on the "
            f"same machine ({record['machine']['cores']} cores), each commit's own `bench/run.py` in alternating "
            f"processes, best of {record['rounds']} (`make bench-ab`, record bench/ab_issue15.json; load "
            f"{min(loads)}–{max(loads)}):")
    table = ["| figure | the issue's floor | that commit here | main here | main's speed over it |",
             "|---|---:|---:|---:|---:|"]
    for f in record["figures"]:
        table.append(f"| {f['figure']} | {f['issue_floor']} | {_g(f['base_best'])} | {_g(f['main_best'])} | "
                     f"{f['main_over_base_speed']:.2f}× |")
    return "\n".join([BEGIN, head, "", *table, END])


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--base", default=BASE, help=f"the commit to compare against (default {BASE})")
    parser.add_argument("--rounds", type=int, default=3, help="processes per side, alternating (default 3)")
    parser.add_argument("--out", type=Path, default=RECORD)
    parser.add_argument("--render", action="store_true", help="rewrite README.md's block from the record, no measuring")
    parser.add_argument("--check", action="store_true", help="exit 1 when README.md's block differs from the record")
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error(f"--rounds must be at least 1, got {args.rounds}")
    sys.path.insert(0, str(ROOT))
    from fivebar.runtime.docblock import rewrite_block
    if not (args.render or args.check):
        record = measure(args.base, args.rounds)
        args.out.write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
        print(f"ab: wrote {args.out}", file=sys.stderr)
    record = json.loads(args.out.read_text(encoding="utf-8"))
    return rewrite_block(README, BEGIN, END, render(record), args.check,
                         "README.md's issue-#15 block differs from bench/ab_issue15.json: run `python bench/ab.py --render`")


if __name__ == "__main__":
    raise SystemExit(main())
