"""Symbols named as in the thesis: link lengths a_ij, centres of mass a_ijg, masses m_ij.

The full coordinates are ordered as eq 5.31, q~ = [psi11, psi21, psi12, psi22]; the active
ones are q = [psi11, psi21] (eq 5.46). Rates are ``dpsi11`` ..., torques ``tau11, tau21``.
"""
from __future__ import annotations

import sympy as sp

from fivebar.contract import PARAMETER_ORDER

# Physical parameters, in the order of the generated parameter vector.
a11, a12, a13, a21, a22, a23, b = sp.symbols("a11 a12 a13 a21 a22 a23 b", real=True)
m12, m13, m22, m23 = sp.symbols("m12 m13 m22 m23", positive=True)
a12g, a13g, a22g, a23g = sp.symbols("a12g a13g a22g a23g", real=True)
I12, I13, I22, I23 = sp.symbols("I12 I13 I22 I23", positive=True)
gx, gy = sp.symbols("gx gy", real=True)

PARAMETERS = (a11, a12, a13, a21, a22, a23, b, m12, m13, m22, m23,
              a12g, a13g, a22g, a23g, I12, I13, I22, I23, gx, gy)
assert tuple(s.name for s in PARAMETERS) == PARAMETER_ORDER

# Per chain i = 1, 2: (base x, proximal length, distal length, masses, centres, inertias).
CHAINS = {
    1: dict(a1=a11, a2=a12, a3=a13, m2=m12, m3=m13, c2=a12g, c3=a13g, I2=I12, I3=I13),
    2: dict(a1=a21, a2=a22, a3=a23, m2=m22, m3=m23, c2=a22g, c3=a23g, I2=I22, I3=I23),
}

# Coordinates (eq 5.31) and rates.
psi11, psi21, psi12, psi22 = sp.symbols("psi11 psi21 psi12 psi22", real=True)
dpsi11, dpsi21, dpsi12, dpsi22 = sp.symbols("dpsi11 dpsi21 dpsi12 dpsi22", real=True)
FULL = (psi11, psi21, psi12, psi22)
FULL_RATES = (dpsi11, dpsi21, dpsi12, dpsi22)
ACTIVE = (psi11, psi21)
ACTIVE_RATES = (dpsi11, dpsi21)
PASSIVE = (psi12, psi22)
tau11, tau21 = sp.symbols("tau11 tau21", real=True)
TORQUES = (tau11, tau21)

# Mode signs, passed to the generated code as numbers (+1 or -1).
assembly = sp.Symbol("assembly", real=True)
working1, working2 = sp.symbols("working1 working2", real=True)
# Tool point (inverse kinematics input), metres.
x_tool, y_tool = sp.symbols("x_tool y_tool", real=True)
