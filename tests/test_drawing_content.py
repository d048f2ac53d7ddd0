"""What of a DXF file is drawn: text in a single-stroke font, hatches and solids (outline and
fill), points, dimensions, layers, line types, far entities, crop, absurd coordinates and
unit hints -- checked against the geometry the entities define."""
import json
import math
import time
import warnings

import numpy as np
import pytest

ezdxf = pytest.importorskip("ezdxf")

from fivebar.runtime.drawing.dxf import DrawingError, DrawingWarning, flatten, read_dxf  # noqa: E402
from fivebar.runtime.drawing.select import clip_polyline, dash, far_entities  # noqa: E402


def _save(tmp_path, build, name="t.dxf", units=4):
    doc = ezdxf.new("R2010", setup=True)
    doc.header["$INSUNITS"] = units
    build(doc, doc.modelspace())
    path = tmp_path / name
    doc.saveas(path)
    return path


def _read(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DrawingWarning)
        return read_dxf(path, **kw)


def _length(pts):
    return float(np.hypot(*np.diff(pts, axis=0).T).sum())


def test_text_at_its_height_rotation_and_alignment(tmp_path):
    # "I" in the Hershey font is one vertical stroke from the base line to the cap line:
    # at height 10, rotated 90 deg, middle-centre aligned at (50, 20), it is a horizontal
    # segment of length 10 centred on (50, 20).
    def build(doc, msp):
        t = msp.add_text("I", height=10, rotation=90)
        t.set_placement((50, 20), align=ezdxf.enums.TextEntityAlignment.MIDDLE_CENTER)
    d = _read(_save(tmp_path, build))
    (pts, _), = flatten(d, 1e-3)
    assert _length(pts) == pytest.approx(10.0, abs=1e-9)
    np.testing.assert_allclose(pts[:, 1], 20.0, atol=1e-9)            # horizontal (rotated 90 deg)
    np.testing.assert_allclose(pts[:, 0].mean(), 50.0, atol=1e-9)     # centred


def test_mtext_lines_and_width_factor(tmp_path):
    def build(doc, msp):
        msp.add_mtext("I\\PI", dxfattribs={"char_height": 6, "insert": (0, 0), "attachment_point": 7})
        msp.add_text("H", height=21, dxfattribs={"insert": (100, 0), "width": 2.0})
    d = _read(_save(tmp_path, build))
    strokes = flatten(d, 1e-3)
    verticals = [p for p, _ in strokes if np.ptp(p[:, 0]) < 1e-9 and p[0, 0] < 50]
    # Bottom-left attachment: the last line's base line at y = 0, the first 5/3 x 6 = 10 above it.
    bottoms = sorted(p[:, 1].min() for p in verticals)
    assert bottoms == pytest.approx([0.0, 10.0], abs=1e-9)
    # 'H' in the font data: stems at x = -7 and 7 font units (cap height 21 = the height); width factor 2.
    h = [p for p, _ in strokes if p[:, 0].min() >= 100]
    xs = sorted({round(float(p[0, 0]), 9) for p in h if np.ptp(p[:, 0]) < 1e-9})
    assert xs[1] - xs[0] == pytest.approx(2.0 * 14.0, abs=1e-9)


def test_a_text_only_file_is_drawn(tmp_path):
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_text("AB", height=5)))
    assert len(d.paths) >= 5 and not d.skipped


def test_hatch_outline_and_fill_at_the_pen_width(tmp_path):
    def build(doc, msp):
        h = msp.add_hatch()
        h.paths.add_polyline_path([(0, 0), (10, 0), (10, 10), (0, 10)], is_closed=True)
    d = _read(_save(tmp_path, build))
    outline = flatten(d, 1e-3)
    assert len(outline) == 1 and _length(outline[0][0]) == pytest.approx(40.0)
    filled = flatten(d, 1e-3, pen_width=0.5, fill=True)
    lines = [p for p, _ in filled[1:]]
    # Parallel strokes 0.5 apart cover the area: total length = area / spacing (within a stroke).
    total = sum(_length(p) for p in lines)
    assert abs(total - 100 / 0.5) < 15
    assert all(p[:, 0].min() >= -1e-9 and p[:, 0].max() <= 10 + 1e-9 for p in lines)


def test_solid_outline_is_a_quadrilateral_not_a_bow_tie(tmp_path):
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_solid([(0, 0), (4, 0), (0, 3), (4, 3)])))
    (ring, closed), = flatten(d, 1e-3)
    assert closed
    x, y = ring[:, 0], ring[:, 1]
    area = 0.5 * abs(np.dot(x[:-1], y[1:]) - np.dot(x[1:], y[:-1]))
    assert area == pytest.approx(12.0)                                  # the 4 x 3 rectangle


def test_point_is_a_dot_of_the_pen_width(tmp_path):
    d = _read(_save(tmp_path, lambda doc, msp: (msp.add_point((5, 5)), msp.add_line((0, 0), (10, 0)))))
    strokes = flatten(d, 1e-3, pen_width=0.4)
    dot = [p for p, _ in strokes if np.ptp(p[:, 1]) > 0][0]
    np.testing.assert_allclose(np.hypot(*(dot - [5, 5]).T), 0.2)


def test_dimension_without_a_block_is_computed(tmp_path):
    def build(doc, msp):
        msp.add_line((0, 0), (10, 0))
        msp.add_linear_dim(base=(0, 5), p1=(0, 0), p2=(10, 0))      # not rendered: no block
    d = _read(_save(tmp_path, build))
    assert any("DIMENSION without a block" in n for n in d.notes)
    kinds = {i.kind for i in d.info}
    assert "LINE" in kinds and ("MTEXT" in kinds or "TEXT" in kinds)  # extension lines and the text
    assert not any(k.startswith("DIMENSION") for k in d.skipped)


def test_hidden_layers_left_out_and_selected_layers(tmp_path):
    def build(doc, msp):
        doc.layers.add("OFFL").off()
        doc.layers.add("FROZ").freeze()
        doc.layers.add("NOPLOT").dxf.plot = 0
        doc.layers.add("A")
        for k, layer in enumerate(["OFFL", "FROZ", "NOPLOT", "A", "0"]):
            msp.add_line((0, k), (10, k), dxfattribs={"layer": layer})
    path = _save(tmp_path, build)
    with pytest.warns(DrawingWarning, match="layers not drawn"):
        d = read_dxf(path)
    assert d.layers_skipped == {"OFFL": "off", "FROZ": "frozen", "NOPLOT": "not plotted"}
    assert sorted(i.layer for i in d.info) == ["0", "A"]
    assert len(_read(path, hidden_layers=True).paths) == 5
    assert [i.layer for i in _read(path, layers=["a"]).info] == ["A"]
    assert [i.layer for i in _read(path, exclude_layers=["A"]).info] == ["0"]


def test_line_type_drawn_as_its_dashes(tmp_path):
    def build(doc, msp):
        doc.linetypes.add("MYDASH", pattern=[15.0, 10.0, -5.0], description="10 on, 5 off")
        msp.add_line((0, 0), (100, 0), dxfattribs={"linetype": "MYDASH"})
    d = _read(_save(tmp_path, build))
    assert d.info[0].pattern == pytest.approx((10.0, 5.0))
    (pts, _), = flatten(d, 1e-3)
    pieces = dash(pts, d.info[0].pattern)
    # Dashes at 0-10, 15-25, ..., 90-100: seven of them, 70 units of ink.
    assert len(pieces) == 7
    assert sum(_length(p) for p in pieces) == pytest.approx(70.0)
    np.testing.assert_allclose([p[0, 0] for p in pieces], np.arange(0, 100, 15))


def test_dashes_reach_the_drawing(tmp_path):
    from fivebar.runtime import Robot
    from fivebar.runtime.drawing.api import prepare

    def build(doc, msp):
        doc.linetypes.add("MYDASH", pattern=[15.0, 10.0, -5.0])
        msp.add_line((0, 0), (60, 0), dxfattribs={"linetype": "MYDASH"})
        msp.add_line((0, 5), (60, 5))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DrawingWarning)
        _, strokes, tr, info = prepare(_save(tmp_path, build), Robot.default(), scale=1.0)
    ink = sum(_length(s) for s in strokes)
    assert ink == pytest.approx((40 + 60) * 1e-3, rel=1e-6)        # 4 dashes of 10 mm + the solid line


def test_far_entities_do_not_decide_the_scale(tmp_path):
    rng = np.random.default_rng(0)

    def build(doc, msp):
        for p in rng.uniform(0, 10, (60, 2)):
            msp.add_line(tuple(p), tuple(p + 1))
        msp.add_line((1e5, 0), (1e5 + 1, 0))
        msp.add_line((0, 3e5), (1, 3e5))
    path = _save(tmp_path, build)
    with pytest.warns(DrawingWarning, match="2 entities far from the rest"):
        d = read_dxf(path)
    assert len(d.paths) == 60 and d.extent < 20
    assert d.outliers["count"] == 2 and d.outliers["min_distance_units"] > 9e4
    assert _read(path, outlier_guard=False).extent > 1e5
    # Two separate views of equal size are not outliers.
    lo = np.array([[0, 0], [1000, 0]] * 10, float)
    assert not far_entities(lo, lo + 1)[0].any()


def test_crop_clips_to_the_box(tmp_path):
    d = _read(_save(tmp_path, lambda doc, msp: (msp.add_line((-10, 5), (20, 5)), msp.add_line((50, 50), (60, 50)))),
              crop=(0, 0, 10, 10))
    (pts, _), = flatten(d, 1e-3)
    np.testing.assert_allclose(pts, [[0, 5], [10, 5]])
    assert clip_polyline(np.array([[0, 0], [2, 2], [4, 0]]), (1, -1, 3, 1.5)) != []


def test_absurd_coordinates_refused_at_once(tmp_path):
    path = _save(tmp_path, lambda doc, msp: (msp.add_line((0, 0), (10, 0)), msp.add_line((0, 0), (1e300, 0))))
    t0 = time.perf_counter()
    with pytest.raises(DrawingError, match="absurd"):
        read_dxf(path)
    assert time.perf_counter() - t0 < 30     # generous: a refusal, not minutes of fitting


def test_units_hint_for_metres_and_unitless(tmp_path):
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_line((0, 0), (210, 297)), units=6))
    assert len(d.hints) == 1 and "probably millimetres" in d.hints[0] and "--scale 0.001" in d.hints[0]
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_line((0, 0), (210, 297)), units=0, name="u.dxf"))
    assert "unitless" in d.hints[0]
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_line((0, 0), (0.2, 0.3)), units=6, name="m.dxf"))
    assert d.hints == []


def test_no_stale_gif_after_a_run_without_one(tmp_path):
    from fivebar.runtime.drawing import draw
    path = _save(tmp_path, lambda doc, msp: msp.add_circle((0, 0), 5))
    out = tmp_path / "out"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DrawingWarning)
        draw(path, out=out, controller=None, scale=1.0, gif=True, gif_frames=2)
        assert (out / "drawing.gif").exists()
        draw(path, out=out, controller=None, scale=1.0, gif=False)
    assert not (out / "drawing.gif").exists()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["pen"]["travel_drawn"] is True and "travel" in summary["pen"]["note"]
    assert math.isfinite(summary["duration_s"])


def test_passes_draw_each_layer_in_turn(tmp_path):
    from fivebar.runtime import Robot
    from fivebar.runtime.drawing.api import Content, prepare

    def build(doc, msp):
        for k in range(6):      # layers A (y = 0) and B (y = 3) interleaved along x
            layer = "A" if k % 2 == 0 else "B"
            y = 0.0 if layer == "A" else 3.0
            msp.add_line((4 * k, y), (4 * k + 2, y), dxfattribs={"layer": layer})
    path = _save(tmp_path, build)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DrawingWarning)
        _, strokes, tr, info = prepare(path, Robot.default(), scale=1.0, content=Content(passes="layer"))
    ys = [round(float(tr.invert(s)[:, 1].mean()), 6) for s in strokes]
    assert ys == [0.0] * 3 + [3.0] * 3                       # all of A, then all of B
    assert [p["key"] for p in info["ordering"]["passes"]] == ["A", "B"]
