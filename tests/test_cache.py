"""The compile cache verifies before it loads (issue 7): damaged, foreign or other-variant
libraries are rebuilt, never loaded; unusable caches fall back or fail by name."""
import json
import os
import stat
import subprocess
import sys
import warnings

import numpy as np
import pytest

from fivebar.runtime import Robot
from fivebar.runtime import backend as backend_mod
from fivebar.runtime.errors import BackendError, StaleGeneratedCodeError

Q = np.radians([120.0, 60.0])


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """Both variants' libraries and sidecars, as the session's compile cache holds them (each
    compile takes seconds; the suite builds them once, tests/conftest.py); tests start from
    copies of this folder."""
    import shutil
    root = tmp_path_factory.mktemp("built")
    for model in ("physical", "thesis"):
        lib = backend_mod.compile_library(model)
        for path in (lib, lib.with_suffix(".json")):
            shutil.copy2(path, root / path.name)
    return root


@pytest.fixture
def fresh(monkeypatch, tmp_path, built):
    import shutil
    cache = tmp_path / "cache"
    shutil.copytree(built, cache)
    monkeypatch.setenv("FIVEBAR_CACHE_DIR", str(cache))
    monkeypatch.setattr(backend_mod, "_C_BACKENDS", {})
    monkeypatch.setattr(backend_mod, "_private_cache", None)
    return cache


def _run_fresh_process(cache, code="from fivebar.runtime import Robot; import numpy as np; "
                                   "r = Robot.default(backend='c'); print(r.tool_position(np.radians([120.0, 60.0])))"):
    env = dict(os.environ, FIVEBAR_CACHE_DIR=str(cache))
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)


def test_library_is_built_with_a_sidecar_and_readable_by_everyone(fresh):
    lib = backend_mod.compile_library("physical")
    meta = json.loads(lib.with_suffix(".json").read_text())
    assert meta["model"] == "physical" and meta["sha256"] == backend_mod._file_sha256(lib)
    assert "-O3" in meta["flags"] and meta["compiler"]
    for path in (lib, lib.with_suffix(".json")):
        mode = stat.S_IMODE(path.stat().st_mode)
        assert mode & stat.S_IROTH and mode & stat.S_IRGRP, oct(mode)
    assert not [p for p in fresh.iterdir() if p.name.startswith(".")]  # no temporary left behind


def test_a_damaged_library_is_rebuilt_not_loaded(fresh):
    lib = backend_mod.compile_library("physical")
    good = lib.read_bytes()
    key = json.loads(lib.with_suffix(".json").read_text())["key"]
    for damage in ("truncate", "garbage"):
        lib.write_bytes(good[: len(good) // 3] if damage == "truncate" else os.urandom(4096))
        assert not backend_mod._verified(lib, lib.with_suffix(".json"), key)
        proc = _run_fresh_process(fresh)  # a separate process: a truncated .so would kill it with SIGBUS
        assert proc.returncode == 0, proc.stderr
        assert backend_mod._verified(lib, lib.with_suffix(".json"), key)  # rebuilt, whole


def test_the_other_variants_library_under_this_name_is_rebuilt(fresh):
    mine = backend_mod.compile_library("physical")
    other = backend_mod.compile_library("thesis")
    mine.write_bytes(other.read_bytes())  # the sidecar still names the physical build
    again = backend_mod.compile_library("physical")
    assert again == mine and backend_mod._file_sha256(mine) != backend_mod._file_sha256(other)
    assert backend_mod.CBackend("physical").function("tool_position")  # loads and binds


def test_a_foreign_library_with_a_forged_sidecar_is_refused(fresh):
    lib = backend_mod.compile_library("physical")
    other = backend_mod.compile_library("thesis")
    lib.write_bytes(other.read_bytes())
    meta = json.loads(lib.with_suffix(".json").read_text())
    meta["sha256"] = backend_mod._file_sha256(lib)  # forged: the bytes "match"
    lib.with_suffix(".json").write_text(json.dumps(meta))
    with pytest.raises(BackendError, match="built from other sources|cannot be used"):
        backend_mod.CBackend("physical")


def test_cache_that_is_a_file_falls_back_for_auto_and_fails_by_name_for_c(monkeypatch, tmp_path):
    """(Also the unwritable case: a cache folder under a file cannot be created, even by root.)"""
    bad = tmp_path / "not-a-dir"
    bad.write_text("x")
    monkeypatch.setenv("FIVEBAR_CACHE_DIR", str(bad))
    monkeypatch.setattr(backend_mod, "_C_BACKENDS", {})
    monkeypatch.setattr(backend_mod, "_private_cache", None)
    with pytest.raises(BackendError, match="FIVEBAR_CACHE_DIR"):
        Robot.default(backend="c")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        robot = Robot.default(backend="auto")
    assert robot.backend == "c"  # compiled into the private temporary cache
    assert any("private temporary cache" in str(w.message) for w in caught)
    assert np.allclose(robot.tool_position(Q), Robot.default(backend="numpy").tool_position(Q), atol=1e-14)


def test_a_hand_edited_generated_c_file_is_refused_and_auto_falls_back(monkeypatch, fresh):
    real = backend_mod.verify_generated

    def edited(name, *args, **kwargs):
        if name == "physical_model.c":
            raise StaleGeneratedCodeError("generated/physical_model.c differs from what `make regenerate` wrote")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(backend_mod, "verify_generated", edited)
    with pytest.raises(StaleGeneratedCodeError, match="differs"):
        Robot.default(backend="c")
    monkeypatch.setattr(backend_mod, "_warned_fallback", False)
    with pytest.warns(RuntimeWarning, match="using NumPy"):
        assert Robot.default(backend="auto").backend == "numpy"


def test_a_hand_edit_of_the_real_generated_file_is_detected(tmp_path):
    """verify_generated on a copy of generated/ with one byte changed in the C source."""
    import shutil

    from fivebar.runtime import provenance
    src = backend_mod.library_sources("physical")[0].parent
    copy = tmp_path / "generated"
    shutil.copytree(src, copy, ignore=shutil.ignore_patterns("__pycache__", "matlab"))
    provenance.verify_generated("physical_loop.c", copy)
    text = (copy / "physical_model.c").read_text()
    (copy / "physical_model.c").write_text(text.replace("sqrt(", "sqrt(1.0000001*", 1))
    with pytest.raises(StaleGeneratedCodeError, match="make regenerate"):
        provenance.verify_generated("physical_model.c", copy)


_SINGLE = ("from fivebar.runtime import Robot; r = Robot.default(backend='c'); "
           "r.forward_dynamics([2.0, 1.0], [0.0, 0.0], [0.0, 0.0]); print(type(r._fc_forward_dynamics).__name__)")


def test_the_single_call_extension_is_cached_verified_and_rebuilt_when_damaged(fresh):
    """runtime/single_call.py's extension sits in the cache with a sidecar like the library;
    a damaged one is rebuilt (in a fresh process), never imported."""
    proc = _run_fresh_process(fresh, _SINGLE)
    assert proc.returncode == 0 and proc.stdout.strip() == "builtin_function_or_method", proc.stderr
    (ext,) = [p for p in fresh.glob("_fivebar_fc_physical_*") if p.suffix == ".so"]
    key = json.loads(ext.with_suffix(".json").read_text())["key"]
    assert backend_mod._verified(ext, ext.with_suffix(".json"), key)
    ext.write_bytes(ext.read_bytes()[:1000])
    proc = _run_fresh_process(fresh, _SINGLE)
    assert proc.returncode == 0 and proc.stdout.strip() == "builtin_function_or_method", proc.stderr
    assert "building the single-call C entry point" in proc.stderr  # it says it compiles
    assert backend_mod._verified(ext, ext.with_suffix(".json"), key)
