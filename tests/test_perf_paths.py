"""Issue 21's build and batch-path settings: FMA contraction by default (FIVEBAR_FMA=0 turns it
off), the angle hint of the batch path (two reductions, either sign), the wheel's platform tag."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from fivebar.runtime import InputError, NonFiniteError, UnitWarning
from fivebar.runtime import backend as bk

ROOT = Path(__file__).resolve().parents[1]


def test_fma_contraction_is_the_default_and_fivebar_fma_0_turns_it_off(monkeypatch):
    monkeypatch.delenv("FIVEBAR_FMA", raising=False)
    monkeypatch.delenv("FIVEBAR_SCALAR_BUILD", raising=False)
    assert "-ffp-contract=fast" in bk.build_flags() and "-march=native" in bk.build_flags()
    assert bk.build_flags() == bk.DEFAULT_FLAGS
    monkeypatch.setenv("FIVEBAR_FMA", "0")
    assert "-ffp-contract=fast" not in bk.build_flags() and "-std=c99" in bk.build_flags()
    monkeypatch.setenv("FIVEBAR_SCALAR_BUILD", "1")
    assert "-ffp-contract=fast" not in bk.build_flags()
    monkeypatch.setenv("FIVEBAR_FMA", "1")
    assert "-ffp-contract=fast" in bk.build_flags() and "-DFIVEBAR_LANES=1" in bk.build_flags()
    monkeypatch.setenv("FIVEBAR_FMA", "yes")
    with pytest.raises(InputError, match="FIVEBAR_FMA must be 0"):
        bk.build_flags()


def test_the_prebuilt_libraries_use_the_default_flags():
    # (runtime/prebuilt.py builds what a process without FIVEBAR_* settings looks up)
    source = (ROOT / "runtime" / "prebuilt.py").read_text()
    assert "flags = bk.DEFAULT_FLAGS" in source


@pytest.mark.parametrize("angle", [800.0, -800.0])
def test_the_batch_path_hints_at_degrees_on_either_sign(angle):
    from fivebar.runtime import Robot
    robot = Robot.default(backend="c")
    q = np.tile(np.radians([120.0, 60.0]), (9000, 1))  # a threaded batch
    q[4321, 1] = angle
    with pytest.warns(UnitWarning, match=r"batch index \(4321,\)"):
        robot.forward_dynamics(q, np.zeros_like(q), np.zeros_like(q))


def test_a_nan_is_no_degrees_hint_but_the_non_finite_error():
    import warnings
    from fivebar.runtime import Robot
    robot = Robot.default(backend="c")
    q = np.tile(np.radians([120.0, 60.0]), (100, 1))
    q[7, 0] = np.nan
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(NonFiniteError):
            robot.forward_dynamics(q, np.zeros_like(q), np.zeros_like(q))


def test_the_wheel_is_tagged_for_its_platform_not_pure():
    """The distribution says it carries binaries, so bdist_wheel makes it non-pure (platlib,
    the interpreter's tag); .ci/wheel-check builds the wheel and refuses a none-any name."""
    spec = importlib.util.spec_from_file_location("fivebar_setup_tag", ROOT / "setup.py")
    setup = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(setup)  # setup() runs only as __main__
    dist = setup.BinaryDistribution({"name": "fivebar-codegen", "version": "0"})
    assert dist.has_ext_modules() and not dist.is_pure()
    assert "none-any.whl" in (ROOT / ".ci" / "wheel-check").read_text()
