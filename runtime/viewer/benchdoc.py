"""docs/viewer.md's frame times, rendered from the committed record bench/viewer.json.

``make bench-viewer`` measures (bench/viewer.py through bench/run.py) and re-renders;
``make check-docs`` fails when the section between the markers is not what the record
renders (as :mod:`fivebar.runtime.docrecords` does for the other docs):

    python -m fivebar.runtime.viewer.benchdoc --write    # after make bench-viewer
    python -m fivebar.runtime.viewer.benchdoc --check    # make check-docs
"""
from __future__ import annotations

import json
from pathlib import Path

from ..docblock import splice, write_or_check

__all__ = ["render", "check", "write", "main", "RECORD", "DOC", "BEGIN", "END", "KIND_LABELS"]

ROOT = Path(__file__).resolve().parents[2]
RECORD = ROOT / "bench" / "viewer.json"
DOC = ROOT / "docs" / "viewer.md"
BEGIN = "<!-- frame times: rendered from bench/viewer.json by `make bench-viewer`; do not edit by hand -->"
END = "<!-- end of the frame times -->"

#: The table's rows: bench/viewer.py's kinds, what each is.
KIND_LABELS = {
    "drag": "dragging the tool (400 moves, inverse kinematics each)",
    "slider": "a ψ11 slider step (100)",
    "zoom": "wheel zoom (60 steps), then the layers drawn afresh",
    "pan": "shift-drag pan (100 moves), then the same",
    "run_selection": "selecting each run (the 20,001-sample drawing first)",
    "playback": "playing the drawing at ×1 for 2 s",
    "mode_switch_cold": "a mode switch with no map cached (coarse map, then finer)",
    "mode_switch": "mode switches through all 8 modes, twice (maps cached)",
}


def _ms(summary: dict) -> str:
    if not summary.get("n"):
        return "–"
    return f"{summary['p95_ms']:.1f} / {summary['max_ms']:.1f}"


def render(record: dict) -> str:
    """The frame-times section of docs/viewer.md, markers included."""
    r = record["results"]["viewer_frames"]
    cores = record.get("machine", {}).get("cores", "?")
    kinds = r["kinds"]
    rows = []
    for name, label in KIND_LABELS.items():
        k = kinds[name]
        frames = k["frames"] if name != "playback" else k["playback_frames"]
        rows.append(f"| {label} | {_ms(frames)} | {_ms(k['main_thread_tasks_cpu'])} | {_ms(k['main_thread_tasks'])} | "
                    f"{k['load_average']:.1f} |")
    cold, sel, play = kinds["mode_switch_cold"], kinds["run_selection"], kinds["playback"]
    page = max((kinds[n]["frames"] if n != "playback" else kinds[n]["playback_frames"])["max_ms"] for n in KIND_LABELS)
    cpu = max(kinds[n]["main_thread_tasks_cpu"]["max_ms"] for n in KIND_LABELS)
    wall = max(kinds[n]["main_thread_tasks"]["max_ms"] for n in KIND_LABELS)
    target = r["target_frame_ms"]
    load = r["load_average"]
    return f"""{BEGIN}
Headless Chromium (software rendering, `--disable-gpu`) on a shared {cores}-core machine, load
average {load['start']:.1f} at the start of the recorded run, {load['end']:.1f} at its end (each row gives its
own). Two measures, as 95th percentile / maximum in ms: **page frame** -- the page's work for
each frame an input caused (its handlers and the frame callback; for playback, every frame),
wall time; **main-thread task** -- every task of the page's main thread during the
interaction, from Chromium's trace (script, style, layout, paint, the commit to the
compositor, the background slices), as the thread's CPU time and as wall time. Wall time
also counts the time the thread waited for a core, which is what a loaded machine adds.

| interaction | page frame | main-thread task, CPU | main-thread task, wall | load |
|---|---:|---:|---:|---:|
{chr(10).join(rows)}

- The longest: page frame {page:.1f} ms, main-thread task {cpu:.1f} ms of CPU, {wall:.1f} ms wall
  (target {target:g} ms: {"met" if page <= target else "not met"} by the page frames at this load).
- A mode switch with nothing cached: a coarse map of the new mode after {cold['to_first_map_ms']:.0f} ms, the
  finest after {cold['to_finest_map_ms']:.0f} ms, computed in background slices of
  {cold['background_slices']['median_ms']:.1f} ms median, {cold['background_slices']['max_ms']:.1f} ms longest (wall). After the page has
  loaded, the maps of all eight modes are ready {r['maps_ahead']['all_modes_ready_s_after_open']:.1f} s later.
- The {sel['largest_samples']:,}-sample drawing is drawn with {sel['largest_drawn_vertices']:,} vertices at the fitted view.
  Playback: {play['rate']}.
- The bench's page ({r['page_bytes'] / 1e6:.2f} MB: three 3 s runs and a 20 s drawing) loads in {r['load_s']:.1f} s;
  with the 3 s log alone it is {r['page_bytes_3s_log_only'] / 1e6:.2f} MB (the limit: 2 MB).
{END}"""


def check() -> list[str]:
    """What is stale (empty: docs/viewer.md quotes what bench/viewer.json holds)."""
    if not RECORD.exists():
        return ["bench/viewer.json is missing (make bench-viewer)"]
    record = json.loads(RECORD.read_text(encoding="utf-8"))
    if render(record) not in DOC.read_text(encoding="utf-8"):
        return ["docs/viewer.md: the frame times are not what bench/viewer.json renders"]
    return []


def write() -> Path:
    record = json.loads(RECORD.read_text(encoding="utf-8"))
    DOC.write_text(splice(DOC.read_text(encoding="utf-8"), BEGIN, END, render(record), "docs/viewer.md"), encoding="utf-8")
    return DOC


def main(argv=None) -> int:
    return write_or_check(argv, "python -m fivebar.runtime.viewer.benchdoc", __doc__.split("\n\n")[0],
                          lambda: [write()], check,
                          "run `make bench-viewer`, or python -m fivebar.runtime.viewer.benchdoc --write",
                          "docs/viewer.md (frame times)")


if __name__ == "__main__":
    raise SystemExit(main())
