"""DXF reading and flattening against analytic geometry (lines, arcs, circles, bulges, blocks)."""
import math
import warnings

import numpy as np
import pytest

ezdxf = pytest.importorskip("ezdxf", reason="ezdxf is not installed (pip install ezdxf, or make venv)")

from fivebar.runtime.drawing.dxf import DrawingError, DrawingWarning, flatten, order_strokes, read_dxf  # noqa: E402


def _save(tmp_path, build, name="t.dxf", units=4):
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = units
    build(doc, doc.modelspace())
    path = tmp_path / name
    doc.saveas(path)
    return path


def _read(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DrawingWarning)
        return read_dxf(path)


def _midpoints(p):
    return 0.5 * (p[1:] + p[:-1])


def test_line_is_its_two_end_points(tmp_path):
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_line((1, 2), (4, 6))))
    (pts, closed), = flatten(d, 0.01)
    np.testing.assert_allclose(pts, [[1, 2], [4, 6]])
    assert not closed
    assert d.unit_to_m == 1e-3 and d.insunits == 4


def test_circle_vertices_and_chords_within_tolerance(tmp_path):
    tol = 0.01
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_circle((3, -2), 5)))
    (pts, closed), = flatten(d, tol)
    assert closed
    r = np.hypot(pts[:, 0] - 3, pts[:, 1] + 2)
    np.testing.assert_allclose(r, 5, atol=1e-5)                 # every vertex on the circle
    rm = np.hypot(*(_midpoints(pts) - [3, -2]).T)
    assert np.all(5 - rm <= tol * 1.01)                          # every chord within the tolerance
    assert np.all(5 - rm >= 0)


def test_arc_runs_counter_clockwise_from_start_to_end(tmp_path):
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_arc((0, 0), 2, 300, 60)))  # crosses 0 deg
    (pts, _), = flatten(d, 1e-3)
    ang = np.unwrap(np.arctan2(pts[:, 1], pts[:, 0]))
    assert np.all(np.diff(ang) > 0)                              # counter-clockwise
    np.testing.assert_allclose(pts[0], 2 * np.array([math.cos(math.radians(300)), math.sin(math.radians(300))]), atol=1e-9)
    np.testing.assert_allclose(pts[-1], 2 * np.array([math.cos(math.radians(60)), math.sin(math.radians(60))]), atol=1e-9)
    assert ang[-1] - ang[0] == pytest.approx(math.radians(120), abs=1e-9)


@pytest.mark.parametrize("bulge, side", [(1.0, -1), (-1.0, +1)])
def test_bulge_sign(tmp_path, bulge, side):
    # Bulge +1 from (0,0) to (2,0): a counter-clockwise half circle about (1,0), through (1,-1).
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_lwpolyline([(0, 0, bulge), (2, 0, 0)], format="xyb")))
    (pts, _), = flatten(d, 1e-3)
    np.testing.assert_allclose(np.hypot(pts[:, 0] - 1, pts[:, 1]), 1, atol=1e-5)
    assert np.all(side * pts[:, 1] >= -1e-9)
    extreme = pts[:, 1].max() if side > 0 else pts[:, 1].min()
    assert extreme == pytest.approx(side, abs=1e-3)


def test_polyline2d_with_bulge(tmp_path):
    def build(doc, msp):
        pl = msp.add_polyline2d([(0, 0), (4, 0)])
        pl.vertices[0].dxf.bulge = math.tan(math.radians(90) / 4)  # a quarter circle
    d = _read(_save(tmp_path, build))
    (pts, _), = flatten(d, 1e-3)
    # Chord 4, included angle 90 deg: radius 4 / (2 sin 45 deg), centre at (2, 2) (left of the chord, ccw).
    r = 4 / (2 * math.sin(math.radians(45)))
    np.testing.assert_allclose(np.hypot(pts[:, 0] - 2, pts[:, 1] - 2), r, atol=1e-5)
    assert pts[:, 1].min() < -0.8  # bows below the chord


def test_nested_scaled_rotated_inserts(tmp_path):
    def build(doc, msp):
        inner = doc.blocks.new("INNER")
        inner.add_circle((1, 0), 1)
        outer = doc.blocks.new("OUTER")
        outer.add_blockref("INNER", (10, 0), dxfattribs={"rotation": 90, "xscale": 2, "yscale": 2})
        msp.add_blockref("OUTER", (100, 0), dxfattribs={"rotation": 30, "xscale": 3, "yscale": 3})
    d = _read(_save(tmp_path, build))
    (pts, _), = flatten(d, 1e-3)
    # Inner centre (1,0) -> OUTER: (10,0) + 2 R(90)(1,0) = (10,2); radius 2.
    # -> model space: (100,0) + 3 R(30)(10,2); radius 6.
    c30, s30 = math.cos(math.radians(30)), math.sin(math.radians(30))
    centre = np.array([100 + 3 * (c30 * 10 - s30 * 2), 3 * (s30 * 10 + c30 * 2)])
    np.testing.assert_allclose(np.hypot(*(pts - centre).T), 6, atol=1e-4)


def test_non_uniform_insert_makes_an_ellipse(tmp_path):
    def build(doc, msp):
        blk = doc.blocks.new("C")
        blk.add_circle((0, 0), 1)
        msp.add_blockref("C", (5, 5), dxfattribs={"xscale": 3, "yscale": 1})
    d = _read(_save(tmp_path, build))
    (pts, _), = flatten(d, 1e-4)
    u, v = (pts[:, 0] - 5) / 3, pts[:, 1] - 5
    np.testing.assert_allclose(u**2 + v**2, 1, atol=1e-4)
    assert np.ptp(pts[:, 0]) == pytest.approx(6, abs=1e-3)


def test_undrawable_entities_listed_by_type_and_count(tmp_path):
    def build(doc, msp):
        msp.add_line((0, 0), (1, 0))
        msp.add_xline((0, 0), (1, 0))          # infinite: nothing a pen can draw
        msp.add_xline((0, 0), (0, 1))
        msp.add_ray((0, 0), (1, 1))
        msp.add_line((0, 0, 0), (1, 1, 5))  # leaves the XY plane
    with pytest.warns(DrawingWarning) as rec:
        d = read_dxf(_save(tmp_path, build))
    text = str(rec[0].message)
    assert "2 XLINE" in text and "1 RAY" in text and "1 LINE (not in the XY plane)" in text
    assert len(d.paths) == 1


def test_bad_files_refused(tmp_path):
    good = _save(tmp_path, lambda doc, msp: msp.add_circle((0, 0), 1))
    txt = good.read_text()
    cases = {"truncated.dxf": txt[: len(txt) // 2], "garbage.dxf": "hello\nworld\n", "empty.dxf": ""}
    for name, content in cases.items():
        (tmp_path / name).write_text(content)
        with pytest.raises(DrawingError):
            read_dxf(tmp_path / name)
    with pytest.raises(DrawingError, match="empty"):
        read_dxf(_save(tmp_path, lambda doc, msp: None, "nothing.dxf"))
    with pytest.raises(DrawingError, match="nothing drawable"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DrawingWarning)
            read_dxf(_save(tmp_path, lambda doc, msp: msp.add_xline((0, 0), (1, 0)), "xline.dxf"))
    with pytest.raises(DrawingError, match="cannot read"):
        read_dxf(tmp_path / "missing.dxf")


def test_strokes_joined_and_ordered():
    sq = [np.array([[0, 0], [1, 0]]), np.array([[1, 1], [1, 0]]), np.array([[0, 1], [1, 1]]), np.array([[0, 0], [0, 1]])]
    far = np.array([[10, 10], [11, 10]])
    strokes = order_strokes([(s, False) for s in [sq[2], far, sq[0], sq[3], sq[1]]], start=(0, 0))
    assert len(strokes) == 2                       # the four sides joined into one stroke, then the far one
    assert len(strokes[0]) == 5
    np.testing.assert_allclose(strokes[0][0], strokes[0][-1])
    np.testing.assert_allclose(strokes[1][0], [10, 10])


def test_arc_with_mirrored_extrusion_runs_clockwise_in_the_world(tmp_path):
    # OCS with extrusion -z: x_wcs = -x_ocs; the arc 0..90 deg about (1, 0) OCS is the arc about
    # (-1, 0) from (-3, 0) to (-1, 2), clockwise seen from +z.
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_arc((1, 0), 2, 0, 90, dxfattribs={"extrusion": (0, 0, -1)})))
    (pts, _), = flatten(d, 1e-3)
    np.testing.assert_allclose(np.hypot(pts[:, 0] + 1, pts[:, 1]), 2, atol=1e-5)
    np.testing.assert_allclose(pts[0], [-3, 0], atol=1e-9)
    np.testing.assert_allclose(pts[-1], [-1, 2], atol=1e-9)
    ang = np.unwrap(np.arctan2(pts[:, 1], pts[:, 0] + 1))
    assert np.all(np.diff(ang) < 0)


def test_rotated_partial_ellipse(tmp_path):
    # Major axis 4 along 30 deg, ratio 0.5, parameters 0 .. pi.
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_ellipse((2, 1), major_axis=(4 * c, 4 * s), ratio=0.5,
                                                                 start_param=0, end_param=math.pi)))
    (pts, _), = flatten(d, 1e-3)
    local = (pts - [2, 1]) @ np.array([[c, -s], [s, c]])      # rotate back by -30 deg
    np.testing.assert_allclose((local[:, 0] / 4) ** 2 + (local[:, 1] / 2) ** 2, 1, atol=1e-4)
    assert np.all(local[:, 1] >= -1e-9)                          # parameters 0..pi: the upper half
    np.testing.assert_allclose(local[[0, -1], 0], [4, -4], atol=1e-6)


def test_quadratic_spline_is_its_bezier(tmp_path):
    ctrl = np.array([[0, 0], [5, 10], [10, 0]], float)
    d = _read(_save(tmp_path, lambda doc, msp: msp.add_open_spline(ctrl, degree=2)))
    tol = 1e-3
    (pts, _), = flatten(d, tol)
    u = np.linspace(0, 1, 20001)[:, None]
    bez = (1 - u) ** 2 * ctrl[0] + 2 * u * (1 - u) * ctrl[1] + u**2 * ctrl[2]
    from scipy.spatial import cKDTree
    dist, _ = cKDTree(bez).query(pts)
    assert dist.max() < 1e-3                                     # every vertex on the analytic curve
    dist_mid, _ = cKDTree(bez).query(_midpoints(pts))
    assert dist_mid.max() < tol * 1.05                           # every chord within the tolerance
