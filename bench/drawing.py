"""Benchmark of `fivebar draw`: wall time of 20 s of robot time on the emulated rig.

Targets: a drawing of 20 s of robot time takes <= 10 s of wall time (issue 9); a sheet of
31,751 lines is ordered in <= 10 s, the same order on a second run (issue 23,
``ordering``); 3 minutes of robot time stream through the emulated board at least 10x
faster than real time in lockstep, and the memory of that run is bounded -- its peak
resident memory within a quarter of what 160 B per extra sample over a 30 s run would add
(issue 23, ``long_stream``); and so is ``fivebar draw``'s own (all its outputs: tracking
errors, trace.csv, figures) for a 30 s, a 3 min and a 10 min drawing (``cli_memory``,
``cli_peak_growth_MB``). ``meets_target`` is all of them. Registered in bench/run.py
(``drawing``):

    python bench/run.py --only drawing --out bench/results.json      # ~1 min
    python bench/drawing.py                                          # the same, to stdout
    python bench/drawing.py --only-cli-memory                        # fivebar draw's memory only
"""
from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

TARGET_ROBOT_S = 20.0
TARGET_WALL_S = 10.0
#: Issue 23: a 31,751-line sheet (a KiCad silkscreen's size) ordered in under 10 s.
SHEET_LINES = 31751
TARGET_ORDER_S = 10.0


def silkscreen_lines(n_lines=SHEET_LINES, seed=1):
    """A synthetic silkscreen: footprint outlines (rectangles of 4 lines, 0.8-6 x 0.5-4 mm)
    and short marks at random on a 100 x 80 mm board, in random (file) order; exactly
    ``n_lines`` lines as [(points (2, 2) mm, closed False)]."""
    import numpy as np
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n_lines:
        x, y = rng.uniform(0, 100), rng.uniform(0, 80)
        w, h = rng.uniform(0.8, 6), rng.uniform(0.5, 4)
        pts = [(x, y), (x + w, y), (x + w, y + h), (x, y + h)]
        for a, b in zip(pts, pts[1:] + pts[:1]):
            out.append((np.array([a, b], float), False))
        for _ in range(int(rng.integers(0, 4))):
            p = np.array([x, y + h + 0.3]) + rng.uniform(0, 1.5, 2)
            out.append((np.array([p, p + rng.uniform(-0.6, 0.6, 2)]), False))
    return out[:n_lines]


LONG_ROBOT_S = 180.0
SHORT_ROBOT_S = 30.0
TARGET_LONG_SPEEDUP = 10.0


def _circle_strokes(robot_s):
    """One stroke: a 16 mm circle drawn over and over for ~``robot_s`` s at the default speed."""
    import numpy as np
    from fivebar.runtime.drawing.trajectory import Limits
    th = np.linspace(0, 2 * np.pi, 181)
    circle = np.array([0.050, 0.112]) + 0.008 * np.stack([np.cos(th), np.sin(th)], -1)
    turns = int(np.ceil(robot_s * Limits().speed / (2 * np.pi * 0.008)))
    return [np.concatenate([circle] + [circle[1:]] * (turns - 1))]


def long_stream_child(robot_s: float) -> dict:
    """In a fresh process: plan ~``robot_s`` s of robot time as a streamed plan, stream it
    through the emulated board in lockstep (default controller) with the trace written to
    a file; the wall time and the process's resident memory (peak, and before planning)."""
    from fivebar.runtime import Robot, quarc
    from fivebar.runtime.drawing.client import stream
    from fivebar.runtime.drawing.trajectory import plan

    robot = Robot.default()
    strokes = _circle_strokes(robot_s)
    quarc.configure(robot=robot, timing="lockstep")
    base = _rss_now()
    t0 = time.perf_counter()
    p = plan(robot, strokes, streamed=True)
    t1 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        trace = stream(robot, p, trace_file=Path(tmp) / "trace.bin")
        wall = time.perf_counter() - t1
        samples, failure = len(trace.t), trace.failure
        del trace
    peak = _peak_rss()
    return {"robot_time_s": float(p.duration), "plan_wall_s": t1 - t0, "stream_wall_s": wall,
            "speedup_over_real_time": float(p.duration) / wall, "samples": samples, "failure": failure,
            "rss_before_plan_MB": base / 1e6, "peak_rss_MB": peak / 1e6, "peak_growth_MB": (peak - base) / 1e6}


def _rss_now():
    """This process's resident memory now, B."""
    import resource
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * resource.getpagesize()


def _peak_rss():
    """VmHWM: this process image's peak resident memory, B (ru_maxrss would carry the parent's over the exec)."""
    import resource
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) * 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _rings_dxf(path, robot_s):
    """A DXF (mm) of concentric circles, 5 mm radius up by 0.1 mm each, ~``robot_s`` s of
    drawing at the default speed: many strokes, as a real drawing has."""
    import ezdxf
    import numpy as np
    from fivebar.runtime.drawing.trajectory import Limits
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = 4
    length, r = 0.0, 5.0
    while length < robot_s * Limits().speed * 1e3:
        doc.modelspace().add_circle((0, 0), r)
        length += 2 * np.pi * r
        r += 0.1
    doc.saveas(path)


def cli_memory_child(robot_s: float) -> dict:
    """In a fresh process: ``fivebar draw`` (the CLI, default options, with the GIF) of a
    drawing of ~``robot_s`` s; the process's resident memory before the command and at its peak."""
    from fivebar.runtime.drawing.cli import main

    import matplotlib  # noqa: F401  (the figures' import, outside the measured growth as the CLI's own)
    import scipy.spatial  # noqa: F401
    with tempfile.TemporaryDirectory() as tmp:
        dxf = Path(tmp) / "rings.dxf"
        _rings_dxf(dxf, robot_s)
        base = _rss_now()
        t0 = time.perf_counter()
        import contextlib
        import io
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            rc = main(["draw", str(dxf), "--scale", "1", "--out", str(Path(tmp) / "out")])
        wall = time.perf_counter() - t0
        summary = json.loads((Path(tmp) / "out" / "summary.json").read_text())
    peak = _peak_rss()
    return {"exit_code": rc, "robot_time_s": summary["duration_s"], "samples": summary["samples"],
            "strokes": summary["strokes"], "wall_s": wall, "rss_before_MB": base / 1e6, "peak_rss_MB": peak / 1e6,
            "peak_growth_MB": (peak - base) / 1e6}


#: The longest `fivebar draw` of the memory bench (s of robot time).
CLI_LONGEST_S = 600.0


def bench_cli_memory() -> dict:
    """Peak resident memory of ``fivebar draw`` (all its outputs) for a ~30 s, a ~3 min and a
    ~10 min drawing, each in a fresh process. ``cli_peak_growth_MB``: the 3 min run's peak
    growth minus the 30 s run's (the allocator's retained memory makes a few MB of noise
    either way); bounded when the 10 min run's is within a quarter of what 160 B per extra
    sample (the whole plan and trace held, as before issue 23) would add."""
    import subprocess
    runs = {}
    for robot_s in (SHORT_ROBOT_S, LONG_ROBOT_S, CLI_LONGEST_S):
        out = subprocess.run([sys.executable, __file__, "--cli-memory-child", str(robot_s)], check=True,
                             capture_output=True, text=True).stdout
        runs[robot_s] = json.loads(out.strip().splitlines()[-1])
    short, long, longest = runs[SHORT_ROBOT_S], runs[LONG_ROBOT_S], runs[CLI_LONGEST_S]
    growth = long["peak_growth_MB"] - short["peak_growth_MB"]
    growth_longest = longest["peak_growth_MB"] - short["peak_growth_MB"]
    extra = max(1, longest["samples"] - short["samples"])
    return {"short_run": short, "long_run": long, "longest_run": longest, "cli_peak_growth_MB": growth,
            "cli_peak_growth_10_min_MB": growth_longest,
            "bytes_per_extra_sample_10_min": growth_longest * 1e6 / extra,
            "memory_bounded": bool(growth_longest < 0.25 * extra * 160 / 1e6)}


def bench_long_stream() -> dict:
    """~3 minutes of robot time (a 16 mm circle drawn over and over) streamed through the
    emulated board in lockstep with the default controller, 10x faster than real time the
    target; memory bounded: the same run of ~30 s in another fresh process, the peak
    resident memory of both (a plan held whole and its trace grew 160 B per sample)."""
    import subprocess
    runs = {}
    for robot_s in (SHORT_ROBOT_S, LONG_ROBOT_S):
        out = subprocess.run([sys.executable, __file__, "--long-stream-child", str(robot_s)], check=True,
                             capture_output=True, text=True).stdout
        runs[robot_s] = json.loads(out.strip().splitlines()[-1])
    long, short = runs[LONG_ROBOT_S], runs[SHORT_ROBOT_S]
    growth = long["peak_growth_MB"] - short["peak_growth_MB"]
    return dict(long, target_speedup=TARGET_LONG_SPEEDUP,
                meets_target=bool(long["speedup_over_real_time"] >= TARGET_LONG_SPEEDUP),
                short_run=short,
                peak_growth_3_min_minus_30_s_MB=growth,
                bytes_per_extra_sample=growth * 1e6 / max(1, long["samples"] - short["samples"]),
                memory_bounded=bool(growth < 0.25 * (long["samples"] - short["samples"]) * 160 / 1e6))


def bench_ordering() -> dict:
    """Order the synthetic 31,751-line sheet (k-d tree nearest neighbour + 2-opt bounded by
    work), twice: the wall time, and whether the two orders are identical."""
    from fivebar.runtime.drawing.order import TWO_OPT_EVALUATIONS, apply_order, plan_order
    lines = silkscreen_lines()
    t0 = time.perf_counter()
    steps, stats = plan_order(lines, start=(0.0, 0.0), join_tol=0.05)
    apply_order(lines, steps, 0.05)
    wall = time.perf_counter() - t0
    again, _ = plan_order(lines, start=(0.0, 0.0), join_tol=0.05)
    return {
        "lines": len(lines),
        "order_wall_s": wall,
        "two_opt_evaluations_bound": TWO_OPT_EVALUATIONS,
        "two_opt_evaluations": stats["two_opt_evaluations"],
        "two_opt_passes": stats["two_opt_passes"],
        "two_opt_converged": stats["two_opt_converged"],
        "two_opt_wall_s": stats["two_opt_s"],
        "same_order_twice": again == steps,
        "strokes_after_joining": stats["strokes"],
        "travel_file_order_mm": stats["travel_file_order"],
        "travel_nearest_neighbour_mm": stats["travel_nearest_neighbour"],
        "travel_after_two_opt_mm": stats["travel"],
        "target_order_s": TARGET_ORDER_S,
        "meets_target": bool(wall <= TARGET_ORDER_S),
    }


def bench_drawing() -> dict:
    """Plan and stream a circle of ~20 s robot time (default limits and controller)."""
    import ezdxf
    import numpy as np

    from fivebar.runtime import Robot, quarc
    from fivebar.runtime.drawing.api import prepare
    from fivebar.runtime.drawing.client import stream
    from fivebar.runtime.drawing.trajectory import Limits, plan

    robot = Robot.default()
    lim = Limits()
    # A circle whose length at the default speed is ~20 s (plus the approach).
    radius_mm = TARGET_ROBOT_S * lim.speed * 1e3 / (2 * np.pi) * 0.85
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "circle.dxf"
        doc = ezdxf.new("R2010", setup=False)
        doc.header["$INSUNITS"] = 4
        doc.modelspace().add_circle((0, 0), radius_mm)
        doc.saveas(path)
        t0 = time.perf_counter()
        _, strokes, _, _ = prepare(path, robot, scale=1.0)
        p = plan(robot, strokes, lim)
        t1 = time.perf_counter()
        quarc.configure(robot=robot)
        trace = stream(robot, p)
        t2 = time.perf_counter()
    robot_s = float(p.duration)
    wall_stream = t2 - t1
    out = {
        "robot_time_s": robot_s,
        "prepare_and_plan_wall_s": t1 - t0,
        "stream_wall_s": wall_stream,
        "wall_per_robot_s": wall_stream / robot_s,
        "wall_s_for_20_s_robot": (t2 - t0) * TARGET_ROBOT_S / robot_s,
        "target_wall_s_for_20_s_robot": TARGET_WALL_S,
        "meets_target_20_s": bool((t2 - t0) * TARGET_ROBOT_S / robot_s <= TARGET_WALL_S),
        "samples": int(len(trace.t)),
    }
    out["ordering"] = bench_ordering()
    out["long_stream"] = bench_long_stream()
    out["cli_memory"] = bench_cli_memory()
    out["cli_peak_growth_MB"] = out["cli_memory"]["cli_peak_growth_MB"]
    out["meets_target"] = bool(out["meets_target_20_s"] and out["ordering"]["meets_target"]
                               and out["ordering"]["same_order_twice"] and out["long_stream"]["meets_target"]
                               and out["long_stream"]["memory_bounded"] and out["cli_memory"]["memory_bounded"])
    return out


if __name__ == "__main__":
    if sys.argv[1:2] == ["--long-stream-child"]:
        print(json.dumps(long_stream_child(float(sys.argv[2]))))
        sys.exit(0)
    if sys.argv[1:2] == ["--cli-memory-child"]:
        print(json.dumps(cli_memory_child(float(sys.argv[2]))))
        sys.exit(0)
    if sys.argv[1:2] == ["--only-cli-memory"]:
        json.dump(bench_cli_memory(), sys.stdout, indent=1)
        print()
        sys.exit(0)
    result = bench_drawing()
    json.dump(result, sys.stdout, indent=1)
    print()
