"""Reduction to the active coordinates (Ghorbel, Chetelat & Longchamp 1994; eqs 5.56-5.72).

With lambda(q~) = 0 the loop closure (eq 5.49) and J = d lambda / d q~ = [J_a | J_p]
(columns [psi11, psi21 | psi12, psi22]), eta = [lambda; psi11; psi21] has the Jacobian of
eq 5.55 and

    gamma = (d eta / d q~)^-1 [0 0; 0 0; 1 0; 0 1] = [I_2; -J_p^-1 J_a]     (eq 5.61)

(the block form is the same inverse: the last two rows of d eta / d q~ are [I_2 0]).
q~' = gamma q' (eq 5.57), and differentiating J_a + J_p Gamma = 0 gives
Gamma' = -J_p^-1 (J_a' + J_p' Gamma), so gamma' needs no derivative of an inverse. Then

    M = gamma^T M~ gamma                          (eq 5.69)
    C = gamma^T M~ gamma' + gamma^T C~ gamma      (eq 5.70)
    G = gamma^T G~                                (gravity, eq 7.1, not derived in the thesis)
    q'' = M^-1 (tau - C q' - G)                   (eq 5.72 plus gravity)

dM/dt - 2C = (X^T - X) + gamma^T (dM~/dt - 2 C~) gamma with X = gamma^T M~ gamma', so C
inherits skew-symmetry from the Christoffel C~.

Everything is written in the cosines and sines of the relative and absolute link angles
(``cp12`` = cos psi12, ``c13`` = cos(psi11 + psi12), ...). The generated code gets those
from the closure point without any extra trigonometric call.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .dynamics import full_model
from .kinematics import Stage, constraint_jacobian
from .symbols import (ACTIVE_RATES, FULL, FULL_RATES, TORQUES, a13, a23, dpsi12,
                      dpsi22, psi11, psi12, psi21, psi22)

__all__ = ["TRIG", "trig_stages_from_angles", "trig_stages_from_closure", "Reduced", "reduced_model"]


def _s(name):
    return sp.Symbol(name, real=True)


#: Trigonometric functions of the full coordinates and the symbol standing for each.
TRIG = {
    sp.cos(psi11): _s("c11"), sp.sin(psi11): _s("s11"),
    sp.cos(psi21): _s("c21"), sp.sin(psi21): _s("s21"),
    sp.cos(psi12): _s("cp12"), sp.sin(psi12): _s("sp12"),
    sp.cos(psi22): _s("cp22"), sp.sin(psi22): _s("sp22"),
    sp.cos(psi11 + psi12): _s("c13"), sp.sin(psi11 + psi12): _s("s13"),
    sp.cos(psi21 + psi22): _s("c23"), sp.sin(psi21 + psi22): _s("s23"),
}


def to_trig_symbols(expr):
    """Replace every trig function of q~ by its symbol; fail loudly if one is left."""
    out = expr.xreplace(TRIG)
    left = out.free_symbols & set(FULL)
    if left:
        raise AssertionError(f"trig rewrite left {left} in {out}")
    return out


def trig_stages_from_angles() -> list[Stage]:
    """The trig symbols computed from q~ itself (for the full-model functions)."""
    return [Stage(sym, fn) for fn, sym in TRIG.items()]


def trig_stages_from_closure() -> list[Stage]:
    """The trig symbols computed from the closure-point stages (after c11, s11, c21, s21).

    r13 = P - E1 = a13 (cos, sin)(psi11 + psi12), and psi12 is the angle from
    (c11, s11) to r13, so its cosine and sine are a dot and a cross product.
    """
    S = _s
    c11, s11, c21, s21 = S("c11"), S("s11"), S("c21"), S("s21")
    r13x, r13y, r23x, r23y = S("r13x"), S("r13y"), S("r23x"), S("r23y")
    return [
        Stage(S("c13"), r13x / a13), Stage(S("s13"), r13y / a13),
        Stage(S("c23"), r23x / a23), Stage(S("s23"), r23y / a23),
        Stage(S("cp12"), c11 * S("c13") + s11 * S("s13")), Stage(S("sp12"), c11 * S("s13") - s11 * S("c13")),
        Stage(S("cp22"), c21 * S("c23") + s21 * S("s23")), Stage(S("sp22"), c21 * S("s23") - s21 * S("c23")),
    ]


@dataclass(frozen=True)
class Reduced:
    """Staged expressions of the reduction (all in trig symbols and rates).

    ``gamma_stages`` define the passive rows of gamma (``g31 g32 g41 g42``) and the
    passive rates; ``gamma_dot_stages`` the passive rows of gamma'. ``gamma`` (4x2),
    ``gamma_dot`` (4x2), ``inertia`` M (2x2), ``coriolis`` C (2x2), ``gravity`` G (2x1),
    ``full_*`` the trig-symbol forms of M~, C~, G~ and J.
    """

    gamma_stages: list[Stage]
    gamma_dot_stages: list[Stage]
    gamma: sp.Matrix
    gamma_dot: sp.Matrix
    inertia: sp.Matrix
    coriolis: sp.Matrix
    gravity: sp.Matrix
    full_inertia: sp.Matrix
    full_coriolis: sp.Matrix
    full_gravity: sp.Matrix
    constraint_jacobian: sp.Matrix
    forward_dynamics_stages: list[Stage]
    forward_dynamics: sp.Matrix


def reduced_model(variant: str = "physical") -> Reduced:
    """Reduce the full model of ``variant`` to the active coordinates."""
    full = full_model(variant)
    J = constraint_jacobian()  # 2x4, columns [psi11, psi21, psi12, psi22]
    # J' = sum_k dJ/dq~_k q~'_k, taken before the trig rewrite.
    J_dot = sp.zeros(2, 4)
    for qk, dqk in zip(FULL, FULL_RATES):
        J_dot += J.diff(qk) * dqk
    J, J_dot = J.applyfunc(to_trig_symbols), J_dot.applyfunc(to_trig_symbols)
    Ja, Jp = J[:, :2], J[:, 2:]
    Ja_dot, Jp_dot = J_dot[:, :2], J_dot[:, 2:]

    S = _s
    det = S("det_jp")
    stages = [Stage(det, sp.expand(Jp.det()))]
    adj = Jp.adjugate()
    Jp_inv = sp.Matrix(2, 2, lambda r, c: S(f"jpi{r}{c}"))
    stages += [Stage(Jp_inv[r, c], adj[r, c] / det) for r in range(2) for c in range(2)]
    Gamma_expr = -Jp_inv * Ja
    Gamma = sp.Matrix([[S("g31"), S("g32")], [S("g41"), S("g42")]])
    stages += [Stage(Gamma[r, c], sp.expand(Gamma_expr[r, c])) for r in range(2) for c in range(2)]
    # Passive rates from the active ones (eq 5.57).
    passive_rates = Gamma * sp.Matrix(ACTIVE_RATES)
    stages += [Stage(dpsi12, passive_rates[0]), Stage(dpsi22, passive_rates[1])]
    gamma = sp.Matrix.vstack(sp.eye(2), Gamma)

    Gamma_dot_expr = -Jp_inv * (Ja_dot + Jp_dot * Gamma)
    Gamma_dot = sp.Matrix([[S("gd31"), S("gd32")], [S("gd41"), S("gd42")]])
    dot_stages = [Stage(Gamma_dot[r, c], sp.expand(Gamma_dot_expr[r, c])) for r in range(2) for c in range(2)]
    gamma_dot = sp.Matrix.vstack(sp.zeros(2, 2), Gamma_dot)

    Mt = full.inertia.applyfunc(to_trig_symbols)
    Ct = full.coriolis.applyfunc(to_trig_symbols)
    Gt = full.gravity.applyfunc(to_trig_symbols)

    M = (gamma.T * Mt * gamma).applyfunc(sp.expand)
    C = (gamma.T * Mt * gamma_dot + gamma.T * Ct * gamma).applyfunc(sp.expand)
    G = (gamma.T * Gt).applyfunc(sp.expand)

    # Forward dynamics, eq 5.72 plus gravity: solve the 2x2 system by Cramer's rule.
    Mr = sp.Matrix(2, 2, lambda r, c: S(f"mr{r}{c}"))
    h = sp.Matrix([S("hr0"), S("hr1")])
    qd = sp.Matrix(ACTIVE_RATES)
    rhs = sp.Matrix(TORQUES) - C * qd - G
    fd_stages = [Stage(Mr[r, c], M[r, c]) for r in range(2) for c in range(2)]
    fd_stages += [Stage(h[r], rhs[r]) for r in range(2)]
    fd_stages.append(Stage(S("det_m"), Mr[0, 0] * Mr[1, 1] - Mr[0, 1] * Mr[1, 0]))
    detm = S("det_m")
    qdd = sp.Matrix([(Mr[1, 1] * h[0] - Mr[0, 1] * h[1]) / detm, (Mr[0, 0] * h[1] - Mr[1, 0] * h[0]) / detm])
    return Reduced(stages, dot_stages, gamma, gamma_dot, M, C, G, Mt, Ct, Gt, J, fd_stages, qdd)
