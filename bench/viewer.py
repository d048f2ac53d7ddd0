"""Benchmark of the viewer page in headless Chromium: interaction frames, playback frames, page size.

Target (issue 19): an interaction frame -- from the input event to the end of the frame's
drawing -- takes at most 16 ms. Measured on a page of the embedded robot with a 3 s joint
log at 1 kHz (a batch of three, as make demo's rig logs) and a 20 s drawing trace: 400
mouse moves of a tool drag, 100 slider steps, 60 wheel zoom steps, playback at x1 for 2 s (its real-time rate),
and a switch of the working mode (which recomputes the workspace maps). Registered in
bench/run.py as ``viewer_frames``; the committed record is bench/viewer.json:

    python bench/run.py --only viewer_frames --out bench/viewer.json    # the record
    python bench/viewer.py                                              # stand-alone, printed
"""
from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

TARGET_FRAME_MS = 16.0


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
    return {"n": int(len(v)), "median_ms": round(float(np.median(v)), 3), "p95_ms": round(float(np.percentile(v, 95)), 3),
            "max_ms": round(float(v.max()), 3)}


def bench_viewer() -> dict:
    import numpy as np

    from fivebar.runtime import Robot
    from fivebar.runtime.viewer.browser import Browser, find_chromium
    if find_chromium() is None:
        return {"skipped": "no Chromium (apt-get install chromium)", "ok": True}
    robot = Robot.default(backend="numpy")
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
            V = "window.fivebarViewer"
            # A drag of the tool through the workspace.
            path = robot.tool_position(np.radians(np.column_stack([np.linspace(150, 110, 5), np.linspace(30, 70, 5)])))
            pix = [browser.evaluate(f"{V}.worldToClient({float(x)!r}, {float(y)!r})") for x, y in path]
            n0 = browser.evaluate(f"{V}.stats.interactions.length")
            browser.mouse("mousePressed", *pix[0])
            for a, b in zip(pix[:-1], pix[1:]):
                for s in np.linspace(0, 1, 101)[1:]:
                    browser.mouse("mouseMoved", a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]))
            browser.mouse("mouseReleased", *pix[-1], buttons=0)
            browser.frames(2)
            drag = browser.evaluate(f"{V}.stats.interactions.slice({n0})")
            # Slider steps (input events on psi11), one frame each.
            n0 = browser.evaluate(f"{V}.stats.interactions.length")
            for k in range(100):
                browser.evaluate("(function(){var e = document.getElementById('psi11'); e.value = %r; "
                                 "e.dispatchEvent(new Event('input'));})()" % (140.0 - 0.2 * k))
                browser.frames(1)
            slider = browser.evaluate(f"{V}.stats.interactions.slice({n0})")
            slider_latency = browser.evaluate(f"{V}.stats.latency.slice({n0})")
            # Wheel zoom in and out about the tool (the static layer follows; redrawn once still).
            n0 = browser.evaluate(f"{V}.stats.interactions.length")
            for k in range(60):
                browser.send("Input.dispatchMouseEvent", type="mouseWheel", x=float(pix[-1][0]), y=float(pix[-1][1]),
                             deltaX=0.0, deltaY=-40.0 if k < 30 else 40.0)
                browser.frames(1)
            zoom = browser.evaluate(f"{V}.stats.interactions.slice({n0})")
            time.sleep(0.3)
            static = browser.evaluate(f"{V}.stats.static.slice()")
            # Playback of the drawing (20 000 samples) at x1 for 2 s: frame times and the real-time rate.
            browser.evaluate(f"{V}.selectRun(3); {V}.state.speed = 1; {V}.play()")
            n0 = browser.evaluate(f"{V}.stats.frames.length")
            time.sleep(2.0)
            play = browser.evaluate(f"{V}.stats.frames.slice({n0})")
            rate_text = browser.evaluate("document.getElementById('rate').textContent")
            browser.evaluate(f"{V}.pause()")
            # A working-mode switch: the workspace maps are recomputed (one frame).
            n0 = browser.evaluate(f"{V}.stats.interactions.length")
            browser.evaluate("(function(){var e = document.getElementById('w2'); e.value = '1'; "
                             "e.dispatchEvent(new Event('change'));})()")
            browser.frames(2)
            switch = browser.evaluate(f"{V}.stats.interactions.slice({n0})")
            fields_ms = browser.evaluate(f"{V}.fieldsMs()")
            errors = browser.errors()
        finally:
            browser.close()
    drag_s, slider_s, zoom_s = _summary(drag), _summary(slider), _summary(zoom)
    return {
        "target_frame_ms": TARGET_FRAME_MS,
        "what": "interaction frame = the input handlers' work + the frame that shows it (ms); latency adds the wait "
                "for the display's next frame",
        "drag_frames": drag_s, "slider_frames": slider_s, "zoom_frames": zoom_s,
        "slider_latency": _summary(slider_latency), "playback_frames": _summary(play),
        "static_layer_redraw": _summary(static),
        "playback_rate": rate_text, "mode_switch_ms": round(float(max(switch)), 1) if switch else None,
        "workspace_maps_ms": round(float(fields_ms), 1),
        "page_bytes": int(size), "page_bytes_3s_log_only": int(small), "write_s": round(write_s, 2),
        "load_s": round(load_s, 2), "console_errors": len(errors),
        "ok": max(drag_s["p95_ms"], slider_s["p95_ms"], zoom_s["p95_ms"]) <= TARGET_FRAME_MS and not errors
        and small <= 2_000_000,
    }


if __name__ == "__main__":
    result = bench_viewer()
    print(json.dumps(result, indent=2))
    sys.exit(0 if result.get("ok") else 1)
