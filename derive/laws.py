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
- ``drive_torque``: the rig's drive, the thesis's relation (Table 9) or a VoltPAQ amplifier
  and a DC motor with its back EMF, joint side through the gearbox.
- ``friction_torque``: viscous and Coulomb friction of a sliding joint.
- ``pd_gravity`` and ``computed_torque``: the model-based controllers (joint side).
- ``rk4_combine``: the RK4 update from the four stage slopes (the rig's substep and the
  ideal loop; the inputs are held over the step: zero-order hold).
- ``energy_guard``: the step guard of :mod:`fivebar.runtime.simulate` (power balance).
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


def _drive_torque() -> Law:
    volts, qd, thesis, N, ktt, amp_gain, amp_limit, kt, R, tau = _s("volts qd thesis N ktt amp_gain amp_limit kt R tau")
    v_amp = sp.Min(sp.Max(amp_gain * volts, -amp_limit), amp_limit)
    return Law(
        "drive_torque", "Joint-side torque of one drive: the thesis's relation (Table 9) or a VoltPAQ amplifier and a DC motor.",
        inputs=((volts, "the DAC's output (V)"), (qd, "joint rate (rad/s)"),
                (thesis, "1: the thesis's relation tau = N volts / K_tt; 0: the amplifier and the motor"),
                (N, "gear ratio"), (ktt, "torque-to-voltage constant (V/(N m))"), (amp_gain, "amplifier gain"),
                (amp_limit, "amplifier output limit (V)"), (kt, "motor torque constant (N m/A)"),
                (R, "motor resistance (ohm)")),
        # VoltPAQ: i = (clip(g v) - k_t N q') / R (the back EMF at the motor's rate N q'), tau = N k_t i.
        steps=((tau, sp.Piecewise((N * volts / ktt, thesis > 0.5), (N * kt * ((v_amp - kt * N * qd) / R), True))),),
        outputs=((tau, "joint-side drive torque (N m)"),))


def _friction_torque() -> Law:
    qd, viscous, coulomb, tau = _s("qd viscous coulomb tau")
    return Law(
        "friction_torque", "Joint friction while the joint slides: viscous and Coulomb (sticking is decided by the rig).",
        inputs=((qd, "joint rate (rad/s)"), (viscous, "N m s/rad"), (coulomb, "N m")),
        steps=((tau, -viscous * qd - coulomb * sp.sign(qd)),),
        outputs=((tau, "friction torque on the joint (N m)"),))


def _pd_gravity() -> Law:
    e, rate, kp, kd, G, tau = _s("e rate kp kd G tau")
    return Law("pd_gravity", "PD plus gravity compensation on one joint (joint side).",
               inputs=((e, "error (rad)"), (rate, "estimated joint rate (rad/s)"), (kp, "gain (N m/rad)"),
                       (kd, "gain (N m s/rad)"), (G, "the model's gravity torque at the measured pose (N m)")),
               steps=((tau, G + kp * e - kd * rate),),
               outputs=((tau, "joint torque (N m)"),))


def _computed_torque() -> Law:
    e0, e1, r0, r1, kp0, kp1, kd0, kd1 = _s("e0 e1 rate0 rate1 kp0 kp1 kd0 kd1")
    m00, m01, m10, m11, j0, j1, b0, b1 = _s("m00 m01 m10 m11 reflected0 reflected1 bias0 bias1")
    a0, a1, tau0, tau1 = _s("a0 a1 tau0 tau1")
    return Law("computed_torque", "Computed torque: tau = (M + N^2 J_m) (kp e - kd q') + C q' + G (both joints).",
               inputs=((e0, "error, joint 11 (rad)"), (e1, "error, joint 21 (rad)"), (r0, "rate estimate (rad/s)"),
                       (r1, ""), (kp0, "gain (1/s^2)"), (kp1, ""), (kd0, "gain (1/s)"), (kd1, ""),
                       (m00, "reduced inertia M (kg m^2)"), (m01, ""), (m10, ""), (m11, ""),
                       (j0, "reflected rotor inertia added to M's diagonal (kg m^2)"), (j1, ""),
                       (b0, "the model's C q' + G (N m)"), (b1, "")),
               steps=((a0, kp0 * e0 - kd0 * r0), (a1, kp1 * e1 - kd1 * r1),
                      (tau0, (m00 + j0) * a0 + m01 * a1 + b0), (tau1, m10 * a0 + (m11 + j1) * a1 + b1)),
               outputs=((tau0, "joint torque, joint 11 (N m)"), (tau1, "joint torque, joint 21 (N m)")))


def _rk4_combine() -> Law:
    x, k1, k2, k3, k4, h, x_new = _s("x k1 k2 k3 k4 h x_new")
    return Law("rk4_combine", "The classical RK4 update of one state entry from its four stage slopes.",
               inputs=((x, "the entry at the step's start"), (k1, "slope at the start"), (k2, "slope at the first midpoint"),
                       (k3, "slope at the second midpoint"), (k4, "slope at the end"), (h, "step (s)")),
               steps=((x_new, x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)),),
               outputs=((x_new, "the entry after the step"),))


def _energy_guard() -> Law:
    T0, T1, W, Wabs, g00, g01, g10, g11, dq0, dq1, atol, rtol = _s("T0 T1 W Wabs G0_0 G0_1 G1_0 G1_1 dq0 dq1 atol rtol")
    dV, imbalance, scale, rejected = _s("dV imbalance scale rejected")
    return Law(
        "energy_guard", "The step guard: the kinetic energy must follow the power balance over a step.",
        inputs=((T0, "kinetic energy at the step's start (J)"), (T1, "at its end (J)"),
                (W, "work of the torques over the step, RK4-weighted stage powers (J)"), (Wabs, "the same of |power| (J)"),
                (g00, "gravity torque at the start, joint 11 (N m)"), (g01, "joint 21"), (g10, "at the end, joint 11"),
                (g11, "joint 21"), (dq0, "angle change, joint 11 (rad)"), (dq1, "joint 21"),
                (atol, "absolute tolerance (J)"), (rtol, "relative tolerance")),
        # The potential change by the trapezoid of G over the step.
        steps=((dV, (g00 + g10) * dq0 / 2 + (g01 + g11) * dq1 / 2),
               (imbalance, sp.Abs(T1 + dV - T0 - W)),
               (scale, atol + rtol * (T0 + T1 + Wabs + sp.Abs(dV))),
               (rejected, sp.Piecewise((1.0, imbalance > scale), (0.0, True)))),
        outputs=((rejected, "1 when the step is refused"), (imbalance, "J"), (scale, "the tolerance (J)")))


LAWS = (_pid_step(), _filter_coefficient(), _drive_torque(), _friction_torque(), _pd_gravity(), _computed_torque(),
        _rk4_combine(), _energy_guard())


class _LawC(_CPrinter):
    def _print_Pi(self, expr):  # M_PI is not C99
        return "3.14159265358979323846"

    def _print_Min(self, expr):  # selects, not fmin: they vectorise in the lanes
        a, b = (self._print(x) for x in expr.args)
        return f"(({a}) < ({b}) ? ({a}) : ({b}))"

    def _print_Max(self, expr):
        a, b = (self._print(x) for x in expr.args)
        return f"(({a}) > ({b}) ? ({a}) : ({b}))"

    def _print_Piecewise(self, expr):  # one line, a select (vectorises in the lanes)
        (a, cond), (b, _) = expr.args
        return f"(({self._print(cond)}) ? ({self._print(a)}) : ({self._print(b)}))"


class _LawNumPy(_NumPyPrinter):
    def _print_Piecewise(self, expr):
        (a, cond), (b, _) = expr.args
        return f"np.where({self._print(cond)}, {self._print(a)}, {self._print(b)})"

    def _print_And(self, expr):
        return " & ".join(f"({self._print(a)})" for a in expr.args)

    def _print_Min(self, expr):  # element-wise, broadcasting (np.amin would stack its arguments)
        a, b = expr.args
        return f"np.minimum({self._print(a)}, {self._print(b)})"

    def _print_Max(self, expr):
        a, b = expr.args
        return f"np.maximum({self._print(a)}, {self._print(b)})"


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
