"""Generated files of the identification model: ``<variant>_regressor.*`` and their MATLAB twins.

The regressor and base-parameter functions (derive/regressor.py) go through the same path
as the model: one CSE over the module (derive/codegen.py), the NumPy, C99 and MATLAB
printers and the model's templates. Written per variant:

- ``<variant>_regressor.py``, ``.c``, ``.h`` -- ``regressor(q, qd, qdd, pk, assembly,
  singular_tol)`` (..., 2, nb) and ``base_parameters(pk)`` (nb,), with this module's own
  ``extended_parameters``; C prefix ``fivebar_<variant>_id``;
- ``<variant>_regressor.json`` -- the base parameters: names, units, printable expressions
  in standard parameters and in the description's quantities, which act only through
  gravity; the standard parameters and their meaning;
- ``matlab/<variant>_regressor.m``, ``matlab/<variant>_base_parameters.m`` and
  ``matlab/<variant>_regressor_extended_parameters.m``.
"""
from __future__ import annotations

import json

import sympy as sp

from .codegen import compile_module, extended_data, function_data, render
from .functions import P, FunctionSpec
from .matlab import _num, matlab_function_data
from .regressor import _MEANING, base_parameters, regressor_functions, standard_parameters
from .symbols import PARAMETERS
from fivebar.contract import SINGULAR_TOL_MIN

__all__ = ["regressor_files"]


def _extension(variant: str, constants):
    spec = FunctionSpec("regressor_extended_parameters",
                        "The regressor module's extended parameter vector: p, then its hoisted constants.",
                        [P], [], [], sp.Matrix([*PARAMETERS, *(c.expr for c in constants)]),
                        f"{len(PARAMETERS) + len(constants)}: p, then the constants of the regressor module")
    return compile_module([spec])[0]


def _description(variant: str) -> str:
    base = base_parameters(variant)
    data = {
        "generated_by": "make regenerate (python -m fivebar.derive.regenerate): do not edit",
        "variant": variant,
        "standard_parameters": [{"name": s.name, "link": s.link, "kind": s.kind, "unit": s.unit,
                                 "meaning": _MEANING[s.kind]} for s in standard_parameters(variant)],
        "base_parameters": [{"name": b.name, "unit": b.unit, "column_of": b.standard.name,
                             "gravity_only": b.gravity_only,
                             "in_standard": sp.sstr(b.in_standard, order="lex"),
                             "in_description": sp.sstr(b.in_description, order="lex")} for b in base],
    }
    return json.dumps(data, indent=2) + "\n"


def regressor_files(variant: str, common: dict, params, singular_tol: float) -> dict[str, str]:
    """{file name: text} of the identification model of ``variant``.

    ``common`` is regenerate's shared template data; ``params`` the embedded description
    (the MATLAB mode defaults).
    """
    specs, constants = regressor_functions(variant)
    compiled = compile_module(specs)
    prefix = f"fivebar_{variant}_id"
    n_params = len(PARAMETERS)
    extended = extended_data(constants, n_params)
    data = dict(common, variant=variant, prefix=prefix, functions=[function_data(cf, prefix) for cf in compiled],
                title=f"fivebar {variant} identification model: base regressor and base parameters",
                extended=extended, n_extended=n_params + len(extended),
                used_parameters=[{"name": n, "index": k} for k, n in enumerate(common["parameter_names"])
                                 if any(n in c["uses"] for c in extended)])
    base = f"{variant}_regressor"
    out = {
        f"{base}.py": render("numpy_module.py.j2", lead="#", **data),
        f"{base}.h": render("c_header.h.j2", lead="//", guard=f"{prefix.upper()}_H", **data),
        f"{base}.c": render("c_source.c.j2", lead="//", header_name=f"{base}.h", **data)
        + render("regressor_lanes.c.j2", f=data["functions"][0], prefix=prefix),
        f"{base}.json": _description(variant),
    }
    defaults = {"assembly": _num(params.assembly), "singular_tol": _num(singular_tol)}
    extension = f"{variant}_regressor_extended_parameters"
    mdata = dict(common, variant=variant, lead="%", nonfinite=common["nonfinite"], singular_tol_min=_num(SINGULAR_TOL_MIN))
    for cf in compiled + [_extension(variant, constants)]:
        own = cf.spec.name == "regressor_extended_parameters"
        f = matlab_function_data(cf, variant, defaults, n_params, None if own else extension, SINGULAR_TOL_MIN)
        out[f"matlab/{f['m_name']}.m"] = render("matlab_function.m.j2", f=f, **dict(mdata, title=f"{f['m_name']}: {f['summary']}"))
    return out
