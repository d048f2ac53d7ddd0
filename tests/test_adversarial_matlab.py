"""The generated MATLAB/Octave functions under misuse, run in GNU Octave (one process for all cases).

Every bad argument is an error with an identifier before anything is computed (fivebar:type,
fivebar:size, fivebar:mode, fivebar:tolerance); inputs so large that the model overflows give
status 4 with out all zeros -- the same status the generated NumPy module gives for them -- and,
with one output, the error fivebar:nonfinite. Never NaN or inf with status 0.
"""
from __future__ import annotations

import numpy as np
import pytest

from fivebar.runtime import Robot
from fivebar.runtime.validation import SINGULAR_TOL_MIN

from test_matlab import OCTAVE, plain_p, run_octave

pytestmark = pytest.mark.skipif(OCTAVE is None, reason="GNU Octave is not installed (apt-get install octave)")

Q = "[2.0; 1.0]"  # rad, in the workspace
X = "[0.05; 0.17]"  # m, reachable
FD = "physical_forward_dynamics"

# (case id, Octave expression of the call with two outputs, expected error identifier or "status=<k>")
CASES = [
    # types
    ("complex q", f"{FD}([2+1i; 1], [0; 0], [0; 0], p)", "fivebar:type"),
    ("complex p", f"{FD}({Q}, [0; 0], [0; 0], p + [1i; zeros(20, 1)])", "fivebar:type"),
    ("char q", f"{FD}('ab', [0; 0], [0; 0], p)", "fivebar:type"),
    ("cell q", f"{FD}({{2, 1}}, [0; 0], [0; 0], p)", "fivebar:type"),
    ("struct qd", f"{FD}({Q}, struct('a', 1), [0; 0], p)", "fivebar:type"),
    ("logical tau", f"{FD}({Q}, [0; 0], [true; false], p)", "fivebar:type"),
    ("int32 q", f"{FD}(int32([2; 1]), [0; 0], [0; 0], p)", "fivebar:type"),
    ("single q", f"{FD}(single([2; 1]), [0; 0], [0; 0], p)", "fivebar:type"),
    ("char p", "physical_tool_position([2; 1], repmat('a', 21, 1))", "fivebar:type"),
    # sizes
    ("q of 3", f"{FD}([2; 1; 0], [0; 0], [0; 0], p)", "fivebar:size"),
    ("p of 20", f"{FD}({Q}, [0; 0], [0; 0], p(1:20))", "fivebar:size"),
    ("empty q", "physical_tool_position([], p)", "fivebar:size"),
    # modes
    ("assembly 2", f"physical_tool_position({Q}, p, 2)", "fivebar:mode"),
    ("assembly 0", f"{FD}({Q}, [0; 0], [0; 0], p, 0)", "fivebar:mode"),
    ("assembly NaN", f"physical_passive_angles({Q}, p, NaN)", "fivebar:mode"),
    ("assembly 1.5", f"physical_gamma({Q}, p, 1.5)", "fivebar:mode"),
    ("assembly pair", f"physical_tool_position({Q}, p, [1 1])", "fivebar:type"),
    ("assembly char", f"physical_tool_position({Q}, p, '1')", "fivebar:type"),
    ("assembly true", f"physical_tool_position({Q}, p, true)", "fivebar:type"),
    ("assembly complex", f"physical_tool_position({Q}, p, 1 + 1i)", "fivebar:type"),
    ("working 0", f"physical_inverse_kinematics({X}, p, 0, 1)", "fivebar:mode"),
    ("working2 0", f"physical_inverse_kinematics({X}, p, 1, 0)", "fivebar:mode"),
    ("working -2", f"physical_inverse_kinematics({X}, p, -2, 1)", "fivebar:mode"),
    # tolerance
    ("tol negative", f"{FD}({Q}, [0; 0], [0; 0], p, 1, -1e-4)", "fivebar:tolerance"),
    ("tol zero", f"physical_reduced_inertia({Q}, p, 1, 0)", "fivebar:tolerance"),
    ("tol tiny", f"physical_reduced_inertia({Q}, p, 1, 1e-300)", "fivebar:tolerance"),
    ("tol below floor", f"physical_reduced_inertia({Q}, p, 1, {SINGULAR_TOL_MIN / 2!r})", "fivebar:tolerance"),
    ("tol one", f"physical_reduced_inertia({Q}, p, 1, 1)", "fivebar:tolerance"),
    ("tol NaN", f"physical_gamma({Q}, p, 1, NaN)", "fivebar:tolerance"),
    ("tol inf", f"physical_gamma({Q}, p, 1, Inf)", "fivebar:tolerance"),
    ("tol complex", f"physical_gamma({Q}, p, 1, 1e-4i)", "fivebar:type"),
    # accepted edges
    ("tol at floor", f"physical_reduced_inertia({Q}, p, 1, {SINGULAR_TOL_MIN!r})", "status=0"),
    ("row vector q", f"physical_tool_position([2, 1], p)", "status=0"),
    # the controllers
    ("pid char setpoint", "physical_pid_step('ab', [2; 1], zeros(7, 1), 1, 0, 0)", "fivebar:type"),
    ("pid complex kp", "physical_pid_step([2; 1], [2; 1], zeros(7, 1), 1i, 0, 0)", "fivebar:type"),
    ("pid cell state", "physical_pid_step([2; 1], [2; 1], num2cell(zeros(7, 1)), 1, 0, 0)", "fivebar:type"),
    ("pid negative kd", "physical_pid_step([2; 1], [2; 1], zeros(7, 1), 1, 0, -1)", "fivebar:gains"),
    ("ct char q", "physical_computed_torque([2; 1], 'ab', [0; 0], 1, 1, p)", "fivebar:type"),
    ("ct negative kp", "physical_computed_torque([2; 1], [2; 1], [0; 0], -1, 1, p)", "fivebar:gains"),
    ("ct inf gear", "physical_computed_torque([2; 1], [2; 1], [0; 0], 1, 1, p, Inf)", "fivebar:arguments"),
    ("ct assembly 2", "physical_computed_torque([2; 1], [2; 1], [0; 0], 1, 1, p, 50, 1, 10, 0, 2)", "fivebar:mode"),
    # non-finite inputs and results
    ("NaN q", f"{FD}([NaN; 1], [0; 0], [0; 0], p)", "status=4"),
    ("huge rates", f"{FD}({Q}, [1e200; 1e200], [0; 0], p)", "status=4"),
    ("huge torque", f"{FD}({Q}, [0; 0], [1e308; -1e308], p)", "status=4"),
    # (C~ is linear in the rates, its coefficients below 1: 1e300 rad/s still gives a finite C)
    ("large coriolis", f"physical_reduced_coriolis({Q}, [1e300; 1e300], p)", "status=0"),
    ("huge terms", f"physical_reduced_terms({Q}, [1e200; -1e200], p)", "status=4"),
    ("huge gamma dot", f"physical_gamma_dot_qd({Q}, [1e200; 1e200], p)", "status=4"),
    ("huge masses", "physical_full_gravity([2; 1; 0.5; 0.5], pbig)", "status=4"),  # 1e300 kg under 1e10 m/s^2
    ("thesis huge rates", f"thesis_forward_dynamics({Q}, [1e200; 1e200], [0; 0], p)", "status=4"),
]


def _driver() -> str:
    lines = ["p = physical_default_parameters();", "pbig = p; pbig(8:11) = 1e300; pbig(20:21) = [1e10; 1e10];"]
    for k, (_, call, _) in enumerate(CASES):
        lines += [
            "try",
            f"  [o, s] = {call};",
            f"  printf('CASE {k} status=%d zeros=%d\\n', s, all(o(:) == 0));",
            "catch err",
            f"  printf('CASE {k} %s\\n', err.identifier);",
            "end",
        ]
        if CASES[k][2].startswith("status=") and CASES[k][2] != "status=0":
            # One output: a nonzero status is an error with its identifier.
            lines += ["try", f"  o = {call};", f"  printf('ONE {k} returned\\n');",
                      "catch err", f"  printf('ONE {k} %s\\n', err.identifier);", "end"]
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module")
def octave_results(tmp_path_factory):
    out = run_octave(_driver(), tmp_path_factory.mktemp("octave_misuse"))
    results = {}
    for line in out.splitlines():
        if line.startswith(("CASE ", "ONE ")):
            kind, k, rest = line.split(" ", 2)
            results[(kind, int(k))] = rest
    return results


@pytest.mark.parametrize("k", range(len(CASES)), ids=[c[0] for c in CASES])
def test_every_misuse_is_an_identified_error_or_a_status(octave_results, k):
    name, call, expected = CASES[k]
    got = octave_results[("CASE", k)]
    if expected.startswith("status="):
        status, zeros = got.split()
        assert status == expected, (name, got)
        if expected != "status=0":
            assert zeros == "zeros=1", f"{name}: out must be all zeros with a nonzero status"
            assert octave_results[("ONE", k)] == "fivebar:nonfinite", name
    else:
        assert got == expected, (name, call, got)


def test_valid_edge_arguments_give_the_numpy_modules_values(tmp_path):
    """Validation refuses nothing valid: the other assembly mode, the other working modes, the
    tolerance at its floor and row vectors give the NumPy module's values."""
    robot = Robot.default(backend="numpy")
    mod = robot._backend.module
    q, x = np.array([2.0, 1.0]), np.array([0.05, 0.17])
    calls = [
        ("physical_passive_angles([2, 1], p, -1)", mod.passive_angles(q, robot._p, -1.0)),
        ("physical_tool_position([2; 1], p, -1)", mod.tool_position(q, robot._p, -1.0)),
        ("physical_inverse_kinematics([0.05, 0.17], p, -1, 1)", mod.inverse_kinematics(x, robot._p, -1.0, 1.0)),
        ("physical_inverse_kinematics([0.05; 0.17], p, 1, -1)", mod.inverse_kinematics(x, robot._p, 1.0, -1.0)),
        (f"physical_reduced_inertia([2; 1], p, 1, {SINGULAR_TOL_MIN!r})",
         mod.reduced_inertia(q, robot._p, 1.0, SINGULAR_TOL_MIN)),
    ]
    lines = ["p = physical_default_parameters();"]
    for call, _ in calls:
        lines.append(f"[o, s] = {call}; o = o.'; printf('%d %s\\n', s, sprintf('%.17g ', o(:)));")
    out = [line for line in run_octave("\n".join(lines) + "\n", tmp_path).splitlines() if line.strip()]
    assert len(out) == len(calls)
    for line, (call, (ref, ref_status)) in zip(out, calls):
        status, *values = line.split()
        assert int(status) == int(ref_status), call
        if int(status) == 0:
            np.testing.assert_allclose(np.array(values, float), np.ravel(ref), rtol=1e-12, atol=1e-15, err_msg=call)


def test_overflow_statuses_are_the_numpy_modules():
    """The inputs that give status 4 in Octave give status 4 in the generated NumPy module too."""
    robot = Robot.default(backend="numpy")
    mod = robot._backend.module
    q = np.array([2.0, 1.0])
    args = robot._reduced_scalars()
    cases = [
        mod.forward_dynamics(q, np.array([1e200, 1e200]), np.zeros(2), robot._p, *args),
        mod.forward_dynamics(q, np.zeros(2), np.array([1e308, -1e308]), robot._p, *args),
        mod.reduced_terms(q, np.array([1e200, -1e200]), robot._p, *args),
        mod.gamma_dot_qd(q, np.array([1e200, 1e200]), robot._p, *args),
    ]
    assert [int(s) for _, s in cases] == [4] * len(cases)
    assert plain_p(robot).shape == (21,)
