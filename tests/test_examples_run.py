"""`python examples/*.py` either works or says how to run it (issue 20): with a Python that
lacks fivebar (the interpreter the venv was made from), each example exits with one message
naming the venv command -- never a traceback."""
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
BASE = getattr(sys, "_base_executable", None)


def _base_lacks_fivebar() -> bool:
    if not BASE or sys.prefix == sys.base_prefix:  # not in a venv: the base is this Python
        return False
    probe = subprocess.run([BASE, "-I", "-c", "import fivebar"], capture_output=True, cwd="/")
    return probe.returncode != 0


@pytest.mark.skipif(not _base_lacks_fivebar(), reason="needs a venv whose base Python lacks fivebar (as after `make venv`)")
@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.name)
def test_example_without_fivebar_says_how_to_run_it(example, tmp_path):
    proc = subprocess.run([BASE, "-I", str(example)], capture_output=True, text=True, cwd=tmp_path, timeout=60)
    assert proc.returncode == 1 and proc.stdout == ""
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "make venv" in proc.stderr and (".venv/bin/python examples/" in proc.stderr or "fivebar hil run" in proc.stderr)
