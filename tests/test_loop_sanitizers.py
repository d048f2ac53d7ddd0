"""The generated closed loop, compiled with AddressSanitizer and UBSan and the strict
warning flags, runs clean: rig loops (scalar and lanes, every controller, a runaway into the
stop), the ideal loop with its step guard, lane forward dynamics on hostile states."""
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fivebar.runtime import Robot

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler on PATH (install gcc, or set CC)")
def test_generated_loop_is_sanitizer_clean_and_warning_free(tmp_path):
    exe = tmp_path / "loop_driver"
    # -g1: line tables, so the reports name file:line (full -g cost GCC ~35 s of variable tracking).
    cmd = ["cc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O1", "-g1",
           "-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer",
           "-I", str(ROOT / "generated"), str(ROOT / "tests" / "c" / "loop_driver.c"), "-o", str(exe), "-lm"]
    build = subprocess.run(cmd, capture_output=True, text=True)
    if build.returncode != 0 and "sanitize" in build.stderr and "cannot find" in build.stderr:
        pytest.skip(f"the sanitizer runtimes are not installed: {build.stderr.strip()[:200]}")
    assert build.returncode == 0, build.stderr
    params = " ".join(repr(v) for v in Robot.default(backend="numpy").parameters.vector())
    run = subprocess.run([str(exe)], input=params, capture_output=True, text=True, timeout=300,
                         env={"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0", "UBSAN_OPTIONS": "print_stacktrace=1"})
    assert run.returncode == 0, run.stderr[-3000:]
    assert "runtime error" not in run.stderr and "ERROR: AddressSanitizer" not in run.stderr
    lines = run.stdout.splitlines()
    rig = [line for line in lines if line.startswith("rig")]
    assert len(rig) == 4
    # The PID's scalar and lane loops agree (to the printed digits), and the runaway met the stop.
    sums = {tuple(line.split()[1:5]): float(line.split()[6]) for line in rig}
    assert np.isclose(sums[("ctrl", "0", "lanes", "0")], sums[("ctrl", "0", "lanes", "1")], atol=1e-9)
    assert all(int(line.split()[8]) > 0 for line in rig if " ctrl 0 " in f" {line} ")  # PID runaway: at the stop
    ideal = [line for line in lines if line.startswith("ideal")]
    assert ideal[0].endswith("failed 0 status 0") and "status 5" in ideal[1]
    fd = [int(x) for x in next(line for line in lines if line.startswith("fd")).split()[1:]]
    assert fd[0] == 0 and fd[1] == 4 and fd[2] == 4 and fd[4] == 4 and fd[3] in (1, 2)
