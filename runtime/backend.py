"""Load the generated model: the NumPy module, or the C source compiled on first use.

Both backends expose the same callables, ``fn(*arrays, *scalars) -> (out, status)``, as
the generated NumPy module does (see its ``ARRAY_INPUTS``/``SCALAR_INPUTS``). The C
library is compiled with the system compiler into a cache folder, keyed by the inputs'
hash, and loaded with ctypes; a stale or foreign build is never reused.

Generated code whose inputs' hash differs from the installed sources is refused
(:class:`StaleGeneratedCodeError`): run ``make regenerate``.
"""
from __future__ import annotations

import ctypes
import hashlib
import importlib
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import warnings
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from .errors import BackendError, CompilerNotFoundError, ModelNotAvailableError, StaleGeneratedCodeError
from .provenance import inputs_hash

__all__ = ["load_backend", "NumpyBackend", "CBackend", "cache_dir", "BACKENDS"]

BACKENDS = ("auto", "c", "numpy")
_C_FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Wextra", "-Werror", "-pedantic")
_warned_fallback = False


@lru_cache(maxsize=1)
def _current_hash() -> str:
    return inputs_hash()


@lru_cache(maxsize=None)
def generated_module(model: str):
    """The generated NumPy module of a model variant, checked against the sources."""
    try:
        module = importlib.import_module(f"fivebar.generated.{model}_model")
    except ModuleNotFoundError:
        available = sorted(p.name[: -len("_model.py")] for p in Path(str(resources.files("fivebar.generated"))).glob("*_model.py"))
        raise ModelNotAvailableError(
            f"model {model!r} is not generated; available: {', '.join(available) or 'none'} "
            "(run `make regenerate` after adding a variant to fivebar.derive.dynamics.VARIANTS)") from None
    if os.environ.get("FIVEBAR_SKIP_HASH_CHECK") != "1" and module.INPUTS_HASH != _current_hash():
        raise StaleGeneratedCodeError(
            f"generated/{model}_model.py was made from other sources (inputs hash {module.INPUTS_HASH[:12]}..., "
            f"installed sources {_current_hash()[:12]}...): run `make regenerate`")
    return module


class NumpyBackend:
    """The generated NumPy functions, as they are."""

    name = "numpy"

    def __init__(self, model: str):
        self.module = generated_module(model)
        self.model = model

    def function(self, name: str):
        return getattr(self.module, name)


def cache_dir() -> Path:
    """Where compiled libraries are kept: $FIVEBAR_CACHE_DIR, else ~/.cache/fivebar."""
    root = os.environ.get("FIVEBAR_CACHE_DIR")
    if root:
        return Path(root)
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "fivebar"


def find_compiler() -> str:
    """$CC, else cc, gcc or clang on PATH; CompilerNotFoundError otherwise."""
    for candidate in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if candidate and shutil.which(candidate):
            return shutil.which(candidate)
    raise CompilerNotFoundError(
        "backend='c' needs a C compiler: none of $CC, cc, gcc, clang is on PATH "
        "(install gcc, or use backend='numpy' or 'auto')")


def compile_library(model: str) -> Path:
    """Compile generated/<model>_model.c into the cache (once per inputs hash)."""
    module = generated_module(model)
    src = Path(str(resources.files("fivebar.generated").joinpath(f"{model}_model.c")))
    if not src.exists():
        raise BackendError(f"generated/{model}_model.c is missing: run `make regenerate`")
    source_hash = hashlib.sha256(src.read_bytes() + src.with_suffix(".h").read_bytes()).hexdigest()[:16]
    tag = sysconfig.get_config_var("SOABI") or sys.platform
    target = cache_dir() / f"{model}_model-{module.INPUTS_HASH[:16]}-{source_hash}-{tag}.so"
    if target.exists():
        return target
    compiler = find_compiler()
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=target.parent)
    os.close(fd)
    cmd = [compiler, *_C_FLAGS, "-I", str(src.parent), "-o", tmp, str(src), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        os.unlink(tmp)
        raise BackendError(f"compiling {src.name} failed ({' '.join(cmd)}):\n{proc.stderr.strip()}")
    os.replace(tmp, target)  # atomic: a concurrent build never sees half a library
    return target


class CBackend:
    """The generated C, compiled and called through ctypes on contiguous batches."""

    name = "c"

    def __init__(self, model: str):
        self.module = generated_module(model)
        self.model = model
        self.library_path = compile_library(model)
        self._lib = ctypes.CDLL(str(self.library_path))
        self._functions = {}

    def function(self, name: str):
        if name not in self._functions:
            self._functions[name] = self._bind(name)
        return self._functions[name]

    def _bind(self, name: str):
        arrays = self.module.ARRAY_INPUTS[name]
        scalars = self.module.SCALAR_INPUTS[name]
        out_shape = tuple(self.module.OUTPUT_SHAPES[name])
        cfn = getattr(self._lib, f"fivebar_{self.model}_{name}_batch")
        cfn.restype = ctypes.c_long
        # Raw addresses (c_void_p) are much cheaper to pass than ctypes pointer objects.
        cfn.argtypes = [ctypes.c_long] + [ctypes.c_void_p] * len(arrays) + [ctypes.c_double] * len(scalars) + [ctypes.c_void_p] * 2
        n_arrays = len(arrays)
        sizes = [size for _, size in arrays]
        is_param = [n == "p" for n, _ in arrays]

        def call(*args):
            if len(args) != n_arrays + len(scalars):
                raise TypeError(f"{name} takes {n_arrays + len(scalars)} arguments, got {len(args)}")
            arrs = [np.asarray(a, dtype=np.float64) for a in args[:n_arrays]]
            shapes = [a.shape[:-1] for a, p in zip(arrs, is_param) if not p]
            shape = shapes[0] if all(s == shapes[0] for s in shapes) else np.broadcast_shapes(*shapes)
            count = 1
            for d in shape:
                count *= d
            addrs = []
            for k, a in enumerate(arrs):
                if not is_param[k] and a.shape[:-1] != shape:
                    a = np.broadcast_to(a, shape + (sizes[k],))
                if not a.flags.c_contiguous:
                    a = np.ascontiguousarray(a)
                arrs[k] = a  # keep alive during the call
                addrs.append(a.ctypes.data)
            out = np.empty(shape + out_shape)
            status = np.empty(shape, dtype=np.intc)
            cfn(count, *addrs, *args[n_arrays:], out.ctypes.data, status.ctypes.data)
            return out, status

        call.__name__ = name
        return call


def load_backend(backend: str, model: str):
    """A backend object for ``backend`` in ("auto", "c", "numpy") and a model variant.

    "auto" uses C when it can be compiled, else NumPy with one warning per process.
    """
    global _warned_fallback
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    if backend == "numpy":
        return NumpyBackend(model)
    if backend == "c":
        return CBackend(model)
    try:
        return CBackend(model)
    except BackendError as exc:
        if not _warned_fallback:
            warnings.warn(f"fivebar: C backend unavailable, using NumPy ({exc})", RuntimeWarning, stacklevel=3)
            _warned_fallback = True
        return NumpyBackend(model)
