"""The registry of the fast controllers: each one declared once, every backend printed from it.

A controller is its name, its gains (per joint, one array of the batch each), its state (per
joint, with how a run starts it), the model quantities it needs and its law (a :class:`Law`
on both joints, made of the laws of :mod:`fivebar.derive.laws`). From the list below are
generated:

- the gain fields of the C loop's ``controller`` struct (:mod:`fivebar.derive.loop_abi`);
- the controllers' laws (``ctrl_<key>``) in generated/laws.py and the C loop, and the C
  dispatch of ``rig_run`` (scalar; the model-free ones also in ``rig_run_lanes``);
- generated/controllers.py: each controller's name, code, gains, state, needs and law for
  :mod:`fivebar.runtime.control` and :mod:`fivebar.runtime.engine`, which build and run any
  registered controller by name.

A law's inputs are named from one vocabulary (joint index 0 / 1 appended where per joint):
``e`` the error set-point - measured angle (rad), ``rate`` the rate estimate (rad/s), each gain,
each state, ``G`` the model's gravity torque (needs "gravity"), ``m00 m01 m10 m11 bias`` the
model's M and C q' + G (needs "terms"), ``reflected`` the controller's reflected rotor inertia,
the scalars ``dt`` (s), ``alpha`` (the derivative filter's coefficient), ``limit`` (the
output limit as a motor torque, v_limit / torque_to_voltage) and ``N`` (gear ratio), and the
per-sample inputs of :data:`SAMPLED` (``ff`` the feed-forward, given with the set-points as a
series: the C ``controller`` struct's ``ff``, ``n_ff``; control.Registered's ``feedforward=``).
Its outputs:
``out0, out1`` (a motor torque for side "motor", a joint torque for side "joint"), then each
state's next value ``<state>_next0, <state>_next1``.

A new fast controller is one entry of :data:`CONTROLLERS` (plus its test).
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .laws import COMPUTED_TORQUE, PD_GRAVITY, PID_STEP, Law, inline

__all__ = ["Controller", "CONTROLLERS", "controller_laws", "gain_names", "controllers_data", "NEEDS", "SAMPLED",
           "sampled_fields"]

#: What a controller may need of the model at the measured pose.
NEEDS = ("none", "gravity", "terms")
#: The scalar inputs of every law (C expression in the loop).
_SCALARS = {"dt": "dt", "alpha": "alpha", "limit": "(v_limit / c_ktt)", "N": "c_N"}
#: The per-sample inputs (per joint): a series given beside the set-points, row min(k, rows - 1)
#: at sample k (the C controller struct's ``<name>`` (rows x B x 2) and ``n_<name>``; 0 rows: the
#: input is 0). ``ff``: a feed-forward on the law's side (a motor torque, N m, for side "motor"),
#: e.g. the drawing plan's model torque, computed in batch before the run.
SAMPLED = {"ff": "feed-forward torque (N m) on the output side of the law (a motor torque for side motor)"}


@dataclass(frozen=True)
class Controller:
    name: str       # the registry name (runtime: Registered(name, ...), run_on_rig)
    key: str        # identifier (C and Python)
    code: int       # the controller struct's ``ctrl``
    doc: str
    gains: tuple    # gain names, per joint
    state: tuple    # ((state name, "zero" | "error"), ...): a run starts it at 0 or at its first error
    needs: str      # one of NEEDS
    side: str       # "motor": out is a motor torque (v = out ktt); "joint": v = out / N ktt
    law: Law


def _v(name: str):
    return sp.Symbol(name, real=True)


def _two_joint(key: str, doc: str, per_joint: Law, args, outputs) -> Law:
    """A per-joint law on both joints: ``args(j)`` maps its inputs, ``outputs`` its outputs
    (law output name -> the controller's output name without the joint index)."""
    steps = []
    for j in (0, 1):
        s, out = inline(per_joint, args(j), f"j{j}")
        steps += list(s)
        steps += [(_v(f"{mine}{j}"), out[theirs]) for theirs, mine in outputs]
    names = [f"{mine}{j}" for j in (0, 1) for _, mine in outputs]
    assigned = {x.name for x, _ in steps}
    used = sorted({x.name for _, expr in steps for x in expr.free_symbols} - assigned, key=str)
    return Law(f"ctrl_{key}", doc, inputs=tuple((_v(n), "") for n in used),
               steps=tuple(steps), outputs=tuple((_v(n), "") for n in sorted(names, key=_output_order)))


def _output_order(name: str):
    return (0 if name.startswith("out") else 1, name[:-1], name[-1])


def _pid(j, ff=0.0):
    return {"e": _v(f"e{j}"), "e_prev": _v(f"e_prev{j}"), "integral": _v(f"integral{j}"), "d": _v(f"d{j}"),
            "kp": _v(f"kp{j}"), "ki": _v(f"ki{j}"), "kd": _v(f"kd{j}"), "ff": ff, "dt": _v("dt"),
            "alpha": _v("alpha"), "limit": _v("limit")}


_PID_OUT = (("u", "out"), ("integral_new", "integral_next"), ("d_new", "d_next"))
_PID_STATE = (("integral", "zero"), ("d", "zero"), ("e_prev", "error"))


def _with_prev(law: Law) -> Law:
    """The PID's previous error is the present one at the next sample."""
    steps = law.steps + tuple((_v(f"e_prev_next{j}"), _v(f"e{j}")) for j in (0, 1))
    outs = tuple(sorted(law.outputs + tuple((_v(f"e_prev_next{j}"), "") for j in (0, 1)),
                        key=lambda o: _output_order(o[0].name)))
    return Law(law.name, law.doc, law.inputs, steps, outs)


def _computed_torque_law() -> Law:
    names = [s.name for s, _ in COMPUTED_TORQUE.inputs]  # its inputs are the vocabulary's names already
    steps, out = inline(COMPUTED_TORQUE, {n: _v(n) for n in names}, "ct")
    steps = steps + ((_v("out0"), out["tau0"]), (_v("out1"), out["tau1"]))
    return Law("ctrl_computed_torque", COMPUTED_TORQUE.doc, tuple((_v(n), "") for n in names), steps,
               ((_v("out0"), ""), (_v("out1"), "")))


#: The fast controllers. Codes 0-2 are the loop's historic ones (tests/c/loop_driver.c).
CONTROLLERS = (
    Controller("pid", "pid", 0, "The PID of eq 6.7 (control.PID): filtered derivative, conditional integration.",
               gains=("kp", "ki", "kd"), state=_PID_STATE, needs="none", side="motor",
               law=_with_prev(_two_joint("pid", "The PID of eq 6.7 on both joints (motor torque).", PID_STEP,
                                         _pid, _PID_OUT))),
    Controller("pd+g", "pd_gravity", 1, "PD plus gravity compensation (control.ModelBased mode 'pd+g').",
               gains=("kp", "kd"), state=(), needs="gravity", side="joint",
               law=_two_joint("pd_gravity", "PD plus gravity compensation on both joints (joint torque).", PD_GRAVITY,
                              lambda j: {"e": _v(f"e{j}"), "rate": _v(f"rate{j}"), "kp": _v(f"kp{j}"),
                                         "kd": _v(f"kd{j}"), "G": _v(f"G{j}")}, (("tau", "out"),))),
    Controller("computed torque", "computed_torque", 2, "Computed torque (control.ModelBased mode 'computed-torque').",
               gains=("kp", "kd"), state=(), needs="terms", side="joint", law=_computed_torque_law()),
    # The proof of the registry: declared here only (and tested in tests/test_controller_registry.py).
    Controller("pid+g", "pid_gravity", 3, "The PID of eq 6.7 plus gravity compensation: the model's gravity torque "
               "at the measured pose as a motor-torque feed-forward G / N (inside the anti-windup's test).",
               gains=("kp", "ki", "kd"), state=_PID_STATE, needs="gravity", side="motor",
               law=_with_prev(_two_joint("pid_gravity", "PID of eq 6.7 plus gravity feed-forward G / N (motor torque).",
                                         PID_STEP, lambda j: _pid(j, ff=_v(f"G{j}") / _v("N")), _PID_OUT))),
    # The drawing's controller (fivebar.runtime.drawing.client): the plan's model torque
    # u_ff = [(M + N^2 J_m) q_r'' + C q_r' + G + friction] / N, computed in batch per chunk of
    # set-points, enters per sample as the input ff.
    Controller("pid+ff", "pid_ff", 4, "The PID of eq 6.7 plus a per-sample feed-forward motor torque ff (given "
               "with the set-points, e.g. the plan's model torque; inside the anti-windup's test): the drawing's "
               "controller.",
               gains=("kp", "ki", "kd"), state=_PID_STATE, needs="none", side="motor",
               law=_with_prev(_two_joint("pid_ff", "PID of eq 6.7 plus the per-sample feed-forward ff (motor torque).",
                                         PID_STEP, lambda j: _pid(j, ff=_v(f"ff{j}")), _PID_OUT))),
)


def _check(controllers) -> None:
    codes = [c.code for c in controllers]
    assert sorted(codes) == list(range(len(codes))), codes
    for c in controllers:
        assert c.needs in NEEDS and c.side in ("motor", "joint"), c.name
        allowed = {"e0", "e1", "rate0", "rate1", *_SCALARS, "reflected0", "reflected1"}
        allowed |= {f"{x}{j}" for x in SAMPLED for j in (0, 1)}
        allowed |= {f"{g}{j}" for g in c.gains for j in (0, 1)}
        allowed |= {f"{s}{j}" for s, _ in c.state for j in (0, 1)}
        if c.needs == "gravity":
            allowed |= {"G0", "G1"}
        if c.needs == "terms":
            allowed |= {"m00", "m01", "m10", "m11", "bias0", "bias1"}
        extra = {s.name for s, _ in c.law.inputs} - allowed
        assert not extra, f"controller {c.name!r}: inputs {sorted(extra)} outside its vocabulary"
        want = ["out0", "out1"] + [f"{s}_next{j}" for s, _ in c.state for j in (0, 1)]
        assert sorted(o.name for o, _ in c.law.outputs) == sorted(want), (c.name, c.law.outputs)


_check(CONTROLLERS)


def sampled_fields() -> list:
    """The controller struct's fields of the per-sample inputs: (name, C type, meaning) each."""
    fields = []
    for x, meaning in SAMPLED.items():
        fields += [(x, "const double *", f"per-sample input: {meaning} (n_{x} x B x 2, row min(k, n_{x} - 1) at "
                                          f"sample k)"),
                   (f"n_{x}", "long", f"rows of {x} (0: the input is 0, {x} may be NULL)")]
    return fields


def sampled(c: Controller) -> list:
    """The per-sample inputs ``c``'s law reads (names of :data:`SAMPLED`)."""
    used = {s.name for s, _ in c.law.inputs}
    return [x for x in SAMPLED if f"{x}0" in used or f"{x}1" in used]


def controller_laws() -> tuple:
    return tuple(c.law for c in CONTROLLERS)


def gain_names() -> tuple:
    """Every registered gain, in order of first appearance: the controller struct's gain fields."""
    seen = []
    for c in CONTROLLERS:
        seen += [g for g in c.gains if g not in seen]
    return tuple(seen)


def _c_arg(c: Controller, name: str, lanes: bool) -> str:
    """The C expression the loop passes for one law input (scalar loop, or lane l)."""
    base, j = name[:-1], name[-1]
    states = [s for s, _ in c.state]
    if name in _SCALARS:
        return _SCALARS[name]
    if base in SAMPLED:  # the row of sample k of run r (k, r and B are the loop's, scalar and lanes)
        return f"(n_{base} > 0 ? {base}[((k < n_{base} ? k : n_{base} - 1) * B + r) * 2 + {j}] : 0.0)"
    if base in states:
        return f"CST[{states.index(base)}][{j}][l]" if lanes else f"cst[{states.index(base)}][{j}]"
    if base in c.gains:
        return f"GAIN_{base}[{j}][l]" if lanes else f"{base}[2 * r + {j}]"
    if base == "e":
        return f"E[{j}]"
    if base == "rate":
        return f"RATE[{j}][l]" if lanes else f"rate[{j}]"
    if base == "G":
        return f"G[{j}]"
    if base == "reflected":
        return f"REFL[{j}][l]" if lanes else f"ctrl_reflected[2 * r + {j}]"
    terms = {"m00": "out[0]", "m01": "out[1]", "m10": "out[2]", "m11": "out[3]", "bias0": "out[4]", "bias1": "out[5]"}
    return terms[name]


def _c_out(c: Controller, name: str, lanes: bool) -> str:
    states = [s for s, _ in c.state]
    if name.startswith("out"):
        return f"&U[{name[-1]}]"
    base, j = name[:-len("_next0")], name[-1]
    return f"&CST[{states.index(base)}][{j}][l]" if lanes else f"&cst[{states.index(base)}][{j}]"


def controllers_data() -> dict:
    """Template data: the controllers (C dispatch and Python description), the gain fields."""
    rows = []
    for c in CONTROLLERS:
        ins = [s.name for s, _ in c.law.inputs]
        outs = [o.name for o, _ in c.law.outputs]
        rows.append({
            "name": c.name, "key": c.key, "code": c.code, "doc": c.doc, "gains": list(c.gains),
            "state": [{"name": s, "init": init, "index": i} for i, (s, init) in enumerate(c.state)],
            "uses": c.needs, "side": c.side, "law": c.law.name, "inputs": ins, "outputs": outs, "sampled": sampled(c),
            "c_call": ", ".join([_c_arg(c, n, False) for n in ins] + [_c_out(c, n, False) for n in outs]),
            "c_call_lanes": ", ".join([_c_arg(c, n, True) for n in ins] + [_c_out(c, n, True) for n in outs]),
        })
    return {"controllers": rows, "gains": list(gain_names()), "sampled": dict(SAMPLED),
            "n_state": max(1, max(len(c.state) for c in CONTROLLERS))}
