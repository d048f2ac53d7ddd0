"""Benchmark of the viewer page in headless Chromium: every kind of interaction's frames, the page size.

Target (issue 19): no interaction frame takes more than 16 ms. The page (the embedded robot,
a 3 s joint log at 1 kHz as a batch of three, as make demo's rig logs, and a 20 s drawing
trace of 20,001 samples) is driven through each kind of interaction:

- ``drag``: 400 mouse moves of a tool drag (inverse kinematics each);
- ``slider``: 100 steps of the psi11 slider;
- ``zoom``: 60 wheel steps, then the view is still and the layers are drawn afresh;
- ``pan``: a shift-drag of 100 moves, then the same;
- ``run_selection``: selecting each run from the list, the 20,001-sample drawing first, its
  paths built for the view (not cached);
- ``playback``: the drawing played at x1 for 2 s (and its real-time rate);
- ``mode_switch_cold``: the workspace maps dropped, then a switch of the working mode:
  the frames until the new mode's finest map is on the screen, how long that takes (a
  coarse map first), and the background slices that compute it between frames;
- ``mode_switch``: all maps cached (computed ahead after the page loaded), a walk through all
  eight modes (assembly x working modes), twice.

Two measures per kind, as max and 95th percentile, in two passes over all kinds: ``frames``
-- the page's own work for each frame an input caused (its handlers and the frame callback,
``stats.interactions``), untraced; and ``main_thread_tasks`` (wall) and
``main_thread_tasks_cpu`` (the thread's CPU time) -- every task of the page's main thread
during the interaction, from Chromium's trace in the second pass: script, style, layout,
paint, the commit to the compositor and the background slices, i.e. the longest the page
could not start a frame. The load average is recorded with each (a shared 2-core machine's
load lengthens the wall times).
Registered in bench/run.py as ``viewer_frames``; the committed record is bench/viewer.json,
and docs/viewer.md's table is rendered from it (``python -m fivebar.runtime.viewer.benchdoc``):

    python bench/run.py --only viewer_frames --out bench/viewer.json    # make bench-viewer
    python bench/viewer.py                                              # stand-alone, printed
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from pathlib import Path

TARGET_FRAME_MS = 16.0
#: The kinds of interaction, in the order measured (and of docs/viewer.md's table).
KINDS = ("drag", "slider", "zoom", "pan", "run_selection", "playback", "mode_switch_cold", "mode_switch")
V = "window.fivebarViewer"


def _logs(robot, folder: Path):
    import numpy as np

    from fivebar.runtime.simulate import Trajectory
    t = np.arange(3001) / 1000.0
    q0 = np.array(robot.parameters.calibration_pose)
    ends = np.radians([[120.0, 60.0], [145.0, 35.0], [135.0, 45.0]])
    s = (0.5 - 0.5 * np.cos(np.pi * np.clip(t / 2.5, 0, 1)))[:, None, None]
    q = q0 + s * (ends - q0)[None]
    Trajectory(t, q, np.zeros_like(q), np.zeros_like(q)).save(folder / "rig_bench.csv")
    t = np.arange(20001) / 1000.0
    a = 2 * np.pi * t / 10.0
    target = np.column_stack([0.02 + 0.02 * np.cos(a), 0.15 + 0.02 * np.sin(a)])
    traced = target + 0.0003 * np.column_stack([np.sin(7 * a), np.cos(5 * a)])
    rows = ["t,x_target,y_target,x,y,pen"] + [f"{t[k]:.6f},{target[k, 0]:.9f},{target[k, 1]:.9f},{traced[k, 0]:.9f},"
                                               f"{traced[k, 1]:.9f},1" for k in range(len(t))]
    (folder / "trace.csv").write_text("\n".join(rows) + "\n")
    return [folder / "rig_bench.csv", folder / "trace.csv"]


def _summary(values) -> dict:
    import numpy as np
    v = np.asarray(values, float)
    if not len(v):
        return {"n": 0}
    return {"n": int(len(v)), "median_ms": round(float(np.median(v)), 2), "p95_ms": round(float(np.percentile(v, 95)), 2),
            "max_ms": round(float(v.max()), 2)}


def _load() -> float | None:
    try:
        return round(os.getloadavg()[0], 2)
    except OSError:  # pragma: no cover - no load average on this platform
        return None


class _Kind:
    """Measure one kind of interaction into ``out[name]``: untraced, the page's interaction frames,
    background slices and the kind's own figures (``extra``); traced, the main thread's tasks."""

    def __init__(self, traced: bool, browser, name: str, out: dict):
        self.traced, self.b, self.name, self.out = traced, browser, name, out

    def __enter__(self):
        self.b.wait_for(f"{V}.settled()", 60)
        self.n0 = self.b.evaluate(f"{V}.stats.interactions.length")
        self.s0 = self.b.evaluate(f"{V}.stats.slices.length")
        self.c0 = self.b.evaluate(f"{V}.stats.count")
        self.load = _load()
        self.extra: dict = {}
        if self.traced:
            self.b.start_trace()
        return self

    def __exit__(self, *exc):
        tasks = self.b.stop_trace() if self.traced else None
        if exc[0] is not None:
            return False
        entry = self.out.setdefault(self.name, {})
        drawn = self.b.evaluate(f"{V}.stats.count") - self.c0  # the page's frames (both passes should draw alike)
        if self.traced:
            entry.update(main_thread_tasks=_summary(tasks["wall"]), main_thread_tasks_cpu=_summary(tasks["cpu"]),
                         load_average_traced=self.load, frames_drawn_traced=drawn)
            return False
        frames = self.b.evaluate(f"{V}.stats.interactions.slice({self.n0})")
        slices = self.b.evaluate(f"{V}.stats.slices.slice({self.s0})")
        entry.update(frames=_summary(frames), background_slices=_summary(slices), load_average=self.load,
                     frames_drawn=drawn, **self.extra)
        return False


def _change(browser, element_id: str, value) -> None:
    browser.evaluate("(function(){var e = document.getElementById(%s); e.value = %s; e.dispatchEvent(new Event(%s));})()"
                     % (json.dumps(element_id), json.dumps(str(value)), json.dumps("change" if element_id != "psi11" else "input")))


def _gray_walk(start):
    """Mode switches (select id, new value) visiting all eight modes from ``start``, one select each."""
    ids = ("assembly", "w1", "w2")
    mode, steps = list(start), []
    for k in range(1, 9):  # the reflected Gray code of 3 bits, and back to the start
        j = (((k ^ (k >> 1)) ^ ((k - 1) ^ ((k - 1) >> 1))).bit_length() - 1) if k < 8 else 2
        mode[j] = -mode[j]
        steps.append((ids[j], mode[j]))
    assert mode == list(start) and len({tuple(m) for m in _modes(start, steps)}) == 8
    return steps


def _modes(start, steps):
    ids, mode, seen = ("assembly", "w1", "w2"), list(start), []
    for name, value in steps:
        mode[ids.index(name)] = value
        seen.append(tuple(mode))
    return seen


def _interactions(browser, robot, kinds: dict, traced: bool) -> None:
    """Drive the page through every kind of interaction, measured into ``kinds`` (see the module docstring)."""
    import numpy as np
    runs = browser.evaluate(f"{V}.runs.map(function (r) {{ return [r.name, r.n]; }})")
    # The same start for both passes: the robot's modes, the fitted view, no run path built, every map cached.
    browser.evaluate(f"{V}.setModes({robot.assembly}, {robot.working_mode[0]}, {robot.working_mode[1]}); "
                     f"{V}.runs.forEach(function (r) {{ delete r.paths; }}); {V}.selectRun(0); {V}.fit()")
    browser.wait_for(f"!{V}.mapsInfo().pending && {V}.settled()", 120)
    path = robot.tool_position(np.radians(np.column_stack([np.linspace(150, 110, 5), np.linspace(30, 70, 5)])))
    pix = [browser.evaluate(f"{V}.worldToClient({float(x)!r}, {float(y)!r})") for x, y in path]
    with _Kind(traced, browser, "drag", kinds):
        browser.mouse("mousePressed", *pix[0])
        for a, b in zip(pix[:-1], pix[1:]):
            for s in np.linspace(0, 1, 101)[1:]:
                browser.mouse("mouseMoved", a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]))
        browser.mouse("mouseReleased", *pix[-1], buttons=0)
        browser.frames(2)
    with _Kind(traced, browser, "slider", kinds):
        for k in range(100):
            _change(browser, "psi11", 140.0 - 0.2 * k)
            browser.frames(1)
    with _Kind(traced, browser, "zoom", kinds):
        for k in range(60):
            browser.send("Input.dispatchMouseEvent", type="mouseWheel", x=float(pix[-1][0]), y=float(pix[-1][1]),
                         deltaX=0.0, deltaY=-40.0 if k < 30 else 25.0)
            browser.frames(1)
        browser.wait_for(f"{V}.settled()", 30)
    with _Kind(traced, browser, "pan", kinds):
        x0, y0 = pix[0]
        browser.send("Input.dispatchMouseEvent", type="mousePressed", x=x0, y=y0, button="left", buttons=1,
                     clickCount=1, modifiers=8)
        for k in range(1, 101):
            browser.send("Input.dispatchMouseEvent", type="mouseMoved", x=x0 + 1.5 * k, y=y0 + 0.5 * k,
                         button="left", buttons=1, modifiers=8)
            browser.frames(1)
        browser.send("Input.dispatchMouseEvent", type="mouseReleased", x=x0 + 150, y=y0 + 50, button="left",
                     buttons=0, clickCount=1, modifiers=8)
        browser.wait_for(f"{V}.settled()", 30)
    largest = int(np.argmax([n for _, n in runs]))
    order = [largest] + [k for k in range(len(runs)) if k != largest]
    with _Kind(traced, browser, "run_selection", kinds) as kind:
        for k in order:
            _change(browser, "run", k)
            browser.wait_for(f"{V}.settled()", 30)
            browser.frames(1)
        kind.extra = {"runs": [runs[k][0] for k in order], "largest_samples": runs[largest][1],
                      "largest_drawn_vertices": None}
    _change(browser, "run", largest)
    browser.wait_for(f"{V}.settled()", 30)
    if not traced:
        kinds["run_selection"]["largest_drawn_vertices"] = browser.evaluate(f"{V}.runPieces().vertices")
    with _Kind(traced, browser, "playback", kinds) as kind:
        browser.evaluate(f"{V}.state.speed = 1; {V}.play()")
        n0 = browser.evaluate(f"{V}.stats.frames.length")
        time.sleep(2.0)
        kind.extra = {"playback_frames": _summary(browser.evaluate(f"{V}.stats.frames.slice({n0})")),
                      "rate": browser.evaluate("document.getElementById('rate').textContent")}
        browser.evaluate(f"{V}.pause()")
    start = browser.evaluate(f"{V}.mapsInfo().current").split(",")
    walk = _gray_walk([int(v) for v in start])
    with _Kind(traced, browser, "mode_switch_cold", kinds) as kind:
        browser.evaluate(f"{V}.dropMaps()")
        t_switch = time.perf_counter()
        _change(browser, *walk[0])
        # (mapShown: what the last frame showed -- until the switch's frame, the old mode's map)
        browser.wait_for(f"{V}.mapShown() !== null && {V}.mapShown().key === {V}.mapsInfo().current", 60)
        coarse_s = time.perf_counter() - t_switch
        browser.wait_for(f"{V}.settled()", 60)
        kind.extra = {"to_first_map_ms": round(1000 * coarse_s, 1),
                      "to_finest_map_ms": round(1000 * (time.perf_counter() - t_switch), 1),
                      "fields_ms": round(float(browser.evaluate(f"{V}.fieldsMs()")), 1)}
    browser.wait_for(f"!{V}.mapsInfo().pending", 120)
    with _Kind(traced, browser, "mode_switch", kinds) as kind:
        shown = []
        for step in walk[1:] + walk[:1] + walk[1:] + walk[:1]:
            _change(browser, *step)
            browser.wait_for(f"{V}.settled()", 30)
            shown.append(browser.evaluate(f"{V}.mapShown().key === {V}.mapsInfo().current"))
        kind.extra = {"switches": len(shown), "modes": 8, "shown_map_of_current_mode": all(shown)}


def bench_viewer() -> dict:
    import numpy as np

    from fivebar.runtime import Robot
    from fivebar.runtime.viewer.browser import Browser, find_chromium
    if find_chromium() is None:
        return {"skipped": "no Chromium (apt-get install chromium)", "ok": True}
    robot = Robot.default(backend="numpy")
    kinds: dict = {}
    load_start = _load()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        started = time.perf_counter()
        page_path = robot.view(_logs(robot, folder)).save(folder / "view.html")
        write_s = time.perf_counter() - started
        size = page_path.stat().st_size
        # The size of a page with the 3 s log alone (the 2 MB bound).
        small = robot.view([folder / "rig_bench.csv"]).save(folder / "small.html").stat().st_size
        browser = Browser()
        try:
            t0 = time.perf_counter()
            browser.open(page_path)
            load_s = time.perf_counter() - t0
            # Every mode's maps are computed ahead, between frames, after the page has loaded.
            browser.wait_for(f"!{V}.mapsInfo().pending", 120)
            ahead_s = time.perf_counter() - t0
            ahead = _summary(browser.evaluate(f"{V}.stats.slices"))
            for traced in (False, True):  # page frames untraced (tracing slows the page), then traced
                _interactions(browser, robot, kinds, traced)
            errors = browser.errors()
        finally:
            browser.close()
    worst = {k: v["frames"].get("max_ms", 0.0) for k, v in kinds.items()}
    return {
        "target_frame_ms": TARGET_FRAME_MS,
        "what": "frames: the page's work for each frame an input caused (handlers + frame callback); main_thread_tasks: "
                "every task of the page's main thread during the interaction (Chromium trace: script, style, layout, "
                "paint, commit, background slices)",
        "kinds": kinds, "load_average": {"start": load_start, "end": _load()},
        "maps_ahead": {"all_modes_ready_s_after_open": round(ahead_s, 2), "slices": ahead},
        "page_bytes": int(size), "page_bytes_3s_log_only": int(small), "write_s": round(write_s, 2),
        "load_s": round(load_s, 2), "console_errors": len(errors),
        "frames_within_target": max(worst.values()) <= TARGET_FRAME_MS,
        "ok": max(worst.values()) <= TARGET_FRAME_MS and not errors and small <= 2_000_000
        and kinds["mode_switch"]["shown_map_of_current_mode"],
    }


if __name__ == "__main__":
    result = bench_viewer()
    print(json.dumps(result, indent=2))
    sys.exit(0 if result.get("ok") else 1)
