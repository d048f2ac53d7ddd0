"""The generated full-coordinate loop under AddressSanitizer and UBSan with the strict warning
flags: a batch through the singularity with sampled torques (tests/c/fullcoord_driver.c), a
the same as the rig, a non-finite start (status 4) and a start one projection call cannot settle (status 7)."""
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fivebar.runtime import Robot

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler")
def test_fullcoord_loop_is_sanitizer_clean(tmp_path):
    robot = Robot.default(backend="numpy")
    qt = robot.full_coordinates(np.radians([120.0, 60.0]))
    qtd = robot.gamma(np.radians([120.0, 60.0])) @ [1.0, -0.5]
    exe = tmp_path / "fullcoord_driver"
    # -g1: line tables, so the reports name file:line (full -g cost GCC ~35 s of variable tracking).
    cmd = ["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O1", "-g1",
           "-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer",
           f"-DPSI12={float(qt[2])!r}", f"-DPSI22={float(qt[3])!r}",
           f"-DDPSI12={float(qtd[2])!r}", f"-DDPSI22={float(qtd[3])!r}",
           "-I", str(ROOT / "generated"), str(ROOT / "tests" / "c" / "fullcoord_driver.c"), "-o", str(exe), "-lm"]
    build = subprocess.run(cmd, capture_output=True, text=True)
    if build.returncode != 0 and "sanitize" in build.stderr and "cannot find" in build.stderr:
        pytest.skip(f"the sanitizer runtimes are not installed: {build.stderr.strip()[:200]}")
    assert build.returncode == 0, build.stderr
    params = " ".join(repr(v) for v in robot.parameters.vector())
    run = subprocess.run([str(exe)], input=params, capture_output=True, text=True, timeout=300,
                         env={"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0", "UBSAN_OPTIONS": "print_stacktrace=1"})
    assert run.returncode == 0, run.stderr[-3000:]
    assert "runtime error" not in run.stderr and "ERROR: AddressSanitizer" not in run.stderr
    lines = {line.split()[0]: line.split() for line in run.stdout.splitlines()}
    batch = lines["batch"]
    assert batch[2] == "0" and batch[4:6] == ["0", "0"]
    assert int(batch[7]) >= 1 and int(batch[8]) >= 1  # both runs crossed the singularity
    assert float(batch[10]) <= 1e-12
    rig = lines["rig"]
    assert rig[2] == "0" and rig[4:6] == ["0", "0"] and float(rig[7]) <= 1e-12
    assert lines["nan"][2:6] == ["1", "status", "4", "at"] and lines["nan"][6] == "0"
    assert lines["settle"][2:5] == ["1", "status", "7"]
