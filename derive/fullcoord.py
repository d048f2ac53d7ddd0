"""Full-coordinate constrained dynamics: the five-bar through its parallel singularity.

The reduced model (eq 5.72) is written in the active angles and divides by
det(d lambda / d q_p); at a Type-2 (parallel) singularity, where links 13 and 23 are
aligned, that determinant vanishes and the reduced model is undefined -- but the mechanism
is not: it passes through and changes assembly mode. In the full coordinates
q~ = [psi11, psi21, psi12, psi22] (eq 5.31) with the loop closure kept as a constraint,

    M~(q~) q~'' + A(q~)^T lambda = tau~ - C~(q~, q~') q~' - G~(q~)      (eq 5.42 plus gravity)
    Phi(q~) = end of chain 1 - end of chain 2 = 0                        (eq 5.49)
    A = d Phi / d q~  (2x4, the first two rows of eq 5.55)

with tau~ = [tau11, tau21, 0, 0] (the elbows are passive). Differentiating the closure
twice, A q~'' = -A' q~' (A' q~' is the difference of the chain ends' centripetal
accelerations); with Baumgarte stabilisation

    A q~'' = -A' q~' - 2 alpha A q~' - beta^2 Phi.

That is the index-1 system [[M~, A^T], [A, 0]] [q~''; lambda] = [f; c], solved here per state
by the Schur complement: M~ is block-diagonal per chain (the chains only meet through
the constraint), so M~^-1 is two 2x2 inverses; with W = M~^-1 A^T (4x2), u = M~^-1 f,
S = A W (2x2, symmetric positive definite while A has full rank),

    lambda = S^-1 (A u - c),   q~'' = u - W lambda.

S stays regular at the Type-2 singularity: there only the passive 2x2 block of A is
singular, A itself keeps rank 2 (it loses rank only where both chains are stretched or
folded at once, a configuration outside the Quanser robot's reach). lambda (N) is the
force that chain 2 exerts on chain 1 at the closure point, in the base frame (up to the
sign convention above).

The projections that keep the closure from drifting are laws too, and are generated here
with the same CSE path: one Gauss-Newton step of the position projection,
q~ <- q~ - A^T (A A^T)^-1 Phi (the least-norm correction), and the velocity projection
q~' <- q~' - A^T (A A^T)^-1 A q~' (least squares onto A q~' = 0). The energy functions
(T = 1/2 q~'^T M~ q~', V from the configured gravity) and the tool point with the
assembly measure sin(psi21 + psi22 - psi11 - psi12) (its sign is the assembly mode of
runtime.Robot: the side of the closure point relative to the line elbow 11 -> elbow 21)
complete the certificates.
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp

from .dynamics import full_model
from .functions import ArrayInput, FunctionSpec, P, QT, QTD, ScalarInput, TAU, hoist_parameter_constants
from .kinematics import Guard, Stage, constraint_jacobian, loop_closure, tool_point
from .reduction import TRIG, to_trig_symbols
from .symbols import FULL, FULL_RATES, PARAMETERS, TORQUES

__all__ = ["fullcoord_functions", "fullcoord_extended_parameters", "trig_stages", "KKT"]

#: The chains' coordinates: chain 1 is (psi11, psi12) = q~[0, 2], chain 2 (psi21, psi22) = q~[1, 3].
CHAIN_INDICES = ((0, 2), (1, 3))

ALPHA = ScalarInput("alpha", sp.Symbol("alpha", real=True),
                    "Baumgarte velocity gain (1/s); 0 with projection onto the constraint manifolds")
BETA = ScalarInput("beta", sp.Symbol("beta", real=True),
                   "Baumgarte position gain (1/s); 0 with projection onto the constraint manifolds")
#: The rotor inertia reflected through the gearbox onto the active joints (N^2 J_m): the rig's.
REFL = ArrayInput("refl", (sp.Symbol("j11", real=True), sp.Symbol("j21", real=True)),
                  "reflected rotor inertia on the active joints [j11, j21] (N^2 J_m, kg m^2; 0 for the free mechanism)")


def _s(name: str) -> sp.Symbol:
    return sp.Symbol(name, real=True)


def trig_stages() -> list[Stage]:
    """cos and sin of the four coordinates, and of the distal links' absolute angles by the
    angle-sum formulas (no further trigonometric call): eight calls per state."""
    c11, s11, c21, s21 = (TRIG[f(x)] for x in FULL[:2] for f in (sp.cos, sp.sin))
    st = [Stage(TRIG[f(x)], f(x)) for x in FULL for f in (sp.cos, sp.sin)]
    cp12, sp12, cp22, sp22 = (TRIG[f(x)] for x in FULL[2:] for f in (sp.cos, sp.sin))
    c13, s13 = TRIG[sp.cos(FULL[0] + FULL[2])], TRIG[sp.sin(FULL[0] + FULL[2])]
    c23, s23 = TRIG[sp.cos(FULL[1] + FULL[3])], TRIG[sp.sin(FULL[1] + FULL[3])]
    st += [Stage(c13, c11 * cp12 - s11 * sp12), Stage(s13, s11 * cp12 + c11 * sp12),
           Stage(c23, c21 * cp22 - s21 * sp22), Stage(s23, s21 * cp22 + c21 * sp22)]
    return st


def _named(prefix: str, matrix: sp.Matrix, stages: list, symmetric: bool = False) -> sp.Matrix:
    """Each non-zero entry of ``matrix`` becomes a named stage (1-based indices)."""
    rows, cols = matrix.shape
    out = sp.zeros(rows, cols)
    for r in range(rows):
        for c in range(r if symmetric else 0, cols):
            e = sp.expand(matrix[r, c])
            if e == 0:
                continue
            sym = _s(f"{prefix}{r + 1}" if cols == 1 else f"{prefix}{r + 1}{c + 1}")
            stages.append(Stage(sym, e))
            out[r, c] = sym
            if symmetric:
                out[c, r] = sym
    return out


class KKT:
    """The staged index-1 system of one model variant (expressions in stage symbols).

    ``stages`` in dependency order (``base_stages`` their unguarded first part: the closure,
    its Jacobian, the residual A q~', M~, C~ q~', G~); ``phi`` (2x1, m), ``A`` (2x4), ``Adot_qd`` (2x1, m/s^2),
    ``inertia`` M~ (4x4), ``bias`` C~ q~' + G~ (4x1), ``qdd`` (4x1) and ``lam`` (2x1) with
    Baumgarte gains alpha, beta; ``kinetic``, ``potential`` (J).
    """

    def __init__(self, variant: str = "physical", reflected: bool = False):
        full = full_model(variant)
        st = trig_stages()
        to = lambda e: sp.expand(to_trig_symbols(e))  # noqa: E731
        phi = _named("phi", loop_closure().applyfunc(to), st)
        A = _named("A", constraint_jacobian().applyfunc(to), st)
        adq_rate = _named("vres", A * sp.Matrix(FULL_RATES), st)  # A q~', the velocity residual
        J = constraint_jacobian()
        J_dot = sp.zeros(2, 4)
        for qk, dqk in zip(FULL, FULL_RATES):
            J_dot += J.diff(qk) * dqk
        adq = _named("adq", (J_dot * sp.Matrix(FULL_RATES)).applyfunc(to), st)
        Mt_expr = full.inertia.applyfunc(to)
        if reflected:  # the rig: the rotors turn with the active joints (geared, N^2 J_m)
            Mt_expr[0, 0] += REFL.symbols[0]
            Mt_expr[1, 1] += REFL.symbols[1]
        Mt = _named("d", Mt_expr, st, symmetric=True)
        hv = _named("hv", (full.coriolis * sp.Matrix(FULL_RATES)).applyfunc(lambda e: sp.factor_terms(to(e))), st)
        gt = _named("gt", full.gravity.applyfunc(to), st)
        n_base = len(st)  # what the residuals and energies of a state need; no guard
        # The chains are coupled only through the constraint: M~ is block-diagonal per chain.
        for i, j in ((0, 1), (0, 3), (2, 1), (2, 3)):
            assert Mt[i, j] == 0, f"M~[{i},{j}] couples the chains"
        Minv = sp.zeros(4, 4)
        for n, (i, j) in enumerate(CHAIN_INDICES, start=1):
            det = _s(f"detm{n}")
            st.append(Stage(det, Mt[i, i] * Mt[j, j] - Mt[i, j] ** 2))
            inv = _s(f"invdetm{n}")
            st.append(Stage(inv, 1 / det))
            Minv[i, i], Minv[j, j] = Mt[j, j] * inv, Mt[i, i] * inv
            Minv[i, j] = Minv[j, i] = -Mt[i, j] * inv
        Minv = _named("mi", Minv, st, symmetric=True)
        tau_full = sp.Matrix([TORQUES[0], TORQUES[1], 0, 0])
        f = _named("f", tau_full - hv - gt, st)
        u = _named("u", Minv * f, st)
        W = _named("w", Minv * A.T, st)
        S = _named("sc", A * W, st, symmetric=True)
        alpha, beta = ALPHA.symbol, BETA.symbol
        # c = -A' q~' - 2 alpha A q~' - beta^2 Phi; S lambda = A u - c.
        r = _named("rl", A * u + adq + 2 * alpha * adq_rate + beta ** 2 * phi, st)
        dets = _s("det_s")
        # NaN-safe: the test is the condition to go on; S is positive definite while A has rank 2.
        st.append(Stage(dets, S[0, 0] * S[1, 1] - S[0, 1] ** 2, Guard(sp.Gt(dets, 0), "singular")))
        lam = sp.Matrix([_s("lam1"), _s("lam2")])
        st += [Stage(lam[0], (S[1, 1] * r[0] - S[0, 1] * r[1]) / dets),
               Stage(lam[1], (S[0, 0] * r[1] - S[0, 1] * r[0]) / dets)]
        qdd = (u - W * lam).applyfunc(sp.expand)
        self.stages, self.base_stages, self.phi, self.A, self.Adot_qd = st, st[:n_base], phi, A, adq
        self.inertia, self.bias, self.qdd, self.lam = Mt, hv + gt, qdd, lam
        self.velocity_residual = adq_rate
        v = sp.Matrix(FULL_RATES)
        self.kinetic = sp.expand((v.T * Mt * v)[0, 0] / 2)
        self.potential = to(full.potential)


def _projection_stages(A: sp.Matrix, stages: list) -> sp.Matrix:
    """(A A^T)^-1 as stages; returns it (2x2 in symbols)."""
    G = _named("aat", A * A.T, stages, symmetric=True)
    det = _s("det_aat")
    stages.append(Stage(det, G[0, 0] * G[1, 1] - G[0, 1] ** 2, Guard(sp.Gt(det, 0), "singular")))
    return sp.Matrix([[G[1, 1], -G[0, 1]], [-G[0, 1], G[0, 0]]]) / det


#: The cosines and sines of the four coordinates, as an input of the ``*_cs`` kernels.
CS = ArrayInput("cs", tuple(TRIG[f(x)] for x in FULL for f in (sp.cos, sp.sin)),
                "[cos psi11, sin psi11, cos psi21, sin psi21, cos psi12, sin psi12, cos psi22, sin psi22]")


def _plain_functions(variant: str) -> list[FunctionSpec]:
    """Two families over the same stages: in q~ (the trig functions computed inside), and
    ``*_cs`` taking their cosines and sines (the generated C loop computes them once per
    state). ``settle`` is the loop's projection step and measures in one call.
    ``dynamics_cs`` also takes the rotor inertia reflected onto the active joints (the
    emulated rig's gearbox, N^2 J_m added to M~'s active diagonal; 0 is ``dynamics``)."""
    kkt = KKT(variant)
    rig = KKT(variant, reflected=True)
    st_dyn = list(kkt.stages)  # the dynamics carries only its own guard (S positive definite)
    st_base = list(kkt.base_stages)  # no guard: the residuals of any state
    st = list(st_base)
    inv = _projection_stages(kkt.A, st)
    q, v = sp.Matrix(FULL), sp.Matrix(FULL_RATES)
    # Position: one Gauss-Newton step towards Phi = 0 (least-norm correction).
    q_new = q - kkt.A.T * (inv * kkt.phi)
    # Velocity: the least-squares projection onto A q~' = 0.
    v_new = v - kkt.A.T * (inv * kkt.velocity_residual)
    tool = tool_point().applyfunc(lambda e: sp.expand(to_trig_symbols(e)))
    # sin(psi21 + psi22 - psi11 - psi12): the sign of the assembly mode (see the module docstring).
    c13, s13 = TRIG[sp.cos(FULL[0] + FULL[2])], TRIG[sp.sin(FULL[0] + FULL[2])]
    c23, s23 = TRIG[sp.cos(FULL[1] + FULL[3])], TRIG[sp.sin(FULL[1] + FULL[3])]
    sing = s23 * c13 - c23 * s13
    col = lambda *e: sp.Matrix(e)  # noqa: E731
    # settle: the projected rate as named stages, so that its residual A vp and its kinetic
    # energy are computed from the rounded values the loop keeps (measured, not cancelled).
    st_settle = list(st)
    vp = sp.Matrix([_s(f"vp{k + 1}") for k in range(4)])
    st_settle += [Stage(vp[k], sp.expand(v_new[k])) for k in range(4)]
    trig = set(CS.symbols)
    st_dyn_cs = [x for x in rig.stages if x.symbol not in trig]
    st_settle_cs = [x for x in st_settle if x.symbol not in trig]
    dyn = col(*kkt.qdd, *kkt.lam)
    dyn_rig = col(*rig.qdd, *rig.lam)
    proj = col(*q_new, *v_new, *kkt.phi, *kkt.velocity_residual)
    meas = col(kkt.kinetic, kkt.potential, tool[0], tool[1], sing, *kkt.phi, *kkt.velocity_residual)
    settle = col(*q_new, *vp, kkt.kinetic.xreplace(dict(zip(FULL_RATES, vp))), kkt.potential, tool[0], tool[1], sing,
                 *kkt.phi, *(kkt.A * vp))
    dyn_doc = "6: q~'' (rad/s^2), then lambda (N), the closure force"
    proj_doc = ("12: q~ after one Gauss-Newton step (rad), q~' projected at the input q~ (rad/s), "
                "then Phi (m) and A q~' (m/s) of the input")
    meas_doc = ("9: T, V (J), tool x, y (m), the assembly measure (its sign is the mode), "
                "then Phi (m) and A q~' (m/s): the certificates of a state")
    settle_doc = ("17: q~ after one Gauss-Newton step (rad), vp = q~' projected at the input q~ (rad/s), then at "
                  "(q~, vp): T, V (J), tool x, y (m), the assembly measure, Phi (m), A vp (m/s)")
    return [
        FunctionSpec("dynamics",
                     "Constrained forward dynamics in full coordinates: [q~'', lambda] of the index-1 system.",
                     [QT, QTD, TAU, P], [ALPHA, BETA], st_dyn, dyn, dyn_doc),
        FunctionSpec("constraints", "Loop closure Phi(q~) (eq 5.49) and its Jacobian A (eq 5.55), row-major.",
                     [QT, P], [], st_base, col(*kkt.phi, *kkt.A), "10: Phi (m), then A (2x4, m/rad) row-major"),
        FunctionSpec("project",
                     "Projection onto the constraint manifolds: q~ - A^T (A A^T)^-1 Phi and q~' - A^T (A A^T)^-1 A q~'.",
                     [QT, QTD, P], [], st, proj, proj_doc),
        FunctionSpec("measures", "Energies, tool point, assembly measure and closure residuals of a state.",
                     [QT, QTD, P], [], st_base, meas, meas_doc),
        FunctionSpec("settle", "One projection step and the measures of its result: the simulation loop's step.",
                     [QT, QTD, P], [], st_settle, settle, settle_doc),
        FunctionSpec("dynamics_cs", "dynamics, from the cosines and sines of q~, with rotor inertia on the active joints.",
                     [CS, QTD, TAU, REFL, P], [ALPHA, BETA], st_dyn_cs, dyn_rig, dyn_doc),
        FunctionSpec("settle_cs", "settle, with the cosines and sines of q~ given.",
                     [CS, QT, QTD, P], [], st_settle_cs, settle, settle_doc),
    ]


@lru_cache(maxsize=None)
def _module(variant: str):
    """The functions with parameter-only subexpressions hoisted (as derive/functions.py does
    for the reduced model): every function takes the extended vector of this module."""
    specs = _plain_functions(variant)
    constants = hoist_parameter_constants(
        specs, "extended parameters pk = extended_parameters(p) of this module: the physical parameters in the "
               "order of PARAMETER_NAMES (SI), then the constants of EXTENDED_PARAMETER_NAMES")
    return specs, constants


def fullcoord_functions(variant: str = "physical") -> list[FunctionSpec]:
    """The functions of generated/<variant>_fullcoord.* (their p is this module's extended vector)."""
    return _module(variant)[0]


def fullcoord_extended_parameters(variant: str = "physical"):
    """The hoisted constants of the full-coordinate module."""
    return _module(variant)[1]


def extension_spec(variant: str = "physical") -> FunctionSpec:
    """extended_parameters as a function (plain p in, pk out), for the MATLAB printer."""
    constants = fullcoord_extended_parameters(variant)
    return FunctionSpec("extended_parameters", "The extended parameter vector pk of the full-coordinate functions.",
                        [P], [], [], sp.Matrix([*PARAMETERS, *(c.expr for c in constants)]),
                        f"{len(PARAMETERS) + len(constants)}: p, then the constants of EXTENDED_PARAMETER_NAMES")

