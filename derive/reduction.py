"""Reduction to the active coordinates (Ghorbel, Chetelat & Longchamp 1994; eqs 5.56-5.72).

With lambda(q~) = 0 the loop closure (eq 5.49) and J = d lambda / d q~ = [J_a | J_p]
(columns [psi11, psi21 | psi12, psi22]), eta = [lambda; psi11; psi21] has the Jacobian of
eq 5.55 and

    gamma = (d eta / d q~)^-1 [0 0; 0 0; 1 0; 0 1] = [I_2; Gamma],  Gamma = -J_p^-1 J_a   (eq 5.61)

(the block form is the same inverse: the last two rows of d eta / d q~ are [I_2 0]).
q~' = gamma q' (eq 5.57), and differentiating J q~' = 0 along the motion gives
J gamma' q' = -J' q~', so gamma' q' = [0; -J_p^-1 (J' q~')] needs no derivative of an
inverse. Then

    M = gamma^T M~ gamma                          (eq 5.69)
    C = gamma^T M~ gamma' + gamma^T C~ gamma      (eq 5.70)
    G = gamma^T G~                                (gravity, eq 7.1, not derived in the thesis)
    q'' = M^-1 (tau - C q' - G)                   (eq 5.72 plus gravity)

dM/dt - 2C = (X^T - X) + gamma^T (dM~/dt - 2 C~) gamma with X = gamma^T M~ gamma', so C
inherits skew-symmetry from the Christoffel C~.

**Staged, not expanded.** The generated code computes these products in the order
written, each factor once, instead of expanding gamma^T M~ gamma into one polynomial:

* the entries of M~, C~ q~' and G~ (d11, d13, ..., hv1.., gt1..) and of Gamma (g31, ...)
  are named stages;
* only vectors are formed where only vectors are needed: the dynamics needs
  C q' + G = gamma^T (M~ gamma' q' + C~ q~' + G~), so neither the 2x2 Gamma' nor the
  matrix C is built for it, and gamma' q' comes from J' q~' -- the centripetal
  accelerations of the chain ends (eq 4.9 differentiated twice at zero angular
  acceleration);
* the distal links appear through the closure vectors r13 = a13 (cos, sin)(psi11 + psi12)
  and r23 (from the closure point, no trigonometric call) and their dot and cross
  products with the proximal directions (a13 cos psi12, a13 sin psi12, ...), and the
  velocity products through the links' absolute rates w13 = psi11' + psi12',
  w23 = psi21' + psi22';
* every coefficient is a polynomial in the parameters only; derive/extended.py hoists
  those into constants computed once per robot.

The full matrix C of eq 5.70 stays a public function (``reduced_coriolis``), staged the
same way with Gamma' = -J_p^-1 (J_a' + J_p' Gamma).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from .dynamics import full_model
from .kinematics import Stage, constraint_jacobian
from .symbols import (ACTIVE_RATES, FULL, FULL_RATES, TORQUES, a13, a23, dpsi11, dpsi12,
                      dpsi21, dpsi22, psi11, psi12, psi21, psi22)

__all__ = ["TRIG", "to_trig_symbols", "trig_stages_from_angles", "trig_stages_from_closure",
           "TO_VECTORS", "Reduced", "reduced_model"]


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


S = _s
c11, s11, c21, s21 = S("c11"), S("s11"), S("c21"), S("s21")
r13x, r13y, r23x, r23y = S("r13x"), S("r13y"), S("r23x"), S("r23y")
#: a13 cos psi12, a13 sin psi12, a23 cos psi22, a23 sin psi22: the distal links against
#: the proximal directions (dot and cross products).
dot12, crs12, dot22, crs22 = S("dot12"), S("crs12"), S("dot22"), S("crs22")
#: Absolute rates of the distal links.
w13, w23 = S("w13"), S("w23")

#: The trig symbols of the distal links in closure vectors (targeted rewrite rule).
TO_VECTORS = {
    S("c13"): r13x / a13, S("s13"): r13y / a13, S("c23"): r23x / a23, S("s23"): r23y / a23,
    S("cp12"): dot12 / a13, S("sp12"): crs12 / a13, S("cp22"): dot22 / a23, S("sp22"): crs22 / a23,
}
#: Passive rates in absolute rates of the distal links.
TO_ABSOLUTE_RATES = {dpsi12: w13 - dpsi11, dpsi22: w23 - dpsi21}
#: The per-state quantities the dynamics' coefficients multiply.
STATE = (c11, s11, c21, s21, r13x, r13y, r23x, r23y, dot12, crs12, dot22, crs22,
         dpsi11, dpsi21, w13, w23)


def _vector_form(expr):
    """An expression of the trig symbols and rates in closure vectors and absolute rates,
    collected by monomial of the state quantities (coefficients: parameters only)."""
    e = sp.expand(to_trig_symbols(expr).xreplace(TO_VECTORS).xreplace(TO_ABSOLUTE_RATES))
    if e == 0:
        return sp.Integer(0)
    gens = [g for g in STATE if g in e.free_symbols]
    if not gens:
        return e
    poly = sp.Poly(e, *gens)
    return sp.Add(*[coeff * sp.Mul(*[g**k for g, k in zip(gens, monom)]) for monom, coeff in poly.terms()])


def _closure_identities(expr):
    """Expand, then fold what the closure already knows (targeted rewrite rules):
    |r13|^2 = a13^2 and |r23|^2 = a23^2 (r13x^2 -> a13^2 - r13y^2, the r13y^2 terms
    cancel), and r13 x r23 = cross."""
    e = sp.expand(sp.expand(expr).xreplace({r13x**2: a13**2 - r13y**2, r23x**2: a23**2 - r23y**2}))
    return e.subs(r13x * r23y - r13y * r23x, S("cross"))


def vector_stages() -> list[Stage]:
    """dot12 = c11 r13x + s11 r13y = a13 cos psi12, crs12 = a13 sin psi12, same for chain 2."""
    return [Stage(dot12, c11 * r13x + s11 * r13y), Stage(crs12, c11 * r13y - s11 * r13x),
            Stage(dot22, c21 * r23x + s21 * r23y), Stage(crs22, c21 * r23y - s21 * r23x)]


def _staged_symmetric(name: str, matrix: sp.Matrix, stages: list, form=_vector_form) -> sp.Matrix:
    """Name every non-zero entry (upper triangle) of a symmetric matrix as a stage."""
    n = matrix.shape[0]
    out = sp.zeros(n, n)
    for r in range(n):
        for c in range(r, n):
            e = form(matrix[r, c])
            if e != 0:
                sym = S(f"{name}{r + 1}{c + 1}")
                stages.append(Stage(sym, e))
                out[r, c] = out[c, r] = sym
    return out


def _staged(name: str, matrix: sp.Matrix, stages: list, form=_vector_form) -> sp.Matrix:
    """Name every non-zero entry of a matrix (or vector) as a stage; 1-based indices."""
    out = sp.zeros(*matrix.shape)
    for r in range(matrix.shape[0]):
        for c in range(matrix.shape[1]):
            e = form(matrix[r, c])
            if e != 0:
                sym = S(f"{name}{r + 1}" if matrix.shape[1] == 1 else f"{name}{r + 1}{c + 1}")
                stages.append(Stage(sym, e))
                out[r, c] = sym
    return out


@dataclass(frozen=True)
class Reduced:
    """The staged reduction (expressions in stage symbols, trig symbols and rates).

    ``stages``: every named intermediate after the closure point, in dependency order
    (the code generator keeps the ones a function needs). ``gamma`` (4x2), ``gamma_dot``
    (4x2), ``gamma_dot_qd`` (4x1), ``inertia`` M (2x2), ``coriolis`` C (2x2), ``gravity``
    G (2x1), ``bias`` C q' + G (2x1), ``forward_dynamics`` q'' (2x1); ``full_*`` the
    trig-symbol forms of M~, C~, G~ and J (for the full-model functions).
    """

    stages: list[Stage]
    gamma: sp.Matrix
    gamma_dot: sp.Matrix
    gamma_dot_qd: sp.Matrix
    inertia: sp.Matrix
    coriolis: sp.Matrix
    gravity: sp.Matrix
    bias: sp.Matrix
    forward_dynamics: sp.Matrix
    full_inertia: sp.Matrix
    full_coriolis: sp.Matrix
    full_gravity: sp.Matrix
    constraint_jacobian: sp.Matrix


@lru_cache(maxsize=None)
def reduced_model(variant: str = "physical") -> Reduced:
    """Reduce the full model of ``variant`` to the active coordinates, staged (once per
    variant: the model and the identification module both start from it)."""
    full = full_model(variant)
    J = constraint_jacobian()  # 2x4, columns [psi11, psi21, psi12, psi22]
    # J' = sum_k dJ/dq~_k q~'_k, taken before the trig rewrite.
    J_dot = sp.zeros(2, 4)
    for qk, dqk in zip(FULL, FULL_RATES):
        J_dot += J.diff(qk) * dqk
    Jv = J.applyfunc(_vector_form)
    Ja, Jp = Jv[:, :2], Jv[:, 2:]
    stages = vector_stages()

    # det J_p = -(r13 x r23): the closure's cross product, already computed.
    det = S("det_jp")
    cross = S("cross")
    assert sp.expand(Jp.det() + (r13x * r23y - r13y * r23x)) == 0
    stages.append(Stage(det, -cross))
    adj = Jp.adjugate()  # J_p^-1 = adj(J_p) / det J_p

    # Gamma = -J_p^-1 J_a (eq 5.61), and the passive rates q_p' = Gamma q' (eq 5.57).
    Gamma = sp.Matrix(2, 2, lambda r, c: S(f"g{r + 3}{c + 1}"))
    minus_adj_ja = -(adj * Ja)
    stages += [Stage(Gamma[r, c], _closure_identities(minus_adj_ja[r, c]) / det) for r in range(2) for c in range(2)]
    passive_rates = Gamma * sp.Matrix(ACTIVE_RATES)
    stages += [Stage(dpsi12, passive_rates[0]), Stage(dpsi22, passive_rates[1])]
    stages += [Stage(w13, dpsi11 + dpsi12), Stage(w23, dpsi21 + dpsi22)]
    gamma = sp.Matrix.vstack(sp.eye(2), Gamma)

    # gamma' q' = [0; -J_p^-1 J' q~']: J' q~' is the difference of the chain ends'
    # centripetal accelerations (lambda'' at zero angular accelerations).
    jdq = _staged("jdq", J_dot * sp.Matrix(FULL_RATES), stages)
    gdq = -(adj * jdq)
    gdq_sym = sp.Matrix([S("gdq12"), S("gdq22")])
    stages += [Stage(gdq_sym[r], sp.expand(gdq[r]) / det) for r in range(2)]
    gamma_dot_qd = sp.Matrix([0, 0, gdq_sym[0], gdq_sym[1]])

    # The full model's entries as stages (eq 5.42 and G~), in closure vectors.
    Mt = _staged_symmetric("d", full.inertia, stages)
    # C~ q~': per chain a factor times (psi_i1'^2 - w_i3^2) or psi_i1'^2 (factor_terms).
    hv = _staged("hv", full.coriolis * sp.Matrix(FULL_RATES), stages, form=lambda e: sp.factor_terms(_vector_form(e)))
    Gt = _staged("gt", full.gravity, stages)

    # Bias C q' + G = gamma^T (M~ gamma' q' + C~ q~' + G~)   (eqs 5.70, 5.72)
    bt = _staged("bt", Mt * gamma_dot_qd + hv + Gt, stages, form=lambda e: e)
    bias = _staged("bias", gamma.T * bt, stages, form=sp.expand)

    # M = gamma^T M~ gamma (eq 5.69), symmetric.
    M = _staged_symmetric("mr", gamma.T * (Mt * gamma), stages, form=lambda e: e)
    G = (gamma.T * Gt).applyfunc(sp.expand)  # eq 7.1

    # The full C of eq 5.70 (public, not on the path of the dynamics):
    # Gamma' = -J_p^-1 (J_a' + J_p' Gamma).
    Jv_dot = J_dot.applyfunc(_vector_form)
    Gamma_dot = sp.Matrix(2, 2, lambda r, c: S(f"gd{r + 3}{c + 1}"))
    gd = -(adj * (Jv_dot[:, :2] + Jv_dot[:, 2:] * Gamma))
    stages += [Stage(Gamma_dot[r, c], _closure_identities(gd[r, c]) / det) for r in range(2) for c in range(2)]
    gamma_dot = sp.Matrix.vstack(sp.zeros(2, 2), Gamma_dot)
    Ct = _staged("ct", full.coriolis, stages)
    C = (gamma.T * Mt * gamma_dot + gamma.T * Ct * gamma).applyfunc(sp.expand)

    # Forward dynamics, eq 5.72 plus gravity: the 2x2 system by Cramer's rule.
    rhs = sp.Matrix([S("rhs1"), S("rhs2")])
    stages += [Stage(rhs[r], TORQUES[r] - bias[r]) for r in range(2)]
    detm = S("det_m")
    stages.append(Stage(detm, M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0]))
    qdd = sp.Matrix([(M[1, 1] * rhs[0] - M[0, 1] * rhs[1]) / detm, (M[0, 0] * rhs[1] - M[1, 0] * rhs[0]) / detm])

    return Reduced(stages, gamma, gamma_dot, gamma_dot_qd, M, C, G, bias, qdd,
                   full.inertia.applyfunc(to_trig_symbols), full.coriolis.applyfunc(to_trig_symbols),
                   full.gravity.applyfunc(to_trig_symbols), J.applyfunc(to_trig_symbols))
