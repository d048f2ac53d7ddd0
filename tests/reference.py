"""An independent, plain-NumPy formulation of the five-bar dynamics, for the tests.

Nothing here uses the derivation, the generated code or gamma. The mechanism is four
planar rigid bodies in the full coordinates q~ = [psi11, psi21, psi12, psi22]; each body's
centre of mass is a sum of rotating vectors l_k u(phi_k) with phi_k = S_k . q~, so its
Jacobian and velocity-product acceleration come straight from kinematics. The loop closure
is enforced by Lagrange multipliers (the KKT system of the constrained Newton-Euler /
Gibbs-Appell equations):

    [ M~  A^T ] [ q~'' ]   [ tau~ - h ]
    [ A   0   ] [ -mu  ] = [ -A' q~'  ]

with M~ = sum m Jv^T Jv + I Jw^T Jw, h = sum m Jv^T (Jv' q~') - sum m Jv^T g, and A the
Jacobian of the closure.
"""
from __future__ import annotations

import numpy as np

# Selection vectors: absolute angle of each link as a function of q~.
_ABS = {
    "12": np.array([1.0, 0, 0, 0]), "13": np.array([1.0, 0, 1, 0]),
    "22": np.array([0, 1.0, 0, 0]), "23": np.array([0, 1.0, 0, 1]),
}


def _u(phi):
    return np.array([np.cos(phi), np.sin(phi)])


def _uperp(phi):
    return np.array([-np.sin(phi), np.cos(phi)])


class ReferenceModel:
    """Plain NumPy rigid-body model of a five-bar, from a fivebar Parameters object."""

    def __init__(self, params, variant="physical"):
        """``variant="thesis"``: the distal links' rotational energy uses the relative rate
        psi_i2' (Appendix A's reading) instead of the absolute one."""
        self.p = params
        P = params
        spin13 = _ABS["13"] if variant == "physical" else np.array([0, 0, 1.0, 0])
        spin23 = _ABS["23"] if variant == "physical" else np.array([0, 0, 0, 1.0])
        # body: (mass, inertia about COM, base x, [(length, selection), ...], angle selection)
        self.bodies = [
            (P.m12, P.I12, P.a11, [(P.a12g, _ABS["12"])], _ABS["12"]),
            (P.m13, P.I13, P.a11, [(P.a12, _ABS["12"]), (P.a13g, _ABS["13"])], spin13),
            (P.m22, P.I22, P.a21, [(P.a22g, _ABS["22"])], _ABS["22"]),
            (P.m23, P.I23, P.a21, [(P.a22, _ABS["22"]), (P.a23g, _ABS["23"])], spin23),
        ]
        self.g = np.array([P.gx, P.gy])
        # Chain ends (closure points), as the same kind of vector sum.
        self.ends = [
            (P.a11, [(P.a12, _ABS["12"]), (P.a13, _ABS["13"])]),
            (P.a21, [(P.a22, _ABS["22"]), (P.a23, _ABS["23"])]),
        ]

    @staticmethod
    def _point(base, terms, qt, qtd):
        """Position, Jacobian (2x4) and velocity-product acceleration of a vector sum."""
        r = np.array([base, 0.0])
        J = np.zeros((2, 4))
        bias = np.zeros(2)
        for length, sel in terms:
            phi, w = sel @ qt, sel @ qtd
            r = r + length * _u(phi)
            J += length * np.outer(_uperp(phi), sel)
            bias += -length * _u(phi) * w**2
        return r, J, bias

    def passive_angles(self, q, assembly):
        """Passive angles by the law of cosines in the triangle E1-E2-P (independent closed form)."""
        P = self.p
        e1 = np.array([P.a11, 0]) + P.a12 * _u(q[0])
        e2 = np.array([P.a21, 0]) + P.a22 * _u(q[1])
        d = e2 - e1
        dist = np.hypot(*d)
        cos_a = (P.a13**2 + dist**2 - P.a23**2) / (2 * P.a13 * dist)
        if abs(cos_a) > 1:
            raise ValueError("no closure")
        base_angle = np.arctan2(d[1], d[0])
        th13 = base_angle + assembly * np.arccos(cos_a)
        pt = e1 + P.a13 * _u(th13)
        th23 = np.arctan2(*(pt - e2)[::-1])
        wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
        return np.array([wrap(th13 - q[0]), wrap(th23 - q[1])])

    def full_state(self, q, qd, assembly):
        """q~ and q~' from the active state, by a numeric solve of A q~' = 0."""
        qt = np.concatenate([q, self.passive_angles(q, assembly)])
        A, _ = self.constraint(qt, np.zeros(4))
        qtd = np.zeros(4)
        qtd[:2] = qd
        qtd[2:] = np.linalg.solve(A[:, 2:], -A[:, :2] @ qd)
        return qt, qtd

    def constraint(self, qt, qtd):
        """A = d lambda / d q~ (2x4) and A' q~' (2)."""
        r1, J1, b1 = self._point(*self.ends[0], qt, qtd)
        r2, J2, b2 = self._point(*self.ends[1], qt, qtd)
        return J1 - J2, b1 - b2

    def mass_matrix(self, qt):
        M = np.zeros((4, 4))
        for m, inertia, base, terms, sel in self.bodies:
            _, Jv, _ = self._point(base, terms, qt, np.zeros(4))
            M += m * Jv.T @ Jv + inertia * np.outer(sel, sel)
        return M

    def bias(self, qt, qtd):
        """Velocity-product plus gravity generalized forces h (4)."""
        h = np.zeros(4)
        for m, _inertia, base, terms, _sel in self.bodies:
            _, Jv, acc = self._point(base, terms, qt, qtd)
            h += m * Jv.T @ acc - m * Jv.T @ self.g
        return h

    def accelerations(self, q, qd, tau, assembly):
        """Active accelerations q'' (2) by the KKT system (Lagrange multipliers)."""
        qt, qtd = self.full_state(q, qd, assembly)
        M = self.mass_matrix(qt)
        A, Adot_qd = self.constraint(qt, qtd)
        K = np.zeros((6, 6))
        K[:4, :4] = M
        K[:4, 4:] = A.T
        K[4:, :4] = A
        rhs = np.concatenate([np.array([tau[0], tau[1], 0.0, 0.0]) - self.bias(qt, qtd), -Adot_qd])
        return np.linalg.solve(K, rhs)[:2]

    def energy(self, q, qd, assembly):
        """Kinetic plus potential energy (J) of the state."""
        qt, qtd = self.full_state(q, qd, assembly)
        kinetic = 0.5 * qtd @ self.mass_matrix(qt) @ qtd
        potential = 0.0
        for m, _inertia, base, terms, _sel in self.bodies:
            r, _, _ = self._point(base, terms, qt, qtd)
            potential -= m * self.g @ r
        return kinetic + potential

    def tool(self, q, assembly):
        P = self.p
        qt = np.concatenate([q, self.passive_angles(q, assembly)])
        r1, _, _ = self._point(*self.ends[0], qt, np.zeros(4))
        return r1 + P.b * _u(qt[0] + qt[2])


def sample_states(robot, n, rng, min_sing=0.1, qd_scale=2.0, tau_scale=0.05):
    """n random (q, qd, tau) of ``robot``'s assembly mode, closing and with |sin| >= min_sing.

    Angles uniform over the full circle; kept when the loop closes and links 13 and 23 are
    at least asin(min_sing) from aligned (checked by the independent reference geometry).
    """
    ref = ReferenceModel(robot.parameters)
    out_q = []
    while len(out_q) < n:
        q = rng.uniform(-np.pi, np.pi, size=2)
        try:
            pa = ref.passive_angles(q, robot.assembly)
        except ValueError:
            continue
        th13, th23 = q[0] + pa[0], q[1] + pa[1]
        if abs(np.sin(th23 - th13)) >= min_sing:
            out_q.append(q)
    q = np.array(out_q)
    qd = rng.uniform(-qd_scale, qd_scale, size=(n, 2))
    tau = rng.uniform(-tau_scale, tau_scale, size=(n, 2))
    return q, qd, tau
