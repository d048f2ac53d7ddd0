"""The drawing's measured numbers in the README, rendered from their committed records.

``bench/drawing_real.json`` (``make drawing-real``: the real DXF files drawn on the emulated
rig) and the ``drawing`` entry of ``bench/results.json`` (``make bench-record``: the ordering
of the 31,751-line sheet, the 3-minute stream through the board) give the README's drawing
paragraph between its markers; ``make check-docs`` fails when the text is not what they
render.

    python -m fivebar.runtime.drawing.recorddoc --write
    python -m fivebar.runtime.drawing.recorddoc --check
"""
from __future__ import annotations

import json
import textwrap
from pathlib import Path

from ..docblock import splice, write_or_check, wrapped

__all__ = ["render", "check", "write", "main"]

ROOT = Path(__file__).resolve().parents[2]
REAL = ROOT / "bench" / "drawing_real.json"
BENCH = ROOT / "bench" / "results.json"
README = ROOT / "README.md"
BEGIN = "<!-- drawing numbers: rendered from bench/drawing_real.json and bench/results.json; do not edit by hand -->"
END = "<!-- end of the drawing numbers -->"


def _load(x) -> str:
    return f"{float(x):.1f}"


def render(real: dict, bench: dict) -> str:
    """The README's paragraph (without the markers) from the two records' contents."""
    s, m = real["summary"], real["machine"]
    d = bench["results"]["drawing"]
    o, ls = d["ordering"], d["long_stream"]
    return textwrap.fill(" ".join((
        f"The {s['files']} real DXF files of `examples/drawings/real` (made by CAD programs; from mozman/ezdxf,\n"
        f"MIT, committed gzipped with their sources): {s['drawn']} drawn on the emulated rig within "
        f"{s['worst_max_tracking_error_mm']:.2f} mm\n(RMS {s['worst_rms_tracking_error_mm']:.2f} mm) of the drawing, "
        f"text included, {s['refused']} refused with one line (`make\ndrawing-real`, `bench/drawing_real.json`, "
        f"load {_load(m['load_average_at_start'])}–{_load(m['load_average_at_end'])} on {m['cores']} cores). "
        f"The stroke order is bounded by work, not time:\nthe same every run (the {o['lines']:,}-line sheet of "
        f"`bench/drawing.py` in {o['order_wall_s']:.1f} s at load {_load(d['load_average_at_start'])}). "
        "Per sample the client runs only the board calls and the generated PID (the\n"
        "feedforward is computed in batch per chunk); with a streamed plan and the trace written to\n"
        f"a file, {ls['robot_time_s'] / 60:.0f} minutes of robot time go through the emulated board in lockstep "
        f"{ls['speedup_over_real_time']:.0f}× faster than\nreal time, with a peak memory "
        f"{ls['peak_growth_3_min_minus_30_s_MB']:.2f} MB above a 30 s run's (`make bench-record`, entry `drawing`).").split()), 92)


def _records() -> tuple[dict, dict]:
    return (json.loads(REAL.read_text(encoding="utf-8")), json.loads(BENCH.read_text(encoding="utf-8")))


def _rendered() -> tuple[str, str]:
    text = README.read_text(encoding="utf-8")
    return text, splice(text, BEGIN, END, wrapped(BEGIN, render(*_records()), END), "README.md")


def check() -> list[str]:
    """What is stale: README's drawing paragraph differs from what the records render."""
    old, new = _rendered()
    return [] if old == new else ["README.md: the drawing numbers are not what bench/drawing_real.json and "
                                  "bench/results.json render"]


def write() -> Path:
    README.write_text(_rendered()[1], encoding="utf-8")
    return README


def main(argv=None) -> int:
    return write_or_check(argv, "python -m fivebar.runtime.drawing.recorddoc", __doc__.split("\n\n")[0],
                          lambda: [write()], check, "run `python -m fivebar.runtime.drawing.recorddoc --write`",
                          "README.md (drawing numbers)")


if __name__ == "__main__":
    raise SystemExit(main())
