"""The closed loop's C interface: one field list, a few arguments per call, layout checked at load."""
import ctypes
import re
from importlib import resources
from pathlib import Path

import pytest

from fivebar.generated import loop_abi as ABI
from fivebar.runtime import engine
from fivebar.runtime.errors import BackendError

GENERATED = Path(str(resources.files("fivebar.generated")))


def _entry_points(source: str) -> dict:
    """Every non-static function defined at file scope in a generated loop: name -> argument count."""
    found = {}
    for m in re.finditer(r"^(?:long|void|int|double|const char \*)\s+(fivebar_\w+)\(([^)]*)\)\s*\{", source, re.M):
        args = m.group(2).strip()
        found[m.group(1)] = 0 if args in ("", "void") else args.count(",") + 1
    return found


@pytest.mark.parametrize("variant", ["physical", "thesis"])
def test_no_loop_entry_point_takes_more_than_five_arguments(variant):
    """The closed-loop calls (ideal, rig step, rig run, lanes) take struct pointers; only the model's
    batch kernel forward_dynamics_lanes keeps the model functions' flat convention (n, arrays, p, modes)."""
    found = _entry_points((GENERATED / f"{variant}_loop.c").read_text())
    prefix = f"fivebar_{variant}_"
    for name in ABI.ENTRY_POINTS:
        assert prefix + name in found
    loop = {k: v for k, v in found.items() if k not in (prefix + "forward_dynamics_lanes", prefix + "forward_dynamics_lanes_beyond")}
    assert max(loop.values()) <= 5, loop
    assert ABI.WIDEST_ENTRY_POINT == max(found[prefix + n] for n in ABI.ENTRY_POINTS)


def test_the_library_reports_the_declared_layout(robot):
    lib, prefix = robot._backend._lib, "fivebar_physical"
    engine.check_layout(lib, prefix)  # no error
    fn = getattr(lib, f"{prefix}_loop_layout")
    buf = (ctypes.c_long * ABI.N_LAYOUT)()
    assert fn(buf, ABI.N_LAYOUT) == ABI.N_LAYOUT
    # Independent of the declaration: the rig config's limits are 4 doubles, after an int (padded).
    cfg = ABI.RigConfig
    assert cfg.limits.size == 32 and cfg.limits.offset % 8 == 0
    assert list(buf) == ABI.layout()


def test_a_declaration_with_two_fields_swapped_is_refused_at_load(robot, monkeypatch):
    """The Python side declares drive (int) and N (double) in the other order: a load error naming
    the first field that moved, not a run with a wrong argument."""
    fields = list(ABI.RigConfig._fields_)
    i, j = [k for k, (name, _) in enumerate(fields) if name in ("drive", "N")]
    fields[i], fields[j] = fields[j], fields[i]
    swapped = type("RigConfig", (ctypes.Structure,), {"_fields_": fields})
    monkeypatch.setitem(ABI.STRUCTS, "rig_config", swapped)
    with pytest.raises(BackendError, match=r"rig_config\.(drive|N): library \d+, declared \d+"):
        engine.check_layout(robot._backend._lib, "fivebar_physical")


def test_a_declaration_with_a_field_missing_is_refused(robot, monkeypatch):
    shorter = type("RunLog", (ctypes.Structure,), {"_fields_": list(ABI.RunLog._fields_)[:-1]})
    monkeypatch.setitem(ABI.STRUCTS, "run_log", shorter)
    with pytest.raises(BackendError, match="does not declare every field"):
        engine.check_layout(robot._backend._lib, "fivebar_physical")
