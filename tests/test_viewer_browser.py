"""The viewer page in a real browser: headless Chromium driven over the DevTools protocol.

One Chromium (a new, empty profile) loads a page written by `fivebar.runtime.viewer` from
disk -- the embedded robot, a 3 s joint log at 1 kHz and a drawing trace -- and the tests
check: no console error or uncaught exception; the generated JavaScript kinematics *inside
the page* agree with the Python robot at 1,000 states; dragging the tool with the mouse
to a point gives the angles of ``robot.inverse_kinematics`` of that point, and an
unreachable point leaves the pose alone and says so; a run plays to its end; a
screenshot is not blank; after a mode switch no frame shows another mode's workspace map,
and the map it settles on is that mode's workspace (Python's inverse kinematics in those
modes, node by node); a run's decimated paths pass within a pixel of every sample, each
piece in its sample's error colour. Frame times are printed (-s), not asserted: the speed
target lives in bench/viewer.py, its record in bench/viewer.json.

Skips, saying how to enable it, when Chromium or websocket-client is missing.
"""
from __future__ import annotations

import base64
import io
import json
import os
import time
from pathlib import Path

import numpy as np
import pytest

from fivebar.runtime import Robot, UnreachableError
from fivebar.runtime.simulate import Trajectory

from fivebar.runtime.viewer.browser import Browser, find_chromium

CHROMIUM = find_chromium()
try:
    import websocket  # noqa: F401  websocket-client (the test extra)
except ImportError:  # pragma: no cover - depends on the environment
    websocket = None

pytestmark = [
    pytest.mark.skipif(CHROMIUM is None, reason="Chromium is not installed: apt-get install -y chromium "
                                                "(.ci/run does it), or set FIVEBAR_CHROMIUM to a Chrome binary"),
    pytest.mark.skipif(websocket is None, reason="websocket-client is not installed: pip install -e '.[test]'"),
]


def _joint_log(robot) -> Trajectory:
    """A 3 s joint log at 1 kHz (a smooth move between two poses of the workspace)."""
    t = np.arange(3001) / 1000.0
    s = 0.5 - 0.5 * np.cos(np.pi * np.clip(t / 2.5, 0, 1))
    q0, q1 = np.array(robot.parameters.calibration_pose), np.radians([120.0, 60.0])
    q = q0 + s[:, None] * (q1 - q0)
    return Trajectory(t, q, np.gradient(q, t, axis=0))


def _drawing_trace(robot, path: Path) -> None:
    """A drawing trace: a 15 mm circle as the target, the traced path a little off it."""
    t = np.arange(2001) / 1000.0
    a = 2 * np.pi * t / 2.0
    target = np.column_stack([0.02 + 0.015 * np.cos(a), 0.15 + 0.015 * np.sin(a)])
    traced = target + 0.0004 * np.column_stack([np.sin(3 * a), np.cos(5 * a)])
    with open(path, "w") as fh:
        fh.write("t,x_target,y_target,x,y,pen\n")
        for k in range(len(t)):
            fh.write(f"{t[k]:.6f},{target[k, 0]:.9f},{target[k, 1]:.9f},{traced[k, 0]:.9f},{traced[k, 1]:.9f},{int(k > 0)}\n")


def _crossing_log(robot, path: Path) -> np.ndarray:
    """A full-coordinate log through the parallel singularity: the working mode's solution along a
    straight tool path that crosses the Type-2 locus (its assembly mode changes from +1 to -1)."""
    s = np.linspace(0, 1, 201)[:, None]
    x = np.array([0.06319233, 0.04130953]) + s * (np.array([0.03663025, 0.02445172]) - [0.06319233, 0.04130953])
    qt, asm = robot.inverse_kinematics_with_assembly(x, masked=True)
    assert not np.ma.getmaskarray(qt).any() and asm[0] == 1 and asm[-1] == -1
    qt = np.ma.getdata(qt)
    cols = np.column_stack([np.linspace(0, 2, 201), qt])
    np.savetxt(path, cols, delimiter=",", header="t_s,psi11_rad,psi21_rad,psi12_rad,psi22_rad", comments="", fmt="%.12g")
    return qt


@pytest.fixture(scope="module")
def robot():
    return Robot.default(backend="numpy")


@pytest.fixture(scope="module")
def page(robot, tmp_path_factory):
    folder = tmp_path_factory.mktemp("viewer")
    log = folder / "rig_run.csv"
    _joint_log(robot).save(log)
    _drawing_trace(robot, folder / "trace.csv")
    _crossing_log(robot, folder / "crossing.csv")
    out = robot.view([log, folder / "trace.csv", folder / "crossing.csv"]).save(folder / "view.html")
    browser = Browser(CHROMIUM)
    try:
        browser.open(out)
        yield browser
    finally:
        browser.close()


def test_loads_from_disk_without_console_errors(page):
    assert page.evaluate("document.title").startswith("fivebar viewer")
    assert page.evaluate("window.fivebarViewer.runs.length") == 3
    assert page.errors() == []


def test_generated_kinematics_in_the_page_agree_with_python(page, robot):
    rng = np.random.default_rng(7)
    x = rng.uniform([-0.10, 0.05], [0.14, 0.26], (4000, 2))
    q = robot.inverse_kinematics(x, masked=True)
    ok = ~np.ma.getmaskarray(q)[:, 0]
    x, q = x[ok][:1000], np.ma.getdata(q)[ok][:1000]
    assert len(x) == 1000
    script = """(function (xs, qs) {
        var V = window.fivebarViewer, K = V.kinematics, out = new Float64Array(5), tp = new Float64Array(2), r = [];
        for (var i = 0; i < xs.length; ++i) {
            var s = K.inverse_kinematics(xs[i], V.pk, %d, %d, out);
            var ik = Array.from(out);
            var s2 = K.tool_position(qs[i], V.pk, %d, tp);
            r.push([s, ik, s2, Array.from(tp)]);
        }
        return r;
    })(%s, %s)""" % (*robot.working_mode, robot.assembly, json.dumps(x.tolist()), json.dumps(q.tolist()))
    res = page.evaluate(script)
    assert all(r[0] == 0 and r[2] == 0 for r in res)
    ik = np.array([r[1] for r in res])
    np.testing.assert_allclose(ik[:, :2], q, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(ik[:, 4], robot.assembly)
    np.testing.assert_allclose(np.array([r[3] for r in res]), robot.tool_position(q), rtol=0, atol=1e-12)


def _drag(page, points_world, steps: int = 40):
    """Press at the first point, move through the rest, release: returns the client pixels used."""
    pix = [page.evaluate(f"window.fivebarViewer.worldToClient({float(x)!r}, {float(y)!r})") for x, y in points_world]
    page.mouse("mousePressed", *pix[0])
    for a, b in zip(pix[:-1], pix[1:]):
        for s in np.linspace(0, 1, steps)[1:]:
            page.mouse("mouseMoved", a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1]))
    page.mouse("mouseReleased", *pix[-1], buttons=0)
    page.frames(2)
    return pix


def test_dragging_the_tool_gives_the_angles_of_robot_inverse_kinematics(page, robot):
    start = robot.tool_position(robot.parameters.calibration_pose)
    goal = robot.tool_position(np.radians([125.0, 55.0]))
    before = page.evaluate("window.fivebarViewer.stats.interactions.length")
    _drag(page, [start, goal])
    st = page.evaluate("(function(){var S = window.fivebarViewer.state; return {q: S.q, t: S.target};})()")
    assert st["t"]["ok"] is True
    # The point the page solved for is the one under the mouse (within a pixel of the goal)...
    scale = page.evaluate("window.fivebarViewer.worldToClient(1, 0)[0] - window.fivebarViewer.worldToClient(0, 0)[0]")
    assert np.hypot(st["t"]["x"] - goal[0], st["t"]["y"] - goal[1]) < 1.5 / scale
    # ... and its angles are Python's for that point.
    np.testing.assert_allclose(st["q"], robot.inverse_kinematics([st["t"]["x"], st["t"]["y"]]), rtol=0, atol=1e-12)
    frames = page.evaluate(f"window.fivebarViewer.stats.interactions.slice({before})")
    assert len(frames) >= 10
    _record("drag", frames)
    assert page.errors() == []


def _slide(page, psi11_deg, psi21_deg):
    page.evaluate("(function(){['psi11', 'psi21'].forEach(function (id, j) { var e = document.getElementById(id); "
                  "e.value = [%r, %r][j]; e.dispatchEvent(new Event('input')); });})()" % (psi11_deg, psi21_deg))
    page.frames(2)
    return page.evaluate("(function(){var P = window.fivebarViewer.pose(); return {status: P.status, T: P.T || null, "
                         "text: document.getElementById('status').textContent};})()")


def test_the_sliders_pose_the_robot_by_its_forward_kinematics(page, robot):
    st = _slide(page, 135.0, 40.0)
    assert st["status"] == 0
    np.testing.assert_allclose(st["T"], robot.tool_position(np.radians([135.0, 40.0])), rtol=0, atol=1e-12)
    # Angles at which the loop cannot close (`fivebar fk 180 0`): said so, no distal links drawn.
    st = _slide(page, 180.0, 0.0)
    assert st["status"] == 1 and st["T"] is None and "the loop cannot close" in st["text"]
    assert page.errors() == []


def test_an_unreachable_point_is_shown_as_such_and_the_pose_kept(page, robot):
    inside = robot.tool_position(np.radians([130.0, 50.0]))
    _drag(page, [inside, inside])
    q_before = page.evaluate("window.fivebarViewer.state.q")
    far = (0.0, 0.40)  # beyond every chain's reach
    with pytest.raises(UnreachableError):
        robot.inverse_kinematics(far)
    _drag(page, [inside, far])
    st = page.evaluate("(function(){var S = window.fivebarViewer.state; return {q: S.q, t: S.target, "
                       "text: document.getElementById('status').textContent, cls: document.getElementById('status').className};})()")
    assert st["t"]["ok"] is False and "unreachable" in st["text"] and st["cls"] == "bad"
    # The robot stays at the last point the mouse could reach, not at a wrong pose.
    last = (st["q"])
    assert robot.tool_position(last)[1] < far[1]
    assert np.all(np.isfinite(last)) and len(q_before) == 2


def test_a_run_plays_to_its_end(page):
    info = page.evaluate("""(function(){var V = window.fivebarViewer; V.selectRun(0); V.state.speed = 10; V.play();
                             return {n: V.runs[0].n, duration: V.runs[0].duration};})()""")
    assert info["n"] == 3001 and abs(info["duration"] - 3.0) < 1e-6
    t0 = time.monotonic()
    page.wait_for("window.fivebarViewer.state.ended", timeout=30)
    wall = time.monotonic() - t0
    st = page.evaluate("(function(){var V = window.fivebarViewer, r = V.runs[0]; return {t: V.state.t, q: V.state.q, "
                       "last: [r.q[2 * r.n - 2], r.q[2 * r.n - 1]], rate: document.getElementById('rate').textContent, "
                       "frames: V.stats.frames.slice(-100)};})()")
    assert st["t"] == pytest.approx(3.0) and st["rate"] == "played to the end"
    np.testing.assert_allclose(st["q"], st["last"], rtol=0, atol=1e-7)  # float32 log
    assert wall < 20
    _record("playback", st["frames"])
    # The drawing run too (its target and traced path are drawn, coloured by error).
    page.evaluate("window.fivebarViewer.selectRun(1); window.fivebarViewer.state.speed = 10; window.fivebarViewer.play()")
    page.wait_for("window.fivebarViewer.state.ended", timeout=30)
    assert page.errors() == []


def test_a_full_coordinate_log_is_drawn_as_logged_through_the_singularity(page, robot, tmp_path):
    qt = _crossing_log(robot, tmp_path / "again.csv")
    got = []
    for at in (0.0, 1.0):
        got.append(page.evaluate("(function(){var V = window.fivebarViewer; V.selectRun(2); V.seek(%r * V.runs[2].duration);"
                                 "var P = V.pose(); return {qt: P.qt, s2: P.sing[0], full: P.full, gap: P.gap};})()" % at))
    start, end = got
    assert start["full"] and end["full"]
    np.testing.assert_allclose(start["qt"], qt[0], atol=1e-6)  # float32
    np.testing.assert_allclose(end["qt"], qt[-1], atol=1e-6)
    assert start["s2"] > 0 > end["s2"]  # the assembly mode changed on the way, and the page shows it
    assert start["gap"] < 1e-6 and end["gap"] < 1e-6
    page.frames(2)
    assert "assembly mode here −1" in page.evaluate("document.getElementById('status').textContent")
    assert page.errors() == []


def test_switching_modes_redraws_the_workspace_of_those_modes(page, robot):
    page.evaluate("window.fivebarViewer.setModes(1, -1, 1)")
    page.frames(2)
    ms = page.evaluate("window.fivebarViewer.fieldsMs()")
    _record("mode switch (workspace fields)", [ms])
    # A point of the new working mode: the page's drag now solves in that mode, as Python does.
    other = Robot.default(backend="numpy", working_mode=(-1, 1))
    pts = np.random.default_rng(3).uniform([-0.15, -0.1], [0.15, 0.25], (2000, 2))
    qs = other.inverse_kinematics(pts, masked=True)
    mine = robot.inverse_kinematics(pts, masked=True)
    k = int(np.flatnonzero(~np.ma.getmaskarray(qs)[:, 0] & np.ma.getmaskarray(mine)[:, 0])[0])
    x, q = pts[k], np.ma.getdata(qs)[k]
    with pytest.raises(UnreachableError):  # not a point of the robot's own modes
        robot.inverse_kinematics(x)
    st = page.evaluate(f"window.fivebarViewer.solveIK({float(x[0])!r}, {float(x[1])!r})")
    assert st["ok"] is True
    np.testing.assert_allclose(st["q"], q, rtol=0, atol=1e-12)
    page.evaluate("window.fivebarViewer.setModes(%d, %d, %d)" % (robot.assembly, *robot.working_mode))
    assert page.errors() == []


V = "window.fivebarViewer"


def _switch(page, element_id: str, value: int) -> None:
    page.evaluate("(function(){var e = document.getElementById(%r); e.value = '%d'; e.dispatchEvent(new Event('change'));})()"
                  % (element_id, value))


def _frames_of_maps(page, until: str, timeout: float = 60.0) -> list:
    """[current mode, the map shown (key, stride) or None] at every frame until ``until`` holds."""
    page.evaluate("window.__stop = false")
    page.evaluate(f"""(function(){{ window.__maps = []; requestAnimationFrame(function f() {{
        // (after the page's frame of this tick: a message posted from rAF runs after the frame)
        var ch = new MessageChannel(); ch.port1.onmessage = function () {{
            var s = {V}.mapShown(); window.__maps.push([{V}.mapsInfo().current, s && [s.key, s.stride]]); }};
        ch.port2.postMessage(0);
        if (!window.__stop) {{ requestAnimationFrame(f); }} }}); }})()""")
    try:
        page.wait_for(until, timeout)
    finally:
        page.evaluate("window.__stop = true")
    page.frames(2)
    return page.evaluate("window.__maps")


def _in_mode_python(page, robot_of_mode) -> tuple[np.ndarray, np.ndarray]:
    """The page's map of the current mode (which grid nodes it counts in the modes) and Python's answer there."""
    info, m = page.evaluate(f"{V}.mapsInfo()"), page.evaluate(f"{V}.mapInMode()")
    g, s = info["grid"], m["stride"]
    jj, ii = np.divmod(np.arange(m["nsx"] * m["nsy"]), m["nsx"])
    pts = np.column_stack([g["x0"] + ii * s * g["dx"], g["y0"] + jj * s * g["dy"]])
    q = robot_of_mode.inverse_kinematics(pts, masked=True)
    return np.array(m["inMode"], bool), ~np.ma.getmaskarray(q)[:, 0]


def test_after_a_mode_switch_no_frame_shows_another_modes_map(page, robot):
    """A cold switch (the maps dropped): frames show no map or the new mode's, coarse to fine;
    the map it settles on is the new mode's workspace, node by node as Python computes it."""
    page.wait_for(f"{V}.settled()")
    page.evaluate(f"{V}.dropMaps()")
    _switch(page, "w1", -robot.working_mode[0])
    log = _frames_of_maps(page, f"{V}.settled()")
    mode = (robot.assembly, -robot.working_mode[0], robot.working_mode[1])
    key = ",".join(map(str, mode))
    assert len(log) >= 3
    assert all(cur == key for cur, _ in log)
    shown = [s for _, s in log if s is not None]
    assert all(s[0] == key for s in shown), "a frame showed the map of another mode"
    strides = [s[1] for s in shown]
    assert strides == sorted(strides, reverse=True) and strides[-1] == 1
    assert log[0][1] is None or log[0][1][1] > 1, "the first frame after a cold switch had the finest map at once"
    inside, python = _in_mode_python(page, Robot.default(backend="numpy", assembly=mode[0], working_mode=mode[1:]))
    assert inside.sum() > 1000
    assert np.array_equal(inside, python), f"{int((inside != python).sum())} grid nodes differ from Python"
    # Quick switches to and fro, maps cached or not: never a frame with another mode's map.
    _switch(page, "assembly", -robot.assembly)
    _switch(page, "w2", -robot.working_mode[1])
    log = _frames_of_maps(page, f"{V}.settled()")
    assert all(s is None or s[0] == cur for cur, s in log)
    inside, python = _in_mode_python(page, Robot.default(backend="numpy", assembly=-robot.assembly,
                                                         working_mode=(-robot.working_mode[0], -robot.working_mode[1])))
    assert np.array_equal(inside, python)
    page.evaluate("window.fivebarViewer.setModes(%d, %d, %d)" % (robot.assembly, *robot.working_mode))
    page.wait_for(f"{V}.settled()")
    assert page.evaluate(f"{V}.mapShown().key") == ",".join(map(str, (robot.assembly, *robot.working_mode)))
    assert page.errors() == []


def _distance_to_polyline(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """The distance of each point (m, 2) to the polyline through ``vertices`` (v, 2)."""
    if len(vertices) == 1:
        return np.hypot(*(points - vertices[0]).T)
    a, b = vertices[:-1], vertices[1:]
    ab = b - a
    t = np.clip(np.einsum("mvk,vk->mv", points[:, None] - a[None], ab) / np.maximum((ab ** 2).sum(1), 1e-30), 0, 1)
    closest = a[None] + t[..., None] * ab[None]
    return np.sqrt(((points[:, None] - closest) ** 2).sum(-1)).min(axis=1)


def _check_pieces(pieces, samples: np.ndarray, scale: float) -> int:
    """Every sample of every piece within a pixel of the piece as drawn; returns the vertices drawn."""
    drawn = 0
    for piece in pieces:
        xy = np.array(piece["xy"]).reshape(-1, 2)
        drawn += len(xy)
        inside = samples[piece["k0"]:piece["k1"] + 1]
        np.testing.assert_allclose(xy[0], inside[0], atol=1e-9)  # each piece starts and ends on a sample
        np.testing.assert_allclose(xy[-1], inside[-1], atol=1e-9)
        gap_px = _distance_to_polyline(inside, xy) * scale
        assert gap_px.max() <= 1.0, f"a sample {gap_px.max():.2f} px from the path drawn"
    return drawn


def test_a_drawings_decimated_paths_pass_within_a_pixel_of_every_sample(page, robot, tmp_path):
    k = page.evaluate(f"{V}.runs.map(function (r) {{ return r.kind; }}).indexOf('drawing')")
    page.evaluate(f"{V}.selectRun({k})")
    page.wait_for(f"{V}.settled()")
    run = page.evaluate(f"(function(){{var r = {V}.runs[{k}]; return {{n: r.n, target: Array.from(r.target), "
                        f"traced: Array.from(r.traced), error: Array.from(r.error), pen: Array.from(r.pen), max: r.max_error}};}})()")
    n = run["n"]
    target, traced = np.array(run["target"]).reshape(n, 2), np.array(run["traced"]).reshape(n, 2)
    # The page's samples are the trace's, as float32 (the data block), and so are its errors.
    _drawing_trace(robot, tmp_path / "trace.csv")
    logged = np.loadtxt(tmp_path / "trace.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(traced, logged[:, 3:5].astype(np.float32))
    error = np.hypot(*(logged[:, 3:5] - logged[:, 1:3]).T).astype(np.float32)
    np.testing.assert_allclose(run["error"], error, rtol=1e-6, atol=1e-12)
    buckets_n = page.evaluate(f"{V}.errorBuckets")
    for zoom in (0, 4):  # at the fitted view, then zoomed in (the paths built again for that scale)
        for _ in range(zoom):
            xy = page.evaluate(f"{V}.worldToClient({float(target[n // 3, 0])!r}, {float(target[n // 3, 1])!r})")
            page.send("Input.dispatchMouseEvent", type="mouseWheel", x=float(xy[0]), y=float(xy[1]), deltaX=0.0, deltaY=-120.0)
            page.frames(1)
        page.wait_for(f"{V}.settled() && {V}.runPieces() !== null && {V}.runPieces().scale === {V}.viewScale()", 30)
        P = page.evaluate(f"{V}.runPieces()")
        scale = P["scale"]
        drawn = _check_pieces(P["pieces"]["traced"], traced, scale)
        assert drawn < n / 2, f"{drawn} vertices drawn for {n} samples: not decimated"
        _check_pieces(P["pieces"]["target"], target, scale)
        # The traced pieces cover every segment once, each in the colour of its sample's error.
        covered = np.zeros(n, int)
        for piece in P["pieces"]["traced"]:
            ks = np.arange(piece["k0"] + 1, piece["k1"] + 1)
            covered[ks] += 1
            expected = np.minimum(buckets_n - 1, np.floor(buckets_n * error[ks] / np.float32(run["max"])).astype(int))
            assert np.all(expected == piece["tag"]), "a piece drawn in another sample's error colour"
        assert covered[0] == 0 and np.all(covered[1:] == 1)
        # The target pieces: the pen-down segments, each once.
        pen = np.array(run["pen"], bool)
        covered = np.zeros(n, int)
        for piece in P["pieces"]["target"]:
            covered[piece["k0"] + 1:piece["k1"] + 1] += 1
        np.testing.assert_array_equal(covered[1:], (pen[1:] & pen[:-1]).astype(int))
    page.evaluate(f"{V}.fit()")
    assert page.errors() == []


def test_a_joint_logs_decimated_path_passes_within_a_pixel_of_its_tool_points(page, robot):
    page.evaluate(f"{V}.selectRun(0)")
    page.wait_for(f"{V}.settled()")
    q = np.array(page.evaluate(f"Array.from({V}.runs[0].q)"), dtype=np.float32).reshape(-1, 2).astype(float)
    tool = robot.tool_position(q)  # Python's forward kinematics of the logged (float32) angles
    P = page.evaluate(f"{V}.runPieces()")
    drawn = _check_pieces(P["pieces"]["path"], tool, P["scale"])
    assert drawn < len(q) / 2
    assert page.errors() == []


def test_a_screenshot_is_not_blank(page):
    shot = page.send("Page.captureScreenshot", format="png")
    import matplotlib.image
    img = matplotlib.image.imread(io.BytesIO(base64.b64decode(shot["data"])), format="png")
    assert img.shape[0] >= 700 and img.shape[1] >= 1200
    colours = np.unique((img[..., :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    assert len(colours) > 200, f"only {len(colours)} colours: the page looks blank"
    # The canvas (left part) holds the drawing: not a flat white area.
    canvas = img[60:760, 50:900, :3]
    assert (canvas.std(axis=(0, 1)) > 0.05).all()
    if os.environ.get("FIVEBAR_VIEWER_SHOT"):  # to look at it: FIVEBAR_VIEWER_SHOT=shot.png pytest ...
        Path(os.environ["FIVEBAR_VIEWER_SHOT"]).write_bytes(base64.b64decode(shot["data"]))


_RECORD: dict = {}


def _record(what: str, frames) -> None:
    """Frame times seen in the test, printed with -s (the committed record is bench/viewer.json)."""
    frames = np.asarray(frames, float)
    _RECORD[what] = {"n": int(len(frames)), "median_ms": float(np.median(frames)), "max_ms": float(frames.max())}
    print(f"viewer {what} frames: {_RECORD[what]}")


def test_the_jupyter_display_runs_the_page_inside_its_iframe(page, robot, tmp_path):
    # (Last in this module: it navigates the browser away from the page.)
    notebook = tmp_path / "notebook.html"
    notebook.write_text("<!DOCTYPE html><html><body><div class='output'>" + robot.view()._repr_html_() +
                        "</div></body></html>", encoding="utf-8")
    page.send("Page.navigate", url=notebook.resolve().as_uri())
    page.wait_for("(function(){var f = document.querySelector('iframe'); return !!(f && f.contentWindow && "
                  "f.contentWindow.fivebarViewer && f.contentWindow.fivebarViewer.stats.count > 0);})()")
    q = page.evaluate("document.querySelector('iframe').contentWindow.fivebarViewer.state.q")
    np.testing.assert_allclose(q, robot.parameters.calibration_pose)
    assert page.errors() == []
