"""The generated files of the full-coordinate model: NumPy, C, MATLAB and the C loop.

The same path as the reduced model (derive/regenerate.py): one CSE over the module's
functions (derive/codegen.py), the NumPy and C templates, the MATLAB printer
(derive/matlab.py). Files per variant: ``<variant>_fullcoord.py``, ``<variant>_fullcoord.c``,
``<variant>_fullcoord.h``, ``<variant>_fullcoord_loop.c`` (RK4 with projection over the
kernels, templates/fullcoord_loop.c.j2) and ``matlab/<variant>_fullcoord_<function>.m``; once
for all variants (:func:`fullcoord_abi_file`) ``fullcoord_abi.py``, the loop's interface on
the Python side (the structs of derive/loop_abi.py's FULLCOORD_STRUCTS).
"""
from __future__ import annotations

from .codegen import compile_module, extended_data, function_data
from .fullcoord import extension_spec, fullcoord_extended_parameters, fullcoord_functions
from .loop_abi import fullcoord_abi_data
from fivebar.contract import SINGULAR_TOL_MIN

from .matlab import _num, matlab_function_data

__all__ = ["fullcoord_files", "fullcoord_abi_file", "PREFIX"]

PREFIX = "fivebar"


def fullcoord_files(variant: str, common: dict, render, n_params: int, singular_tol: float,
                    assembly: int) -> tuple[dict[str, str], list[dict]]:
    """{file name: text} of one variant's full-coordinate model, and op-count rows.

    ``common``: regenerate's shared template data; ``render(template, **data)``.
    """
    compiled = compile_module(fullcoord_functions(variant))
    prefix = f"{PREFIX}_{variant}_fullcoord"
    fdata = [function_data(cf, prefix) for cf in compiled]
    extended = extended_data(fullcoord_extended_parameters(variant), n_params)
    base = f"{variant}_fullcoord"
    data = dict(common, variant=variant, functions=fdata, prefix=prefix, extended=extended,
                title=f"fivebar {variant} five-bar in full coordinates (constrained dynamics through the parallel singularity)",
                n_extended=n_params + len(extended),
                used_parameters=[{"name": n, "index": k} for k, n in enumerate(common["parameter_names"])
                                 if any(n in c["uses"] for c in extended)])
    out = {
        f"{base}.py": render("numpy_module.py.j2", lead="#", **data),
        f"{base}.h": render("c_header.h.j2", lead="//", guard=f"{prefix.upper()}_H", **data),
        f"{base}.c": render("c_source.c.j2", lead="//", header_name=f"{base}.h", **data),
        # Its interface from the one field list (derive/loop_abi.py; generated/fullcoord_abi.py beside it).
        f"{base}_loop.c": render("fullcoord_loop.c.j2", lead="//", model_c=f"{base}.c", abi=fullcoord_abi_data(prefix),
                                 abi_module="fullcoord_abi.py",
                                 **dict(data, title=f"fivebar {variant} full-coordinate simulation loop")),
    }
    ext = compile_module([extension_spec(variant)])[0]
    mdata = dict(common, variant=variant, lead="%", status_codes=common["status_codes"], singular_tol_min=_num(SINGULAR_TOL_MIN))
    defaults = {"singular_tol": repr(float(singular_tol)), "assembly": repr(int(assembly)),
                "alpha": "0", "beta": "0"}
    # MATLAB names: <variant>_fullcoord_<function>.
    ext_name = f"{base}_{ext.spec.name}"
    for cf in [*compiled, ext]:
        f = matlab_function_data(cf, base, defaults, n_params, None if cf is ext else ext_name, SINGULAR_TOL_MIN)
        out[f"matlab/{f['m_name']}.m"] = render("matlab_function.m.j2", f=f,
                                                **dict(mdata, title=f"{f['m_name']}: {f['summary']}"))
    rows = [{"variant": f"{variant} (full coordinates)", "name": f["name"], "before": f["ops_before"],
             "after": f["ops_after"], "steps": len(f["steps"]), "old_before": "-", "old_after": "-"} for f in fdata]
    return out, rows


def fullcoord_abi_file(common: dict, render) -> dict[str, str]:
    """{"fullcoord_abi.py": text}: the ctypes structures, signatures and layout of the
    full-coordinate loop's structs (the same for every variant; "{prefix}" to fill)."""
    return {"fullcoord_abi.py": render("loop_abi.py.j2", lead="#", abi=fullcoord_abi_data("{prefix}"),
                                       abi_loop="<variant>_fullcoord_loop.c",
                                       **dict(common, variant="all", title="fivebar full-coordinate loop interface"))}
