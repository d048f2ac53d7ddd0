"""Kinematics of the five-bar (thesis chapter 4 and eqs 5.49-5.55).

Two chains i = 1, 2 start at base joints on the x axis (x = a_i1), a proximal link of
length a_i2 at absolute angle psi_i1, a distal link of length a_i3 at absolute angle
psi_i1 + psi_i2. Their ends meet at the closure point; the tool sits a distance b beyond
it along link 13 (eq 4.35).

Closed forms here replace the thesis's arcsin/arccos formulas (eqs 4.12-4.16, 4.24-4.28),
which lose the quadrant: the closure point is the intersection of two circles, the
inverse kinematics of each chain a triangle, and every angle comes out of ``atan2`` of a
cross and a dot product, so it is exact in every quadrant. Each closed form is a
:class:`Stage` list: named intermediate quantities in order, with the guards that make the
generated code return a status instead of a NaN.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from fivebar.contract import MODEL_STATUS

from .symbols import (CHAINS, FULL, a11, a12, a13, a21, a22, a23, assembly, b,
                      psi11, psi12, psi21, psi22, working1, working2, x_tool, y_tool)

__all__ = [
    "Stage", "Guard", "dh_transform", "chain_transforms", "chain_end", "loop_closure",
    "eta", "eta_jacobian", "constraint_jacobian", "closure_point_stages", "tool_point",
    "inverse_kinematics_stages", "STATUS",
]

#: Status codes returned by the generated model functions (0 = evaluated): fivebar/contract.py.
STATUS = MODEL_STATUS


@dataclass(frozen=True)
class Guard:
    """After ``symbol`` is computed: go on only while ``ok`` holds, else stop with ``status``.

    ``ok`` is a SymPy relational in already computed symbols (and, for the singularity
    guard, the run-time tolerance ``singular_tol``). The generated code tests ``!(ok)``:
    every comparison with a NaN is false, so a NaN trips the guard instead of passing it.
    """

    ok: sp.Basic
    status: str


@dataclass(frozen=True)
class Stage:
    """One named intermediate quantity ``symbol = expr``, optionally guarded."""

    symbol: sp.Symbol
    expr: sp.Basic
    guard: Guard | None = None


singular_tol = sp.Symbol("singular_tol", positive=True)


# --- Denavit-Hartenberg transforms (eqs 4.1-4.9) -----------------------------------------

def dh_transform(a, psi) -> sp.Matrix:
    """Homogeneous transform of a planar revolute joint, eq 4.3 (alpha = d = 0)."""
    c, s = sp.cos(psi), sp.sin(psi)
    return sp.Matrix([[c, -s, 0, a], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def chain_transforms(i: int) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
    """0T_i1, i1T_i2, i2T_i3 of chain i (eqs 4.4-4.6), with psi_i3 = 0 (Table 3)."""
    c = CHAINS[i]
    q1, q2 = (psi11, psi12) if i == 1 else (psi21, psi22)
    return dh_transform(c["a1"], q1), dh_transform(c["a2"], q2), dh_transform(c["a3"], 0)


def chain_end(i: int) -> sp.Matrix:
    """0P_i3ORG, the end of chain i in the base frame (eqs 4.7-4.9), 2x1."""
    t01, t12, t23 = chain_transforms(i)
    # Eq 4.8: the translation of 0T_i3. The translation of 0T_i1 is a_i1 and the next
    # frames add a_i2, a_i3 along their rotated x axes.
    total = t01 * t12 * t23
    return sp.Matrix([sp.expand_trig(sp.trigsimp(total[0, 3])), sp.expand_trig(sp.trigsimp(total[1, 3]))])


def _chain_end_direct(i: int) -> sp.Matrix:
    """Eq 4.9 written out: a_i1 + a_i2 cos psi_i1 + a_i3 cos(psi_i1 + psi_i2), ..."""
    c = CHAINS[i]
    q1, q2 = (psi11, psi12) if i == 1 else (psi21, psi22)
    return sp.Matrix([c["a1"] + c["a2"] * sp.cos(q1) + c["a3"] * sp.cos(q1 + q2),
                      c["a2"] * sp.sin(q1) + c["a3"] * sp.sin(q1 + q2)])


# --- Holonomic constraints (eqs 5.49-5.55) -----------------------------------------------

def loop_closure() -> sp.Matrix:
    """lambda(q~) = end of chain 1 - end of chain 2 (eq 5.49), 2x1."""
    return _chain_end_direct(1) - _chain_end_direct(2)


def eta() -> sp.Matrix:
    """eta(q~) = [lambda(q~); psi11; psi21] (eq 5.52), 4x1."""
    return sp.Matrix.vstack(loop_closure(), sp.Matrix([psi11, psi21]))


def eta_jacobian() -> sp.Matrix:
    """d eta / d q~ (eq 5.55), 4x4; rows 1-2 hold the k_ij."""
    return eta().jacobian(sp.Matrix(FULL))


def constraint_jacobian() -> sp.Matrix:
    """d lambda / d q~, 2x4 (the first two rows of eq 5.55)."""
    return loop_closure().jacobian(sp.Matrix(FULL))


# --- Closed-form passive angles (replaces eqs 4.12-4.16) ----------------------------------

def _sym(name: str) -> sp.Symbol:
    return sp.Symbol(name, real=True)


def closure_point_stages(with_singularity: bool = False) -> list[Stage]:
    """Stages computing the closure point and the passive angles from the active ones.

    The elbows E_i = (a_i1 + a_i2 cos psi_i1, a_i2 sin psi_i1); the closure point P is at
    distance a13 from E1 and a23 from E2. With e = E2 - E1, d^2 = |e|^2,
    P = E1 + f e + assembly * h rot90(e), f = (a13^2 - a23^2 + d^2) / (2 d^2),
    h^2 = a13^2 / d^2 - f^2 (no real P when h^2 < 0: the loop cannot close), computed as
    h = sqrt(4 a13^2 d^2 - (a13^2 - a23^2 + d^2)^2) / (2 d^2).
    psi_i2 is the angle from link i2 to link i3: atan2(cross, dot), in (-pi, pi].

    With ``with_singularity`` the stages end with the singularity measure
    s = cross(u13, u23) = sin(psi21 + psi22 - psi11 - psi12) (|s| < singular_tol stops):
    det(d lambda / d q_passive) = a13 a23 sin(psi11 + psi12 - psi21 - psi22) = -a13 a23 s.
    """
    S = _sym
    st = [
        Stage(S("c11"), sp.cos(psi11)), Stage(S("s11"), sp.sin(psi11)),
        Stage(S("c21"), sp.cos(psi21)), Stage(S("s21"), sp.sin(psi21)),
    ]
    c11, s11, c21, s21 = (x.symbol for x in st)
    e1x, e1y = a11 + a12 * c11, a12 * s11
    st += [Stage(S("ex"), a21 + a22 * c21 - e1x), Stage(S("ey"), a22 * s21 - e1y)]
    ex, ey = S("ex"), S("ey")
    st.append(Stage(S("d2"), ex**2 + ey**2, Guard(sp.Gt(S("d2"), 0), "no_closure")))
    d2 = S("d2")
    # f = g / (2 d^2) and h = sqrt(disc) / (2 d^2) with g = a13^2 - a23^2 + d^2 and
    # disc = 4 a13^2 d^2 - g^2 (= 4 d^4 h^2): the reciprocal and the square root both start
    # from d^2 and run side by side, instead of the square root waiting for the division.
    st.append(Stage(S("g"), a13**2 - a23**2 + d2))
    g = S("g")
    st.append(Stage(S("disc"), 4 * a13**2 * d2 - g**2, Guard(sp.Ge(S("disc"), 0), "no_closure")))
    st.append(Stage(S("inv2d2"), 1 / (2 * d2)))
    inv2d2 = S("inv2d2")
    st.append(Stage(S("f"), g * inv2d2))
    f = S("f")
    # The signed height assembly * h, the assembly mode folded into the reciprocal (off the
    # square root's path).
    st.append(Stage(S("side"), assembly * inv2d2))
    hs = S("hs")
    st.append(Stage(hs, sp.sqrt(S("disc")) * S("side")))
    # P - E1 and P - E2 (the distal links as vectors).
    st += [Stage(S("r13x"), f * ex - hs * ey), Stage(S("r13y"), f * ey + hs * ex)]
    r13x, r13y = S("r13x"), S("r13y")
    st += [Stage(S("r23x"), r13x - ex), Stage(S("r23y"), r13y - ey)]
    r23x, r23y = S("r23x"), S("r23y")
    st.append(Stage(psi12, sp.atan2(c11 * r13y - s11 * r13x, c11 * r13x + s11 * r13y)))
    st.append(Stage(psi22, sp.atan2(c21 * r23y - s21 * r23x, c21 * r23x + s21 * r23y)))
    if with_singularity:
        # cross = r13 x r23 = a13 a23 sin(psi21 + psi22 - psi11 - psi12); the reduction
        # reuses it as -det(J_p).
        st.append(Stage(S("cross"), r13x * r23y - r13y * r23x))
        s = S("sing")
        st.append(Stage(s, S("cross") / (a13 * a23), Guard(sp.Ge(sp.Abs(s), singular_tol), "singular")))
    return st


def tool_point() -> sp.Matrix:
    """Tool position, eq 4.35: the closure point plus b along link 13.

    beta = psi11 + psi12 - 2 pi (eq 4.34); the 2 pi drops out of cos and sin.
    """
    end = _chain_end_direct(1)
    beta = psi11 + psi12
    return end + b * sp.Matrix([sp.cos(beta), sp.sin(beta)])


# --- Closed-form inverse kinematics (replaces eqs 4.17-4.28, 4.36) -----------------------

def inverse_kinematics_stages() -> list[Stage]:
    """Stages from the tool point (x_tool, y_tool) to q~ = [psi11, psi21, psi12, psi22].

    The tool lies on the extension of link 13, at a13 + b from elbow 11; so chain 1 is a
    two-link arm of lengths a12 and a13 + b reaching the tool. Its elbow direction is the
    base-to-tool direction turned by +-alpha, cos alpha from the law of cosines
    (working1 picks the sign). The closure point follows on the segment elbow-tool
    (eq 4.36), and chain 2 (a22, a23, sign working2) reaches it. The assembly mode of the
    solution is reported as the sign of cross(E2 - E1, P - E1).
    """
    S = _sym
    st: list[Stage] = []
    L1 = a13 + b

    def chain(tag, base_x, l_prox, l_dist, px, py, w):
        rx, ry = S(f"r{tag}x"), S(f"r{tag}y")
        st.extend([Stage(rx, px - base_x), Stage(ry, py)])
        r2 = S(f"r{tag}2")
        st.append(Stage(r2, rx**2 + ry**2, Guard(sp.Gt(r2, 0), "unreachable")))
        r = S(f"r{tag}")
        st.append(Stage(r, sp.sqrt(r2)))
        c = S(f"cos{tag}")
        st.append(Stage(c, (l_prox**2 + r2 - l_dist**2) / (2 * l_prox * r)))
        sn2 = S(f"sin{tag}sq")
        st.append(Stage(sn2, 1 - c**2, Guard(sp.Ge(sn2, 0), "unreachable")))
        sn = S(f"sin{tag}")
        st.append(Stage(sn, w * sp.sqrt(sn2)))
        ux, uy = S(f"u{tag}x"), S(f"u{tag}y")  # unit vector of the proximal link
        st.extend([Stage(ux, (rx * c - ry * sn) / r), Stage(uy, (ry * c + rx * sn) / r)])
        return ux, uy

    u1x, u1y = chain("1", a11, a12, L1, x_tool, y_tool, working1)
    st.append(Stage(psi11, sp.atan2(u1y, u1x)))
    e1x, e1y = a11 + a12 * u1x, a12 * u1y
    # P = E1 + (T - E1) a13 / (a13 + b)
    px, py = S("px"), S("py")
    st.extend([Stage(px, e1x + (x_tool - e1x) * a13 / L1), Stage(py, e1y + (y_tool - e1y) * a13 / L1)])
    u2x, u2y = chain("2", a21, a22, a23, px, py, working2)
    st.append(Stage(psi21, sp.atan2(u2y, u2x)))
    e2x, e2y = a21 + a22 * u2x, a22 * u2y
    d13x, d13y, d23x, d23y = px - e1x, py - e1y, px - e2x, py - e2y
    st.append(Stage(psi12, sp.atan2(u1x * d13y - u1y * d13x, u1x * d13x + u1y * d13y)))
    st.append(Stage(psi22, sp.atan2(u2x * d23y - u2y * d23x, u2x * d23x + u2y * d23y)))
    st.append(Stage(S("assembly_out"), sp.sign((e2x - e1x) * d13y - (e2y - e1y) * d13x)))
    return st


