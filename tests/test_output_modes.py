"""Output folders are readable by the user's group as their umask says (issue 20): the
drawing's (made in a temporary folder, then renamed) as the demo's (mkdir)."""
import os
import stat

import pytest

ezdxf = pytest.importorskip("ezdxf", reason="ezdxf is not installed (pip install ezdxf, or make venv)")


@pytest.fixture
def umask_027():
    old = os.umask(0o027)
    try:
        yield 0o750
    finally:
        os.umask(old)


def _mode(path):
    return stat.S_IMODE(os.stat(path).st_mode)


def test_demo_output_folder_follows_the_umask(tmp_path, umask_027):
    from fivebar.runtime.cli import output_dir
    out = output_dir(tmp_path / "a" / "demo")
    assert _mode(out) == umask_027 and _mode(out.parent) == umask_027


def test_drawing_output_folder_follows_the_umask(tmp_path, umask_027):
    """draw() writes into a temporary folder (mkdtemp: 0700) that is renamed to --out at the end."""
    from fivebar.runtime.drawing.api import _check_out
    staging = _check_out(tmp_path / "drawing")
    assert _mode(staging) == umask_027
