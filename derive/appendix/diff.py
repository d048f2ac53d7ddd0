"""`make diff-appendix`: the printed equations against the derivation, machine-checked.

    python -m fivebar.derive.appendix.diff [--check] [--quiet]

For every printed entry (Appendix A, Appendix B, eqs 4.12-4.16, 4.24-4.28, 5.40, 5.41
and the k_ij of eq 5.55), each reading (literal, and repaired where a repair is held)
is compared with both model variants:

- symbolically where SymPy can decide it (Appendix A, k_ij, eqs 5.40/5.41), with the
  thesis's rod inertias I_ij = m_ij a_ij^2 / 12 substituted into the derivation;
- numerically otherwise, at 60 random *consistent* states (loop closed to machine
  precision by the closed-form passive angles, passive rates from gamma), tolerance
  1e-9 relative; a match is then retried with other link lengths to tell a formula that
  holds for any five-bar from one with the Quanser lengths baked in.

Coriolis entries that differ are checked row-wise: if the printed row gives the same
C q' the verdict is ``factorization-differs``. The kinetic energy Appendix A encodes is
identified by comparing the inertia matrices of three candidate energies, and its effect
on the reduced model is measured over the workspace. Writes generated/appendix_diff.json
and docs/errata.md (from templates/errata.md.j2).
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import re
import sys
import time
from pathlib import Path

import numpy as np
import sympy as sp

from fivebar.description import load_description
from fivebar.errors import FivebarError
from fivebar.thesis_tables import TABLE6, TABLE7, TABLE11, TABLE12_GAINS, THESIS_POSES_DEG
from fivebar.units import deg_to_rad, m_to_mm, mm_to_m, rad_to_deg

from .. import kinematics
from ..codegen import render
from ..outputs import ensure_hash_seed, write_or_check
from ..dynamics import VARIANTS, full_model
from ..symbols import FULL, FULL_RATES, I12, I13, I22, I23, PARAMETERS, a12, a13, a22, a23, m12, m13, m22, m23
from .model import GeneratedModel
from .latex import LatexError
from .latex import parse as _parse_latex
from .printed import PRINTED
from .readings import REPAIRS, check_repair
from .verdicts import table6_hypotheses, table7_hypotheses

ROOT = Path(__file__).resolve().parents[2]
#: The derivation's own symbols, so that a printed a12 or m13 is the derivation's a12, m13.
SYMBOLS = {s.name: s for s in (*PARAMETERS, *FULL, *FULL_RATES)}


def parse(text: str, side: str = "rhs") -> sp.Expr:
    """Read a printed equation into the derivation's symbols."""
    return _parse_latex(text, side=side, symbols=dict(SYMBOLS))
REL_TOL = 1e-9
N_STATES = 60
#: Their bounding box (deg): the robot's operating range as the thesis uses it.
OPERATING_BOX_DEG = [[85.0, 150.31], [0.0, 90.0]]
ROD = {I12: m12 * a12**2 / 12, I13: m13 * a13**2 / 12, I22: m22 * a22**2 / 12, I23: m23 * a23**2 / 12}
#: Other link lengths (m) for the "does it hold for any five-bar" test.
OTHER_LENGTHS = {"a12": 0.11, "a13": 0.14, "a22": 0.09, "a23": 0.125}


def _fmt(x):
    """Floats rounded to 3 significant digits: the report must not depend on the last ulp."""
    return None if x is None else float(f"{x:.2e}")


# --- states -----------------------------------------------------------------------------

class States:
    """Consistent states of a robot: q~, q~' (60 x 4) and the derived reduced M, C."""

    def __init__(self, robot: GeneratedModel, n=N_STATES, seed=7):
        rng = np.random.default_rng(seed)
        q = []
        while len(q) < n:
            cand = rng.uniform([np.pi / 6, -np.pi / 6], [np.pi, 5 * np.pi / 6], size=2)
            try:
                qt = robot.full_coordinates(cand)
            except FivebarError:
                continue
            if abs(np.sin(qt[1] + qt[3] - qt[0] - qt[2])) > 0.2:  # well away from singularities
                q.append(cand)
        self.q = np.array(q)
        self.qd = rng.uniform(-2, 2, size=self.q.shape)
        self.qt = robot.full_coordinates(self.q)
        self.qtd = np.einsum("nij,nj->ni", robot.gamma(self.q), self.qd)
        self.M = robot.reduced_inertia(self.q)
        self.C = robot.reduced_coriolis(self.q, self.qd)
        P = robot.parameters
        e1 = np.stack([P.a11 + P.a12 * np.cos(self.qt[:, 0]) + P.a13 * np.cos(self.qt[:, 0] + self.qt[:, 2]),
                       P.a12 * np.sin(self.qt[:, 0]) + P.a13 * np.sin(self.qt[:, 0] + self.qt[:, 2])], -1)
        e2 = np.stack([P.a21 + P.a22 * np.cos(self.qt[:, 1]) + P.a23 * np.cos(self.qt[:, 1] + self.qt[:, 3]),
                       P.a22 * np.sin(self.qt[:, 1]) + P.a23 * np.sin(self.qt[:, 1] + self.qt[:, 3])], -1)
        assert np.abs(e1 - e2).max() < 1e-14, "states must close the loop to machine precision"
        self.env = {n: float(getattr(P, n)) for n in ("a11", "a12", "a13", "a21", "a22", "a23", "m12", "m13",
                                                       "m22", "m23", "a12g", "a13g", "a22g", "a23g")}
        for k, name in enumerate(("psi11", "psi21", "psi12", "psi22")):
            self.env[name] = self.qt[:, k]
            self.env["d" + name] = self.qtd[:, k]


def _evaluate(expr: sp.Expr, env: dict) -> np.ndarray:
    syms = sorted(expr.free_symbols, key=lambda s: s.name)
    missing = [s.name for s in syms if s.name not in env]
    if missing:
        raise LatexError(f"unknown symbols {missing}")
    fn = sp.lambdify(syms, expr, "numpy")
    with np.errstate(all="ignore"):
        return np.broadcast_to(np.asarray(fn(*[env[s.name] for s in syms]), dtype=float), (N_STATES,))


def _rel_err(value, ref) -> float:
    floor = max(np.abs(ref).max() * 1e-9, 1e-300)
    with np.errstate(all="ignore"):
        err = np.abs(value - ref) / np.maximum(np.abs(ref), floor)
    return float(np.nanmax(err)) if np.all(np.isfinite(err)) else float("inf")


# --- the catalogue ----------------------------------------------------------------------

def _targets():
    """id -> (kind, indices) for every matrix entry."""
    t = {}
    for k in range(16):
        t[f"A.{k + 1}"] = ("full_inertia", divmod(k, 4))
        t[f"A.{k + 17}"] = ("full_coriolis", divmod(k, 4))
    for k in range(4):
        t[f"B.{k + 1}"] = ("reduced_inertia", divmod(k, 2))
        t[f"B.{k + 5}"] = ("reduced_coriolis", divmod(k, 2))
    for r in range(2):
        for c in range(4):
            t[f"5.55/k{r + 1}{c + 1}"] = ("constraint_jacobian", (r, c))
    return t


TARGETS = _targets()


def readings(entry_id: str):
    """(name, text) of each reading held for an entry."""
    out = [("literal", PRINTED[entry_id])]
    if entry_id in REPAIRS:
        out.append(("repaired", check_repair(entry_id)))
    return out


def _record(entry_id, reading, variant, verdict, holds_for, err, diagnosis):
    return {"id": entry_id, "reading": reading, "variant": variant, "verdict": verdict,
            "holds_for": holds_for, "max_rel_err": _fmt(err), "diagnosis": diagnosis}


def _derived_symbolic(kind, rc, variant):
    r, c = rc
    if kind == "full_inertia":
        return full_model(variant).inertia[r, c].subs(ROD)
    if kind == "full_coriolis":
        return full_model(variant).coriolis[r, c].subs(ROD)
    return kinematics.constraint_jacobian()[r, c]


def _symbolic_equal(a, b) -> bool:
    return sp.expand(sp.expand_trig(a - b)) == 0


class Differ:
    def __init__(self, quiet=False):
        self.quiet = quiet
        self.start = time.perf_counter()
        self.params = load_description()
        self.robots = {v: GeneratedModel(self.params, v) for v in VARIANTS}
        self.states = {v: States(self.robots[v]) for v in VARIANTS}
        other = dataclasses.replace(self.params, **OTHER_LENGTHS)
        self.other_robots = {v: GeneratedModel(other, v) for v in VARIANTS}
        self.other_states = {v: States(self.other_robots[v]) for v in VARIANTS}
        self.records = []

    def progress(self, text):
        if not self.quiet:
            print(f"[{time.perf_counter() - self.start:6.1f} s] {text}", file=sys.stderr, flush=True)

    # matrix entries ------------------------------------------------------------------

    def matrix_entries(self):
        for entry_id, (kind, rc) in TARGETS.items():
            for reading, text in readings(entry_id):
                for variant in VARIANTS:
                    self.records.append(self._matrix_entry(entry_id, kind, rc, reading, text, variant))

    def _parse(self, text):
        try:
            return parse(text), None
        except LatexError as exc:
            return None, str(exc)

    def _matrix_entry(self, entry_id, kind, rc, reading, text, variant):
        expr, problem = self._parse(text)
        if expr is None:
            return _record(entry_id, reading, variant, "unparseable", None, None, f"cannot be read: {problem}")
        st = self.states[variant]
        if kind in ("full_inertia", "full_coriolis", "constraint_jacobian"):
            derived = _derived_symbolic(kind, rc, variant)
            err = _rel_err(_evaluate(expr, st.env), _evaluate(derived, st.env)) if derived != 0 or expr != 0 else 0.0
            if _symbolic_equal(expr, derived):
                return _record(entry_id, reading, variant, "match", "all-parameters", err,
                               "symbolically equal to the derivation (with I_ij = m_ij a_ij^2/12)")
            if kind == "full_coriolis":
                row = self._coriolis_row_matches(rc[0], variant)
                if row:
                    return _record(entry_id, reading, variant, "factorization-differs", None, err,
                                   "entry differs, but the printed row gives the derivation's C~ q~' "
                                   "(another factorisation of the same forces)")
            return _record(entry_id, reading, variant, "mismatch", None, err,
                           f"printed - derived = {sp.simplify(expr - derived)}")
        value = _evaluate(expr, st.env)
        ref = (st.M if kind == "reduced_inertia" else st.C)[:, rc[0], rc[1]]
        err = _rel_err(value, ref)
        if err < REL_TOL:
            ost = self.other_states[variant]
            oerr = _rel_err(_evaluate(expr, ost.env), (ost.M if kind == "reduced_inertia" else ost.C)[:, rc[0], rc[1]])
            holds = "all-parameters" if oerr < REL_TOL else "thesis-parameters-only"
            why = ("numerically equal at 60 consistent states" if holds == "all-parameters" else
                   f"numerically equal at 60 consistent states with the Quanser lengths; with other lengths "
                   f"off by {oerr:.1e}: the bare numbers are link lengths in metres "
                   "(8 = 1/a13, 16/25 = a22/a13, 20/23 = a12/a23, 200/23 = 1/a23)")
            return _record(entry_id, reading, variant, "match", holds, err, why)
        return _record(entry_id, reading, variant, "mismatch", None, err,
                       "parses, but evaluates to something else" + (
                           " (the literal nesting of its parentheses; see the repaired reading)"
                           if reading == "literal" and entry_id in REPAIRS else ""))

    def _coriolis_row_matches(self, row, variant):
        derived = full_model(variant).coriolis.subs(ROD)
        printed = []
        for col in range(4):
            expr, _ = self._parse(PRINTED[f"A.{17 + 4 * row + col}"])
            if expr is None:
                return False
            printed.append(expr)
        lhs = sum(printed[c] * FULL_RATES[c] for c in range(4))
        rhs = sum(derived[row, c] * FULL_RATES[c] for c in range(4))
        return _symbolic_equal(lhs, rhs)

    # eqs 5.40 and 5.41 -----------------------------------------------------------------

    def lagrange_rows(self):
        acc = {n: sp.Symbol("dd" + n.name, real=True) for n in FULL}
        for entry_id, j in (("5.40", 1), ("5.41", 2)):
            for reading, text in readings(entry_id):
                for variant in VARIANTS:
                    model = full_model(variant)
                    fails = []
                    for i in (1, 2):
                        expr = _for_chain(parse(text, side="middle"), i)
                        row = FULL.index(sp.Symbol(f"psi{i}{j}", real=True))
                        derived = (sum(model.inertia[row, c] * acc[FULL[c]] for c in range(4))
                                   + sum(model.coriolis[row, c] * FULL_RATES[c] for c in range(4))).subs(ROD)
                        if not _symbolic_equal(expr, derived):
                            fails.append((i, sp.factor(sp.expand(expr - derived))))
                    if fails:
                        diag = "; ".join(f"chain {i}: printed - derived = {d}" for i, d in fails)
                        self.records.append(_record(entry_id, reading, variant, "mismatch", None, None, diag))
                    else:
                        self.records.append(_record(entry_id, reading, variant, "match", "all-parameters", 0.0,
                                                    "symbolically equal for both chains"))

    # chapter 4 closed forms --------------------------------------------------------------

    def kinematic_formulas(self, q=None, record=True, where="workspace states"):
        """Eqs 4.12-4.16 and 4.24-4.28 at consistent states (the whole workspace by default).

        Records verdicts when ``record``; returns {entry id: fraction of states right}.
        """
        robot = self.robots["physical"]
        if q is None:
            rng = np.random.default_rng(11)
            q = rng.uniform(-np.pi, np.pi, size=(4000, 2))
        q = np.asarray(q, float)
        ok = ~np.ma.getmaskarray(robot.tool_position(q, masked=True))[:, 0]
        q = q[ok][:1000]
        qt = robot.full_coordinates(q)
        fractions = {}
        env = {n: float(getattr(self.params, n)) for n in ("a11", "a12", "a13", "a21", "a22", "a23")}
        env.update({name: qt[:, k] for k, name in enumerate(("psi11", "psi21", "psi12", "psi22"))})
        n = len(q)

        def ev(expr, extra=None):
            e = dict(env, **(extra or {}))
            syms = sorted(expr.free_symbols, key=lambda s: s.name)
            with np.errstate(all="ignore"):
                return np.broadcast_to(np.asarray(sp.lambdify(syms, expr, "numpy")(*[e[s.name] for s in syms]), float), (n,))

        def same_angle(a, b):
            return np.abs(np.angle(np.exp(1j * (a - b)))) < 1e-9

        failed = {}

        def add(entry_id, holds, diag_ok, diag_part):
            frac = float(np.mean(holds))
            fractions[entry_id] = round(frac, 4)
            if n <= 50:  # a short list of named poses: say which fail
                failed[entry_id] = [[round(float(v), 2) for v in rad_to_deg(q[k])] for k in np.nonzero(~np.asarray(holds))[0]]
            if not record:
                return
            for variant in VARIANTS:
                if frac == 1.0:
                    self.records.append(_record(entry_id, "literal", variant, "match", "all-parameters", None, diag_ok))
                else:
                    self.records.append(_record(entry_id, "literal", variant, "mismatch", None, None,
                                                f"{diag_part} at {100 * frac:.1f}% of {n} {where}"))

        zeta, kappa = parse(PRINTED["4.14"]), parse(PRINTED["4.15"])
        eps = parse(PRINTED["4.16"]).xreplace({sp.Symbol("zeta", real=True): zeta, sp.Symbol("kappa", real=True): kappa})
        Z, K, E = ev(zeta), ev(kappa), ev(eps)
        th23 = qt[:, 1] + qt[:, 3]
        e2x = env["a21"] + env["a22"] * np.cos(qt[:, 1]) - env["a11"] - env["a12"] * np.cos(qt[:, 0])
        e2y = env["a22"] * np.sin(qt[:, 1]) - env["a12"] * np.sin(qt[:, 0])
        add("4.14", np.abs(Z - e2x) < 1e-12, "zeta = x of elbow 21 minus x of elbow 11", "holds")
        add("4.15", np.abs(K - e2y) < 1e-12, "kappa = y of elbow 21 minus y of elbow 11", "holds")
        add("4.16", np.abs(Z * np.cos(th23) + K * np.sin(th23) - E) < 1e-12,
            "epsilon = (zeta, kappa) . u23 as the closure requires", "the closure identity holds")
        f413 = parse(PRINTED["4.13"]).xreplace({sp.Symbol("zeta", real=True): zeta, sp.Symbol("kappa", real=True): kappa,
                                                  sp.Symbol("varepsilon", real=True): parse(PRINTED["4.16"])})
        f413 = f413.xreplace({sp.Symbol("zeta", real=True): zeta, sp.Symbol("kappa", real=True): kappa})
        plus, minus = ev(f413, {"pm": 1.0}), ev(f413, {"pm": -1.0})
        holds = same_angle(plus, qt[:, 3]) | same_angle(minus, qt[:, 3])
        add("4.13", holds, "reproduces psi22 with one of the two signs",
            "arccos returns psi21 + psi22 in [0, pi] only: right")
        f412 = parse(PRINTED["4.12"])
        add("4.12", same_angle(ev(f412), qt[:, 2]), "reproduces psi12",
            "arcsin returns psi11 + psi12 in [-pi/2, pi/2] only: right")
        # Inverse kinematics, eq 4.24 with 4.25-4.27, per chain, at the closure point.
        px = env["a11"] + env["a12"] * np.cos(qt[:, 0]) + env["a13"] * np.cos(qt[:, 0] + qt[:, 2])
        py = env["a12"] * np.sin(qt[:, 0]) + env["a13"] * np.sin(qt[:, 0] + qt[:, 2])
        defs = {name: parse(PRINTED[i]) for name, i in (("Gamma_i", "4.25"), ("Theta_i", "4.26"), ("Upsilon_i", "4.27"))}
        f424 = parse(PRINTED["4.24"]).xreplace({sp.Symbol(k, real=True): v for k, v in defs.items()})
        all_hold, ident = [], []
        for i, (base, prox, dist) in enumerate((("a11", "a12", "a13"), ("a21", "a22", "a23"))):
            extra = {"ai1": env[base], "ai2": env[prox], "ai3": env[dist], "x_tool": px, "y_tool": py}
            g, t, u = (ev(defs[k], extra) for k in ("Gamma_i", "Theta_i", "Upsilon_i"))
            ident.append(np.abs(g * np.cos(qt[:, i]) + t * np.sin(qt[:, i]) - u) < 1e-12)
            a, b = ev(f424, dict(extra, pm=1.0)), ev(f424, dict(extra, pm=-1.0))
            all_hold.append(same_angle(a, qt[:, i]) | same_angle(b, qt[:, i]))
        for k in ("4.25", "4.26", "4.27"):
            add(k, ident[0] & ident[1], "Gamma cos psi_i1 + Theta sin psi_i1 = Upsilon holds (law of cosines)",
                "the law-of-cosines identity holds")
        add("4.24", all_hold[0] & all_hold[1], "reproduces psi_i1 with one of the two signs",
            "arccos returns psi_i1 in [0, pi] only: right")
        # Eq 4.28 restates 4.24, 4.12, 4.13 (its OCR reads Upsilon_i as r_i and Theta_i as theta_i).
        rows = _bmatrix_rows(PRINTED["4.28"])
        for name, row_text in zip(("psi11", "psi21", "psi12", "psi22"), rows):
            expr = parse("= " + row_text)
            if name in ("psi11", "psi21"):
                i = 1 if name == "psi11" else 2
                sub = {sp.Symbol(k.replace("_i", f"_{i}"), real=True): v.xreplace({sp.Symbol(s, real=True): sp.Symbol(s.replace("i", str(i), 1), real=True)
                                                                     for s in ("ai1", "ai2", "ai3")})
                       for k, v in defs.items()}
                expr = expr.xreplace(sub)
                k = i - 1
                extra = {"x_tool": px, "y_tool": py}
                h = same_angle(ev(expr, dict(extra, pm=1.0)), qt[:, k]) | same_angle(ev(expr, dict(extra, pm=-1.0)), qt[:, k])
                add(f"4.28/{name}", h, "as eq 4.24", "as eq 4.24, arccos: right")
            elif name == "psi12":
                add(f"4.28/{name}", same_angle(ev(expr), qt[:, 2]), "as eq 4.12", "as eq 4.12, arcsin: right")
            else:
                e = expr.xreplace({sp.Symbol("zeta", real=True): zeta, sp.Symbol("kappa", real=True): kappa,
                                   sp.Symbol("varepsilon", real=True): parse(PRINTED["4.16"])})
                e = e.xreplace({sp.Symbol("zeta", real=True): zeta, sp.Symbol("kappa", real=True): kappa})
                h = same_angle(ev(e, {"pm": 1.0}), qt[:, 3]) | same_angle(ev(e, {"pm": -1.0}), qt[:, 3])
                add(f"4.28/{name}", h, "as eq 4.13", "as eq 4.13, arccos: right")
        out = {"states": n, "fraction_right": fractions}
        if n <= 50:
            out["failed"] = failed
        return out

    def operating_range(self):
        """Eqs 4.12/4.13/4.24 (and 4.28) where the thesis's robot works, not over (-pi, pi]^2.

        Two sets: 1000 reachable states uniform in the box spanned by every pose the thesis
        tabulates (OPERATING_BOX_DEG, or the description's joint limits when it has them),
        and those tabulated poses themselves.
        """
        limits = getattr(self.params, "joint_limits", None)
        box = np.radians(OPERATING_BOX_DEG) if limits is None else np.asarray(limits, float)
        rng = np.random.default_rng(12)
        q = rng.uniform(box[:, 0], box[:, 1], size=(4000, 2))
        uniform = self.kinematic_formulas(q, record=False)
        tab = self.kinematic_formulas(np.radians(THESIS_POSES_DEG), record=False)
        return {"box_deg": np.degrees(box).round(2).tolist(), "from": "joint_limits" if limits is not None else
                "the poses the thesis tabulates (Tables 6 rows 1-6, 7, 10, 14, 15, 16)",
                "uniform": uniform, "tabulated": tab}

    # kinetic energy ----------------------------------------------------------------------

    def kinetic_energy(self):
        """Which kinetic energy Appendix A encodes, and what it does to the reduced model."""
        phys, thesis = full_model("physical"), full_model("thesis")
        d13, d23 = sp.Symbol("dpsi12", real=True), sp.Symbol("dpsi22", real=True)
        a13g, a23g = sp.Symbol("a13g", real=True), sp.Symbol("a23g", real=True)
        # Eq 5.35 (and 5.38): the relative-rate rotation with the parallel-axis term on top.
        t535 = thesis.kinetic + sp.Rational(1, 2) * (m13 * a13g**2 * d13**2 + m23 * a23g**2 * d23**2)
        candidates = {
            "physical (rigid body: 1/2 m v_G^2 + 1/2 I_G (psi_i1' + psi_i2')^2)": phys.kinetic,
            "relative rate (1/2 m v_G^2 + 1/2 I_G psi_i2'^2) = the thesis variant": thesis.kinetic,
            "eqs 5.35/5.38 as printed (1/2 m v_G^2 + 1/2 (I_G + m a_i3g^2) psi_i2'^2)": t535,
        }
        appendix = sp.Matrix(4, 4, lambda r, c: parse(PRINTED[f"A.{4 * r + c + 1}"]))
        acc = [sp.Symbol("dd" + s.name, real=True) for s in FULL]
        eq = {}
        for entry_id in ("5.40", "5.41"):
            expr = _for_chain(parse(PRINTED[entry_id], side="middle"), 1)
            eq[entry_id] = [sp.expand(expr).coeff(a) for a in (acc[0], acc[2])]  # coefficients of psi11'', psi12''
        rows = []
        for name, T in candidates.items():
            M = sp.hessian(T, FULL_RATES).subs(ROD)
            rows.append({
                "energy": name,
                "appendix_A": all(_symbolic_equal(M[r, c], appendix[r, c]) for r in range(4) for c in range(4)),
                "eq_5.40": all(_symbolic_equal(M[0, c], eq["5.40"][k]) for k, c in enumerate((0, 2))),
                "eq_5.41": all(_symbolic_equal(M[2, c], eq["5.41"][k]) for k, c in enumerate((0, 2))),
            })
        # The effect on the reduced model over the workspace.
        st = States(self.robots["physical"], n=N_STATES)
        rng = np.random.default_rng(5)
        q = []
        rp, rt = self.robots["physical"], self.robots["thesis"]
        while len(q) < 2000:
            cand = rng.uniform(-np.pi, np.pi, size=(4000, 2))
            pts = rp.tool_position(cand, masked=True)
            cand = cand[~np.ma.getmaskarray(pts)[:, 0]]
            sing = np.abs(np.sin(rp.full_coordinates(cand)[:, [0, 2]].sum(-1) - rp.full_coordinates(cand)[:, [1, 3]].sum(-1)))
            q.extend(cand[sing > 0.05])
        q = np.array(q[:2000])
        qd = rng.uniform(-2, 2, size=q.shape)
        Mp, Mt = rp.reduced_inertia(q), rt.reduced_inertia(q)
        cp = np.einsum("nij,nj->ni", rp.reduced_coriolis(q, qd), qd)
        ct = np.einsum("nij,nj->ni", rt.reduced_coriolis(q, qd), qd)
        dm = np.linalg.norm(Mt - Mp, axis=(1, 2)) / np.linalg.norm(Mp, axis=(1, 2))
        dc = np.linalg.norm(ct - cp, axis=1) / np.linalg.norm(cp, axis=1)

        def stats(x):
            return {"min": _fmt(x.min()), "median": _fmt(np.median(x)), "p95": _fmt(np.percentile(x, 95)), "max": _fmt(x.max())}

        h = 1e-6
        skew = {}
        for v in VARIANTS:
            r = self.robots[v]
            Md = (r.reduced_inertia(st.q + h * st.qd) - r.reduced_inertia(st.q - h * st.qd)) / (2 * h)
            N = Md - 2 * r.reduced_coriolis(st.q, st.qd)
            sym = np.abs(N + np.swapaxes(N, 1, 2)).max(axis=(1, 2)) / np.abs(Md).max(axis=(1, 2))
            full = full_model(v)
            Mdot = sum((full.inertia.diff(qk) * dqk for qk, dqk in zip(FULL, FULL_RATES)), sp.zeros(4, 4))
            Nf = (Mdot - 2 * full.coriolis).applyfunc(sp.expand)
            skew[v] = {"full_symbolic": bool((Nf + Nf.T).applyfunc(sp.expand) == sp.zeros(4, 4)),
                       "reduced_max_rel_asymmetry": _fmt(sym.max())}
        inertia_terms = {
            "physical d~11 - appendix d~11": str(sp.simplify(phys.inertia[0, 0].subs(ROD) - appendix[0, 0])),
            "physical d~13 - appendix d~13": str(sp.simplify(phys.inertia[0, 2].subs(ROD) - appendix[0, 2])),
            "physical d~33 - appendix d~33": str(sp.simplify(phys.inertia[2, 2].subs(ROD) - appendix[2, 2])),
        }
        return {"candidates": rows, "reduced_inertia_rel_diff": stats(dm), "reduced_coriolis_force_rel_diff": stats(dc),
                "states": len(q), "skew_symmetry": skew, "inertia_differences": inertia_terms}

    # tables ------------------------------------------------------------------------------

    def tables(self):
        robot = self.robots["physical"]
        t6 = []
        for psi11, psi21, x, y in TABLE6:
            got = m_to_mm(robot.tool_position(deg_to_rad([psi11, psi21])))
            err = float(np.abs(got - [x, y]).max())
            row = {"psi11_deg": psi11, "psi21_deg": psi21, "printed_mm": [x, y], "computed_mm": [round(float(v), 3) for v in got],
                   "max_err_mm": round(err, 3), "reproduced": err < 0.01}
            if err >= 0.01:
                q = rad_to_deg(robot.inverse_kinematics(mm_to_m([x, y])))
                row["angles_that_give_the_printed_point_deg"] = [round(float(v), 2) for v in q]
                row["hypotheses"] = table6_hypotheses(self.params, (psi11, psi21), (x, y))
            t6.append(row)
        t7 = []
        for x, y, *ref in TABLE7:
            got = rad_to_deg(robot.inverse_kinematics(mm_to_m([x, y]), full=True))
            err = np.abs(got - np.array(ref))
            row = {"point_mm": [x, y], "printed_as_mm": [y, x], "printed_deg": ref,
                   "computed_deg": [round(float(v), 3) for v in got], "max_err_active_deg": round(float(err[:2].max()), 3),
                   "max_err_passive_deg": round(float(err[2:].max()), 3),
                   "reproduced": bool(err.max() < 0.01)}
            hyp = table7_hypotheses(self.params, (x, y), ref)
            row["closure_gap_mm"] = hyp["closure_gap_mm"]
            if not row["reproduced"]:
                row["hypotheses"] = hyp
            t7.append(row)
        # b from Table 6, rows 1-6: least squares of the tool offset along link 13.
        P0 = dataclasses.replace(self.params, b=0.0)
        r0 = GeneratedModel(P0)
        qs = deg_to_rad([r[:2] for r in TABLE6[:6]])
        closure = r0.tool_position(qs)
        qt = r0.full_coordinates(qs)
        u = np.stack([np.cos(qt[:, 0] + qt[:, 2]), np.sin(qt[:, 0] + qt[:, 2])], -1)
        d = mm_to_m([r[2:] for r in TABLE6[:6]]) - closure
        b_lsq = float((u * d).sum() / (u * u).sum())
        perp = np.abs(d[:, 0] * u[:, 1] - d[:, 1] * u[:, 0])
        # Table 12 from Table 4 (PID row) and Table 11.
        t12_printed = {j: tuple(g[k] for g in TABLE12_GAINS) for k, j in enumerate(TABLE11)}
        t12 = {}
        for j, (kcr, tcr) in TABLE11.items():
            kp = 0.6 * kcr
            rule = (kp, 2 * kp / tcr, 0.125 * kp * tcr)
            t12[j] = {"Kcr": kcr, "Tcr_s": tcr, "rule": [round(v, 6) for v in rule], "printed": list(t12_printed[j]),
                      "follows": bool(np.allclose(rule, t12_printed[j], rtol=1e-9))}
        return {"table6": t6, "table7": t7,
                "tool_offset": {"b_lsq_mm": round(b_lsq * 1e3, 4), "b_used_mm": round(self.params.b * 1e3, 3),
                                "max_perpendicular_residual_mm": round(float(perp.max() * 1e3), 4),
                                "per_row_b_mm": [round(float(v) * 1e3, 4) for v in (u * d).sum(-1)]},
                "table12": t12}

    def run(self):
        self.progress("matrix entries (Appendices A and B, eq 5.55)")
        self.matrix_entries()
        self.progress("eqs 5.40 and 5.41")
        self.lagrange_rows()
        self.progress("chapter 4 closed forms")
        workspace = self.kinematic_formulas()
        self.progress("chapter 4 closed forms over the operating range")
        operating = self.operating_range()
        self.progress("kinetic energy")
        ke = self.kinetic_energy()
        self.progress("tables")
        tables = self.tables()
        order = {k: i for i, k in enumerate(PRINTED)}
        self.records.sort(key=lambda r: (order.get(r["id"].split("/")[0] if r["id"].startswith("4.28") else r["id"], 999),
                                         r["id"], r["reading"], r["variant"]))
        repairs = {k: [dataclasses.asdict(e) for e in v] for k, v in REPAIRS.items()}
        parsed = {}
        for entry_id in PRINTED:
            parsed[entry_id] = {}
            for reading, text in readings(entry_id):
                try:
                    side = "middle" if entry_id in ("5.40", "5.41") else "rhs"
                    parsed[entry_id][reading] = None if entry_id == "4.28" else sp.sstr(parse(text, side=side))
                except LatexError:
                    parsed[entry_id][reading] = None
        return {"entries": self.records, "workspace_range": workspace, "operating_range": operating, "readings": parsed, "kinetic_energy": ke, "tables": tables, "repairs": repairs,
                "tolerance": REL_TOL, "states": N_STATES, "other_lengths_m": OTHER_LENGTHS}


def _grouped(entries):
    """One row per (id, reading) with both variants, for the document's tables."""
    rows = {}
    for e in entries:
        row = rows.setdefault((e["id"], e["reading"]), {"id": e["id"], "reading": e["reading"]})
        row[e["variant"]] = e
    for row in rows.values():
        ph, th = row["physical"], row["thesis"]
        if ph["verdict"] == th["verdict"]:
            row["diagnosis"] = th["diagnosis"]
        elif th["verdict"] == "match" and ph["verdict"] == "mismatch" and ph["max_rel_err"] is not None and th["id"].startswith("B"):
            row["diagnosis"] = f"{th['diagnosis']}; the physical model differs by up to {ph['max_rel_err']:.3g} (Appendix A's energy)"
        else:
            row["diagnosis"] = "physical: " + ph["diagnosis"] + "; thesis: " + th["diagnosis"]
    return list(rows.values())


def _for_chain(expr: sp.Expr, i: int) -> sp.Expr:
    """Eqs 5.40/5.41 are written for a generic chain i: a_i2, m_i3, psi_i1 ... -> chain i."""
    sub = {}
    for s in expr.free_symbols:
        name = re.sub(r"^(a|m|psi|dpsi|ddpsi)i(\d)", rf"\g<1>{i}\2", s.name)
        sub[s] = SYMBOLS.get(name, sp.Symbol(name, real=True))
    return expr.xreplace(sub)


def _bmatrix_rows(text: str) -> list[str]:
    """The four rows of the right-hand bmatrix of eq 4.28."""
    body = text.split("\\begin{bmatrix}")[2].split("\\end{bmatrix}")[0]
    return [r.strip() for r in body.split("\\\\")]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m fivebar.derive.appendix.diff", description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="exit 1 when the committed report is stale")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args(argv)
    ensure_hash_seed("fivebar.derive.appendix.diff", argv)
    report = Differ(quiet=args.quiet).run()
    files = {
        ROOT / "generated" / "appendix_diff.json": json.dumps(report, indent=1, sort_keys=False) + "\n",
        ROOT / "docs" / "errata.md": render("errata.md.j2", r=report, printed=PRINTED, grouped=_grouped(report["entries"]),
                                            repaired={k: check_repair(k) for k in REPAIRS},
                                            workspace_fraction=report["workspace_range"]["fraction_right"],
                                            ids_a=[f"A.{k}" for k in range(1, 33)], ids_b=[f"B.{k}" for k in range(1, 9)],
                                            ids_4=[g for g in dict.fromkeys(e["id"] for e in report["entries"])
                                                   if g[0] in "45"]),
    }
    return write_or_check(files, args.check, "run `make diff-appendix` and commit them", quiet=args.quiet, root=ROOT)


if __name__ == "__main__":
    raise SystemExit(main())
