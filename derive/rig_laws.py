"""The emulated rig's substep, written once: its stages in order, every language's copy printed.

A substep of the rig (runtime/rig.py, the scalar C loop and the lane C loop alike) is the
program below: blocks of assignments made of the laws of :mod:`fivebar.derive.laws`
(inlined, not copied) and calls of the model's ``reduced_terms`` (at the stop margin):

- ``slow``: which joints may stick (``rig_slow``);
- ``stick``: the model at the held rates, ``rig_accel`` with no joint stuck, the breakaway
  decision (``rig_stick``);
- ``nostick``: no joint stuck (what ``stick`` gives when no joint is slow or no joint has a
  breakaway torque: the skeletons skip ``stick`` then, an exact shortcut);
- ``rk4``: the drive, friction and the model at the four RK4 stages (``rig_accel``), the
  RK4 update (``rk4_combine``), the stops and the zero crossing (``rig_stop``);
- ``contact``: a substep that met the singularity stop (``rk4`` wrote ``contact`` = 1; the
  skeletons run it then): the model's ``singularity_measure`` and terms, the impact
  (``rig_impact``), the substep at the stop (``rig_slide``), back onto it (``rig_settle``).

The state of one run is a vector of doubles (``STATE``; flags are 0.0/1.0); the settings
shared by the runs are ``CONFIG`` (plus the model's p, assembly and the stop margin). From
the one program are printed: NumPy functions (generated/laws.py, ``rig_<block>(c, s,
terms)``, broadcasting over the batch), scalar C (``<prefix>_rig_<block>(c, s)``) and lane
C (``<prefix>_rig_<block>_lanes(c, S)``, S[STATE][FIVEBAR_LANES]: one branch-free loop over
the lanes per model call, so that the compiler vectorises it). What stays hand-written per
language is the skeleton: samples, substeps, which blocks to skip, memory layout.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import sympy as sp

from .laws import (RIG_ACCEL, RIG_IMPACT, RIG_SETTLE, RIG_SLIDE, RIG_SLOW, RIG_STICK, RIG_STOP, RK4_COMBINE, RK4_NODES,
                   _LawC, _LawNumPy, inline)

__all__ = ["STATE", "CONFIG", "BLOCKS", "rig_data"]

#: One run's state, in this order (pairs joint 11, joint 21 adjacent). Read-only per run:
#: volts (held over the sample), friction, reflected inertia.
STATE = ("q0", "q1", "v0", "v1", "qs0", "qs1", "stuck0", "stuck1", "crossed0", "crossed1", "slow0", "slow1",
         "volts0", "volts1", "visc0", "visc1", "coul0", "coul1", "stic0", "stic1", "refl0", "refl1", "hits", "contact")
#: Settings shared by the runs of a batch.
CONFIG = ("thesis", "N", "ktt", "amp_gain", "amp_limit", "kt", "R", "rest_rate", "has_limits", "lo0", "hi0",
          "lo1", "hi1", "h")


#: What a block may read of the settings: CONFIG and the model's stop margin (c->stop_margin).
SETTINGS = CONFIG + ("stop_margin",)


def _v(name):
    return sp.Symbol(name, real=True)


#: The RK4 stages' tolerance, as a multiple of the stop margin: a substep is integrated by RK4
#: only while every stage keeps this clear of the stop (then its end cannot overshoot the stop
#: itself); closer, the contact block integrates it (free, or at the stop).
RK4_TOL = 1.01
#: The tolerance of the contact's model calls, as a fraction of the stop margin: the contact
#: evaluates the model a little inside the stop (a pose the RK4 stages refused), never at
#: the singularity; the singularity measure itself is evaluated wherever the loop closes.
CONTACT_TOL = 0.5


@dataclass(frozen=True)
class Model:
    """out, status = function(q, [qd,] p, assembly, tol_scale stop_margin) inside a block:
    the model's reduced_terms (6 outputs) or singularity_measure (3, no qd).

    ``anchor`` and ``step`` (optional): q = anchor + step, the anchor a pair of state angles
    and the step short (an RK4 stage's offset from the substep's start). The scalar C print
    then takes the sines and cosines of q by rotation from those of the anchor (computed
    once per block), off the latency-bound path of a single run; the lanes and NumPy
    evaluate them at q (the same numbers to an ulp or two)."""
    q: tuple
    qd: tuple
    out: tuple      # symbols, one per output
    status: object  # symbol
    anchor: tuple = ()
    step: tuple = ()
    function: str = "reduced_terms"
    tol_scale: float = 1.0


@dataclass(frozen=True)
class Block:
    name: str
    doc: str
    ops: tuple      # (symbol, expr) assignments and Model calls, in order
    writes: tuple   # ((state name, expr), ...) after the ops


def _accel(ops, q, qd, stuck, tag, anchor=(), step=(), tol_scale=1.0):
    """The model at (q, qd) (= anchor + step when given) and the rig's accelerations there
    (appends to ops)."""
    out = tuple(_v(f"o{i}_{tag}") for i in range(6))
    st = _v(f"st_{tag}")
    ops.append(Model(tuple(q), tuple(qd), out, st, tuple(anchor), tuple(step), tol_scale=tol_scale))
    args = {f"o{i}": out[i] for i in range(6)}
    args.update(st=st, v0=qd[0], v1=qd[1], stuck0=stuck[0], stuck1=stuck[1])
    args.update({n: _v(n) for n in ("volts0", "volts1", "thesis", "N", "ktt", "amp_gain", "amp_limit", "kt", "R",
                                    "visc0", "visc1", "coul0", "coul1", "refl0", "refl1")})
    steps, res = inline(RIG_ACCEL, args, tag)
    ops.extend(steps)
    return res


def _blocks() -> tuple:
    S = {n: _v(n) for n in STATE + CONFIG}
    # slow: which joints may stick.
    ops, writes = [], []
    for j in (0, 1):
        steps, res = inline(RIG_SLOW, {"v": S[f"v{j}"], "rest_rate": S["rest_rate"], "crossed": S[f"crossed{j}"],
                                       "stuck": S[f"stuck{j}"]}, f"j{j}")
        ops += steps
        writes.append((f"slow{j}", res["slow"]))
    slow = Block("slow", "Which joints may stick (rig_slow).", tuple(ops), tuple(writes))
    # stick: the model at the held rates, no joint stuck, then the breakaway decision.
    ops = []
    hold = []
    for j in (0, 1):
        h = _v(f"hold{j}")
        ops.append((h, sp.Piecewise((0.0, S[f"slow{j}"] > 0.5), (S[f"v{j}"], True))))
        hold.append(h)
    free = _accel(ops, (S["q0"], S["q1"]), hold, (0.0, 0.0), "free")
    steps, res = inline(RIG_STICK, {"slow0": S["slow0"], "slow1": S["slow1"], "drive0": free["drive0"],
                                    "drive1": free["drive1"], "bias0": free["bias0"], "bias1": free["bias1"],
                                    "m01": free["m01"], "m10": free["m10"], "af0": free["a0"], "af1": free["a1"],
                                    "stic0": S["stic0"], "stic1": S["stic1"], "ok": free["ok"], "v0": S["v0"],
                                    "v1": S["v1"]}, "stick")
    ops += steps
    stick = Block("stick", "The breakaway decision at the held rates (rig_accel, rig_stick).", tuple(ops),
                  (("stuck0", res["stuck0"]), ("stuck1", res["stuck1"]), ("v0", res["w0"]), ("v1", res["w1"])))
    nostick = Block("nostick", "No joint stuck.", (), (("stuck0", sp.Float(0.0)), ("stuck1", sp.Float(0.0))))
    # rk4: four stages of the drive, friction and the model; the update; the stops.
    ops = []
    q, v, h = (S["q0"], S["q1"]), (S["v0"], S["v1"]), S["h"]
    stuck = (S["stuck0"], S["stuck1"])
    acc, oks, points = [], [], []
    x, w = q, v
    for k, node in enumerate(RK4_NODES):  # the stage order, written once (derive/laws.py)
        cq = cv = node * h
        step = (sp.Integer(0), sp.Integer(0))
        if k:
            # Stage k+1 from stage k's slope: x = q + c w_k, w = v + c a_k (zero-order hold: the volts).
            x = tuple(_v(f"x{j}_s{k + 1}") for j in (0, 1))
            w_new = tuple(_v(f"w{j}_s{k + 1}") for j in (0, 1))
            step = tuple(cq * w[j] for j in (0, 1))
            for j in (0, 1):
                ops.append((x[j], q[j] + step[j]))
                ops.append((w_new[j], v[j] + cv * acc[-1][j]))
            w = w_new
        points.append(w)
        res = _accel(ops, x, w, stuck, f"s{k + 1}", anchor=q, step=step, tol_scale=RK4_TOL)
        acc.append((res["a0"], res["a1"]))
        oks.append(res["ok"])
    new = {}
    for j in (0, 1):
        steps, r1 = inline(RK4_COMBINE, {"x": q[j], "k1": v[j], "k2": points[1][j], "k3": points[2][j],
                                         "k4": points[3][j], "h": h}, f"q{j}")
        ops += steps
        steps, r2 = inline(RK4_COMBINE, {"x": v[j], "k1": acc[0][j], "k2": acc[1][j], "k3": acc[2][j],
                                         "k4": acc[3][j], "h": h}, f"v{j}")
        ops += steps
        new[f"qn{j}"], new[f"vn{j}"] = r1["x_new"], r2["x_new"]
    args = dict(new, q0=q[0], q1=q[1], v0=v[0], v1=v[1], ok1=oks[0], ok2=oks[1], ok3=oks[2], ok4=oks[3])
    args.update({n: S[n] for n in ("qs0", "qs1", "hits", "has_limits", "lo0", "hi0", "lo1", "hi1", "refl0", "refl1",
                                   "stuck0", "stuck1")})
    args.update({f"o{i}": _v(f"o{i}_s1") for i in range(4)})  # M at the start (stage 1)
    steps, res = inline(RIG_STOP, args, "stop")
    ops += steps
    rk4 = Block("rk4", "One RK4 substep of the rig under the held volts, then the stops (rig_accel, rk4_combine, "
                "rig_stop).", tuple(ops),
                (("q0", res["p0"]), ("q1", res["p1"]), ("v0", res["w0"]), ("v1", res["w1"]), ("qs0", res["ps0"]),
                 ("qs1", res["ps1"]), ("hits", res["hits2"]), ("crossed0", res["crossed0"]),
                 ("crossed1", res["crossed1"]), ("contact", res["contact"])))
    return (slow, stick, nostick, rk4, _stop_block(S))


def _measure(ops, q, tag):
    """The singularity measure and its gradient at q (appends to ops)."""
    out = tuple(_v(f"{n}_{tag}") for n in ("s", "ds0", "ds1"))
    st = _v(f"st_{tag}")
    ops.append(Model(tuple(q), (), out, st, function="singularity_measure", tol_scale=0.0))
    return out, st


def _stop_block(S) -> Block:
    """stop: the substep that met the singularity stop (rk4 wrote contact = 1 and left the
    start): the impact, the substep along the stop, the settling back onto it. The writes
    select on contact (the lanes run the block for every lane)."""
    ops = []
    q, v = (S["q0"], S["q1"]), (S["v0"], S["v1"])
    (s, ds0, ds1), gst = _measure(ops, q, "g1")
    free = _accel(ops, q, v, (0.0, 0.0), "m", tol_scale=CONTACT_TOL)
    out, st = tuple(_v(f"o{i}_m") for i in range(6)), _v("st_m")  # the model's own M (rig_accel adds the rotors)
    steps, imp = inline(RIG_IMPACT, {"sg": s, "sg0": ds0, "sg1": ds1, "gst": gst, "o0": out[0], "o1": out[1],
                                     "o2": out[2], "o3": out[3], "st": st, "refl0": S["refl0"], "refl1": S["refl1"],
                                     "v0": v[0], "v1": v[1], "af0": free["a0"], "af1": free["a1"], "aok": free["ok"],
                                     "h": S["h"], "stop_margin": _v("stop_margin")}, "imp")
    ops += steps
    vp = (imp["vp0"], imp["vp1"])
    # At the stop the joints move together (or are held by the stop): no joint sticks on its own.
    acc = _accel(ops, q, vp, (0.0, 0.0), "c", tol_scale=CONTACT_TOL)
    common = {"w0": imp["w0"], "w1": imp["w1"]}
    mm = {n: imp[n] for n in ("mm00", "mm01", "mm10", "mm11")}
    args = dict(common, **mm, a0=acc["a0"], a1=acc["a1"], aok=acc["ok"], live=imp["live"], kd=imp["kd"], n0=imp["n0"],
                n1=imp["n1"], g=imp["g"], q0=q[0], q1=q[1], vp0=vp[0], vp1=vp[1], h=S["h"],
                stop_margin=_v("stop_margin"), drive0=acc["drive0"], drive1=acc["drive1"], bias0=acc["bias0"],
                bias1=acc["bias1"], hit=imp["hit"])
    args.update({n: S[n] for n in ("visc0", "visc1", "coul0", "coul1", "stic0", "stic1")})
    steps, sl = inline(RIG_SLIDE, args, "slide")
    ops += steps
    (s2, d20, d21), gst2 = _measure(ops, (sl["y0"], sl["y1"]), "g2")
    args = dict(common, s2=s2, s20=d20, s21=d21, gst=gst2, on=sl["on"], sgn=imp["sgn"], y0=sl["y0"], y1=sl["y1"],
                u0=sl["u0"], u1=sl["u1"], target=sl["target"], q0=q[0], q1=q[1], v0=v[0], v1=v[1], g=imp["g"],
                hit=imp["hit"],
                stop_margin=_v("stop_margin"))
    args.update({n: S[n] for n in ("qs0", "qs1", "hits", "has_limits", "lo0", "hi0", "lo1", "hi1")})
    args.update(mm, stuck0=0.0, stuck1=0.0)
    steps, res = inline(RIG_SETTLE, args, "settle")
    ops += steps
    on = S["contact"] > 0.5
    writes = [(n, sp.Piecewise((res[r], on), (S[n], True))) for n, r in
              (("q0", "p0r"), ("q1", "p1r"), ("v0", "w0r"), ("v1", "w1r"), ("qs0", "ps0"), ("qs1", "ps1"),
               ("hits", "hits2"), ("crossed0", "crossed0"), ("crossed1", "crossed1"))]
    writes += [(n, sp.Piecewise((sp.Float(0.0), on), (S[n], True))) for n in ("stuck0", "stuck1")]
    return Block("contact", "The substep that met the singularity stop: impact, a substep along the stop, back onto "
                 "it (rig_impact, rig_accel, rig_slide, rig_settle).", tuple(ops), tuple(writes))


BLOCKS = _blocks()


def _free(expr) -> set:
    return {s.name for s in sp.sympify(expr).free_symbols}


def _uses(op, rotated: bool = True) -> set:
    """The names ``op`` reads; a model call's anchor and step only where it is printed
    ``rotated`` (the scalar C: the lanes and NumPy evaluate the model at q itself)."""
    if isinstance(op, Model):
        return set().union(*(_free(e) for e in op.q + op.qd + ((op.anchor + op.step) if rotated else ())))
    return _free(op[1])


def _defines(op) -> list:
    if isinstance(op, Model):
        return [s.name for s in op.out] + [op.status.name]
    return [op[0].name]


def _prune(block: Block) -> Block:
    """Without the assignments nothing reads (a law's outputs a stage does not need): C
    would warn of unused variables. A model call stays when any of its outputs is read."""
    need = set().union(*(_free(e) for _, e in block.writes)) if block.writes else set()
    kept = []
    for op in reversed(block.ops):
        if isinstance(op, Model):
            used = [o for o in op.out if o.name in need]
            if used or op.status.name in need:
                kept.append(op)
                need |= _uses(op)
        elif op[0].name in need:
            kept.append(op)
            need |= _uses(op)
    return Block(block.name, block.doc, tuple(reversed(kept)), block.writes)


def _anchor_lines(anchor: tuple, prefix: str) -> list:
    """The sines and cosines of a block's anchor angles (sc = [cos, sin, cos, sin])."""
    name = _anchor_name(anchor)
    return [f"double {name}[4];"] + [f"{prefix}_sincos({a.name}, &{name}[{2 * j + 1}], &{name}[{2 * j}]);"
                                     for j, a in enumerate(anchor)]


def _anchor_name(anchor: tuple) -> str:
    return "sc_" + "_".join(a.name for a in anchor)


def _tol(op: Model, margin: str) -> str:
    if op.tol_scale == 0.0:
        return "0.0"
    return margin if op.tol_scale == 1.0 else f"{op.tol_scale!r} * {margin}"


def _model_lines(cp, op: Model, prefix: str, need: set, rotate: bool = False) -> list:
    tag = op.status.name
    lines = [f"double qq_{tag}[2], {f'vv_{tag}[2], ' if op.qd else ''}out_{tag}[{len(op.out)}];"]
    lines += [f"qq_{tag}[{j}] = {cp.doprint(op.q[j])};" for j in (0, 1)]
    lines += [f"vv_{tag}[{j}] = {cp.doprint(op.qd[j])};" for j in range(len(op.qd))]
    rates = f"vv_{tag}, " if op.qd else ""
    tol = _tol(op, "c->stop_margin")
    call = f"{prefix}_{op.function}_lane(qq_{tag}, {rates}c->p, c->assembly, {tol}, out_{tag})"
    if rotate and op.anchor and op.function == "reduced_terms":
        base = _anchor_name(op.anchor)
        if all(sp.sympify(d) == 0 for d in op.step):
            trig = base
        else:
            trig = f"sc_{tag}"
            lines.append(f"double {trig}[4];")
            lines += [f"{prefix}_sincos_step({base}[{2 * j + 1}], {base}[{2 * j}], {cp.doprint(op.step[j])}, "
                      f"qq_{tag}[{j}], &{trig}[{2 * j + 1}], &{trig}[{2 * j}]);" for j in (0, 1)]
        call = f"{prefix}_reduced_terms_trig_lane(qq_{tag}, {trig}, vv_{tag}, c->p, c->assembly, {tol}, out_{tag})"
    lines.append(f"const double {tag} = {call};" if tag in need else f"(void){call};")
    lines += [f"const double {o.name} = out_{tag}[{i}];" for i, o in enumerate(op.out) if o.name in need]
    return lines


def _scalar_c(block: Block, prefix: str) -> list:
    """The block as one C function on one run's state s[STATE]."""
    cp = _LawC()
    block = _prune(block)
    lines = []
    used = set().union(set(), *(_uses(op) for op in block.ops), *(_free(e) for _, e in block.writes))
    for n in STATE:
        if n in used:
            lines.append(f"const double {n} = s[{prefix.upper()}_RS_{n}];")
    for n in SETTINGS:
        if n in used:
            lines.append(f"const double {n} = c->{n};")
    anchors = []
    for op in block.ops:
        if isinstance(op, Model):
            if op.anchor and op.anchor not in anchors:
                anchors.append(op.anchor)
                lines += _anchor_lines(op.anchor, prefix)
            lines += _model_lines(cp, op, prefix, used, rotate=True)
        else:
            lines.append(f"const double {op[0].name} = {cp.doprint(op[1])};")
    lines += [f"s[{prefix.upper()}_RS_{n}] = {cp.doprint(e)};" for n, e in block.writes]
    return lines


def _segments(block: Block) -> list:
    """The ops cut around every model call: one lane loop each. A
    model's inputs that are not plain state are computed in the loop before (and reach it
    through lane arrays): the compiler must not see a constant input on one side of a select
    (a held rate of 0), or it threads the model's input checks into branches, and the loop
    no longer vectorises."""
    ops = []
    for op in block.ops:
        if isinstance(op, Model):
            tag = op.status.name
            ins = []
            for j, x in enumerate(op.q + op.qd):
                if isinstance(x, sp.Symbol) and x.name in STATE:
                    ins.append(x)
                else:
                    s = _v(f"in{j}_{tag}")
                    ops.append((s, x))
                    ins.append(s)
            op = replace(op, q=tuple(ins[:2]), qd=tuple(ins[2:]))
        ops.append(op)
    # Each model call in a loop of its own (it vectorises there whatever follows it; the
    # breakaway decision and the stops do not yet, GCC 12 refusing their selects of masks).
    segs, cur = [], []
    for op in ops:
        if isinstance(op, Model):
            if cur:
                segs.append(cur)
            segs.append([op])
            cur = []
        else:
            cur.append(op)
    if cur or not segs:
        segs.append(cur)
    return segs


def _lane_c(block: Block, prefix: str) -> dict:
    """The block across the lanes: S[STATE][FIVEBAR_LANES]; values that cross from one
    loop to the next are lane arrays (T_<name>[FB_L])."""
    cp = _LawC()
    block = _prune(block)
    used = set().union(set(), *(_uses(op) for op in block.ops), *(_free(e) for _, e in block.writes))
    segs = _segments(block)
    where = {}
    for i, seg in enumerate(segs):
        for op in seg:
            for n in _defines(op):
                where[n] = i
    last = len(segs) - 1
    need = [set() for _ in segs]
    for i, seg in enumerate(segs):
        for op in seg:
            need[i] |= _uses(op, rotated=False)
    need[last] |= set().union(*(_free(e) for _, e in block.writes)) if block.writes else set()
    crossing = sorted({n for i in range(len(segs)) for n in need[i] if n in where and where[n] < i},
                      key=lambda n: (where[n], n))
    loops = []
    for i, seg in enumerate(segs):
        body = []
        defined_here = {n for op in seg for n in _defines(op)}
        for n in STATE:
            if n in need[i]:
                body.append(f"const double {n} = S[{prefix.upper()}_RS_{n}][l];")
        for n in crossing:
            if n in need[i] and where[n] < i:
                body.append(f"const double {n} = T_{n}[l];")
        for op in seg:
            if isinstance(op, Model):
                body += _model_lines(cp, op, prefix, used)
            else:
                body.append(f"const double {op[0].name} = {cp.doprint(op[1])};")
        body += [f"T_{n}[l] = {n};" for n in crossing if n in defined_here]
        if i == last:
            # Into lane arrays of their own, copied into S by a loop after: a write of a value
            # that may be the one just read from the same slot (q_safe kept, a rate not
            # stuck) would become a conditional store, which keeps the loop from vectorising.
            body += [f"W_{n}[l] = {cp.doprint(e)};" for n, e in block.writes]
        loops.append(body)
    # The settings are read once, before the loops: a load through c inside a select's arm
    # could trap, which would keep the compiler from if-converting (and vectorising) the loop.
    config = [f"const double {n} = c->{n};" for n in SETTINGS if n in set().union(*need)]
    return {"temps": crossing, "loops": loops, "config": config,
            "writes": [{"name": n, "index": f"{prefix.upper()}_RS_{n}"} for n, _ in block.writes]}


def _numpy(block: Block) -> list:
    pp = _LawNumPy()
    block = _prune(block)
    lines = []
    used = set().union(set(), *(_uses(op) for op in block.ops), *(_free(e) for _, e in block.writes))
    for n in STATE:
        if n in used:
            lines.append(f"{n} = s[\"{n}\"]")
    for n in SETTINGS:
        if n in used:
            lines.append(f"{n} = c[\"{n}\"]")
    for op in block.ops:
        if isinstance(op, Model):
            tag = op.status.name
            q = ", ".join(pp.doprint(e) for e in op.q)
            qd = ", ".join(pp.doprint(e) for e in op.qd)
            fn, rates = ("terms", f"_pair({qd}), ") if op.function == "reduced_terms" else ("measure", "")
            tol = _tol(op, 'c["stop_margin"]')
            lines.append(f"out_{tag}, {tag} = {fn}(_pair({q}), {rates}c[\"p\"], c[\"assembly\"], {tol})")
            lines.append(f"{tag} = np.asarray({tag}, dtype=float)")
            lines += [f"{o.name} = out_{tag}[..., {i}]" for i, o in enumerate(op.out)]
        else:
            lines.append(f"{op[0].name} = {pp.doprint(op[1])}")
    # A constant is written batch-shaped (like the state it replaces).
    lines += [f"s[\"{n}\"] = np.full_like(s[\"q0\"], {pp.doprint(e)})" if not _free(e) else f"s[\"{n}\"] = {pp.doprint(e)}"
              for n, e in block.writes]
    return lines


def rig_data(prefix: str | None = None) -> dict:
    """Template data: the state and settings, and each block printed (C needs the prefix)."""
    blocks = []
    for b in BLOCKS:
        d = {"name": b.name, "doc": b.doc, "numpy": _numpy(b),
             "n_models": sum(isinstance(op, Model) for op in b.ops)}
        if prefix is not None:
            d["c"] = _scalar_c(b, prefix)
            d["lanes"] = _lane_c(b, prefix)
        blocks.append(d)
    return {"state": list(STATE), "config": list(CONFIG), "blocks": blocks}
