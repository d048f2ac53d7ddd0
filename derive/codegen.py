"""Code generation: one CSE pass per module, NumPy and C99 printers, Jinja2 templates.

The derivation hands over :class:`~fivebar.derive.functions.FunctionSpec` objects. Here
all their stage and output expressions go through a single ``sympy.cse`` call (so a
subexpression shared by two functions is found once), then each function keeps the
common subexpressions and stages it needs, in dependency order, with each guard right
after the quantity it tests. Expressions are printed to strings per language; the
templates receive only plain data (names, argument lists, assignment strings).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import jinja2
import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.numpy import NumPyPrinter

from .functions import FunctionSpec
from .kinematics import STATUS

__all__ = ["CompiledFunction", "SharedTermOrder", "compile_module", "function_data", "extended_data", "render", "count_operations"]


@dataclass
class Step:
    """One line of a generated function body."""

    kind: str  # "assign" or "guard"
    symbol: sp.Symbol
    expr: sp.Basic
    status: str = ""


@dataclass
class CompiledFunction:
    """A function after CSE: its ordered steps and its output entries."""

    spec: FunctionSpec
    steps: list[Step]
    outputs: list[sp.Basic]
    ops_before: int
    ops_after: int
    used_symbols: set


def count_operations(exprs) -> int:
    """Arithmetic and function operations in ``exprs`` (SymPy's count_ops)."""
    return int(sum(_count_ops(e) for e in exprs))


@lru_cache(maxsize=None)
def _count_ops(expr) -> int:
    # Cached: the functions of a module count the same stages again and again.
    return sp.count_ops(expr)


def compile_module(specs: list[FunctionSpec]) -> list[CompiledFunction]:
    """Run one CSE over every expression of the module and split it back per function."""
    flat: list[sp.Basic] = []
    slots = []
    for spec in specs:
        stage_slots = []
        for st in spec.stages:
            stage_slots.append(len(flat))
            flat.append(st.expr)
        out_slots = []
        for e in spec.output:
            out_slots.append(len(flat))
            flat.append(e)
        slots.append((stage_slots, out_slots))
    replacements, reduced = sp.cse(flat, symbols=sp.numbered_symbols("cse"), order="canonical")
    repl = dict(replacements)
    repl_rank = {s: k for k, (s, _) in enumerate(replacements)}
    return [_split(spec, [reduced[k] for k in stage_slots], [reduced[k] for k in out_slots], repl, repl_rank)
            for spec, (stage_slots, out_slots) in zip(specs, slots)]


def _split(spec: FunctionSpec, stage_reduced, outputs, repl: dict, repl_rank: dict) -> CompiledFunction:
    """One function's share of the module's CSE: what it needs, in dependency order."""
    stage_expr = {st.symbol: e for st, e in zip(spec.stages, stage_reduced)}
    stage_rank = {st.symbol: k for k, st in enumerate(spec.stages)}
    guards = {st.symbol: st.guard for st in spec.stages if st.guard is not None}
    inputs = {s for a in spec.inputs for s in a.symbols} | {s.symbol for s in spec.scalars}

    def deps(sym):
        expr = stage_expr[sym] if sym in stage_expr else repl[sym]
        found = set(expr.free_symbols)
        if sym in guards:
            found |= guards[sym].ok.free_symbols - {sym}
        return found

    def rank(sym):
        return (0, stage_rank[sym]) if sym in stage_rank else (1, repl_rank.get(sym, -1))

    # Transitive closure of what the outputs and the guards need.
    needed: set = set()
    todo = [s for e in outputs for s in e.free_symbols] + list(guards)
    while todo:
        s = todo.pop()
        if s in needed or s in inputs:
            continue
        if s not in stage_expr and s not in repl:
            raise AssertionError(f"{spec.name}: {s} is neither an input, a stage nor a CSE symbol")
        needed.add(s)
        todo.extend(deps(s))
    steps: list[Step] = []
    done: set = set()
    alias: dict = {}  # CSE symbol -> the stage that is exactly that subexpression

    def visit(sym):
        if sym in done or sym in inputs:
            return
        done.add(sym)
        expr = stage_expr[sym] if sym in stage_expr else repl[sym]
        if sym in stage_expr and expr in repl and expr not in done:
            # The whole stage is a shared subexpression: emit it once, under the stage's name.
            done.add(expr)
            alias[expr] = sym
            expr = repl[expr]
        extra = guards[sym].ok.free_symbols - {sym} if sym in guards else set()
        for d in sorted(expr.free_symbols | extra, key=rank):
            visit(d)
        steps.append(Step("assign", sym, expr))
        if sym in guards:
            steps.append(Step("guard", sym, guards[sym].ok, guards[sym].status))

    for st in spec.stages:
        if st.symbol in needed:
            visit(st.symbol)
    for e in outputs:
        for s in sorted(e.free_symbols, key=rank):
            visit(s)
    for st in steps:
        st.expr = st.expr.xreplace(alias)
    outputs = [e.xreplace(alias) for e in outputs]
    before = count_operations([st.expr for st in spec.stages if st.symbol in needed] + list(spec.output))
    after = count_operations([s.expr for s in steps if s.kind == "assign"] + outputs)
    used = set(inputs) & ({s for st in steps for s in st.expr.free_symbols} | {s for e in outputs for s in e.free_symbols})
    return CompiledFunction(spec, steps, outputs, before, after, used)


# --- Printers ---------------------------------------------------------------------------

def small_integer_power(printer, expr, one: str = "1") -> str | None:
    """``expr`` (a Pow) as a product when its exponent is an integer of magnitude 2 to 4, or
    ``one/base`` for -1; None otherwise. Products are exact and give the same bits in every
    language's printer (C, MATLAB, JavaScript), and NumPy's ``x**2`` squares alike.
    ``one`` is the language's literal 1 (``1.0`` in C)."""
    base, exp = expr.base, expr.exp
    mul = sp.printing.precedence.PRECEDENCE["Mul"] + 1
    if exp.is_Integer and 1 < abs(int(exp)) <= 4:
        prod = "*".join([printer.parenthesize(base, mul)] * abs(int(exp)))
        return f"({prod})" if exp > 0 else f"({one}/({prod}))"
    if exp == -1:
        return f"({one}/{printer.parenthesize(base, mul)})"
    return None


@lru_cache(maxsize=None)
def _ordered_terms(expr, order) -> tuple:
    return tuple(expr.as_ordered_terms(order=order))


class SharedTermOrder:
    """Printer mixin: the printed order of a sum's terms, sorted once per expression for
    every printer (C, NumPy, MATLAB, JavaScript print the same expressions; the sort is
    SymPy's own, so the output is the same as without the mixin)."""

    def _as_ordered_terms(self, expr, order=None):
        order = order or self.order
        if order in ("old", "none"):
            return super()._as_ordered_terms(expr, order=order)
        return list(_ordered_terms(expr, order))


class _CPrinter(SharedTermOrder, C99CodePrinter):
    """C99 with small integer powers as products (exact, and no call to pow)."""

    def _print_Pow(self, expr):
        return small_integer_power(self, expr, "1.0") or super()._print_Pow(expr)

    def _print_sign(self, expr):
        a = self._print(expr.args[0])
        return f"((double)(({a}) > 0) - (double)(({a}) < 0))"


class _NumPyPrinter(SharedTermOrder, NumPyPrinter):
    """NumPy with ``np.`` as the module name."""

    def __init__(self):
        super().__init__({"fully_qualified_modules": False})

    def _module_format(self, fqn, register=True):
        if fqn.startswith("numpy."):
            return "np." + fqn[len("numpy."):]
        return super()._module_format(fqn, register)


@lru_cache(maxsize=None)
def _c(expr) -> str:
    # Cached: the functions of a module share most of their steps.
    return _CPrinter().doprint(expr)


@lru_cache(maxsize=None)
def _py(expr) -> str:
    return _NumPyPrinter().doprint(expr)


# --- Rendering --------------------------------------------------------------------------

@lru_cache(maxsize=1)
def _environment() -> jinja2.Environment:
    loader = jinja2.FunctionLoader(
        lambda name: resources.files("fivebar.templates").joinpath(name).read_text(encoding="utf-8"))
    return jinja2.Environment(loader=loader, undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                              trim_blocks=True, lstrip_blocks=True)


def function_data(cf: CompiledFunction, prefix: str) -> dict:
    """Plain data of one compiled function for the templates (strings and numbers only)."""
    spec = cf.spec
    size = 1
    for d in spec.output_shape:
        size *= d
    arrays = []
    for a in spec.inputs:
        arrays.append({
            "name": a.name, "size": len(a.symbols), "doc": a.doc,
            "unpack": [{"name": s.name, "index": k} for k, s in enumerate(a.symbols) if s in cf.used_symbols],
        })
    scalars = [{"name": s.name, "doc": s.doc, "used": s.symbol in cf.used_symbols} for s in spec.scalars]
    steps = []
    for st in cf.steps:
        if st.kind == "assign":
            steps.append({"kind": "assign", "name": st.symbol.name, "c": _c(st.expr), "py": _py(st.expr)})
        else:
            # The failure test is the negated ok condition, so that NaN fails (see Guard).
            steps.append({"kind": "guard", "name": st.symbol.name, "c": f"!({_c(st.expr)})", "py": f"~({_py(st.expr)})",
                          "status": st.status, "code": STATUS[st.status]})
    outputs = []
    for k, e in enumerate(cf.outputs):
        idx = []
        rest = k
        for d in reversed(spec.output_shape):
            idx.append(rest % d)
            rest //= d
        outputs.append({"flat": k, "index": ", ".join(str(i) for i in reversed(idx)), "c": _c(e), "py": _py(e)})
    return {
        "name": spec.name, "c_name": f"{prefix}_{spec.name}", "summary": spec.summary,
        "arrays": arrays, "scalars": scalars, "steps": steps, "outputs": outputs,
        "output_shape": list(spec.output_shape), "output_size": size, "output_doc": spec.output_doc,
        "ops_before": cf.ops_before, "ops_after": cf.ops_after,
    }


def extended_data(constants, n_params: int) -> list[dict]:
    """Plain data of the hoisted constants: index in pk, name, C and NumPy expressions."""
    return [{"name": c.symbol.name, "index": n_params + k, "c": _c(c.expr), "py": _py(c.expr),
             "uses": sorted(s.name for s in c.expr.free_symbols)} for k, c in enumerate(constants)]


def render(template: str, **data) -> str:
    """Render ``templates/<template>`` with plain data."""
    return _environment().get_template(template).render(**data)
