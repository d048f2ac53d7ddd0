"""Packaging: every package folder and data file of the checkout goes into the distribution.

The wheel itself is built, installed non-editable and run by .ci/wheel-check (CI); these
checks are the fast part: the discovery in setup.py against an independent walk of the
folders, and the package-data globs against the files git tracks.
"""
import importlib.util
import os
import shutil
import subprocess
import tomllib
from fnmatch import fnmatch
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _setup_module():
    spec = importlib.util.spec_from_file_location("fivebar_setup", ROOT / "setup.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # setup() runs only as __main__
    return module


def _pyproject():
    with open(ROOT / "pyproject.toml", "rb") as fh:
        return tomllib.load(fh)


def _tracked(folder):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    out = subprocess.run(["git", "ls-files", "-z", "--", folder], cwd=ROOT, capture_output=True, check=True).stdout
    return [ROOT / p for p in out.decode().split("\0") if p]


def test_every_folder_below_a_package_root_is_a_package():
    setup = _setup_module()
    expected = set()
    for package, folder in setup.PACKAGE_ROOTS.items():
        for dirpath, dirnames, _ in os.walk(ROOT / folder):
            dirnames[:] = [d for d in dirnames if d != "__pycache__" and not d.endswith(".egg-info")]
            rel = Path(dirpath).relative_to(ROOT / folder).parts
            expected.add(".".join((package, *rel)))
    found = set(setup.discover_packages())
    assert found == expected
    assert "fivebar.derive.appendix" in found  # the one the hand-written list left out


def test_discovery_picks_up_new_subpackages_and_data_folders(tmp_path):
    setup = _setup_module()
    for folder in setup.PACKAGE_ROOTS.values():
        (tmp_path / folder).mkdir()
    (tmp_path / "runtime" / "quarc").mkdir()
    (tmp_path / "runtime" / "quarc" / "__init__.py").write_text("")
    (tmp_path / "generated" / "matlab").mkdir()  # data only, no __init__.py
    (tmp_path / "generated" / "matlab" / "physical_gamma.m").write_text("")
    (tmp_path / "runtime" / "__pycache__").mkdir()
    found = setup.discover_packages(tmp_path)
    assert "fivebar.runtime.quarc" in found and "fivebar.generated.matlab" in found
    assert not any("__pycache__" in p for p in found)


def test_package_dir_maps_each_root_to_its_folder():
    setup = _setup_module()
    assert setup.PACKAGE_ROOTS == {"fivebar": "fivebar", "fivebar.derive": "derive", "fivebar.generated": "generated",
                                   "fivebar.runtime": "runtime", "fivebar.templates": "templates", "fivebar.robots": "robots"}
    assert all((ROOT / folder).is_dir() for folder in setup.PACKAGE_ROOTS.values())
    # pyproject.toml must not also list packages: that hand list is what left derive/appendix out.
    tool = _pyproject()["tool"]["setuptools"]
    assert "packages" not in tool and "package-dir" not in tool


def test_every_tracked_data_file_matches_a_package_data_glob():
    setup = _setup_module()
    globs = _pyproject()["tool"]["setuptools"]["package-data"]["*"]
    for wanted in ("*.c", "*.h", "*.md", "*.json", "*.j2", "*.toml", "*.m"):
        assert wanted in globs
    left_out = [str(p.relative_to(ROOT)) for folder in setup.PACKAGE_ROOTS.values() for p in _tracked(folder)
                if p.suffix != ".py" and not any(fnmatch(p.name, g) for g in globs)]
    assert left_out == []


def test_console_script_points_at_the_cli():
    from fivebar.runtime import cli
    assert _pyproject()["project"]["scripts"] == {"fivebar": "fivebar.runtime.cli:main"}
    assert callable(cli.main)


def test_ci_runs_the_wheel_check_and_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text()
    assert "make test" in ci and "make wheel-check" in ci
    assert ".ci/wheel-check" in (ROOT / "Makefile").read_text()
    assert os.access(ROOT / ".ci" / "wheel-check", os.X_OK)
    assert "make test" in (ROOT / "README.md").read_text(encoding="utf-8")


# --- the C side built at install (setup.py's build step, runtime/prebuilt.py) ---------------

_FIRST_USE = """
import sys
from fivebar.runtime import Robot
try:
    robot = Robot.default(backend="c")
except Exception as exc:
    print("ERROR", type(exc).__name__); sys.exit(0)
out = robot.forward_dynamics(robot.parameters.calibration_pose, [0.0, 0.0], [0.01, 0.0])
print(robot._backend.library_path)
print(type(robot._fc_forward_dynamics).__name__)
"""


def _first_use(prebuilt, cache, extra=None):
    """A fresh interpreter's first C use with no compiler on PATH and an empty cache."""
    import sys
    env = dict(os.environ, FIVEBAR_PREBUILT_DIR=str(prebuilt), FIVEBAR_CACHE_DIR=str(cache), CC="",
               PATH=str(Path(sys.executable).parent), **(extra or {}))
    env.pop("FIVEBAR_QUIET", None)
    return subprocess.run([sys.executable, "-c", _FIRST_USE], env=env, capture_output=True, text=True, timeout=120)


def test_prebuilt_artefacts_serve_a_first_use_without_a_compiler(tmp_path):
    """What `pip install .` builds: the first use loads it (no compile, no compiler needed);
    a damaged artefact is refused like a damaged cache entry."""
    from fivebar.runtime import prebuilt
    dest = tmp_path / "prebuilt"
    manifest = prebuilt.build_all(dest, models=["physical"])
    kinds = sorted(e["kind"] for e in manifest["artefacts"])
    assert kinds == ["extension", "library"], manifest
    proc = _first_use(dest, tmp_path / "cache")
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.split()
    assert lines[0] == str(dest / "physical.so"), proc.stdout + proc.stderr
    assert lines[1] == "builtin_function_or_method"  # the single-call entry point, prebuilt too
    assert "compil" not in proc.stderr and "building" not in proc.stderr, proc.stderr
    # The same file with one byte changed: refused (and with no compiler, the typed error).
    lib = dest / "physical.so"
    data = bytearray(lib.read_bytes())
    data[len(data) // 2] ^= 0xFF
    lib.write_bytes(bytes(data))
    proc = _first_use(dest, tmp_path / "cache2")
    assert proc.stdout.split()[:2] == ["ERROR", "CompilerNotFoundError"], proc.stdout + proc.stderr


def test_prebuilt_artefacts_of_other_flags_are_not_used(tmp_path):
    """A manifest entry built with other flags (or for another CPU) does not match this process."""
    import json
    from fivebar.runtime import prebuilt
    dest = tmp_path / "prebuilt"
    dest.mkdir()
    (dest / "physical.so").write_bytes(b"not a library")
    entry = {"kind": "library", "model": "physical", "file": "physical.so", "compiler": "/usr/bin/cc",
             "flags": ["-O0"], "key": "0" * 64, "sha256": prebuilt._sha256(dest / "physical.so")}
    (dest / prebuilt.MANIFEST).write_text(json.dumps({"artefacts": [entry]}))
    os.environ["FIVEBAR_PREBUILT_DIR"] = str(dest)
    try:
        from fivebar.runtime.backend import build_flags
        assert prebuilt.find_library("physical", ["-O0"]) is None  # key mismatch
        assert prebuilt.find_library("physical", build_flags()) is None  # flags mismatch
    finally:
        del os.environ["FIVEBAR_PREBUILT_DIR"]


def test_setup_builds_the_c_side_in_its_build_step():
    setup = _setup_module()
    assert issubclass(setup.BuildWithPrebuiltC, __import__("setuptools.command.build_py").command.build_py.build_py)
