"""The real DXF files (examples/drawings/real, made by CAD programs; bench/drawing_real.py):
committed gzipped, each the listed repository's bytes (sha256), with the licence beside them."""
import gzip
import hashlib
import json
from pathlib import Path

import pytest

REAL = Path(__file__).resolve().parents[1] / "examples" / "drawings" / "real"


def test_every_listed_file_is_committed_with_its_hash_and_licence():
    sources = json.loads((REAL / "SOURCES.json").read_text())
    for repo in sources["repositories"].values():
        assert "MIT" in (REAL / repo["licence_file"]).read_text()
    assert len(sources["files"]) >= 15
    for entry in sources["files"]:
        data = gzip.decompress((REAL / entry["file"]).read_bytes())
        assert len(data) == entry["bytes"] and hashlib.sha256(data).hexdigest() == entry["sha256"], entry["path"]


def _unpacked(name, tmp_path):
    path = tmp_path / name[:-3]
    path.write_bytes(gzip.decompress((REAL / name).read_bytes()))
    return path


def test_a_small_real_file_is_read(tmp_path):
    from fivebar.runtime.drawing import read_dxf
    drawing = read_dxf(_unpacked("AC1003_LINE_Example.dxf.gz", tmp_path))
    assert len(drawing.paths) >= 3 and drawing.extent > 0


def test_a_real_file_with_nothing_in_the_plane_is_refused_in_one_line(tmp_path):
    from fivebar.runtime import Robot
    from fivebar.runtime.drawing import DrawingError, prepare
    with pytest.raises(DrawingError, match=r"nothing drawable in the XY plane \(found 1 POLYLINE"):
        prepare(_unpacked("cc_dxflib.dxf.gz", tmp_path), Robot.default())
