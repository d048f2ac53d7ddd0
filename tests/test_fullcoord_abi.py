"""The full-coordinate loop's C interface (issue 15's rule): its structs come from the one field
list (derive/loop_abi.py FULLCOORD_STRUCTS), its simulate takes two struct pointers, and a
declaration that differs from the compiled layout is refused when the library is loaded."""
import ctypes
import re
from importlib import resources
from pathlib import Path

import pytest

from fivebar.generated import fullcoord_abi as ABI
from fivebar.runtime import engine, fullcoord
from fivebar.runtime.errors import BackendError

GENERATED = Path(str(resources.files("fivebar.generated")))


def _entry_points(source: str) -> dict:
    """Every non-static function defined at file scope: name -> argument count."""
    found = {}
    for m in re.finditer(r"^(?:long|void|int|double|const char \*)\s+(fivebar_\w+)\(([^)]*)\)\s*\{", source, re.M):
        args = m.group(2).strip()
        found[m.group(1)] = 0 if args in ("", "void") else args.count(",") + 1
    return found


@pytest.fixture
def fresh_library():
    """_library loads (and checks) anew inside the test and again after it."""
    fullcoord._library.cache_clear()
    yield
    fullcoord._library.cache_clear()


@pytest.mark.parametrize("variant", ["physical", "thesis"])
def test_no_fullcoord_entry_point_takes_more_than_four_arguments(variant):
    found = _entry_points((GENERATED / f"{variant}_fullcoord_loop.c").read_text())
    prefix = f"fivebar_{variant}_fullcoord_"
    assert found[prefix + "simulate"] == 2 == ABI.WIDEST_ENTRY_POINT
    assert prefix + "loop_layout" in found
    assert max(found.values()) <= 4, found  # loop_sincos(n, x, s, c), the tests' window on the loop's trig


def test_the_library_reports_the_declared_layout():
    lib = fullcoord._library("physical", True).library
    engine.check_layout(lib, "fivebar_physical_fullcoord", ABI)  # no error
    buf = (ctypes.c_long * ABI.N_LAYOUT)()
    assert lib.fivebar_physical_fullcoord_loop_layout(buf, ABI.N_LAYOUT) == ABI.N_LAYOUT
    assert list(buf) == ABI.layout()
    # Independent of the declaration (LP64): a long, two ints, then dt on its 8-byte boundary.
    cfg = ABI.SimConfig
    assert (cfg.n_runs.offset, cfg.lanes.offset, cfg.rig.offset, cfg.dt.offset) == (0, 8, 12, 16)
    # The drive's constants are named fields, not a 7-array: thesis ... R follow max_newton (int, padded).
    assert [f for f, _ in cfg._fields_][-8:] == ["thesis", "N", "ktt", "amp_gain", "amp_limit", "kt", "R", "max_cross"]


def test_a_declaration_with_two_fields_swapped_is_refused_at_load(monkeypatch, fresh_library):
    """dt (double) and steps (long) in the other order on the Python side -- the same size, so the
    struct's size does not tell, and a positional list of 8-byte slots would not either: loading
    the library is a BackendError naming the field that moved."""
    fields = list(ABI.SimConfig._fields_)
    i, j = [k for k, (name, _) in enumerate(fields) if name in ("dt", "steps")]
    fields[i], fields[j] = fields[j], fields[i]
    monkeypatch.setitem(ABI.STRUCTS, "sim_config", type("SimConfig", (ctypes.Structure,), {"_fields_": fields}))
    with pytest.raises(BackendError, match=r"fullcoord_abi\.py \(sim_config\.dt: library 16, declared 24\)"):
        fullcoord._library("physical", True)


def test_a_declaration_with_a_field_missing_is_refused_at_load(monkeypatch, fresh_library):
    shorter = type("SimIo", (ctypes.Structure,), {"_fields_": list(ABI.SimIo._fields_)[:-1]})  # no n_cross
    monkeypatch.setitem(ABI.STRUCTS, "sim_io", shorter)
    with pytest.raises(BackendError, match=r"fullcoord_abi\.py does not declare every field.*n_cross"):
        fullcoord._library("physical", True)


def test_a_layout_with_a_field_dropped_on_both_sides_is_still_refused(monkeypatch, fresh_library):
    """The declaration's own structs altered consistently (a field gone from list and order): the
    sizes differ from the library's, so the first size or offset that moved is named."""
    fields = [f for f in ABI.SimIo._fields_ if f[0] != "hold"]
    monkeypatch.setitem(ABI.STRUCTS, "sim_io", type("SimIo", (ctypes.Structure,), {"_fields_": fields}))
    monkeypatch.setitem(ABI.FIELD_ORDER, "sim_io", tuple(f for f in ABI.FIELD_ORDER["sim_io"] if f != "hold"))
    with pytest.raises(BackendError, match=r"layout differs from generated/fullcoord_abi\.py \((sizeof sim_io|sim_io\.\w+|\d+ entries)"):
        fullcoord._library("physical", True)
