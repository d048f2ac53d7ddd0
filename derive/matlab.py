"""The MATLAB/Octave backend: the same compiled functions, printed as ``.m`` files.

:func:`compile_module` (derive/codegen.py) runs one CSE over a variant's functions; the
NumPy and C printers turn its steps and outputs into ``<variant>_model.py`` and
``<variant>_model.c``. This module prints the *same* steps and outputs, in MATLAB syntax,
one file per function: ``generated/matlab/<variant>_<function>.m``. What is computed is
decided in derive/; the templates ``templates/matlab_*.j2`` decide only how it looks.

The printer works over whatever a :class:`~fivebar.derive.codegen.CompiledFunction`
holds (its array and scalar inputs, its ordered "assign"/"guard" steps, its output
entries), so a new function or a new stage needs nothing here. Conventions of the files:

- ``[out, status] = <variant>_<function>(arrays..., p, scalars...)``: column vectors in
  the runtime's order; ``p`` is the plain parameter vector in ``PARAMETER_ORDER``
  (gravity included). When the compiled kernels take an *extended* parameter vector
  (an ``extended_parameters`` function among the compiled ones, mapping the plain ``p``
  to ``pk``), each file calls ``<variant>_extended_parameters(p)`` itself: callers
  always pass the plain vector.
- Mode arguments (assembly, singular_tol, working modes) are optional trailing
  arguments with the embedded description's defaults.
- ``status`` (int32) uses the generated modules' codes; a failed guard returns at once
  with ``out`` all zeros and the code in ``status``; a result that is not finite (inputs
  so large that the model overflows) is status 4, as in the C and NumPy modules. Called
  with one output, a nonzero status raises an error (``fivebar:<status name>``): never a
  silent NaN.
- Arguments are validated before anything is computed, each refusal an error with an
  identifier: ``fivebar:type`` (not a real double: complex, char, cell, logical, integer
  types), ``fivebar:size`` (wrong number of entries), ``fivebar:mode`` (an assembly or
  working mode other than +1 or -1), ``fivebar:tolerance`` (singular_tol outside
  [singular_tol_min, 1), the runtime's range). A non-finite input is status 4.
- Fixed sizes, scalar arithmetic, no toolboxes: fit for a Simulink MATLAB Function block
  (MATLAB Coder / Simulink Coder, and so QUARC's external mode).
"""
from __future__ import annotations

import re
from functools import lru_cache

from sympy.printing.octave import OctaveCodePrinter

from .codegen import CompiledFunction, SharedTermOrder, small_integer_power
from .kinematics import STATUS
from .laws import LAWS, law_data

__all__ = ["MatlabPrinter", "matlab_code", "matlab_function_data", "matlab_files", "EXTENSION"]

#: Name of the compiled function that maps the plain parameter vector to the extended one.
EXTENSION = "extended_parameters"

# MATLAB keywords and the built-ins the printed expressions call: no generated variable
# may take one of these names.
_RESERVED = frozenset("""
break case catch classdef continue else elseif end for function global if otherwise parfor
persistent return spmd switch try while abs atan2 cos sin sqrt sign exp log pi error zeros
int32 nargin nargout numel double isfinite any all eye inf nan out status p pk pk_status isa isreal class
""".split())


class MatlabPrinter(SharedTermOrder, OctaveCodePrinter):
    """Octave/MATLAB code for scalar expressions, small integer powers as products.

    Products are exact and match the C printer's (and NumPy's ``x**2``, which squares).
    """

    def _print_Pow(self, expr):
        return small_integer_power(self, expr) or super()._print_Pow(expr)


@lru_cache(maxsize=None)
def matlab_code(expr) -> str:
    """``expr`` as a MATLAB expression (scalars only). Cached: the model, identification and
    full-coordinate functions print the same stages."""
    return MatlabPrinter().doprint(expr)


def _name(symbol) -> str:
    text = matlab_code(symbol)
    if text in _RESERVED or not text.isidentifier():
        raise ValueError(f"symbol {symbol} prints as {text!r}, which is not a usable MATLAB variable name")
    return text


#: The laws' symbols under the MATLAB functions' own names (pid_step.m: fixed-size 2x1 gains).
MATLAB_NAMES = {"kp": "gp", "ki": "gi", "kd": "gd", "cutoff": "derivative_cutoff"}

#: The status codes of the MATLAB files: the generated modules', and "nonfinite" for a
#: non-finite input (the contract's code 4), which every MATLAB function checks itself
#: (there is no Robot in front of it to refuse a NaN).
MATLAB_STATUS = dict(STATUS)
MATLAB_STATUS.setdefault("nonfinite", 4)

#: What a failed guard means, for the error raised when the caller takes no status.
STATUS_TEXT = {
    "no_closure": "outside the workspace (the loop cannot close)",
    "singular": "within singular_tol of a parallel singularity",
    "unreachable": "the tool point is unreachable in this working mode",
    "nonfinite": "a non-finite input or result",
}


#: How each scalar argument is checked: "sign" (+1 or -1) or "tolerance" (in [min, 1)); any
#: other scalar must be a finite real double.
SCALAR_RULES = {"assembly": "sign", "working1": "sign", "working2": "sign", "singular_tol": "tolerance"}


def matlab_function_data(cf: CompiledFunction, variant: str, scalar_defaults: dict, n_params: int,
                         extension: str | None = None, singular_tol_min: float = 0.0) -> dict:
    """Plain data (strings and numbers) of one compiled function for templates/matlab_function.m.j2.

    ``scalar_defaults`` maps scalar input names to the default printed in the file (a
    scalar without one is a required argument). ``n_params`` is the size of the plain
    parameter vector; an array named "p" of another size is the extended vector, computed
    by ``extension`` (the MATLAB function name) from the plain one.
    """
    spec = cf.spec
    shape = tuple(spec.output_shape)
    rows, cols = (shape[0], 1) if len(shape) == 1 else shape
    arrays = []
    for a in spec.inputs:
        extended = a.name == "p" and len(a.symbols) != n_params
        if extended and extension is None:
            raise ValueError(f"{spec.name}: p has {len(a.symbols)} entries, not {n_params}, "
                             f"and no {EXTENSION} function computes them")
        arrays.append({
            "name": a.name, "size": n_params if a.name == "p" else len(a.symbols), "doc": a.doc,
            "source": "pk" if extended else a.name, "extended": extended, "extended_size": len(a.symbols),
            "unpack": [{"name": _name(s), "index": k + 1} for k, s in enumerate(a.symbols) if s in cf.used_symbols],
        })
    scalars = []
    for s in spec.scalars:
        default = scalar_defaults.get(s.name)
        scalars.append({"name": s.name, "doc": s.doc, "default": default, "used": s.symbol in cf.used_symbols,
                        "rule": SCALAR_RULES.get(s.name, "number"), "minimum": _num(singular_tol_min)})
    required = len(arrays) + sum(1 for s in scalars if s["default"] is None)
    # Optional scalars must trail the required ones.
    seen_optional = False
    for s in scalars:
        if s["default"] is None and seen_optional:
            raise ValueError(f"{spec.name}: required scalar {s['name']} follows an optional one")
        seen_optional |= s["default"] is not None
    steps = []
    for st in cf.steps:
        if st.kind == "assign":
            steps.append({"kind": "assign", "name": _name(st.symbol), "m": matlab_code(st.expr)})
        else:
            # A guard holds the condition to carry on (NaN-safe): the function stops when it fails.
            steps.append({"kind": "guard", "m": f"~({matlab_code(st.expr)})", "status": st.status, "code": STATUS[st.status],
                          "text": STATUS_TEXT.get(st.status, st.status.replace("_", " "))})
    outputs = []
    for k, e in enumerate(cf.outputs):
        r, c = (k, 0) if len(shape) == 1 else divmod(k, cols)
        outputs.append({"index": f"{r + 1}, {c + 1}" if len(shape) == 2 else f"{r + 1}", "m": matlab_code(e)})
    return {
        "name": spec.name, "m_name": f"{variant}_{spec.name}", "summary": spec.summary,
        "arrays": arrays, "scalars": scalars, "n_required": required, "steps": steps, "outputs": outputs,
        "rows": rows, "cols": cols, "shape_doc": f"{rows}x{cols}",
        "output_doc": re.sub(r"^\d+(x\d+)?(: |, )", "", spec.output_doc),
        "extension": extension, "needs_extension": any(a["extended"] for a in arrays),
    }


def matlab_files(compiled: list[CompiledFunction], variant: str, common: dict, render, params,
                 singular_tol: float, singular_tol_min: float = 0.0) -> dict[str, str]:
    """Every ``.m`` file of one variant: {"matlab/<variant>_<name>.m": text}.

    ``common`` is regenerate's shared template data (hash, inputs, parameter names,
    defaults, status codes); ``render(template, **data)`` renders a template; ``params``
    the embedded description (rig defaults for the controllers); ``singular_tol`` the
    runtime's default tolerance, ``singular_tol_min`` the smallest it accepts.
    """
    defaults = {"assembly": _num(params.assembly), "working1": _num(params.working[0]),
                "working2": _num(params.working[1]), "singular_tol": _num(singular_tol)}
    n_params = len(common["parameter_names"])
    names = [cf.spec.name for cf in compiled]
    extension = f"{variant}_{EXTENSION}" if EXTENSION in names else None
    data = dict(common, variant=variant, lead="%", title="",
                status_codes=sorted(MATLAB_STATUS.items(), key=lambda kv: kv[1]),
                nonfinite=MATLAB_STATUS["nonfinite"], singular_tol_min=_num(singular_tol_min))
    files = {}
    fdata = {}
    for cf in compiled:
        f = matlab_function_data(cf, variant, defaults, n_params, extension if cf.spec.name != EXTENSION else None,
                                 singular_tol_min)
        fdata[f["name"]] = f
        files[f"matlab/{f['m_name']}.m"] = render(
            "matlab_function.m.j2", f=f, **dict(data, title=f"{f['m_name']}: {f['summary']}"))
    files[f"matlab/{variant}_default_parameters.m"] = render(
        "matlab_default_parameters.m.j2", **dict(data, title=f"{variant}_default_parameters: the embedded description"))
    rig = {"torque_to_voltage": _num(params.torque_to_voltage), "v_limit": _num(params.dac_range),
           "gear_ratio": _num(params.gear_ratio), "sample_period": _num(1.0 / params.sample_rate),
           "derivative_cutoff": _num(params.derivative_cutoff), "rotor_inertia_reflected": _num(params.gear_ratio**2 * params.rotor_inertia)}
    files[f"matlab/{variant}_pid_step.m"] = render(
        "matlab_pid_step.m.j2", rig=rig,
        **dict(data, laws=[law_data(law, MATLAB_NAMES) for law in LAWS], title=f"{variant}_pid_step: discrete PID of eq 6.7"))
    if "reduced_terms" in fdata:
        files[f"matlab/{variant}_computed_torque.m"] = render(
            "matlab_computed_torque.m.j2", rig=rig, terms=fdata["reduced_terms"],
            **dict(data, laws=[law_data(law, MATLAB_NAMES) for law in LAWS], title=f"{variant}_computed_torque: computed-torque control on the reduced model"))
    return files


def _num(value) -> str:
    """A number as MATLAB reads it back exactly (repr of a float round-trips)."""
    value = float(value)
    return repr(int(value)) if value.is_integer() and abs(value) < 2**53 else repr(value)
