"""What the generated modules compute: one :class:`FunctionSpec` per generated function.

This is where the derivation meets code generation. Each spec names its inputs (arrays
with their units and layout, scalar mode arguments), the staged intermediate quantities
(with the guards that turn a closure failure or a singularity into a status code) and
its output. The templates decide only how a function looks in NumPy or C.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import sympy as sp

from .extended import ExtendedParameter, Hoist
from .kinematics import Guard, Stage, closure_point_stages, inverse_kinematics_stages, singular_tol
from .reduction import reduced_model, trig_stages_from_angles
from .symbols import (ACTIVE, ACTIVE_RATES, FULL, FULL_RATES, PARAMETERS, TORQUES, a13,
                      assembly, b, psi11, psi12, psi21, psi22, working1, working2, x_tool,
                      y_tool)

__all__ = ["ArrayInput", "ScalarInput", "FunctionSpec", "model_functions", "extended_parameters"]


@dataclass(frozen=True)
class ArrayInput:
    """A per-state input array: ``name`` with entries ``symbols`` (layout), ``doc``."""

    name: str
    symbols: tuple[sp.Symbol, ...]
    doc: str


@dataclass(frozen=True)
class ScalarInput:
    """A scalar argument shared by the whole batch (a mode sign or a tolerance)."""

    name: str
    symbol: sp.Symbol
    doc: str


@dataclass
class FunctionSpec:
    """One generated function: ``output`` (a matrix) from ``inputs`` through ``stages``."""

    name: str
    summary: str
    inputs: list[ArrayInput]
    scalars: list[ScalarInput]
    stages: list[Stage]
    output: sp.Matrix
    output_doc: str
    output_shape: tuple[int, ...] = field(default=())

    def __post_init__(self):
        if not self.output_shape:
            r, c = self.output.shape
            self.output_shape = (r,) if c == 1 else (r, c)


P = ArrayInput("p", PARAMETERS, "physical parameters, see PARAMETER_NAMES (SI: m, kg, kg*m^2, m/s^2)")
Q = ArrayInput("q", ACTIVE, "active angles [psi11, psi21], rad")
QD = ArrayInput("qd", ACTIVE_RATES, "active rates [dpsi11, dpsi21], rad/s")
TAU = ArrayInput("tau", TORQUES, "active joint torques [tau11, tau21], N*m")
QT = ArrayInput("qt", FULL, "full coordinates [psi11, psi21, psi12, psi22] (eq 5.31), rad")
QTD = ArrayInput("qtd", FULL_RATES, "full rates [dpsi11, dpsi21, dpsi12, dpsi22], rad/s")
X = ArrayInput("x", (x_tool, y_tool), "tool point [x, y] in the base frame, m")
ASSEMBLY = ScalarInput("assembly", assembly, "assembly mode, +1 or -1 (side of the closure point)")
TOL = ScalarInput("singular_tol", singular_tol, "refuse |sin(angle between links 13 and 23)| below this")
W1 = ScalarInput("working1", working1, "working mode of chain 1, +1 or -1")
W2 = ScalarInput("working2", working2, "working mode of chain 2, +1 or -1")


def _col(*entries) -> sp.Matrix:
    return sp.Matrix(entries)


def model_functions(variant: str = "physical") -> list[FunctionSpec]:
    """The functions of the generated model module of ``variant``, in output order.

    Their ``p`` input is the extended parameter vector (see :func:`extended_parameters`).
    """
    return _module(variant)[0]


def extended_parameters(variant: str = "physical") -> list[ExtendedParameter]:
    """The constants appended to the physical parameters in the ``p`` the functions take."""
    return _module(variant)[1]


@lru_cache(maxsize=None)
def _module(variant: str):
    specs = _plain_functions(variant)
    constants = hoist_parameter_constants(
        specs, "extended parameters pk = extended_parameters(p): the physical parameters in the order "
               "of PARAMETER_NAMES (SI: m, kg, kg*m^2, m/s^2), then the constants of EXTENDED_PARAMETER_NAMES")
    return specs, constants


def _singularity_measure(gamma: sp.Matrix) -> sp.Matrix:
    """[s, ds/dpsi11, ds/dpsi21] with s = sin(theta), theta = (psi21 + psi22) - (psi11 + psi12)
    the angle from link 13 to link 23: ds/dq = cos(theta) dtheta/dq, the passive rates from
    gamma (eq 5.61: q~' = gamma q', rows psi12 and psi22), cos(theta) = u13 . u23."""
    S = lambda n: sp.Symbol(n, real=True)  # noqa: E731
    a23 = sp.Symbol("a23", real=True)
    cos_theta = (S("r13x") * S("r23x") + S("r13y") * S("r23y")) / (a13 * a23)
    return _col(S("sing"), cos_theta * (gamma[3, 0] - 1 - gamma[2, 0]), cos_theta * (1 + gamma[3, 1] - gamma[2, 1]))


def _plain_functions(variant: str) -> list[FunctionSpec]:
    """The functions in the physical parameters, before hoisting."""
    red = reduced_model(variant)
    closure = closure_point_stages()
    closure_s = closure_point_stages(with_singularity=True)
    from_angles = trig_stages_from_angles()
    S = lambda n: sp.Symbol(n, real=True)  # noqa: E731
    # The closure point from the stages, and the tool point b beyond it along link 13.
    e1x = sp.Symbol("a11", real=True) + sp.Symbol("a12", real=True) * S("c11")
    e1y = sp.Symbol("a12", real=True) * S("s11")
    tool = _col(e1x + S("r13x") * (1 + b / a13), e1y + S("r13y") * (1 + b / a13))
    # Every reduced function gets every stage; the code generator keeps what it needs.
    reduced = closure_s + red.stages
    ik = inverse_kinematics_stages()

    fns = [
        FunctionSpec("passive_angles", "Passive angles [psi12, psi22] from the active ones (closed form).",
                     [Q, P], [ASSEMBLY], closure, _col(psi12, psi22), "[psi12, psi22], rad, in (-pi, pi]"),
        FunctionSpec("full_coordinates", "Full coordinates q~ from the active angles.",
                     [Q, P], [ASSEMBLY], closure, _col(psi11, psi21, psi12, psi22),
                     "[psi11, psi21, psi12, psi22], rad"),
        FunctionSpec("tool_position", "Tool point (eq 4.35): closure point plus b along link 13.",
                     [Q, P], [ASSEMBLY], closure, tool, "[x, y] in the base frame, m"),
        FunctionSpec("inverse_kinematics", "Full coordinates and assembly mode that put the tool at x.",
                     [X, P], [W1, W2], ik, _col(psi11, psi21, psi12, psi22, S("assembly_out")),
                     "[psi11, psi21, psi12, psi22] in rad, then the assembly mode (+1 or -1) of the solution"),
        FunctionSpec("full_inertia", "Full inertia matrix M~(q~) (eq 5.42), row-major.",
                     [QT, P], [], from_angles, red.full_inertia, "4x4, kg*m^2"),
        FunctionSpec("full_coriolis", "Full Coriolis matrix C~(q~, q~') in Christoffel form, row-major.",
                     [QT, QTD, P], [], from_angles, red.full_coriolis, "4x4, kg*m^2/s"),
        FunctionSpec("full_gravity", "Full gravity vector G~(q~) = dV/dq~.",
                     [QT, P], [], from_angles, red.full_gravity, "4, N*m"),
        FunctionSpec("constraint_jacobian", "Jacobian of the loop closure d lambda / d q~ (eqs 5.49, 5.55).",
                     [QT, P], [], from_angles, red.constraint_jacobian, "2x4, m/rad"),
        FunctionSpec("gamma", "gamma (eq 5.61): q~' = gamma q'.",
                     [Q, P], [ASSEMBLY, TOL], reduced, red.gamma, "4x2, dimensionless"),
        FunctionSpec("gamma_dot_qd", "gamma' q': the velocity-product part of q~'' = gamma q'' + gamma' q'.",
                     [Q, QD, P], [ASSEMBLY, TOL], reduced, red.gamma_dot_qd, "4, rad/s^2"),
        FunctionSpec("reduced_inertia", "Reduced inertia M = gamma^T M~ gamma (eq 5.69), row-major.",
                     [Q, P], [ASSEMBLY, TOL], reduced, red.inertia, "2x2, kg*m^2"),
        FunctionSpec("reduced_coriolis", "Reduced Coriolis matrix C (eq 5.70), row-major.",
                     [Q, QD, P], [ASSEMBLY, TOL], reduced, red.coriolis, "2x2, kg*m^2/s"),
        FunctionSpec("reduced_gravity", "Reduced gravity G = gamma^T G~.",
                     [Q, P], [ASSEMBLY, TOL], reduced, red.gravity, "2, N*m"),
        FunctionSpec("reduced_terms", "M and the bias C q' + G in one call (for plants that add inertia, e.g. rotors).",
                     [Q, QD, P], [ASSEMBLY, TOL], reduced, sp.Matrix([*red.inertia, *red.bias]),
                     "6: M row-major (kg*m^2), then C q' + G (N*m)"),
        FunctionSpec("forward_dynamics", "Forward dynamics q'' = M^-1 (tau - C q' - G) (eq 5.72).",
                     [Q, QD, TAU, P], [ASSEMBLY, TOL], reduced, red.forward_dynamics, "2, rad/s^2"),
        FunctionSpec("singularity_measure", "The singularity measure s = sin(angle from link 13 to link 23) and its "
                     "gradient ds/dq (the rig's stop is |s| >= its margin).",
                     [Q, P], [ASSEMBLY, TOL], reduced, _singularity_measure(red.gamma),
                     "3: s, then ds/dpsi11, ds/dpsi21 (1/rad)"),
    ]
    return fns


def hoist_parameter_constants(specs: list, pk_doc: str) -> list[ExtendedParameter]:
    """Hoist the parameter-only subexpressions of ``specs`` (in place) into constants computed
    once per robot: every function then takes the extended vector ``p`` (the physical
    parameters, then the constants), documented as ``pk_doc``. Returns the constants. One
    rule for the model, the identification and the full-coordinate modules."""
    hoist = Hoist()
    for spec in specs:
        spec.stages = [Stage(st.symbol, hoist(st.expr),
                             None if st.guard is None else Guard(hoist(st.guard.ok), st.guard.status))
                       for st in spec.stages]
        spec.output = spec.output.applyfunc(hoist)
    rename, constants = hoist.finish()
    pk = ArrayInput("p", PARAMETERS + tuple(c.symbol for c in constants), pk_doc)
    for spec in specs:
        spec.stages = [Stage(st.symbol, st.expr.xreplace(rename),
                             None if st.guard is None else Guard(st.guard.ok.xreplace(rename), st.guard.status))
                       for st in spec.stages]
        spec.output = spec.output.xreplace(rename)
        spec.inputs = [pk if a.name == "p" else a for a in spec.inputs]
    return constants
