"""Issue 20, the error contract: every error a user can cause is a FivebarError subclass
(still a ValueError where it is one), every error the README names is importable from
fivebar.runtime, and implausible units draw a hint naming what was assumed and what was
probably meant."""
import builtins
import re
import warnings
from pathlib import Path

import numpy as np
import pytest

import fivebar.runtime as runtime
from fivebar.runtime import FivebarError, InputError, NonFiniteError, UnitWarning, UnreachableError

README = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
#: Named in the README but not fivebar's: Python's own, and the emulated board's HILError
#: (Quanser's class hierarchy, importable from fivebar.runtime.quarc).
NOT_FIVEBARS = {name for name in dir(builtins) if name.endswith("Error")} | {"HILError"}


def test_every_error_the_readme_names_is_importable_from_fivebar_runtime():
    named = set(re.findall(r"`(?:fivebar\.runtime\.)?([A-Z]\w*Error)`", README)) - NOT_FIVEBARS
    assert {"NonFiniteError", "SimulationError", "BackendError", "CompilerNotFoundError"} <= named
    for name in sorted(named):
        cls = getattr(runtime, name, None)
        assert cls is not None, f"README names {name}, which fivebar.runtime does not export"
        assert issubclass(cls, FivebarError), name
        assert name in runtime.__all__, name
        assert cls is FivebarError or issubclass(cls, (ValueError, RuntimeError)), name  # as the README says


def test_hil_error_is_importable_where_the_readme_says():
    from fivebar.runtime.quarc import HILError  # noqa: F401


@pytest.mark.parametrize("backend", ["c", "numpy"])
@pytest.mark.parametrize("q", [[np.nan, 1.0], (1.0, float("inf")), np.array([np.nan, 1.0])])
def test_nan_input_to_forward_dynamics_is_non_finite_error(backend, q):
    robot = runtime.Robot.default(backend=backend)
    with pytest.raises(NonFiniteError, match="q must be finite") as exc:
        robot.forward_dynamics(q, [0.0, 0.0], [0.0, 0.0])
    assert isinstance(exc.value, ValueError) and isinstance(exc.value, FivebarError)
    assert exc.value.index == ()


def test_nan_in_a_batch_names_the_first_state_and_its_index(robot):
    q = np.tile(robot.parameters.calibration_pose, (4, 3, 1))
    qd = np.zeros_like(q)
    qd[2, 1, 1] = np.nan
    qd[3, 0, 0] = np.inf
    with pytest.raises(NonFiniteError, match=r"qd must be finite") as exc:
        robot.forward_dynamics(q, qd, np.zeros_like(q))
    assert exc.value.index == (2, 1) and exc.value.count == 2
    assert np.isnan(exc.value.configuration[1])


@pytest.mark.parametrize("call", [
    lambda r: r.forward_dynamics([1.0, 1.0, 1.0], [0.0, 0.0], [0.0, 0.0]),
    lambda r: r.tool_position(1.0),
    lambda r: r.reduced_inertia([[1.0], [2.0]]),
    lambda r: r.inverse_kinematics("abc"),
    lambda r: r.forward_dynamics([1.0, 1.0], None, [0.0, 0.0]),
])
def test_wrong_shape_or_type_is_input_error_and_value_error(robot, call):
    with pytest.raises(InputError, match=r"must (have shape|be an array of numbers)") as exc:
        call(robot)
    assert isinstance(exc.value, ValueError)


@pytest.mark.parametrize("kwargs, fragment", [
    ({"assembly": 2}, "assembly must be +1 or -1"),
    ({"working_mode": (1,)}, "working_mode must be a pair"),
    ({"singular_tol": 2.0}, "singular_tol must be in [1e-05, 1)"),
])
def test_bad_robot_options_are_input_errors(kwargs, fragment):
    with pytest.raises(InputError, match=re.escape(fragment)):
        runtime.Robot.default(backend="numpy", **kwargs)


@pytest.mark.parametrize("backend", ["c", "numpy"])
def test_degrees_into_the_radian_api_warn(backend):
    robot = runtime.Robot.default(backend=backend)
    with pytest.warns(UnitWarning, match=r"radians.*looks like degrees.*np\.radians\(q\) = \[1\.5708 1\.5708\] rad"):
        robot.tool_position([90, 90])
    with pytest.warns(UnitWarning, match=r"batch index \(1,\)"):
        robot.forward_dynamics(np.array([[1.0, 0.5], [120.0, 60.0]]), np.zeros((2, 2)), np.zeros((2, 2)))


def test_radians_within_two_turns_do_not_warn(robot):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        robot.tool_position([2.2, 0.8])
        robot.tool_position(np.array([[2.2, 0.8], [2.2 + 2 * np.pi, 0.8]]))  # a wrapped angle


def test_millimetres_into_the_metre_api_say_so(robot):
    with pytest.raises(UnreachableError, match=r"fivebar takes metres.*p / 1000 = \[0\.05 +0\.17\] m"):
        robot.inverse_kinematics([50.0, 170.0])
    robot.inverse_kinematics(np.array([50.0, 170.0]) / 1000)  # and the suggestion works
