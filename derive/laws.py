"""The laws of the closed loop, written once; every language's copy is printed from here.

A law is an ordered list of assignments (symbol = SymPy expression of the law's inputs and
earlier symbols) plus the outputs. The same printers as the model's emit it as NumPy
(generated/laws.py, broadcasting over any batch), as a scalar C function in the generated
loop (``<prefix>_<law>``, used by the scalar and the lane loops alike: branch-free) and as
MATLAB/Octave lines (element-wise). Conditionals are Piecewise (a select in every language).

Laws here:

- ``pid_step``, the discrete PID of eq 6.7 on one joint: derivative on the error through a
  first-order filter (coefficient ``alpha`` from the cut-off and the sample rate, see
  ``filter_coefficient``), conditional integration per joint (the integral is not advanced
  while the output, feed-forward included, saturates in the direction of the error), an
  optional motor-torque feed-forward ``ff`` (0 for the plain PID; the drawing adds the
  model's torque), output the motor torque u (N m).
- ``filter_coefficient``: alpha = 1 - exp(-2 pi f_c dt) of a first-order low-pass sampled at
  1/dt (exact discretisation of the pole; alpha = 1 for an infinite cut-off).
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.printing.octave import OctaveCodePrinter

from .codegen import _CPrinter, _NumPyPrinter

__all__ = ["Law", "LAWS", "law_data"]


@dataclass(frozen=True)
class Law:
    name: str
    doc: str
    inputs: tuple      # ((symbol, meaning), ...)
    steps: tuple       # ((symbol, expr), ...) in order
    outputs: tuple     # ((symbol, meaning), ...): symbols assigned in steps


def _s(names: str):
    return sp.symbols(names, real=True)


def _pid_step() -> Law:
    e, e_prev, integral, d, kp, ki, kd, ff, dt, alpha, limit = _s("e e_prev integral d kp ki kd ff dt alpha limit")
    d_new, trial, u_trial, integral_new, u = _s("d_new trial u_trial integral_new u")
    winding = sp.And(sp.Abs(u_trial) > limit, sp.Eq(sp.sign(e), sp.sign(u_trial)))
    return Law(
        "pid_step", "One sample of the PID of eq 6.7 on one joint (motor side).",
        inputs=((e, "error set-point - measured angle (rad)"), (e_prev, "the previous sample's error (rad)"),
                (integral, "integral of the error so far (rad s)"), (d, "filtered derivative so far (rad/s)"),
                (kp, "gain (N m/rad)"), (ki, "gain (N m/(rad s))"), (kd, "gain (N m s/rad)"),
                (ff, "feed-forward motor torque (N m), 0 for the plain PID"), (dt, "sample period (s)"),
                (alpha, "derivative filter coefficient (filter_coefficient)"),
                (limit, "the output's saturation as a motor torque, v_limit / torque_to_voltage (N m)")),
        steps=((d_new, d + alpha * ((e - e_prev) / dt - d)),
               (trial, integral + e * dt),
               (u_trial, kp * e + ki * trial + kd * d_new + ff),
               # Conditional integration (anti-windup), per joint: not further into saturation.
               (integral_new, sp.Piecewise((integral, winding), (trial, True))),
               (u, kp * e + ki * integral_new + kd * d_new + ff)),
        outputs=((u, "motor torque (N m), before the output's saturation"),
                 (integral_new, "the integral to keep"), (d_new, "the filtered derivative to keep")))


def _filter_coefficient() -> Law:
    cutoff, dt, alpha = _s("cutoff dt alpha")
    return Law("filter_coefficient", "First-order low-pass coefficient for a cut-off (Hz) sampled every dt (s).",
               inputs=((cutoff, "cut-off (Hz), inf for no filter"), (dt, "sample period (s)")),
               steps=((alpha, 1 - sp.exp(-2 * sp.pi * cutoff * dt)),),
               outputs=((alpha, "the coefficient (1 without a filter)"),))


LAWS = (_pid_step(), _filter_coefficient())


class _LawC(_CPrinter):
    def _print_Pi(self, expr):  # M_PI is not C99
        return "3.14159265358979323846"

    def _print_Piecewise(self, expr):  # one line, a select (vectorises in the lanes)
        (a, cond), (b, _) = expr.args
        return f"(({self._print(cond)}) ? ({self._print(a)}) : ({self._print(b)}))"


class _LawNumPy(_NumPyPrinter):
    def _print_Piecewise(self, expr):
        (a, cond), (b, _) = expr.args
        return f"np.where({self._print(cond)}, {self._print(a)}, {self._print(b)})"

    def _print_And(self, expr):
        return " & ".join(f"({self._print(a)})" for a in expr.args)


class _LawMatlab(OctaveCodePrinter):
    def _print_Piecewise(self, expr):
        (a, cond), (b, _) = expr.args
        c = self._print(cond)
        return f"(({c}) .* ({self._print(a)}) + (~({c})) .* ({self._print(b)}))"


def law_data(law: Law, matlab_names: dict | None = None) -> dict:
    """Plain data for the templates: names, meanings and each step printed in every language.

    ``matlab_names`` renames symbols in the MATLAB lines (the MATLAB function's own names)."""
    symbols = {s.name: s for s, _ in law.inputs + law.steps}
    rename = {symbols[old]: sp.Symbol(new, real=True) for old, new in (matlab_names or {}).items() if old in symbols}
    steps = [{"name": s.name, "c": _LawC().doprint(x), "py": _LawNumPy().doprint(x),
              "matlab_name": rename.get(s, s).name, "matlab": _LawMatlab().doprint(x.xreplace(rename))}
             for s, x in law.steps]
    return {"name": law.name, "doc": law.doc,
            "inputs": [{"name": s.name, "meaning": m, "matlab_name": rename.get(s, s).name} for s, m in law.inputs],
            "outputs": [{"name": s.name, "meaning": m} for s, m in law.outputs], "steps": steps}
