"""The `fivebar` command under misuse: every user error one line on stderr, exit status 2.

Most cases run ``main([...])`` in-process; a few go through a subprocess to check the real
exit status and that no traceback is printed. Long commands (demo, fit-friction) are never
run here: their argument and output-path checks must fail before the long work starts,
which the tests make sure of by replacing the long work with a function that fails the test.
"""
import re
import json
import os
import subprocess
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from fivebar.runtime import cli, identify
from fivebar.runtime.description import default_description_path

DEFAULT_TEXT = default_description_path().read_text(encoding="utf-8")


def run(capsys, *argv):
    rc = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def user_error(capsys, fragment, *argv):
    """The command fails as a user error: status 2, nothing on stdout, one line on stderr."""
    rc, out, err = run(capsys, *argv)
    assert rc == 2, (rc, out, err)
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("fivebar"), err
    assert ": error: " in lines[0] and "Traceback" not in err
    assert fragment in lines[0], f"{fragment!r} not in {lines[0]!r}"
    return lines[0]


def _never(*args, **kwargs):
    raise AssertionError("the long work started although the arguments were bad")


@pytest.fixture
def no_long_work(monkeypatch):
    """Replace the friction fit and the demo by functions that fail the test if called."""
    import fivebar.runtime.demo as demo
    monkeypatch.setattr(identify, "fit_friction", _never)
    monkeypatch.setattr(demo, "run_demo", _never)


# --- numbers -----------------------------------------------------------------------------

@pytest.mark.parametrize("argv, fragment", [
    (("fk", "nan", "90"), "argument psi11: must be a finite number in degrees, got 'nan'"),
    (("fk", "90", "nan"), "argument psi21: must be a finite number in degrees"),
    (("fk", "NaN", "90"), "must be a finite number in degrees, got 'NaN'"),
    (("ik", "nan", "170"), "argument x: must be a finite number in millimetres, got 'nan'"),
    (("ik", "50", "nan"), "argument y: must be a finite number in millimetres"),
    (("fk", "1e400", "90"), "got '1e400' (beyond the float range)"),
    (("ik", "50", "-1e999"), "got '-1e999' (beyond the float range)"),
    (("fk", "inf", "90"), "must be a finite number in degrees, got 'inf'"),
    (("fk", "90", "-inf"), "must be a finite number in degrees, got '-inf'"),
    (("fk", "90", "-1e999"), "got '-1e999' (beyond the float range)"),
    (("fk", "abc", "90"), "argument psi11: must be a number in degrees, got 'abc'"),
    (("ik", "5O", "170"), "argument x: must be a number in millimetres, got '5O'"),
    (("fk", "1e300", "90"), "argument psi11: must be within [-720, 720] deg, got 1e300"),
    (("ik", "1e7", "0"), "argument x: must be within [-100000, 100000] mm"),
    (("fk", "90"), "the following arguments are required: psi21"),
    (("fk", "90", "90", "90"), "unrecognized arguments: 90"),
    ((), "the following arguments are required: COMMAND"),
    (("fkk", "90", "90"), "argument COMMAND: invalid choice: 'fkk'"),
    (("fk", "90", "90", "--backend", "fortran"), "argument --backend: invalid choice: 'fortran'"),
    (("fk", "90", "90", "--bogus"), "unrecognized arguments: --bogus"),
])
def test_bad_arguments(capsys, argv, fragment):
    user_error(capsys, fragment, *argv)


@pytest.mark.parametrize("model", ["nope", "../physical", "", "physical.x", "PHYSICAL"])
def test_unknown_model(capsys, model):
    user_error(capsys, f"--model {model!r} is not generated; available: physical", "fk", "90", "90", "--model", model)


# --- kinematics errors -----------------------------------------------------------------------

def test_fk_outside_the_workspace(capsys):
    user_error(capsys, "(180, 0) deg: the loop cannot close", "fk", "180", "0", "--backend", "numpy")


def test_ik_unreachable(capsys):
    user_error(capsys, "(500, 0) mm: tool point unreachable in this working mode (1, -1)", "ik", "500", "0")


def test_ik_never_reports_another_modes_solution(capsys):
    # Near the bases the solver used to return the other assembly mode's angles, whose tool
    # point is (33.7, 73.5) mm. Either the robot refuses (typed error) or the CLI's check does.
    line = user_error(capsys, "(39.0625, 0) mm:", "ik", "39.0625", "0", "--backend", "numpy")
    assert "unreachable" in line or "another mode's" in line


def test_fk_prints_table6(capsys):
    rc, out, err = run(capsys, "fk", "90", "90", "--backend", "numpy")
    assert rc == 0 and err == ""
    assert out.startswith("tool x = 79.043 mm, y = 229.317 mm")  # Table 6: (79.04, 229.32) mm


def test_ik_prints_table7(capsys):
    rc, out, err = run(capsys, "ik", "50", "170", "--backend", "numpy")
    assert rc == 0 and err == ""
    # Table 7, row 1: (127.99, 48.24, -95.92, 83.73) deg
    assert out.strip() == "psi11 = 127.991 deg, psi21 = 48.239 deg, psi12 = -95.924 deg, psi22 = 83.732 deg"


# --- description files ---------------------------------------------------------------------

def _robot_file(tmp_path, content, name="robot.toml"):
    path = tmp_path / name
    path.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8"))
    return path


@pytest.mark.parametrize("content, fragment", [
    (b"\x7fELF\x02\x01\x01\x00" + bytes(range(256)), "<file>: contains NUL bytes"),
    (DEFAULT_TEXT.encode("utf-16"), "<file>: is encoded as UTF-16"),
    (b"\xef\xbb\xbf" + DEFAULT_TEXT.encode(), "<file>: is encoded as UTF-8 with a byte-order mark"),
    (DEFAULT_TEXT.replace("# Quanser", "# Qu\u00e9nser", 1).encode("latin-1"), "<file>: is not UTF-8 text: byte 0xe9"),
    (b"", "<file>: is empty"),
    ("schema = 1\nname = [", "<file>: not valid TOML"),
    (DEFAULT_TEXT.replace("[rig]", "[Rig]"), ": Rig: unknown top-level section; did you mean `rig`?"),
    (DEFAULT_TEXT.replace("a13 = { value = 0.125,", "a13 = { value = 1e300,"), "geometry.a13: must be a link length"),
    (re.sub(r"stiction = \{ value = \[[0-9.]+", "stiction = { value = [0.30", DEFAULT_TEXT), "rig.stiction: the breakaway torque"),
])
def test_bad_robot_file(capsys, tmp_path, content, fragment):
    path = _robot_file(tmp_path, content)
    line = user_error(capsys, fragment, "info", "--robot", path)
    assert str(path) in line


def test_info_shows_limits_and_sources(capsys, tmp_path):
    path = _robot_file(tmp_path, DEFAULT_TEXT + '\n[limits]\npsi11 = { value = [0.0, 3.14159265358979], unit = "rad", source = "stops" }\n'
                                                'psi21 = { value = [-1.5707963267949, 1.5707963267949], unit = "rad", source = "assumed" }\n')
    rc, out, err = run(capsys, "info", "--robot", path, "--backend", "numpy")
    assert rc == 0 and err == ""
    assert "joint limits: psi11 [0.00, 180.00] deg, psi21 [-90.00, 90.00] deg" in out
    # each number with its value, unit and source (issue 20)
    assert re.search(r"^  limits\.psi21 +\[-1\.5708, 1\.5708\] rad +assumed$", out, flags=re.M), out
    assert re.search(r"^  geometry\.a13 +0\.125 m +Table 5 \(a13 = 125 mm\)$", out, flags=re.M), out
    assert re.search(r"^  links\.23\.mass +0\.41373 kg +Table 8 \(m23 = 413\.73 g\)$", out, flags=re.M), out
    assert re.search(r"^  rig\.viscous +\[[0-9.e-]+, [0-9.e-]+\] N\*m\*s/rad +fit to Table 15", out, flags=re.M), out
    assert "models: physical (in use), thesis" in out


def test_version(capsys):
    from importlib import metadata
    rc, out, err = run(capsys, "--version")
    assert rc == 0 and err == ""
    assert out == f"fivebar {metadata.version('fivebar-codegen')} (fivebar-codegen, Python {sys.version.split()[0]})\n"


def test_robot_is_a_directory(capsys, tmp_path):
    user_error(capsys, f"{tmp_path}: <file>: is a directory", "info", "--robot", tmp_path)


def test_robot_missing(capsys, tmp_path):
    user_error(capsys, "missing.toml: <file>: no such file", "fk", "90", "90", "--robot", tmp_path / "missing.toml")


def test_robot_is_a_device(capsys):
    user_error(capsys, "/dev/zero: <file>: is not a regular file", "info", "--robot", "/dev/zero")


# --- output paths, checked before the long work ---------------------------------------------

def test_demo_out_is_an_existing_file(capsys, tmp_path, no_long_work):
    f = tmp_path / "results"
    f.write_text("keep me")
    user_error(capsys, f"--out {f}: exists and is not a folder", "demo", "--out", f)
    assert f.read_text() == "keep me"


def test_demo_out_below_a_file(capsys, tmp_path, no_long_work):
    f = tmp_path / "file"
    f.write_text("")
    user_error(capsys, f"{f} is a file, not a folder", "demo", "--out", f / "sub" / "dir")


def test_demo_out_cannot_be_created(capsys, no_long_work):
    user_error(capsys, "--out /proc/fivebar-demo: cannot create the folder", "demo", "--out", "/proc/fivebar-demo")


def test_demo_bad_robot_fails_before_making_the_folder(capsys, tmp_path, no_long_work):
    out = tmp_path / "out"
    user_error(capsys, "is a directory", "demo", "--out", out, "--robot", tmp_path)
    assert not out.exists()


def test_demo_unknown_model_fails_before_making_the_folder(capsys, tmp_path, no_long_work):
    out = tmp_path / "out"
    user_error(capsys, "--model 'nope' is not generated", "demo", "--out", out, "--model", "nope")
    assert not out.exists()


def test_demo_passes_model_and_a_checked_folder(capsys, tmp_path, monkeypatch):
    import fivebar.runtime.demo as demo
    seen = {}

    def fake_run_demo(out, backend="auto", robot_file=None, model="physical"):
        seen.update(out=out, backend=backend, robot_file=robot_file, model=model)
        return 0

    monkeypatch.setattr(demo, "run_demo", fake_run_demo)
    out = tmp_path / "new" / "demo"
    rc, _, err = run(capsys, "demo", "--out", out, "--model", "thesis", "--backend", "numpy")
    assert rc == 0 and err == ""
    assert seen == {"out": out, "backend": "numpy", "robot_file": None, "model": "thesis"}
    assert out.is_dir()


def test_demo_model_with_an_older_run_demo(capsys, tmp_path, monkeypatch):
    import fivebar.runtime.demo as demo
    monkeypatch.setattr(demo, "run_demo", lambda out, backend="auto", robot_file=None: _never())
    user_error(capsys, "demo --model needs the newer fivebar.runtime.demo", "demo", "--out", tmp_path / "o", "--model", "thesis")


def test_fit_friction_out_in_a_missing_folder(capsys, no_long_work):
    user_error(capsys, "--out /missing/dir/x.json: the folder /missing/dir does not exist", "fit-friction",
               "--out", "/missing/dir/x.json")


def test_fit_friction_out_is_a_folder(capsys, tmp_path, no_long_work):
    user_error(capsys, f"--out {tmp_path}: is a folder; give a file name", "fit-friction", "--out", tmp_path)


def test_fit_friction_out_not_writable(capsys, no_long_work):
    user_error(capsys, "--out /proc/fit.json: cannot write in /proc", "fit-friction", "--out", "/proc/fit.json")


def test_fit_friction_out_below_a_file(capsys, tmp_path, no_long_work):
    f = tmp_path / "f"
    f.write_text("")
    user_error(capsys, f"{f} is a file, not a folder", "fit-friction", "--out", f / "x.json")


@pytest.mark.parametrize("value, fragment", [
    ("0", "argument --readout-time: must be in (0.1, 60] s"),
    ("-1", "must be in (0.1, 60] s"),
    ("1000", "must be in (0.1, 60] s (the error is averaged over the 0.1 s before it), got 1000"),
    ("nan", "argument --readout-time: must be a finite number in seconds"),
    ("soon", "argument --readout-time: must be a number in seconds, got 'soon'"),
])
def test_fit_friction_bad_readout_time(capsys, no_long_work, value, fragment):
    user_error(capsys, fragment, "fit-friction", "--readout-time", value)


def _newer_identify(monkeypatch, seen):
    """A fit_friction with the contract's newer signature that records what it was given."""
    def fit_friction(robot, measurements=None, readout_time=1.5, maxiter=15, popsize=8, seed=3, progress=True):
        seen.update(measurements=measurements, readout_time=readout_time)
        sp = (measurements or {}).get("setpoints_deg", [(90.0, 90.0)])
        return {"coulomb": np.array([0.9, 1.2]), "stiction": np.array([1.3, 2.1]), "viscous": np.array([0.04, 0.02]),
                "simulated_deg": np.zeros((len(sp), 2)), "printed_deg": np.zeros((len(sp), 2)), "rms_deg": 0.0,
                "setpoints_deg": sp, "source": (measurements or {}).get("source", "Table 15"), "seconds": 0.0}

    def read_measurements(path):
        path = Path(path)
        if not path.is_file():
            from fivebar.runtime.errors import DescriptionError
            raise DescriptionError(str(path), "file", "no such file")
        return {"setpoints_deg": [(100.0, 80.0)], "errors_deg": np.array([[0.1, -0.2]]), "source": str(path)}

    monkeypatch.setattr(identify, "fit_friction", fit_friction)
    monkeypatch.setattr(identify, "read_measurements", read_measurements, raising=False)
    monkeypatch.setattr(identify, "holdout", _never)


def test_fit_friction_measurements_and_readout_time_are_passed(capsys, tmp_path, monkeypatch):
    seen = {}
    _newer_identify(monkeypatch, seen)
    csv = tmp_path / "m.csv"
    csv.write_text("psi11_setpoint_deg,psi21_setpoint_deg,err11_deg,err21_deg\n100,80,0.1,-0.2\n")
    out = tmp_path / "fit.json"
    rc, stdout, err = run(capsys, "fit-friction", "--measurements", csv, "--readout-time", "2.5", "--out", out,
                          "--backend", "numpy")
    assert rc == 0, err
    assert seen["readout_time"] == 2.5 and seen["measurements"]["source"] == str(csv)
    assert f"friction fit ({csv})" in stdout
    assert json.loads(out.read_text())["fit"]["coulomb"] == [0.9, 1.2]


def test_fit_friction_missing_measurements_file(capsys, tmp_path, monkeypatch):
    _newer_identify(monkeypatch, {})
    user_error(capsys, "nope.csv: file: no such file", "fit-friction", "--measurements", tmp_path / "nope.csv")


def test_fit_friction_options_with_an_older_identify(capsys, monkeypatch, tmp_path):
    monkeypatch.setattr(identify, "fit_friction", lambda robot, duration=1.5, maxiter=15, popsize=8, seed=3, progress=True: _never())
    user_error(capsys, "fit-friction --measurements needs the newer fivebar.runtime.identify", "fit-friction",
               "--measurements", tmp_path / "m.csv")
    user_error(capsys, "fit-friction --readout-time needs the newer fivebar.runtime.identify", "fit-friction",
               "--readout-time", "2")


# --- errors from inside commands ----------------------------------------------------------------

def test_os_error_is_one_line(capsys, monkeypatch):
    def refuse(args):
        raise PermissionError(13, "Permission denied", "/somewhere/cache")

    monkeypatch.setattr(cli, "_robot", refuse)
    user_error(capsys, "fivebar: error: /somewhere/cache: Permission denied", "info")


def test_multi_line_error_is_folded(capsys, monkeypatch):
    from fivebar.runtime.errors import BackendError

    def fail(args):
        raise BackendError("compiling physical_model.c failed (cc ...):\nerror: one\n\nerror: two")

    monkeypatch.setattr(cli, "_robot", fail)
    user_error(capsys, "failed (cc ...): | error: one | error: two", "info")


def test_stale_generated_code_says_what_to_do_in_both_settings(capsys, monkeypatch):
    from fivebar.runtime.errors import StaleGeneratedCodeError

    def stale(args):
        raise StaleGeneratedCodeError("generated/physical_model.py was made from other sources: run `make regenerate`")

    monkeypatch.setattr(cli, "_robot", stale)
    line = user_error(capsys, "in a checkout run `make regenerate`", "info")
    assert "reinstall it (pip install --force-reinstall fivebar-codegen)" in line


def test_warnings_are_one_line(tmp_path):
    # In a real process: pytest records warnings instead of printing them.
    code = ("import sys, warnings\n"
            "from fivebar.runtime import cli\n"
            "cli.cmd_info = lambda args: warnings.warn('no C compiler:\\nusing NumPy', RuntimeWarning) or 0\n"
            "sys.exit(cli.main(['info']))\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, FIVEBAR_CACHE_DIR=str(tmp_path)))
    assert proc.returncode == 0 and proc.stderr == "fivebar: warning: no C compiler: | using NumPy\n"


def test_help(capsys):
    rc, out, err = run(capsys, "--help")
    assert rc == 0 and out.startswith("usage: fivebar") and "fit-friction" in out
    rc, out, err = run(capsys, "fk", "--help")
    assert rc == 0 and "psi11" in out


# --- optional subcommand modules ---------------------------------------------------------------

def test_optional_module_registers_its_commands(capsys, monkeypatch):
    calls = []

    def register(subparsers, common):
        p = subparsers.add_parser("draw", parents=[common], help="draw a DXF")
        p.add_argument("file")
        p.set_defaults(func=lambda args: calls.append((args.file, args.backend)) or 0)

    module = types.ModuleType("fivebar_test_drawing_cli")
    module.register = register
    monkeypatch.setitem(sys.modules, "fivebar_test_drawing_cli", module)
    monkeypatch.setattr(cli, "SUBCOMMAND_MODULES", ("fivebar_test_drawing_cli", "fivebar.runtime.not_installed.cli"))
    rc, out, err = run(capsys, "draw", "a.dxf", "--backend", "numpy")
    assert rc == 0 and calls == [("a.dxf", "numpy")]
    rc, out, _ = run(capsys, "--help")
    assert "draw a DXF" in out


def test_optional_module_missing_a_dependency(capsys, monkeypatch, tmp_path):
    (tmp_path / "fivebar_test_broken_cli.py").write_text("import fivebar_no_such_dependency\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(cli, "SUBCOMMAND_MODULES", ("fivebar_test_broken_cli",))
    rc, out, err = run(capsys, "--help")
    assert rc == 0 and "need the package 'fivebar_no_such_dependency'" in " ".join(out.split())
    rc, out, err = run(capsys, "fk", "90", "90", "--backend", "numpy")
    assert rc == 0


def test_the_default_registry_names_the_hil_drawing_identification_and_viewer_modules():
    assert cli.SUBCOMMAND_MODULES == ("fivebar.runtime.quarc.cli", "fivebar.runtime.drawing.cli",
                                      "fivebar.runtime.identification.cli", "fivebar.runtime.viewer.cli")


# --- the real process: exit status and no traceback ---------------------------------------------

@pytest.mark.parametrize("argv, fragment", [
    (["fk", "nan", "90"], "must be a finite number"),
    (["fk", "1e400", "90"], "beyond the float range"),
    (["info", "--robot", "{tmp}"], "is a directory"),
    (["demo", "--out", "{file}"], "exists and is not a folder"),
    (["fit-friction", "--out", "/missing/dir/x.json"], "does not exist"),
])
def test_subprocess_exit_status(tmp_path, argv, fragment):
    f = tmp_path / "a-file"
    f.write_text("")
    argv = [a.format(tmp=tmp_path, file=f) for a in argv]
    env = dict(os.environ, FIVEBAR_CACHE_DIR=str(tmp_path / "cache"))
    proc = subprocess.run([sys.executable, "-m", "fivebar.runtime.cli", *argv], capture_output=True, text=True,
                          env=env, timeout=120)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1 and fragment in proc.stderr


def test_stale_derivation_is_said_once_without_a_numpy_fallback(capsys, monkeypatch):
    """Issue 20: a comment edited in derive/ changes the inputs hash; `auto` used to warn "C
    backend unavailable, using NumPy" and then fail on the NumPy module, stale for the same
    reason. Now: one error saying what changed and what to do, no fallback warning."""
    import warnings

    from fivebar.runtime import backend as backend_mod
    backend_mod.generated_module.cache_clear()
    monkeypatch.setattr(backend_mod, "_current_hash", lambda: "0" * 64)
    monkeypatch.setattr(backend_mod, "_C_BACKENDS", {})
    monkeypatch.setattr(backend_mod, "_warned_fallback", False)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            line = user_error(capsys, "generated/physical_model.py was made from other sources", "fk", "90", "90")
    finally:
        backend_mod.generated_module.cache_clear()
    assert not [w for w in caught if "using NumPy" in str(w.message)], [str(w.message) for w in caught]
    assert "a comment counts" in line and "make regenerate" in line and "FIVEBAR_SKIP_HASH_CHECK=1" in line


# --- unit slips (issue 20): what was assumed and what was probably meant --------------------

def test_ik_in_metres_suggests_millimetres(capsys):
    line = user_error(capsys, "(0.05, 0.17) mm: tool point unreachable", "ik", "0.05", "0.17", "--backend", "numpy")
    assert "look like metres: did you mean `fivebar ik 50 170`?" in line


def test_ik_small_but_unhelpful_point_gets_no_metres_hint(capsys):
    line = user_error(capsys, "(0.5, 0.5) mm: tool point unreachable", "ik", "0.5", "0.5", "--backend", "numpy")
    assert "metres" not in line  # (500, 500) mm is unreachable too: no false suggestion


def test_fk_in_radians_warns_and_names_the_degrees(capsys):
    rc, out, err = run(capsys, "fk", "1.5708", "1.5708", "--backend", "numpy")
    assert rc == 0 and out.startswith("tool x = ")
    assert err == "fivebar: warning: fk takes degrees; if (1.5708, 1.5708) are radians, that is `fivebar fk 90.000 90.000`\n"
    rc, out, err = run(capsys, "fk", "90", "90", "--backend", "numpy")
    assert rc == 0 and err == ""
