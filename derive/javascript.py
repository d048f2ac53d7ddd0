"""The JavaScript backend: the kinematics of the browser viewer, printed from the same stages.

:func:`~fivebar.derive.codegen.compile_module` runs one CSE over a variant's functions; the
NumPy, C and MATLAB printers turn its steps into code. This module prints the kinematic
ones among them -- ``passive_angles``, ``full_coordinates``, ``tool_position``,
``inverse_kinematics`` and ``extended_parameters`` -- from the *same* compiled steps, in
JavaScript, into ``generated/js/<variant>_kinematics.js`` (templates/js_kinematics.js.j2).
The viewer (runtime/viewer) inlines that file into its page, so what the page draws is
computed by the derivation, not by a second hand-written copy.

Two functions are the viewer's own, built here from the derivation's stages
(derive/kinematics.py) with the singularity guards left out, so that they return the
measure instead of refusing the state:

- ``singularity_measures(q, p, assembly)``: [sin(psi21 + psi22 - psi11 - psi12),
  sin psi12, sin psi22] -- the Type-2 (parallel: links 13 and 23 aligned) and the two
  Type-1 (serial: a chain stretched or folded) measures at a pose; the drawing's
  conditioning is the smallest of their magnitudes.
- ``workspace_measures(x, p, working1, working2)``: [sin^2 of chain 1's elbow angle,
  the same for chain 2, the Type-2 measure] of the working mode's solution for a tool
  point, NaN where a chain cannot reach. The first two cross zero on the Type-1 loci
  (the working mode's reach), the third on the Type-2 locus: the page contours them.

Conventions of the file (a UMD module: ``require`` in Node, a global
``FivebarKinematics[<variant>]`` in a page): ``status = f(arrays..., p, scalars..., out)``
with plain arrays (or typed arrays) in the runtime's order, ``p`` the extended parameter
vector ``extended_parameters(p_physical, pk)`` as in the NumPy module, ``out`` a
caller-owned array the function fills; ``status`` uses the generated modules' codes (0 ok,
1 no closure, 2 singular, 3 unreachable, 4 non-finite) and ``out`` is all zeros unless it
is 0. No allocation per call: the viewer evaluates tens of thousands of states per frame.
"""
from __future__ import annotations

from functools import lru_cache

import sympy as sp
from sympy.printing.jscode import JavascriptCodePrinter

from .codegen import CompiledFunction, SharedTermOrder, compile_module, small_integer_power
from .functions import ASSEMBLY, Q, W1, W2, X, FunctionSpec
from .kinematics import STATUS, Stage, closure_point_stages, inverse_kinematics_stages
from .symbols import psi11, psi12, psi21, psi22

__all__ = ["JavascriptPrinter", "javascript_code", "KINEMATIC_FUNCTIONS", "viewer_functions",
           "javascript_function_data", "javascript_files"]

#: The compiled model functions the page needs (the rest is dynamics).
KINEMATIC_FUNCTIONS = ("extended_parameters", "passive_angles", "full_coordinates", "tool_position",
                       "inverse_kinematics")

# JavaScript reserved words and the names the template itself uses.
_RESERVED = frozenset("""
break case catch class const continue debugger default delete do else enum export extends false
finally for function if import in instanceof new null return super switch this throw true try
typeof var void while with yield let static implements interface package private protected public
await arguments eval undefined NaN Infinity Math out status p pk k isFinite
""".split())


class JavascriptPrinter(SharedTermOrder, JavascriptCodePrinter):
    """JavaScript for scalar expressions, small integer powers as products.

    Products are exact and match the C printer's and NumPy's ``x**2`` (which squares);
    ``Math.pow`` is not required to be correctly rounded.
    """

    def _print_Pow(self, expr):
        return small_integer_power(self, expr) or super()._print_Pow(expr)


@lru_cache(maxsize=None)
def javascript_code(expr) -> str:
    """``expr`` as a JavaScript expression (scalars only). Cached: functions share steps."""
    return JavascriptPrinter().doprint(expr)


def _name(symbol) -> str:
    text = javascript_code(symbol)
    if text in _RESERVED or not text.isidentifier():
        raise ValueError(f"symbol {symbol} prints as {text!r}, which is not a usable JavaScript variable name")
    return text


def _unguarded(stages, keep=("no_closure",)) -> list[Stage]:
    """The stages with the guards whose status is not in ``keep`` removed (measures, not refusals)."""
    return [st if st.guard is None or st.guard.status in keep else Stage(st.symbol, st.expr) for st in stages]


def viewer_functions(p_input) -> list[FunctionSpec]:
    """The viewer's own functions (see the module docstring); ``p_input`` is the model's
    extended parameter input, so that every function of the file takes the same ``p``."""
    closure = _unguarded(closure_point_stages(with_singularity=True))
    ik = _unguarded(inverse_kinematics_stages(), keep=())
    S = lambda n: sp.Symbol(n, real=True)  # noqa: E731
    type2 = sp.sin(psi21 + psi22 - psi11 - psi12)
    return [
        FunctionSpec("singularity_measures",
                     "Type-2 and Type-1 singularity measures at a pose: sin(psi21 + psi22 - psi11 - psi12), "
                     "sin psi12, sin psi22.",
                     [Q, p_input], [ASSEMBLY], closure, sp.Matrix([S("sing"), sp.sin(psi12), sp.sin(psi22)]),
                     "[s2, s12, s22]: zero at a parallel (s2) or a serial (s12 chain 1, s22 chain 2) singularity"),
        FunctionSpec("workspace_measures",
                     "Reach and singularity measures of the working mode's solution for a tool point "
                     "(NaN where a chain cannot reach).",
                     [X, p_input], [W1, W2], ik, sp.Matrix([S("sin1sq"), S("sin2sq"), type2]),
                     "[r1, r2, s2]: r_i = sin^2 of chain i's elbow angle (< 0: out of reach), "
                     "s2 = sin(psi21 + psi22 - psi11 - psi12) (sign: the assembly mode)"),
    ]


def javascript_function_data(cf: CompiledFunction) -> dict:
    """Plain data (strings and numbers) of one compiled function for templates/js_kinematics.js.j2."""
    spec = cf.spec
    size = 1
    for d in spec.output_shape:
        size *= d
    arrays = [{"name": a.name, "size": len(a.symbols), "doc": a.doc,
               "unpack": [{"name": _name(s), "index": k} for k, s in enumerate(a.symbols) if s in cf.used_symbols]}
              for a in spec.inputs]
    scalars = [{"name": s.name, "doc": s.doc} for s in spec.scalars]
    steps = []
    for st in cf.steps:
        if st.kind == "assign":
            steps.append({"kind": "assign", "name": _name(st.symbol), "js": javascript_code(st.expr)})
        else:
            # The failure test is the negated ok condition, so that NaN fails (see Guard).
            steps.append({"kind": "guard", "js": f"!({javascript_code(st.expr)})", "status": st.status,
                          "code": STATUS[st.status]})
    outputs = [{"flat": k, "js": javascript_code(e)} for k, e in enumerate(cf.outputs)]
    return {"name": spec.name, "summary": spec.summary, "arrays": arrays, "scalars": scalars, "steps": steps,
            "outputs": outputs, "output_size": size, "output_shape": list(spec.output_shape),
            "output_doc": spec.output_doc}


def javascript_files(compiled: list[CompiledFunction], extension: list[CompiledFunction], variant: str,
                     common: dict, render) -> dict[str, str]:
    """``{"js/<variant>_kinematics.js": text}`` from a variant's compiled model functions.

    ``compiled`` is the module's :func:`compile_module` output (the kinematic functions are
    taken from it unchanged), ``extension`` the compiled ``extended_parameters`` (plain p in,
    pk out); ``common`` is regenerate's shared template data; ``render(template, **data)``.
    """
    by_name = {cf.spec.name: cf for cf in list(compiled) + list(extension)}
    missing = [n for n in KINEMATIC_FUNCTIONS if n not in by_name]
    if missing:
        raise ValueError(f"the compiled module has no {', '.join(missing)}: the viewer needs them")
    p_input = next(a for a in by_name["passive_angles"].spec.inputs if a.name == "p")
    own = compile_module(viewer_functions(p_input))
    functions = [javascript_function_data(by_name[n]) for n in KINEMATIC_FUNCTIONS]
    functions += [javascript_function_data(cf) for cf in own]
    ext = by_name["extended_parameters"].spec
    data = dict(common, variant=variant, lead="//", functions=functions,
                n_extended=len(ext.output), title=f"fivebar {variant} kinematics for the browser viewer")
    return {f"js/{variant}_kinematics.js": render("js_kinematics.js.j2", **data)}
