"""Write the example DXF drawings of examples/drawings/ with ezdxf (run from the repo root).

    python examples/make_drawings.py [OUT_DIR]

- ``square.dxf``: a 40 mm square of four LINEs (the smallest test of the pipeline);
- ``flower.dxf``: a circle, six petal ARCs, an LWPOLYLINE stem with bulges (the demo one);
- ``house.dxf``: a house from a nested block (window block inside a wall block,
  inserted scaled and rotated), a SPLINE smoke, an ELLIPSE door knob, a POLYLINE roof, a
  TEXT label and a HATCH (these two are not drawn and are reported).

All in millimetres ($INSUNITS = 4). The files are reproducible (ezdxf's fixed meta data:
no time stamps or random GUIDs), so re-running the script changes nothing.
"""
import math
import sys
from pathlib import Path

try:
    import ezdxf
except ModuleNotFoundError as exc:  # a Python without the project's dependencies: say how to run it
    sys.exit(f"examples/make_drawings.py: {exc}; run it with the project's venv, from the repository root: `make venv`, then `.venv/bin/python examples/make_drawings.py` (or `. .venv/bin/activate` first)")


def _new():
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = 4  # millimetres
    return doc, doc.modelspace()


def square(path):
    doc, msp = _new()
    pts = [(0, 0), (40, 0), (40, 40), (0, 40)]
    for a, b in zip(pts, pts[1:] + pts[:1]):
        msp.add_line(a, b)
    doc.saveas(path)


def flower(path):
    doc, msp = _new()
    msp.add_circle((0, 0), 6)
    for k in range(6):
        a = k * 60
        c = (12 * math.cos(math.radians(a)), 12 * math.sin(math.radians(a)))
        msp.add_arc(c, 6, a - 90, a + 90)  # the outer half of each petal (counter-clockwise)
    # The stem: bulge -0.3 bows it to the right, then a leaf of two bulged segments.
    msp.add_lwpolyline([(0, -18, -0.3), (0, -40, 0.0)], format="xyb")
    msp.add_lwpolyline([(0, -30, 0.6), (10, -26, 0.6), (0, -30, 0)], format="xyb")
    doc.saveas(path)


def house(path):
    doc, msp = _new()
    window = doc.blocks.new("WINDOW")
    window.add_lwpolyline([(0, 0), (8, 0), (8, 8), (0, 8)], close=True)
    window.add_line((4, 0), (4, 8))
    wall = doc.blocks.new("WALL")
    wall.add_lwpolyline([(0, 0), (40, 0), (40, 30), (0, 30)], close=True)
    wall.add_blockref("WINDOW", (6, 14))
    wall.add_blockref("WINDOW", (30, 14), dxfattribs={"xscale": 0.5, "yscale": 0.5, "rotation": 90})
    msp.add_blockref("WALL", (0, 0))
    msp.add_polyline2d([(0, 30), (20, 45), (40, 30)])
    msp.add_lwpolyline([(16, 0), (16, 12), (24, 12), (24, 0)])
    msp.add_ellipse((22, 6), major_axis=(1.0, 0), ratio=0.6)
    msp.add_spline([(32, 38), (34, 46), (31, 52), (35, 58)])
    msp.add_text("HOUSE", dxfattribs={"height": 3}).set_placement((0, -6))
    hatch = msp.add_hatch()
    hatch.paths.add_polyline_path([(16, 0), (24, 0), (24, 12), (16, 12)], is_closed=True)
    doc.saveas(path)


def main(out="examples/drawings"):
    ezdxf.options.write_fixed_meta_data_for_testing = True  # no time stamps, fixed GUIDs: reproducible files
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for fn in (square, flower, house):
        fn(out / f"{fn.__name__}.dxf")
        print(f"wrote {out / (fn.__name__ + '.dxf')}")


if __name__ == "__main__":
    main(*sys.argv[1:])
