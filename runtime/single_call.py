"""The single-state C entry point: a CPython extension calling the generated scalar functions.

A call such as ``Robot.forward_dynamics(q, qd, tau)`` on one state spends almost all of its time
in Python (validation, dispatch, building the output) and ~0.03 us in the model itself. This
module renders, from the generated NumPy module's function list (``FUNCTIONS``,
``ARRAY_INPUTS``, ``SCALAR_INPUTS``, ``OUTPUT_SHAPES`` -- no argument list is kept by hand), one
``METH_FASTCALL`` function per model function. Each takes the C function's arguments in its
order (the per-state vectors, the parameter vector ``p``, the scalars), accepts only exact
float64 NumPy arrays of the right length (or lists/tuples of exact floats) with finite entries
(the first vector, the angles, within ``angle_limit``), calls the generated scalar function
directly and returns a new float64 array -- or ``None`` for anything else: another type or
shape, a NaN, a failed state (a non-zero status). ``None`` hands the call to the validating
path, which raises the typed error, so this path never decides what an error is.

The extension is compiled once into the compile cache next to the C library, keyed by the
model sources, this template, the compiler, the flags, the interpreter's ABI and NumPy's
version, with the same sidecar/SHA-256 check as the library (or found prebuilt in the
installed package, built by :mod:`fivebar.runtime.prebuilt`). Its flags are the library's
(FMA contraction included, or not with FIVEBAR_FMA=0), so results are bit-identical to the
library's scalar functions (tests/test_single_call.py).
"""
from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import subprocess
import sys
import sysconfig
import tempfile
import time
from pathlib import Path

import numpy as np

__all__ = ["render_source", "extension_flags", "build_extension", "load_extension", "EXTENSION_VERSION"]

#: Bumped when the rendering below changes in a way the key would not see (it hashes the text anyway).
EXTENSION_VERSION = 1

#: The C function's status 0 means success; anything else returns None (the validating path).
_HEAD = r"""/* fivebar single-state entry points for the ${model} model: rendered by
 * fivebar.runtime.single_call from the generated module's function list (do not edit). */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <float.h>
#include <string.h>

#include "${model_c}"

/* One per-state vector into buf: an exact float64 ndarray of shape (n,) (any stride, aligned,
 * native byte order), or an exact list/tuple of n floats (np.float64 included); every entry within
 * [-limit, limit] (false for NaN and the infinities). 0 when it is anything else. */
static int fb_vector(PyObject *obj, Py_ssize_t n, double *buf, double limit)
{
    Py_ssize_t k;
    if (PyArray_CheckExact(obj)) {
        PyArrayObject *a = (PyArrayObject *)obj;
        const char *data;
        npy_intp stride;
        if (PyArray_TYPE(a) != NPY_DOUBLE || PyArray_NDIM(a) != 1 || PyArray_DIM(a, 0) != n
            || !PyArray_ISBEHAVED_RO(a))
            return 0;
        data = PyArray_BYTES(a);
        stride = PyArray_STRIDE(a, 0);
        for (k = 0; k < n; ++k)
            memcpy(buf + k, data + k * stride, sizeof(double));
    } else if (PyList_CheckExact(obj) || PyTuple_CheckExact(obj)) {
        PyObject **items;
        if (PySequence_Fast_GET_SIZE(obj) != n)
            return 0;
        items = PySequence_Fast_ITEMS(obj);
        for (k = 0; k < n; ++k) {
            if (!PyFloat_Check(items[k]))  /* float or np.float64 (a float subclass) */
                return 0;
            buf[k] = PyFloat_AS_DOUBLE(items[k]);
        }
    } else {
        return 0;
    }
    for (k = 0; k < n; ++k)
        if (!(buf[k] >= -limit && buf[k] <= limit))
            return 0;
    return 1;
}

/* The parameter vector: an exact, C-contiguous float64 ndarray of n entries (used in place). */
static const double *fb_params(PyObject *obj, Py_ssize_t n)
{
    PyArrayObject *a = (PyArrayObject *)obj;
    if (!PyArray_CheckExact(obj) || PyArray_TYPE(a) != NPY_DOUBLE || PyArray_SIZE(a) != n
        || !PyArray_IS_C_CONTIGUOUS(a) || !PyArray_ISBEHAVED_RO(a))
        return NULL;
    return (const double *)PyArray_DATA(a);
}

/* A scalar argument: a float (np.float64 included) or an exact int. 0 when it is anything else. */
static int fb_scalar(PyObject *obj, double *value)
{
    if (PyFloat_Check(obj)) {
        *value = PyFloat_AS_DOUBLE(obj);
        return 1;
    }
    if (PyLong_CheckExact(obj)) {
        *value = PyLong_AsDouble(obj);
        if (*value == -1.0 && PyErr_Occurred()) {
            PyErr_Clear();
            return 0;
        }
        return 1;
    }
    return 0;
}

/* A new float64 array of the given shape holding out. */
static PyObject *fb_result(const double *out, int ndim, npy_intp *dims, Py_ssize_t size)
{
    PyObject *arr = PyArray_SimpleNew(ndim, dims, NPY_DOUBLE);
    if (arr != NULL)
        memcpy(PyArray_DATA((PyArrayObject *)arr), out, (size_t)size * sizeof(double));
    return arr;
}
"""

_FUNCTION = string_template = r"""
/* ${name}(${signature}) -> float64 array ${shape}, or None (the validating path decides). */
static PyObject *fb_${name}(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
${declarations}    double out[${size}];
    npy_intp dims[${ndim}] = {${dims}};
    (void)self;
    if (nargs != ${nargs})
        Py_RETURN_NONE;
${checks}    if (${cfunction}(${call_args}, out) != 0)
        Py_RETURN_NONE;
    return fb_result(out, ${ndim}, dims, ${size});
}
"""

_TAIL = r"""
static PyMethodDef fb_methods[] = {
${table}    {NULL, NULL, 0, NULL}
};

static struct PyModuleDef fb_module = {
    PyModuleDef_HEAD_INIT, "${module_name}",
    "fivebar ${model} single-state entry points (see fivebar.runtime.single_call)", -1, fb_methods,
    NULL, NULL, NULL, NULL
};

PyMODINIT_FUNC PyInit_${module_name}(void)
{
    PyObject *module;
    import_array();
    module = PyModule_Create(&fb_module);
    if (module != NULL && PyModule_AddStringConstant(module, "INPUTS_HASH", "${inputs_hash}") < 0) {
        Py_DECREF(module);
        return NULL;
    }
    return module;
}
"""


def _fill(template: str, **values) -> str:
    from string import Template
    return Template(template).substitute(**values)


def _function_source(module, model: str, name: str, angle_limit: float) -> str:
    """One METH_FASTCALL wrapper, its arguments from ARRAY_INPUTS/SCALAR_INPUTS of ``name``."""
    arrays = module.ARRAY_INPUTS[name]
    scalars = module.SCALAR_INPUTS[name]
    shape = tuple(module.OUTPUT_SHAPES[name])
    size = int(np.prod(shape))
    decls, checks, call = [], [], []
    first_vector = True
    for k, (arg, n) in enumerate(arrays):
        if arg == "p":
            decls.append(f"    const double *{arg};\n")
            checks.append(f"    if (({arg} = fb_params(args[{k}], {n})) == NULL)\n        Py_RETURN_NONE;\n")
        else:
            # The first vector is the state's angles: beyond the limit, the unit-hint path.
            limit = repr(float(angle_limit)) if first_vector else "DBL_MAX"
            first_vector = False
            decls.append(f"    double {arg}[{n}];\n")
            checks.append(f"    if (!fb_vector(args[{k}], {n}, {arg}, {limit}))\n        Py_RETURN_NONE;\n")
        call.append(arg)
    for j, arg in enumerate(scalars):
        k = len(arrays) + j
        decls.append(f"    double {arg};\n")
        checks.append(f"    if (!fb_scalar(args[{k}], &{arg}))\n        Py_RETURN_NONE;\n")
        call.append(arg)
    return _fill(_FUNCTION, name=name, signature=", ".join(call), shape=str(shape), declarations="".join(decls),
                 size=size, ndim=len(shape), dims=", ".join(str(d) for d in shape), nargs=len(call),
                 checks="".join(checks), cfunction=f"fivebar_{model}_{name}", call_args=", ".join(call))


def render_source(module, model: str, module_name: str, angle_limit: float) -> str:
    """The extension's C source for the generated NumPy ``module`` of ``model``."""
    parts = [_fill(_HEAD, model=model, model_c=f"{model}_model.c")]
    parts += [_function_source(module, model, name, angle_limit) for name in module.FUNCTIONS]
    table = "".join(f'    {{"{name}", (PyCFunction)(void (*)(void))fb_{name}, METH_FASTCALL, NULL}},\n'
                    for name in module.FUNCTIONS)
    parts.append(_fill(_TAIL, table=table, module_name=module_name, model=model, inputs_hash=module.INPUTS_HASH))
    return "".join(parts)


def extension_flags() -> tuple:
    """The extension's compiler flags: the library's (:func:`fivebar.runtime.backend.build_flags`),
    so the scalar functions are the same machine code and give the same bits as the library's
    (its lanes kernels may differ in the last bits: see README, Performance); warnings stay
    errors, less the two that Python's and NumPy's headers raise under -pedantic."""
    from .backend import build_flags
    return tuple(build_flags()) + ("-Wno-unused-function", "-Wno-pedantic")


def _includes() -> list[str]:
    paths = sysconfig.get_paths()
    return [paths["include"], paths.get("platinclude") or paths["include"], np.get_include()]


def extension_key(source: str, model_sources, compiler: str, flags) -> str:
    """What a built extension is valid for: its rendered source, the model files, the compiler
    and flags, this interpreter's ABI and NumPy's major.minor version."""
    digest = hashlib.sha256(source.encode())
    for path in model_sources:
        digest.update(Path(path).name.encode() + b"\0" + hashlib.sha256(Path(path).read_bytes()).digest())
    digest.update(compiler.encode() + b"\0" + " ".join(flags).encode())
    digest.update((sysconfig.get_config_var("SOABI") or sys.platform).encode())
    digest.update(".".join(np.__version__.split(".")[:2]).encode())
    digest.update(str(EXTENSION_VERSION).encode())
    return digest.hexdigest()


def build_extension(source: str, module_name: str, include_dir: Path, target: Path, compiler: str, flags,
                    progress=None) -> None:
    """Compile ``source`` into the extension file ``target`` (a temporary file, then renamed by
    the caller's install step); BackendError-free: raises RuntimeError with the compiler's words."""
    with tempfile.TemporaryDirectory(dir=target.parent, prefix=".ext-") as tmp:
        c_path = Path(tmp) / f"{module_name}.c"
        c_path.write_text(source, encoding="utf-8")
        out = Path(tmp) / target.name
        cmd = [compiler, *flags, *(f"-I{d}" for d in _includes()), f"-I{include_dir}", "-o", str(out), str(c_path)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"compiling the single-call extension failed ({' '.join(cmd)}):\n{proc.stderr.strip()}")
        os.replace(out, target.with_name(f".{target.name}.new"))


def load_extension(path: Path, module_name: str):
    """Import the extension file at ``path`` as ``module_name``."""
    spec = importlib.util.spec_from_file_location(module_name, str(path))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def find_extension(model: str, source: str):
    """(path, module name) of the prebuilt single-call extension of ``model`` when it was built
    from this rendered ``source`` for this interpreter and NumPy; else None."""
    from . import backend as bk
    for entry in bk.prebuilt_entries():
        if entry.get("kind") != "extension" or entry.get("model") != model:
            continue
        try:
            key = extension_key(source, bk.library_sources(model)[1:], entry["compiler"], extension_flags())
        except Exception:  # noqa: BLE001
            return None
        if key == entry.get("key"):
            path = bk.prebuilt_intact(entry)
            return None if path is None else (path, entry["module_name"])
    return None


def fastcall(backend, name: str, angle_limit: float):
    """The single-state C entry point of ``name`` for a CBackend (fn(*arrays, *scalars) ->
    array or None), the extension loaded once per backend; None when it cannot be had."""
    loaded = getattr(backend, "_fastcall", None)
    if loaded is None:
        loaded = backend._fastcall = extension(backend, angle_limit) or False
    return getattr(loaded, name, None) if loaded else None


def extension(backend, angle_limit: float):
    """The single-call extension module of a CBackend (built once into the compile cache, or
    taken prebuilt from the installed package), or None when it cannot be had (no Python or
    NumPy headers, no compiler, a failed build): the cffi path then serves."""
    from . import backend as bk
    model = backend.model
    module = backend.module
    try:
        compiler = bk.find_compiler()
    except Exception:  # noqa: BLE001 - no compiler: only a prebuilt extension can serve
        compiler = None
    flags = extension_flags()
    model_sources = bk.library_sources(model)[1:]
    source_probe = render_source(module, model, "_fivebar_fc_probe", angle_limit)
    found = find_extension(model, source_probe)
    if found is not None:
        path, module_name = found
        try:
            loaded = load_extension(path, module_name)
            if loaded.INPUTS_HASH == module.INPUTS_HASH:
                return loaded
        except Exception:  # noqa: BLE001 - a foreign prebuilt file: build our own
            pass
    if compiler is None:
        return None
    key = extension_key(source_probe, model_sources, compiler, flags)
    module_name = f"_fivebar_fc_{model}_{key[:16]}"
    suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
    try:
        root = bk._usable_cache(False)  # (the library may be a prebuilt one in a read-only package)
        target = root / f"{module_name}{suffix}"
        sidecar = target.with_suffix(".json")
        if not (target.exists() and bk._verified(target, sidecar, key)):
            source = render_source(module, model, module_name, angle_limit)
            start = bk._progress(f"building the single-call C entry point ({model}) once into {root} (a few seconds)...")
            build_extension(source, module_name, model_sources[0].parent, target, compiler, flags)
            bk._install(target.with_name(f".{target.name}.new"), target,
                        {"key": key, "model": model, "kind": "single-call extension", "flags": list(flags)})
            bk._progress(f"built the single-call C entry point in {time.perf_counter() - start:.1f} s")
            if not bk._verified(target, sidecar, key):
                return None
        loaded = load_extension(target, module_name)
        return loaded if loaded.INPUTS_HASH == module.INPUTS_HASH else None
    except Exception:  # noqa: BLE001 - any failure leaves the cffi path in charge
        return None
