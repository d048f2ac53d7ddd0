"""`fivebar draw` on DXF files made by CAD programs (examples/drawings/real/SOURCES.json).

    make drawing-real           # = python bench/drawing_real.py  -> bench/drawing_real.json
    python bench/drawing_real.py [--out FILE] [--controller pid+ff|none] [--only NAME ...]
                                 [--clones CLONES_DIR]

The files are committed gzipped beside SOURCES.json (with their repository's licence);
each is unpacked into a temporary folder, its sha256 checked against SOURCES.json, and
drawn: read, order, fit, plan (and streamed through the emulated board unless
``--controller none``). ``--clones`` reads them instead from git clones, one per
repository as OWNER+NAME (e.g. mozman+ezdxf), at the listed commit (``git show
COMMIT:PATH``). The record lists per file what was drawn, what was left out (and why), the
fit, the planned duration, the tracking errors and the wall times, and the machine's load.
"""
from __future__ import annotations

import argparse
import gzip
import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


REAL = ROOT / "examples" / "drawings" / "real"


def _file_bytes(entry, repo, clones):
    """The bytes of one listed file: from its committed .gz, or from a clone at the commit."""
    if clones is None:
        data = gzip.decompress((REAL / entry["file"]).read_bytes())
    else:
        git = Path(clones) / entry["repo"].replace("/", "+")
        git = git / "repo" if (git / "repo").exists() else git
        data = subprocess.run(["git", "-C", str(git), "show", f"{repo['commit']}:{entry['path']}"],
                              capture_output=True, check=True).stdout
    if "sha256" in entry and hashlib.sha256(data).hexdigest() != entry["sha256"]:
        raise SystemExit(f"{entry['path']}: sha256 differs from SOURCES.json")
    return data


def run(clones=None, controller="pid+ff", only=None):
    from fivebar.runtime.drawing import draw
    from fivebar.runtime.drawing.dxf import DrawingError, DrawingWarning
    sources = json.loads((REAL / "SOURCES.json").read_text())
    load_at_start = os.getloadavg()[0]
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        for entry in sources["files"]:
            repo = sources["repositories"][entry["repo"]]
            name = Path(entry["path"]).name
            if only and name not in only:
                continue
            data = _file_bytes(entry, repo, clones)
            path = Path(tmp) / name
            path.write_bytes(data)
            row = {"file": entry["path"], "repo": entry["repo"], "bytes": len(data)}
            t0 = time.perf_counter()
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", DrawingWarning)
                try:
                    r = draw(path, controller=None if controller == "none" else controller, gif=False)
                    s = r.summary
                    row.update(ok=True, strokes=s["strokes"], curves=s["ordering"]["curves"],
                               scale_m_per_unit=s["transform"]["scale"],
                               rotation_deg=round(float(s["transform"]["rotation_rad"]) * 57.29577951308232, 1),
                               duration_s=s["duration_s"], ink_m=s["path_length_m"],
                               travel_file_order_m=s["ordering"]["travel_file_order_m"],
                               travel_planned_m=s["ordering"]["travel_planned_m"],
                               max_tracking_error_mm=s["max_tracking_error_mm"],
                               rms_tracking_error_mm=s["rms_tracking_error_mm"], not_drawn=s["not_drawn"],
                               layers_not_drawn=s["layers_not_drawn"], outliers=s["outliers_not_drawn"],
                               insunits=s["insunits"], hints=s["hints"])
                except DrawingError as exc:
                    row.update(ok=False, refused=str(exc).replace(str(path), name))
                except Exception as exc:  # noqa: BLE001 - a bug: recorded, the other files still run
                    row.update(ok=False, crashed=f"{type(exc).__name__}: {exc}")
            row["warnings"] = [str(w.message).replace(str(path), name) for w in caught]
            row["wall_s"] = round(time.perf_counter() - t0, 2)
            print(json.dumps({k: row.get(k) for k in ("file", "ok", "strokes", "max_tracking_error_mm",
                                                           "rms_tracking_error_mm", "wall_s", "refused", "crashed")}), flush=True)
            results.append(row)
    traced = [r for r in results if r.get("ok") and r.get("max_tracking_error_mm") is not None]
    summary = {"files": len(results), "drawn": sum(1 for r in results if r.get("ok")),
               "refused": sum(1 for r in results if r.get("refused")),
               "crashed": sum(1 for r in results if r.get("crashed"))}
    if traced:
        summary.update(worst_max_tracking_error_mm=max(r["max_tracking_error_mm"] for r in traced),
                       worst_rms_tracking_error_mm=max(r["rms_tracking_error_mm"] for r in traced),
                       all_within_1_mm_max_and_0_3_mm_rms=all(r["max_tracking_error_mm"] <= 1.0
                                                              and r["rms_tracking_error_mm"] <= 0.3 for r in traced))
    return {"controller": controller, "machine": {"cores": os.cpu_count(), "load_average_at_start": load_at_start,
                                                  "load_average_at_end": os.getloadavg()[0]},
            "wall_s": round(sum(r["wall_s"] for r in results), 1), "summary": summary, "results": results}


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--clones", help="read the files from git clones in this folder (OWNER+NAME each)")
    ap.add_argument("--out", default=str(ROOT / "bench" / "drawing_real.json"))
    ap.add_argument("--controller", default="pid+ff")
    ap.add_argument("--only", nargs="*")
    a = ap.parse_args()
    rec = run(a.clones, a.controller, a.only)
    Path(a.out).write_text(json.dumps(rec, indent=1) + "\n")
    sys.exit(0)
