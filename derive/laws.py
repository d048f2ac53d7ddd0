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
  ideal loop; the inputs are held over the step: zero-order hold); ``rk4_stage`` and
  ``RK4_NODES``: where each stage is evaluated (the stage order, written once).
- ``energy_guard``: the step guard of :mod:`fivebar.runtime.simulate` (power balance).
- The rig's own laws (its substep is the program of :mod:`fivebar.derive.rig_laws`, made of
  them): ``rig_accel`` (the joint accelerations from the model's M, C q' + G: drive and
  friction, the reflected rotor inertia, a stuck joint held), ``rig_slow`` (which joints may
  stick), ``rig_stick`` (the breakaway decision), ``rig_stop`` (after an RK4 substep: hands a
  substep that met the singularity stop to the contact; the joint ranges; the rate's zero
  crossing), and the contact with the singularity stop g(q) = |s(q)| >= stop_margin, a
  unilateral constraint: ``rig_impact`` (inelastic, in the mass metric: v+ = v - M^-1 n
  min(n^T v, 0) / (n^T M^-1 n), n = grad g), ``rig_slide`` (pushed into the stop, one degree
  of freedom along it with the joints' friction projected on it; pulled off, free) and
  ``rig_settle`` (back onto the stop, the rate into it removed, never a NaN).
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from sympy.printing.octave import OctaveCodePrinter

from .codegen import _CPrinter, _NumPyPrinter

__all__ = ["Law", "LAWS", "law_data", "inline", "finite", "DMAX", "RK4_NODES"]

#: The largest finite double; |x| <= DMAX is isfinite(x) as a comparison (a select in the
#: lanes, and false for NaN). Printed as the literal in C, a module constant in NumPy.
DMAX = sp.Symbol("DMAX", real=True)


@dataclass(frozen=True)
class Law:
    name: str
    doc: str
    inputs: tuple      # ((symbol, meaning), ...)
    steps: tuple       # ((symbol, expr), ...) in order
    outputs: tuple     # ((symbol, meaning), ...): symbols assigned in steps


def _s(names: str):
    return sp.symbols(names, real=True)


def finite(*xs):
    """x finite (each of xs), as comparisons: a condition for Piecewise."""
    return sp.And(*(sp.Abs(x) <= DMAX for x in xs))


def _flag(cond):
    """A condition as a double flag (1.0 or 0.0): the lanes compare doubles only."""
    return sp.Piecewise((1.0, cond), (0.0, True))


def _on(flag):
    return flag > 0.5


def inline(law: Law, args: dict, tag: str):
    """The law's steps as assignments to new symbols ``<step>_<tag>``, its inputs replaced by
    ``args`` (input name -> expression). Returns (steps, {output name: symbol}): how one law
    is composed into another, or into a program, without a second copy of its arithmetic."""
    sub = {s: sp.sympify(args[s.name]) for s, _ in law.inputs}
    steps = []
    for s, x in law.steps:
        new = sp.Symbol(f"{s.name}_{tag}", real=True)
        steps.append((new, x.xreplace(sub)))
        sub[s] = new
    return tuple(steps), {s.name: sub[s] for s, _ in law.outputs}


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


#: The stage order of the classical RK4 (its nodes c_i): stage i + 1 is evaluated at
#: x + c_(i+1) h k_i, from the start x and stage i's slope k_i (rk4_stage); the update weighs
#: the four slopes 1, 2, 2, 1 (rk4_combine). The rig's substep (derive/rig_laws.py) and the
#: ideal loop (simulate.integrate, the C ideal_run) both run their stages from this table.
RK4_NODES = (sp.Integer(0), sp.Rational(1, 2), sp.Rational(1, 2), sp.Integer(1))


def _rk4_stage() -> Law:
    x, k, c, h, x_stage = _s("x k c h x_stage")
    return Law("rk4_stage", "The state entry at an RK4 stage: from the step's start along the previous stage's slope.",
               inputs=((x, "the entry at the step's start"), (k, "the previous stage's slope"),
                       (c, "the stage's node (RK4_NODES)"), (h, "step (s)")),
               steps=((x_stage, x + c * h * k),),
               outputs=((x_stage, "the entry at the stage"),))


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


def _rig_accel() -> Law:
    o = _s("o0 o1 o2 o3 o4 o5")
    st, volts0, volts1, v0, v1 = _s("st volts0 volts1 v0 v1")
    thesis, N, ktt, amp_gain, amp_limit, kt, R = _s("thesis N ktt amp_gain amp_limit kt R")
    visc0, visc1, coul0, coul1, refl0, refl1, stuck0, stuck1 = _s("visc0 visc1 coul0 coul1 refl0 refl1 stuck0 stuck1")
    ok_m, m00, m01, m10, m11, bias0, bias1 = _s("ok_model m00 m01 m10 m11 bias0 bias1")
    r0, r1, det, free0, free1, d00, d11, b0, b1, ok, a0, a1 = _s("r0 r1 det free0 free1 d00 d11 b0 b1 ok a0 a1")
    one0, one1 = _s("one0 one1")
    steps = [(ok_m, _flag(sp.And(sp.Eq(st, 0), finite(*o))))]
    # Where the model could not be evaluated (the stop, a non-finite state) its terms count as 0.
    t = [sp.Symbol(f"t{i}", real=True) for i in range(6)]
    steps += [(t[i], sp.Piecewise((o[i], _on(ok_m)), (0.0, True))) for i in range(6)]
    steps += [(m00, t[0] + refl0), (m01, t[1]), (m10, t[2]), (m11, t[3] + refl1), (bias0, t[4]), (bias1, t[5])]
    drive = {}
    for j, (volts, v) in enumerate(((volts0, v0), (volts1, v1))):
        s1, out1 = inline(DRIVE_TORQUE, {"volts": volts, "qd": v, "thesis": thesis, "N": N, "ktt": ktt,
                                         "amp_gain": amp_gain, "amp_limit": amp_limit, "kt": kt, "R": R}, f"drive{j}")
        s2, out2 = inline(FRICTION_TORQUE, {"qd": v, "viscous": (visc0, visc1)[j], "coulomb": (coul0, coul1)[j]},
                          f"friction{j}")
        steps += list(s1 + s2)
        drive[j] = (out1["tau"], out2["tau"])
    dr0, dr1 = _s("drive0 drive1")
    steps += [(dr0, drive[0][0]), (dr1, drive[1][0]),
              (r0, dr0 + drive[0][1] - bias0), (r1, dr1 + drive[1][1] - bias1),
              (det, sp.Piecewise((m00 * m11 - m01 * m10, _on(ok_m)), (1.0, True))),
              # Cramer's rule on (M + N^2 J_m) q'' = drive + friction - (C q' + G).
              (free0, (m11 * r0 - m01 * r1) / det), (free1, (m00 * r1 - m10 * r0) / det),
              (d00, sp.Piecewise((m00, _on(ok_m)), (1.0, True))), (d11, sp.Piecewise((m11, _on(ok_m)), (1.0, True))),
              (one0, r0 / d00), (one1, r1 / d11),
              # Every candidate finite (not only the one selected below: then no compiler can
              # simplify the check per branch into a select of masks, which GCC 12 cannot vectorise).
              (ok, _flag(sp.And(_on(ok_m), finite(free0, free1, one0, one1)))),
              # A stuck joint has q'' = 0; the other obeys its own row: M_ff q''_f = rhs_f.
              (b0, sp.Piecewise((0.0, _on(stuck0)), (one0, _on(stuck1)), (free0, True))),
              (b1, sp.Piecewise((0.0, _on(stuck1)), (one1, _on(stuck0)), (free1, True))),
              (a0, sp.Piecewise((b0, _on(ok)), (0.0, True))), (a1, sp.Piecewise((b1, _on(ok)), (0.0, True)))]
    return Law(
        "rig_accel", "The rig's joint accelerations from the model's terms (rig.Rig._accel).",
        inputs=tuple((x, f"the model's reduced_terms output {i} (M row-major, then C q' + G)") for i, x in enumerate(o))
        + ((st, "the model's status (0 ok)"), (volts0, "held DAC output, joint 11 (V)"), (volts1, "joint 21"),
           (v0, "joint rate, joint 11 (rad/s)"), (v1, "joint 21"),
           (thesis, "1: the thesis's drive relation; 0: VoltPAQ and DC motor"), (N, "gear ratio"),
           (ktt, "torque-to-voltage constant (V/(N m))"), (amp_gain, "amplifier gain"), (amp_limit, "amplifier limit (V)"),
           (kt, "motor torque constant (N m/A)"), (R, "motor resistance (ohm)"),
           (visc0, "viscous friction (N m s/rad)"), (visc1, ""), (coul0, "Coulomb friction (N m)"), (coul1, ""),
           (refl0, "reflected rotor inertia N^2 J_m (kg m^2)"), (refl1, ""), (stuck0, "1: joint 11 stuck"),
           (stuck1, "1: joint 21 stuck")),
        steps=tuple(steps),
        outputs=((a0, "q'' joint 11 (rad/s^2), 0 where not ok"), (a1, "joint 21"), (ok, "1: the model was evaluated"),
                 (m01, "M_12 (kg m^2)"), (m10, "M_21"), (dr0, "drive torque, joint 11 (N m)"), (dr1, "joint 21"),
                 (bias0, "C q' + G, joint 11 (N m)"), (bias1, "joint 21")))


def _rig_slow() -> Law:
    v, rest_rate, crossed, stuck, slow, hold = _s("v rest_rate crossed stuck slow hold")
    return Law(
        "rig_slow", "Which joint may stick (Karnopp): at rest, its rate just crossed zero, or stuck already.",
        inputs=((v, "joint rate (rad/s)"), (rest_rate, "below this rate a joint counts as at rest (rad/s)"),
                (crossed, "1: the rate crossed zero in the last substep"), (stuck, "1: stuck")),
        steps=((slow, _flag(sp.Or(sp.Abs(v) < rest_rate, _on(crossed), _on(stuck)))),
               (hold, sp.Piecewise((0.0, _on(slow)), (v, True)))),
        outputs=((slow, "1: the joint may stick"), (hold, "the rate with the slow joints held (rad/s)")))


def _rig_stick() -> Law:
    slow0, slow1, dr0, dr1, bias0, bias1, m01, m10, af0, af1 = _s("slow0 slow1 drive0 drive1 bias0 bias1 m01 m10 af0 af1")
    stic0, stic1, ok, v0, v1 = _s("stic0 stic1 ok v0 v1")
    need0, need1, stuck0, stuck1, w0, w1 = _s("need0 need1 stuck0 stuck1 w0 w1")
    return Law(
        "rig_stick", "The breakaway decision: a slow joint sticks while the friction needed to hold it is within "
        "its breakaway torque (the other joint free).",
        inputs=((slow0, "1: joint 11 may stick (rig_slow)"), (slow1, "joint 21"),
                (dr0, "drive torque at the held rates (N m)"), (dr1, ""), (bias0, "C q' + G at the held rates (N m)"),
                (bias1, ""), (m01, "M_12 (kg m^2)"), (m10, "M_21"),
                (af0, "q'' with no joint stuck at the held rates (rad/s^2)"), (af1, ""),
                (stic0, "breakaway torque (N m)"), (stic1, ""), (ok, "1: the model was evaluated"),
                (v0, "joint rate (rad/s)"), (v1, "")),
        # What friction must cancel to hold each joint still, the other free.
        steps=((need0, dr0 - bias0 - m01 * af1), (need1, dr1 - bias1 - m10 * af0),
               (stuck0, _flag(sp.And(_on(slow0), sp.Abs(need0) <= stic0, stic0 > 0, _on(ok)))),
               (stuck1, _flag(sp.And(_on(slow1), sp.Abs(need1) <= stic1, stic1 > 0, _on(ok)))),
               (w0, sp.Piecewise((0.0, _on(stuck0)), (v0, True))), (w1, sp.Piecewise((0.0, _on(stuck1)), (v1, True)))),
        outputs=((stuck0, "1: joint 11 stuck"), (stuck1, "joint 21"), (w0, "rate after sticking (rad/s)"), (w1, "")))


def _range_steps(qa, va, m, stuck, has, lo, hi, tag):
    """The joint ranges as stops, per joint: a joint beyond its range is clipped to it, at rest.
    The other joint (free, not stuck, in its range) takes what the stop's reaction gives it in
    the mass metric: the projection along M^-1 e_j, q_i += (m_ij / m_ii) (q_j - clip), and the
    same for the rates (inelastic; it leaves the other joint the dynamics of its own row, as if
    the stopped joint were held, instead of the pull of the coupling through M^-1).
    Returns (steps, (p0, p1), (w0, w1), (out0, out1))."""
    m00, m01, m10, m11 = m
    out = _s(f"out0{tag} out1{tag}")
    c = _s(f"c0{tag} c1{tag}")
    x = _s(f"x0{tag} x1{tag}")
    y = _s(f"y0{tag} y1{tag}")
    p = _s(f"p0{tag} p1{tag}")
    w = _s(f"w0{tag} w1{tag}")
    k = _s(f"k01{tag} k10{tag}")
    steps = []
    for j in (0, 1):
        steps += [(out[j], _flag(sp.And(_on(has), sp.Or(qa[j] < lo[j], qa[j] > hi[j])))),
                  (c[j], sp.Piecewise((lo[j], sp.And(_on(has), qa[j] < lo[j])), (hi[j], sp.And(_on(has), qa[j] > hi[j])),
                                      (qa[j], True)))]
    # k01: what joint 0 takes of joint 1's stop, m01 / m00 (0 where joint 0 cannot take it).
    for (i, j, mij, mii) in ((0, 1, m01, m00), (1, 0, m10, m11)):
        steps.append((k[i], sp.Piecewise((mij / mii, sp.And(_on(out[j]), ~_on(out[i]), ~_on(stuck[i]),
                                                          mii > 0, finite(mij))), (0.0, True))))
    for (i, j) in ((0, 1), (1, 0)):
        # The transfer may itself leave the range: then a plain clip, at rest.
        steps += [(x[i], sp.Piecewise((c[i], _on(out[i])), (qa[i] + k[i] * (qa[j] - c[j]), True))),
                  (y[i], _flag(sp.Or(_on(out[i]), sp.And(_on(has), sp.Or(x[i] < lo[i], x[i] > hi[i]))))),
                  (p[i], sp.Piecewise((lo[i], sp.And(_on(has), x[i] < lo[i])), (hi[i], sp.And(_on(has), x[i] > hi[i])),
                                      (x[i], True))),
                  (w[i], sp.Piecewise((0.0, _on(y[i])), (va[i] + k[i] * va[j], True)))]
    return tuple(steps), p, w, out


def _crossed(w, v):
    """1 where the rate changed sign over the substep (from v, nonzero, to w)."""
    return _flag(sp.And(sp.Ne(sp.sign(w), sp.sign(v)), sp.Ne(v, 0)))


#: The stop's clearance: a contact leaves the mechanism at g = margin (1 + STOP_CLEARANCE),
#: just clear of the stop, so that the next substep's model (evaluated at the margin) holds.
STOP_CLEARANCE = sp.Float(1e-4)


def _rig_stop() -> Law:
    q0, q1, v0, v1, qn0, qn1, vn0, vn1 = _s("q0 q1 v0 v1 qn0 qn1 vn0 vn1")
    ok1, ok2, ok3, ok4, qs0, qs1, hits = _s("ok1 ok2 ok3 ok4 qs0 qs1 hits")
    has, lo0, hi0, lo1, hi1 = _s("has_limits lo0 hi0 lo1 hi1")
    ok, contact, ps0, ps1, hits1, qa0, qa1, va0, va1 = _s("ok contact ps0 ps1 hits1 qa0 qa1 va0 va1")
    hits2, c0, c1 = _s("hits2 crossed0 crossed1")
    o, refl0, refl1, stuck0, stuck1 = _s("o0 o1 o2 o3"), *_s("refl0 refl1 stuck0 stuck1")
    m = (o[0] + refl0, o[1], o[2], o[3] + refl1)
    ranges, (p0, p1), (w0, w1), (out0, out1) = _range_steps((qa0, qa1), (va0, va1), m, (stuck0, stuck1), has,
                                                             (lo0, lo1), (hi0, hi1), "")
    return Law(
        "rig_stop", "The stops after an RK4 substep: a substep that met the singularity stop (some stage inside "
        "the margin, or not finite) stays at its start and is handed to the contact (rig_impact, rig_slide, "
        "rig_settle); the joint ranges (clipped, at rest); and which rate crossed zero.",
        inputs=((q0, "angles at the substep's start (rad)"), (q1, ""), (v0, "rates at its start (rad/s)"), (v1, ""),
                (qn0, "the RK4 update (rad)"), (qn1, ""), (vn0, "(rad/s)"), (vn1, ""),
                (ok1, "1: the model was evaluated at RK4 stage 1"), (ok2, "stage 2"), (ok3, "stage 3"), (ok4, "stage 4"),
                (qs0, "the last pose known clear of the stop (rad)"), (qs1, ""), (hits, "stop events so far"),
                (has, "1: the joint ranges are stops"), (lo0, "range of joint 11 (rad)"), (hi0, ""),
                (lo1, "range of joint 21 (rad)"), (hi1, ""),
                (o[0], "the model's M at the start (RK4 stage 1, row-major, kg m^2)"), (o[1], ""), (o[2], ""), (o[3], ""),
                (refl0, "reflected rotor inertia (kg m^2)"), (refl1, ""), (stuck0, "1: joint 11 stuck"),
                (stuck1, "joint 21")),
        steps=((ok, _flag(sp.And(_on(ok1), _on(ok2), _on(ok3), _on(ok4), finite(qn0, qn1, vn0, vn1)))),
               (contact, 1 - ok),
               # Stage 1 is the start itself: evaluated there, the start is clear of the stop.
               (ps0, sp.Piecewise((q0, _on(ok1)), (qs0, True))), (ps1, sp.Piecewise((q1, _on(ok1)), (qs1, True))),
               (hits1, hits),
               (qa0, sp.Piecewise((qn0, _on(ok)), (q0, True))), (qa1, sp.Piecewise((qn1, _on(ok)), (q1, True))),
               (va0, sp.Piecewise((vn0, _on(ok)), (v0, True))), (va1, sp.Piecewise((vn1, _on(ok)), (v1, True))))
        + ranges
        + ((hits2, hits1 + _flag(sp.Or(_on(out0), _on(out1)))), (c0, _crossed(w0, v0)), (c1, _crossed(w1, v1))),
        outputs=((p0, "angle after the stops (rad)"), (p1, ""), (w0, "rate after the stops (rad/s)"), (w1, ""),
                 (ps0, "the last pose known clear of the stop (rad)"), (ps1, ""), (hits2, "stop events"),
                 (c0, "1: the rate of joint 11 crossed zero"), (c1, "joint 21"),
                 (contact, "1: the substep met the singularity stop (the contact resolves it)")))


def _rig_impact() -> Law:
    """The impact on the stop g(q) = |s(q)| >= margin: inelastic, in the mass metric."""
    sg, sg0, sg1, gst, o0, o1, o2, o3, st, refl0, refl1 = _s("sg sg0 sg1 gst o0 o1 o2 o3 st refl0 refl1")
    v0, v1, af0, af1, aok, h, margin = _s("v0 v1 af0 af1 aok h stop_margin")
    sgn, g, n0, n1, okm, m00, m11, m01, m10 = _s("sgn g n0 n1 okm mm00 mm11 mm01 mm10")
    target, glin, hit = _s("target glin hit")
    det, w0, w1, k, live, kd, vn, lam, vp0, vp1 = _s("det w0 w1 k live kd vn lam vp0 vp1")
    return Law(
        "rig_impact", "The impact on the singularity stop g(q) = |s(q)| >= margin: only the rate into the stop is "
        "removed, in the mass metric, v+ = v - M^-1 n min(n^T v, 0) / (n^T M^-1 n), n = grad g (inelastic: "
        "the kinetic energy drops by (n^T v)^2 / (2 n^T M^-1 n); the impulse overcomes any sticking).",
        inputs=((sg, "the singularity measure s at the substep's start"), (sg0, "ds/dpsi11 (1/rad)"), (sg1, "ds/dpsi21"),
                (gst, "its status (0 ok)"), (o0, "the model's M (row-major, kg m^2) at the start"), (o1, ""), (o2, ""),
                (o3, ""), (st, "its status (0 ok)"), (refl0, "reflected rotor inertia (kg m^2)"), (refl1, ""),
                (v0, "rates at the start (rad/s)"), (v1, ""),
                (af0, "free q'' at the start (rig_accel, no joint stuck; rad/s^2)"), (af1, ""),
                (aok, "1: rig_accel evaluated"), (h, "substep (s)"), (margin, "the stop margin")),
        # g = |s|: the mechanism stays on one side of the singularity (the assembly mode's).
        steps=((sgn, sp.Piecewise((1.0, sg >= 0), (-1.0, True))), (g, sgn * sg), (n0, sgn * sg0), (n1, sgn * sg1),
               (okm, _flag(sp.And(sp.Eq(gst, 0), sp.Eq(st, 0), finite(sg, sg0, sg1, o0, o1, o2, o3)))),
               (m00, sp.Piecewise((o0 + refl0, _on(okm)), (1.0, True))), (m01, sp.Piecewise((o1, _on(okm)), (0.0, True))),
               (m10, sp.Piecewise((o2, _on(okm)), (0.0, True))), (m11, sp.Piecewise((o3 + refl1, _on(okm)), (1.0, True))),
               # w = M^-1 n (Cramer), k = n^T M^-1 n: the stop's inverse effective inertia.
               (det, m00 * m11 - m01 * m10), (w0, (m11 * n0 - m01 * n1) / det), (w1, (m00 * n1 - m10 * n0) / det),
               (k, n0 * w0 + n1 * w1),
               (live, _flag(sp.And(_on(okm), k > 0, finite(w0, w1, k)))), (kd, sp.Piecewise((k, _on(live)), (1.0, True))),
               (vn, n0 * v0 + n1 * v1),
               # The stop is met in this substep when g is at it or a free (semi-implicit Euler)
               # step would take the linearised g below it; else the substep is free flight.
               (target, margin * (1 + STOP_CLEARANCE)),
               (glin, g + h * (vn + h * (n0 * af0 + n1 * af1))),
               (hit, _flag(sp.Or(~_on(live), ~_on(aok), g < target, glin < target))),
               (lam, sp.Piecewise((sp.Min(vn, 0) / kd, sp.And(_on(live), _on(hit))), (0.0, True))),
               (vp0, v0 - sp.Piecewise((w0, _on(live)), (0.0, True)) * lam),
               (vp1, v1 - sp.Piecewise((w1, _on(live)), (0.0, True)) * lam)),
        outputs=((vp0, "rate after the impact (rad/s)"), (vp1, ""), (live, "1: the contact could be evaluated"),
                 (hit, "1: the substep meets the stop"),
                 (sgn, "the side of the singularity (+1 or -1)"), (g, "g = |s| at the start"), (n0, "grad g (1/rad)"),
                 (n1, ""), (w0, "M^-1 grad g (1/(kg m^2 rad))"), (w1, ""),
                 (kd, "grad g^T M^-1 grad g (1 where not live)"), (m00, "M with the rotor inertia (kg m^2)"),
                 (m01, ""), (m10, ""), (m11, "")))


def _rig_slide() -> Law:
    a0, a1, aok, live, w0, w1, kd, n0, n1, g = _s("a0 a1 aok live w0 w1 kd n0 n1 g")
    dr0, dr1, bias0, bias1, m00, m01, m10, m11 = _s("drive0 drive1 bias0 bias1 mm00 mm01 mm10 mm11")
    visc0, visc1, coul0, coul1, stic0, stic1 = _s("visc0 visc1 coul0 coul1 stic0 stic1")
    q0, q1, vp0, vp1, h, margin, hit = _s("q0 q1 vp0 vp1 h stop_margin hit")
    on, an, push, t0, t1, mt, sig, nu, F, bt, lim, trial, sig1, nu1 = _s(
        "on an push t0 t1 mt sig nu F bt lim trial sig1 nu1")
    fu0, fu1, u0, u1, x0, x1, target, glin, d, y0, y1 = _s("fu0 fu1 u0 u1 x0 x1 target glin d y0 y1")
    return Law(
        "rig_slide", "A substep at the stop. Pulled off it (n^T a >= 0, a the free q''): free, semi-implicit Euler. "
        "Pushed into it: one degree of freedom along the stop, q' = t sigma + M^-1 n nu with t = (n_2, -n_1) "
        "(t^T n = 0): (t^T M t) sigma' = t^T (drive - C q' - G) - (sum b_j t_j^2) sigma - (sum tau_c,j |t_j|) "
        "sign(sigma), viscous friction implicit, Coulomb friction as an impulse that can stop the slide and hold it "
        "(breakaway sum tau_s,j |t_j| from rest), the leaving rate nu not below 0. Then q' = q + h q', back onto "
        "the stop along M^-1 n where the linearised g falls below margin (1 + STOP_CLEARANCE).",
        inputs=((a0, "free q'' at the start and the rates after the impact (rig_accel, rad/s^2)"), (a1, ""),
                (aok, "1: rig_accel evaluated"), (dr0, "drive torque there (N m)"), (dr1, ""),
                (bias0, "C q' + G there (N m)"), (bias1, ""), (live, "rig_impact's flag"), (w0, "rig_impact's M^-1 n"),
                (w1, ""), (kd, "n^T M^-1 n"), (n0, "grad g (1/rad)"), (n1, ""), (g, "g at the start"),
                (m00, "M with the rotor inertia (kg m^2)"), (m01, ""), (m10, ""), (m11, ""),
                (visc0, "viscous friction (N m s/rad)"), (visc1, ""), (coul0, "Coulomb friction (N m)"), (coul1, ""),
                (stic0, "breakaway torque (N m)"), (stic1, ""),
                (q0, "angles at the start (rad)"), (q1, ""), (vp0, "rates after the impact (rad/s)"), (vp1, ""),
                (h, "substep (s)"), (margin, "the stop margin (|s| of the stop)"), (hit, "rig_impact's flag")),
        steps=((on, _flag(sp.And(_on(live), _on(aok)))),
               (an, n0 * a0 + n1 * a1), (push, _flag(sp.And(_on(on), _on(hit), an < 0))),
               (t0, n1), (t1, -n0),
               (mt, sp.Piecewise((t0 * (m00 * t0 + m01 * t1) + t1 * (m10 * t0 + m11 * t1), _on(push)), (1.0, True))),
               # v = t sigma + w nu: t and w = M^-1 n are orthogonal in the mass metric (t^T M w = t^T n = 0).
               (sig, (t0 * (m00 * vp0 + m01 * vp1) + t1 * (m10 * vp0 + m11 * vp1)) / mt),
               (nu, (n0 * vp0 + n1 * vp1) / kd),
               (F, t0 * (dr0 - bias0) + t1 * (dr1 - bias1)), (bt, visc0 * t0**2 + visc1 * t1**2),
               (lim, h * sp.Piecewise((stic0 * sp.Abs(t0) + stic1 * sp.Abs(t1), sp.Eq(sig, 0)),
                                      (coul0 * sp.Abs(t0) + coul1 * sp.Abs(t1), True)) / mt),
               (trial, (sig + h * F / mt) / (1 + h * bt / mt)),
               (sig1, sp.sign(trial) * sp.Max(sp.Abs(trial) - lim, 0)),
               (nu1, sp.Max(nu + h * an / kd, 0)),
               (fu0, vp0 + h * a0), (fu1, vp1 + h * a1),
               (u0, sp.Piecewise((t0 * sig1 + w0 * nu1, _on(push)), (fu0, True))),
               (u1, sp.Piecewise((t1 * sig1 + w1 * nu1, _on(push)), (fu1, True))),
               (x0, q0 + h * u0), (x1, q1 + h * u1),
               (target, margin * (1 + STOP_CLEARANCE)),
               (glin, g + n0 * (x0 - q0) + n1 * (x1 - q1)),
               (d, sp.Piecewise((sp.Max(target - glin, 0) / kd, _on(on)), (0.0, True))),
               (y0, x0 + w0 * d), (y1, x1 + w1 * d)),
        outputs=((y0, "angles after the substep (rad)"), (y1, ""), (u0, "rates (rad/s)"), (u1, ""),
                 (on, "1: the substep could be evaluated"), (target, "the g it aims at")))


def _rig_settle() -> Law:
    s2, s20, s21, gst, on, sgn, y0, y1, u0, u1, w0, w1, target = _s("s2 s20 s21 gst on sgn y0 y1 u0 u1 w0 w1 target")
    q0, q1, v0, v1, g, margin, qs0, qs1, hits, hit = _s("q0 q1 v0 v1 g stop_margin qs0 qs1 hits hit")
    has, lo0, hi0, lo1, hi1 = _s("has_limits lo0 hi0 lo1 hi1")
    g2, m0, m1, k2, ok2, k2d, d2, z0, z1, vn2, lam2, f0, f1, fine = _s("g2 m0 m1 k2 ok2 k2d d2 z0 z1 vn2 lam2 f0 f1 fine")
    qa0, qa1, va0, va1, ps0, ps1, hits2, c0, c1 = _s("qa0 qa1 va0 va1 ps0 ps1 hits2 crossed0 crossed1")
    mm, stuck0, stuck1 = _s("mm00 mm01 mm10 mm11"), *_s("stuck0 stuck1")
    ranges, (p0, p1), (w0r, w1r), (out0, out1) = _range_steps((qa0, qa1), (va0, va1), mm, (stuck0, stuck1), has,
                                                               (lo0, lo1), (hi0, hi1), "r")
    return Law(
        "rig_settle", "The end of a substep along the stop: g evaluated where rig_slide arrived, a second step back "
        "onto the stop where it is still below the aim, the rate into the stop removed there (inelastic); where "
        "anything could not be evaluated, the last pose known clear of the stop, at rest (never a NaN); then "
        "the joint ranges and which rate crossed zero.",
        inputs=((s2, "s where rig_slide arrived"), (s20, "ds/dpsi11 there (1/rad)"), (s21, ""), (gst, "its status"),
                (on, "rig_slide's flag"), (sgn, "the side of the singularity (rig_impact)"),
                (y0, "rig_slide's angles (rad)"), (y1, ""), (u0, "its rates (rad/s)"), (u1, ""),
                (w0, "rig_impact's M^-1 n"), (w1, ""), (target, "the g aimed at"),
                (q0, "angles at the substep's start (rad)"), (q1, ""), (v0, "rates at its start (rad/s)"), (v1, ""),
                (g, "g at the start"), (margin, "the stop margin"),
                (qs0, "the last pose known clear of the stop (rad)"), (qs1, ""), (hits, "stop events so far"),
                (hit, "1: the substep met the stop (rig_impact)"),
                (has, "1: the joint ranges are stops"), (lo0, "range of joint 11 (rad)"), (hi0, ""),
                (lo1, "range of joint 21 (rad)"), (hi1, ""),
                (mm[0], "rig_impact's M (with the rotor inertia, kg m^2)"), (mm[1], ""), (mm[2], ""), (mm[3], ""),
                (stuck0, "1: joint 11 stuck"), (stuck1, "joint 21")),
        steps=((g2, sgn * s2), (m0, sgn * s20), (m1, sgn * s21), (k2, m0 * w0 + m1 * w1),
               (ok2, _flag(sp.And(_on(on), sp.Eq(gst, 0), finite(s2, s20, s21), k2 > 0))),
               (k2d, sp.Piecewise((k2, _on(ok2)), (1.0, True))),
               (d2, sp.Max(target - g2, 0) / k2d), (z0, y0 + w0 * d2), (z1, y1 + w1 * d2),
               (vn2, m0 * u0 + m1 * u1), (lam2, sp.Min(vn2, 0) / k2d), (f0, u0 - w0 * lam2), (f1, u1 - w1 * lam2),
               (fine, _flag(sp.And(_on(ok2), finite(z0, z1, f0, f1)))),
               (qa0, sp.Piecewise((z0, _on(fine)), (qs0, True))), (qa1, sp.Piecewise((z1, _on(fine)), (qs1, True))),
               (va0, sp.Piecewise((f0, _on(fine)), (0.0, True))), (va1, sp.Piecewise((f1, _on(fine)), (0.0, True))),
               (ps0, sp.Piecewise((q0, _on(fine) & (g >= margin)), (qs0, True))),
               (ps1, sp.Piecewise((q1, _on(fine) & (g >= margin)), (qs1, True))))
        + ranges
        + ((hits2, hits + _flag(sp.Or(_on(hit), ~_on(fine), _on(out0), _on(out1)))), (c0, _crossed(w0r, v0)),
           (c1, _crossed(w1r, v1))),
        outputs=((p0, "angle after the contact (rad)"), (p1, ""), (w0r, "rate (rad/s)"), (w1r, ""),
                 (ps0, "the last pose known clear of the stop (rad)"), (ps1, ""), (hits2, "stop events"),
                 (c0, "1: the rate of joint 11 crossed zero"), (c1, "joint 21")))


DRIVE_TORQUE, FRICTION_TORQUE = _drive_torque(), _friction_torque()
PID_STEP, PD_GRAVITY, COMPUTED_TORQUE = _pid_step(), _pd_gravity(), _computed_torque()
RIG_ACCEL, RIG_SLOW, RIG_STICK, RIG_STOP = _rig_accel(), _rig_slow(), _rig_stick(), _rig_stop()
RIG_IMPACT, RIG_SLIDE, RIG_SETTLE = _rig_impact(), _rig_slide(), _rig_settle()
LAWS = (PID_STEP, _filter_coefficient(), DRIVE_TORQUE, FRICTION_TORQUE, PD_GRAVITY, COMPUTED_TORQUE,
        _rk4_combine(), _energy_guard(), RIG_ACCEL, RIG_SLOW, RIG_STICK, RIG_STOP, _rk4_stage(),
        RIG_IMPACT, RIG_SLIDE, RIG_SETTLE)
RK4_COMBINE = LAWS[6]


class _LawC(_CPrinter):
    def _print_Pi(self, expr):  # M_PI is not C99
        return "3.14159265358979323846"

    def _print_Min(self, expr):  # selects, not fmin: they vectorise in the lanes
        a, b = (self._print(x) for x in expr.args)
        return f"(({a}) < ({b}) ? ({a}) : ({b}))"

    def _print_Max(self, expr):
        a, b = (self._print(x) for x in expr.args)
        return f"(({a}) > ({b}) ? ({a}) : ({b}))"

    def _print_Piecewise(self, expr):  # one line, selects (vectorise in the lanes)
        (a, cond), rest = expr.args[0], expr.args[1:]
        other = self._print(rest[0][0]) if len(rest) == 1 else self._print(sp.Piecewise(*rest))
        return f"(({self._print(cond)}) ? ({self._print(a)}) : ({other}))"

    # & and |, not && and ||: no short circuit, no branch (the lanes if-convert them).
    def _print_And(self, expr):
        return " & ".join(f"({self._print(a)})" for a in expr.args)

    def _print_Or(self, expr):
        return " | ".join(f"({self._print(a)})" for a in expr.args)

    def _print_Not(self, expr):
        return f"!({self._print(expr.args[0])})"

    def _print_Symbol(self, expr):
        return "1.7976931348623157e308" if expr == DMAX else super()._print_Symbol(expr)


class _LawNumPy(_NumPyPrinter):
    def _print_Piecewise(self, expr):
        (a, cond), rest = expr.args[0], expr.args[1:]
        other = self._print(rest[0][0]) if len(rest) == 1 else self._print(sp.Piecewise(*rest))
        return f"np.where({self._print(cond)}, {self._print(a)}, {other})"

    def _print_And(self, expr):
        return " & ".join(f"({self._print(a)})" for a in expr.args)

    def _print_Or(self, expr):
        return " | ".join(f"({self._print(a)})" for a in expr.args)

    def _print_Not(self, expr):
        return f"~({self._print(expr.args[0])})"

    def _print_Min(self, expr):  # element-wise, broadcasting (np.amin would stack its arguments)
        a, b = expr.args
        return f"np.minimum({self._print(a)}, {self._print(b)})"

    def _print_Max(self, expr):
        a, b = expr.args
        return f"np.maximum({self._print(a)}, {self._print(b)})"


class _LawMatlab(OctaveCodePrinter):
    def _print_Piecewise(self, expr):
        (a, cond), rest = expr.args[0], expr.args[1:]
        other = self._print(rest[0][0]) if len(rest) == 1 else self._print(sp.Piecewise(*rest))
        c = self._print(cond)
        return f"(({c}) .* ({self._print(a)}) + (~({c})) .* ({other}))"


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
