"""The identification model: the reduced closed-chain dynamics as a regressor times parameters.

Every link is a planar rigid body described by its *standard inertial parameters* in its
own frame (origin at the link's proximal joint, x along the link, y turned +90 deg):

    m    mass (kg)
    mx   = int x dm,  my = int y dm          first moments (kg m)
    zz   = int (x^2 + y^2) dm                inertia about the proximal joint (kg m^2)

(for link i2 the base joint A_i1, for link i3 the elbow A_i2). A description's link
(mass m, centre of mass c along the link, inertia I about it) is mx = m c, my = 0,
zz = I + m c^2. In those parameters the kinetic and potential energies are *linear*
(eqs 5.32-5.39 written with the first moments, not the centres of mass):

    link i2:  T = 1/2 zz psi_i1'^2,   V = -g . (m A_i1 + R(psi_i1) [mx, my])
    link i3:  T = 1/2 m |v_E|^2 + w (v_E . R(theta) [-my, mx]) + 1/2 zz w^2
              V = -g . (m E_i + R(theta) [mx, my]),   theta = psi_i1 + psi_i2, w = theta'

The ``thesis`` variant (Appendix A's energy, see derive/dynamics.py) spins each distal
link's central inertia I_G with the relative rate: T gains 1/2 ir (psi_i2'^2 - w^2) with
the extra parameter ir_i3 = I_G.

Lagrange's equations of the full model (eq 5.30) are then linear in the parameters pi,
tau~ = Y~(q~, q~', q~'') pi, and so is the reduced model (eq 5.72 with the reduction of
derive/reduction.py): with q~' = gamma q' and q~'' = gamma q'' + gamma' q',

    M q'' + C q' + G = gamma^T tau~ = gamma^T Y~ pi = Y(q, q', q'') pi.

**Base parameters.** Not every standard parameter acts on the motion; some act only in
fixed combinations. Rules (each a null vector n of Y, Y n = 0, checked numerically by
tests/test_regressor.py against the SVD rank of Y stacked over random states):

1. m_i2: a proximal link's mass sits on the fixed axis -- no column at all.
2. m_i3: a distal link's mass moves with the elbow, as a point mass at distance a_i2 on
   link i2: its column is a_i2^2 col(zz_i2) + a_i2 col(mx_i2), so
   zz_i2 <- zz_i2 + a_i2^2 m_i3 and mx_i2 <- mx_i2 + a_i2 m_i3.
3. The closure: a point mass at the closure point moves the same whether it belongs to
   link 13 or to link 23. Its null vector (after rule 2) is
   n = (zz12: a12^2, mx12: a12, zz13: a13^2, mx13: a13) - (zz22: a22^2, mx22: a22,
        zz23: a23^2, mx23: a23);
   mx23 is eliminated: every other parameter k becomes pi_k + (n_k / a23) mx23.
4. Without gravity the first moments of the proximal links (mx_i2, my_i2 after rules 2
   and 3) act on nothing: those four base parameters exist only when g != 0.

The base regressor's columns are the standard columns of the kept parameters (the
eliminated columns are combinations of them), so Y_base beta = Y pi exactly.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

from .dynamics import VARIANTS
from .functions import ASSEMBLY, P, QD, Q, TOL, ArrayInput, FunctionSpec, hoist_parameter_constants
from .kinematics import Stage, closure_point_stages
from .reduction import TO_VECTORS, reduced_model, to_trig_symbols
from .symbols import (CHAINS, FULL, FULL_RATES, I12, I13, I22, I23, a12, a12g, a13, a13g, a22, a22g, a23,
                      a23g, gx, gy, m12, m13, m22, m23)

__all__ = ["StandardParameter", "BaseParameter", "standard_parameters", "base_parameters", "full_torque",
           "regressor_functions", "QDD", "ACCELERATIONS", "description_values"]

ddpsi11, ddpsi21, ddpsi12, ddpsi22 = sp.symbols("ddpsi11 ddpsi21 ddpsi12 ddpsi22", real=True)
#: Full accelerations q~'' in the order of eq 5.31.
ACCELERATIONS = (ddpsi11, ddpsi21, ddpsi12, ddpsi22)
QDD = ArrayInput("qdd", (ddpsi11, ddpsi21), "active accelerations [ddpsi11, ddpsi21], rad/s^2")

_UNITS = {"m": "kg", "mx": "kg*m", "my": "kg*m", "zz": "kg*m^2", "ir": "kg*m^2"}
_MEANING = {"m": "mass", "mx": "first moment along the link", "my": "first moment across the link",
            "zz": "inertia about the link's proximal joint", "ir": "central inertia spun at the relative rate (thesis)"}


@dataclass(frozen=True)
class StandardParameter:
    """One standard inertial parameter of one link: ``kind`` in m, mx, my, zz, ir."""

    symbol: sp.Symbol
    link: str  # "12", "13", "22", "23"
    kind: str

    @property
    def name(self) -> str:
        return self.symbol.name

    @property
    def unit(self) -> str:
        return _UNITS[self.kind]


@dataclass(frozen=True)
class BaseParameter:
    """One base parameter: ``name``, its expression in standard parameters and in the
    description's quantities, unit, and whether it acts only through gravity."""

    name: str
    standard: StandardParameter  # the kept standard parameter whose column it takes
    in_standard: sp.Expr
    in_description: sp.Expr
    unit: str
    gravity_only: bool


def _links(variant: str):
    kinds = {"12": ("m", "mx", "my", "zz"), "22": ("m", "mx", "my", "zz"),
             "13": ("m", "mx", "my", "zz") + (("ir",) if variant == "thesis" else ()),
             "23": ("m", "mx", "my", "zz") + (("ir",) if variant == "thesis" else ())}
    return kinds


@lru_cache(maxsize=None)
def standard_parameters(variant: str = "physical") -> tuple[StandardParameter, ...]:
    """The standard parameters of ``variant``, ordered by link (12, 13, 22, 23), then kind."""
    if variant not in VARIANTS:
        raise ValueError(f"unknown model variant {variant!r}; derivable: {', '.join(VARIANTS)}")
    out = []
    for link, kinds in _links(variant).items():
        for kind in kinds:
            out.append(StandardParameter(sp.Symbol(f"{kind}{link}", real=True), link, kind))
    order = ("12", "13", "22", "23")
    return tuple(sorted(out, key=lambda s: (order.index(s.link), _links(variant)[s.link].index(s.kind))))


def _pi(variant: str) -> dict:
    return {s.name: s.symbol for s in standard_parameters(variant)}


def _energies(variant: str):
    """T(q~, q~') and V(q~), linear in the standard parameters."""
    pi = _pi(variant)
    T = sp.Integer(0)
    V = sp.Integer(0)
    angles = {1: (FULL[0], FULL[2]), 2: (FULL[1], FULL[3])}
    rates = {1: (FULL_RATES[0], FULL_RATES[2]), 2: (FULL_RATES[1], FULL_RATES[3])}
    for i, c in CHAINS.items():
        q1, q2 = angles[i]
        d1, d2 = rates[i]
        prox, dist = f"{i}2", f"{i}3"
        ux, uy = sp.cos(q1), sp.sin(q1)
        th, w = q1 + q2, d1 + d2
        vx, vy = sp.cos(th), sp.sin(th)
        # Link i2 rotates about its fixed base joint A_i1 = (a_i1, 0).
        mx, my = pi[f"mx{prox}"], pi[f"my{prox}"]
        T += pi[f"zz{prox}"] * d1**2 / 2
        V -= gx * (pi[f"m{prox}"] * c["a1"] + mx * ux - my * uy) + gy * (mx * uy + my * ux)
        # Link i3: frame at the elbow E_i, turned by theta.
        ex, ey = c["a1"] + c["a2"] * ux, c["a2"] * uy
        vex, vey = -c["a2"] * uy * d1, c["a2"] * ux * d1
        mx, my, m = pi[f"mx{dist}"], pi[f"my{dist}"], pi[f"m{dist}"]
        hx, hy = mx * vx - my * vy, mx * vy + my * vx  # first moment in the base frame
        T += m * (vex**2 + vey**2) / 2 + w * (-vex * hy + vey * hx) + pi[f"zz{dist}"] * w**2 / 2
        if variant == "thesis":
            T += pi[f"ir{dist}"] * (d2**2 - w**2) / 2
        V -= gx * (m * ex + hx) + gy * (m * ey + hy)
    return sp.expand(T), sp.expand(V)


@lru_cache(maxsize=None)
def full_torque(variant: str = "physical") -> sp.Matrix:
    """tau~ = d/dt dT/dq~' - dT/dq~ + dV/dq~ (eq 5.30), 4x1, in q~, q~', q~'' and pi."""
    T, V = _energies(variant)
    tau = []
    for qk, dk in zip(FULL, FULL_RATES):
        p = T.diff(dk)
        dt = sum(p.diff(qj) * dj + p.diff(dj) * aj for qj, dj, aj in zip(FULL, FULL_RATES, ACCELERATIONS))
        tau.append(sp.expand(dt - T.diff(qk) + V.diff(qk)))
    return sp.Matrix(tau)


def description_values(variant: str = "physical") -> dict:
    """Each standard parameter in the description's quantities (mx = m c, my = 0, zz = I + m c^2)."""
    desc = {"12": (m12, a12g, I12), "13": (m13, a13g, I13), "22": (m22, a22g, I22), "23": (m23, a23g, I23)}
    out = {}
    for s in standard_parameters(variant):
        m, c, inertia = desc[s.link]
        out[s.symbol] = {"m": m, "mx": m * c, "my": sp.Integer(0), "zz": inertia + m * c**2, "ir": inertia}[s.kind]
    return out


@lru_cache(maxsize=None)
def base_parameters(variant: str = "physical") -> tuple[BaseParameter, ...]:
    """The base parameters by the grouping rules of the module docstring, in a fixed order."""
    pi = _pi(variant)
    # Rules 1 and 2: the masses leave; the distal masses join the proximal links.
    group = {s.symbol: s.symbol for s in standard_parameters(variant) if s.kind != "m"}
    lengths = {"12": a12, "22": a22, "13": a13, "23": a23}
    for i in (1, 2):
        a2, m3 = lengths[f"{i}2"], pi[f"m{i}3"]
        group[pi[f"zz{i}2"]] += a2**2 * m3
        group[pi[f"mx{i}2"]] += a2 * m3
    # Rule 3: the closure's null vector; mx23 is eliminated.
    null = {pi["zz12"]: a12**2, pi["mx12"]: a12, pi["zz13"]: a13**2, pi["mx13"]: a13,
            pi["zz22"]: -a22**2, pi["mx22"]: -a22, pi["zz23"]: -a23**2, pi["mx23"]: -a23}
    eliminated = pi["mx23"]
    carried = group.pop(eliminated)
    for k, nk in null.items():
        if k != eliminated:
            group[k] = group[k] - nk / null[eliminated] * carried
    values = description_values(variant)
    out = []
    for s in standard_parameters(variant):
        if s.symbol not in group:
            continue
        expr = sp.expand(group[s.symbol])
        regrouped = expr != s.symbol
        name = s.name + ("R" if regrouped else "")
        desc = sp.factor_terms(sp.expand(expr.xreplace(values)))
        out.append(BaseParameter(name, s, expr, desc, s.unit, gravity_only=s.link in ("12", "22") and s.kind in ("mx", "my")))
    # Those that act only through gravity last: a horizontal robot's base regressor is a prefix.
    return tuple(sorted(out, key=lambda b: b.gravity_only))


def _vector_form(expr):
    """Trig functions of q~ as the closure stages' symbols and vectors (derive/reduction.py)."""
    return sp.expand(to_trig_symbols(expr).xreplace(TO_VECTORS))


@lru_cache(maxsize=None)
def _plain_specs(variant: str) -> tuple:
    """The regressor and base-parameter functions, in the physical parameters."""
    red = reduced_model(variant)
    S = lambda n: sp.Symbol(n, real=True)  # noqa: E731
    Gamma = sp.Matrix([[S("g31"), S("g32")], [S("g41"), S("g42")]])
    stages = closure_point_stages(with_singularity=True) + list(red.stages)
    names = {st.symbol for st in stages}
    for sym in (*Gamma, S("gdq12"), S("gdq22"), FULL_RATES[2], FULL_RATES[3]):
        if sym not in names:
            raise AssertionError(f"the staged reduction no longer provides {sym}")
    # q~'' = gamma q'' + gamma' q' (eq 5.57 differentiated).
    stages.append(Stage(ddpsi12, Gamma[0, 0] * ddpsi11 + Gamma[0, 1] * ddpsi21 + S("gdq12")))
    stages.append(Stage(ddpsi22, Gamma[1, 0] * ddpsi11 + Gamma[1, 1] * ddpsi21 + S("gdq22")))
    tau = full_torque(variant)
    base = base_parameters(variant)
    cols = [b.standard.symbol for b in base]
    Yfull = sp.Matrix(4, len(cols), lambda r, c: tau[r].diff(cols[c]))
    yf = sp.zeros(4, len(cols))
    for r in range(4):
        for c in range(len(cols)):
            e = _vector_form(Yfull[r, c])
            if e != 0:
                sym = S(f"yf{r + 1}_{c + 1}")
                stages.append(Stage(sym, e))
                yf[r, c] = sym
    gamma = sp.Matrix.vstack(sp.eye(2), Gamma)
    Y = gamma.T * yf
    from .symbols import PARAMETERS
    regressor = FunctionSpec(
        "regressor", "Base regressor Y(q, q', q''): M q'' + C q' + G = Y beta (eq 5.72), row-major.",
        [Q, QD, QDD, P], [ASSEMBLY, TOL], stages, Y,
        f"2x{len(cols)}: row i = joint i, column j = base parameter j (BASE_PARAMETER_NAMES); N*m per unit of beta_j")
    values = sp.Matrix([b.in_description for b in base])
    params = FunctionSpec(
        "base_parameters", "Base parameter values beta of the description's physical parameters.",
        [P], [], [], values, f"{len(cols)}: the base parameters in the order of BASE_PARAMETER_NAMES (SI)")
    assert set(values.free_symbols) <= set(PARAMETERS)
    return regressor, params


def regressor_functions(variant: str = "physical"):
    """(specs with the extended parameter vector, hoisted constants): the regressor module."""
    specs = [FunctionSpec(s.name, s.summary, list(s.inputs), list(s.scalars), list(s.stages), s.output, s.output_doc,
                          s.output_shape) for s in _plain_specs(variant)]
    constants = hoist_parameter_constants(
        specs, "extended parameters pk = extended_parameters(p) of this module: the physical parameters in "
               "the order of PARAMETER_NAMES, then the constants of EXTENDED_PARAMETER_NAMES")
    return specs, constants
