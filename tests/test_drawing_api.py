"""`fivebar draw` end to end on the emulated rig: the output contract, the traced path
against the analytic drawing, and bad input (one line, exit 2, nothing half-written)."""
import csv
import json

import numpy as np
import pytest

ezdxf = pytest.importorskip("ezdxf", reason="ezdxf is not installed (pip install ezdxf, or make venv)")

from fivebar.runtime.drawing.cli import main  # noqa: E402
from fivebar.runtime.drawing.api import SUMMARY_KEYS, TRACE_COLUMNS  # noqa: E402

SIDE = 10.0  # mm


@pytest.fixture(scope="module")
def square_dxf(tmp_path_factory):
    path = tmp_path_factory.mktemp("dxf") / "square.dxf"
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = 4
    msp = doc.modelspace()
    pts = [(0, 0), (SIDE, 0), (SIDE, SIDE), (0, SIDE)]
    for a, b in zip(pts, pts[1:] + pts[:1]):
        msp.add_line(a, b)
    msp.add_xline((0, 0), (1, 0))          # not drawable: reported
    doc.saveas(path)
    return path


@pytest.fixture(scope="module")
def drawn(square_dxf, tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "out"
    status = main(["draw", str(square_dxf), "--true-size", "--out", str(out), "--no-gif"])
    return status, out


def _square_distance(p):
    """Distance (mm) of points (n, 2) mm from the boundary of [0, SIDE]^2 (analytic)."""
    x, y = p[:, 0], p[:, 1]
    inside = (x >= 0) & (x <= SIDE) & (y >= 0) & (y <= SIDE)
    d_in = np.minimum.reduce([x, SIDE - x, y, SIDE - y])
    dx = np.maximum.reduce([-x, np.zeros_like(x), x - SIDE])
    dy = np.maximum.reduce([-y, np.zeros_like(y), y - SIDE])
    return np.where(inside, d_in, np.hypot(dx, dy))


def test_outputs_contract_and_traced_path_within_targets(drawn):
    status, out = drawn
    assert status == 0
    assert sorted(p.name for p in out.iterdir()) == ["drawing.png", "strokes.npz", "summary.json", "trace.csv"]
    summary = json.loads((out / "summary.json").read_text())
    assert set(SUMMARY_KEYS) <= set(summary)
    assert set(summary["transform"]) == {"scale", "rotation_rad", "offset_m"}
    assert summary["transform"]["scale"] == pytest.approx(1e-3)    # true size: mm -> m
    assert summary["path_length_m"] == pytest.approx(4 * SIDE * 1e-3, rel=1e-9)
    assert summary["not_drawn"] == {"XLINE": 1}
    o = summary["ordering"]
    assert o["curves"] == 4 and o["strokes"] == 1                       # the four sides joined
    assert o["travel_planned_m"] <= o["travel_file_order_m"] + 1e-12
    with open(out / "trace.csv") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == TRACE_COLUMNS
    data = np.array(rows[1:], float)
    t, xt, yt, x, y, pen = data.T
    assert np.allclose(np.diff(t), 1e-3)
    assert summary["duration_s"] == pytest.approx(t[-1], abs=1e-9)
    # Back to drawing units with the summary's transform, then the distance from the analytic square.
    tr = summary["transform"]
    c, s = np.cos(tr["rotation_rad"]), np.sin(tr["rotation_rad"])
    R = np.array([[c, -s], [s, c]])

    def to_dxf(px, py):
        return (np.stack([px, py], -1) - tr["offset_m"]) @ R / tr["scale"]

    down = pen == 1
    assert _square_distance(to_dxf(xt, yt)[down]).max() < 1e-6        # the targets are on the square
    d_mm = _square_distance(to_dxf(x, y)[down]) * tr["scale"] * 1e3
    assert d_mm.max() <= 1.0                                           # targets of the issue
    assert np.sqrt(np.mean(d_mm**2)) <= 0.3
    assert summary["max_tracking_error_mm"] == pytest.approx(d_mm.max(), abs=0.02)
    # No part left out: every corner of the square is visited by the traced pen-down path.
    traced = to_dxf(x, y)[down]
    for corner in [(0, 0), (SIDE, 0), (SIDE, SIDE), (0, SIDE)]:
        assert np.min(np.hypot(*(traced - corner).T)) * tr["scale"] * 1e3 < 1.0


def _fails(argv, capsys):
    status = main(argv)
    err = capsys.readouterr().err.strip().splitlines()
    assert status == 2
    assert len(err) == 1 and err[0].startswith("fivebar: error:")
    assert "Traceback" not in err[0]
    return err[0]


def test_bad_input(tmp_path, square_dxf, capsys):
    out = tmp_path / "out"
    bad = tmp_path / "cut.dxf"
    bad.write_text(square_dxf.read_text()[:500])
    assert "truncated" in _fails(["draw", str(bad), "--out", str(out)], capsys)
    empty = tmp_path / "empty.dxf"
    doc = ezdxf.new("R2010", setup=False)
    doc.saveas(empty)
    assert "empty" in _fails(["draw", str(empty), "--out", str(out)], capsys)
    garbage = tmp_path / "garbage.dxf"
    garbage.write_text("0\nSECTION\n2\nENTITIES\n0\nLINE\n10\n1\n20\n2\n11\n3\n21\n4\n0\nSECTION\n0\nEOF\n")
    assert "corrupt DXF" in _fails(["draw", str(garbage), "--out", str(out)], capsys)
    text_only = tmp_path / "text.dxf"
    doc = ezdxf.new("R2010", setup=False)
    doc.modelspace().add_xline((0, 0), (1, 0))
    doc.saveas(text_only)
    assert "nothing drawable" in _fails(["draw", str(text_only), "--out", str(out)], capsys)
    assert "largest scale" in _fails(["draw", str(square_dxf), "--scale", "40", "--out", str(out)], capsys)
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert "cannot write" in _fails(["draw", str(square_dxf), "--out", str(blocker / "sub")], capsys)
    # Nothing half-written: no output folder, no temporary folder left behind.
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.dxf", "empty.dxf", "file", "garbage.dxf", "text.dxf"]


def test_chord_tolerance_holds_at_the_final_size(tmp_path):
    from fivebar.runtime import Robot
    from fivebar.runtime.drawing.api import prepare
    path = tmp_path / "circle.dxf"
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = 6                       # metres: true size would be far too large
    doc.modelspace().add_circle((3, 4), 1.0)
    doc.saveas(path)
    robot = Robot.default()
    for tol in (5e-5, 2e-4):
        _, strokes, tr, info = prepare(path, robot, tolerance=tol)   # the largest fit
        (pts,) = strokes
        centre = tr.apply(np.array([[3.0, 4.0]]))[0]
        r = tr.scale * 1.0
        np.testing.assert_allclose(np.hypot(*(pts - centre).T), r, rtol=1e-6)
        sag = r - np.hypot(*(0.5 * (pts[1:] + pts[:-1]) - centre).T)
        assert sag.max() <= tol * 1.001                # within the tolerance at the final size
        assert sag.max() >= 0.25 * tol                 # and not needlessly finer
    from fivebar.runtime.drawing.dxf import DrawingError
    with pytest.raises(DrawingError, match="largest scale"):
        prepare(path, robot, true_size=True)


def test_preview_only_api(square_dxf):
    from fivebar.runtime.drawing import draw
    with pytest.warns(UserWarning, match="1 XLINE"):
        result = draw(square_dxf, controller=None, scale=2.0)     # no rig, no files
    assert result.out is None and result.trace.controller.startswith("none")
    assert result.transform.scale == pytest.approx(2e-3)
    assert result.summary["max_tracking_error_mm"] < 0.01           # the plan itself lies on the drawing
    assert result.summary["path_length_m"] == pytest.approx(8 * SIDE * 1e-3, rel=1e-9)
