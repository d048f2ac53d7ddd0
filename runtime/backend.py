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
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time
import warnings
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from .errors import BackendError, CompilerNotFoundError, InputError, ModelNotAvailableError, StaleGeneratedCodeError
from .threads import run_groups
from .provenance import FIX_CHECKOUT, FIX_INSTALLED, inputs_hash, verify_generated

__all__ = ["load_backend", "NumpyBackend", "CBackend", "cache_dir", "BACKENDS"]

BACKENDS = ("auto", "c", "numpy")
#: -O3, -fno-math-errno and -fno-trapping-math let the compiler vectorise the lanes across
#: runs (sqrt without errno, comparisons if-converted; NaN still comes out of sqrt(-1) and is
#: reported); -march=native uses this CPU's
#: vector width, so the CPU's identity is part of the cache key. FIVEBAR_SCALAR_BUILD=1
#: builds without vectorisation (the scalar fallback).
_C_FLAGS = ("-std=c99", "-O3", "-fno-math-errno", "-fno-trapping-math", "-march=native", "-fPIC", "-shared", "-Wall", "-Wextra", "-Werror",
            "-pedantic")
_SCALAR_FLAGS = ("-std=c99", "-O2", "-fno-tree-vectorize", "-DFIVEBAR_LANES=1", "-fPIC", "-shared", "-Wall", "-Wextra",
                 "-Werror", "-pedantic")


#: Fused multiply-adds wherever the compiler sees a*b+c (-std=c99 alone keeps contraction
#: off): on by default in the -march=native build, so a CPU with FMA (x86-64 since Haswell /
#: Zen, every AArch64) uses it and one without gets the plain build (the flag is then a no-op).
#: Shorter dependency chains and fewer instructions; results are no longer bit-equal to the
#: unfused build (by at most a few ulp of the largest term: README, Performance).
#: FIVEBAR_FMA=0 builds without contraction (bit-equal to the unfused build); with
#: FIVEBAR_SCALAR_BUILD=1 contraction is off unless FIVEBAR_FMA=1.
_FMA_FLAGS = ("-ffp-contract=fast",)

#: The default build (also the one prebuilt at install, runtime/prebuilt.py).
DEFAULT_FLAGS = _C_FLAGS + _FMA_FLAGS


def build_flags() -> tuple:
    """The compiler flags of this process's builds (part of the cache key): DEFAULT_FLAGS;
    FIVEBAR_FMA=0 without contraction; FIVEBAR_SCALAR_BUILD=1 the scalar fallback."""
    fma = os.environ.get("FIVEBAR_FMA", "")
    if fma not in ("", "0", "1"):
        raise InputError(f"FIVEBAR_FMA must be 0 (no fused multiply-add) or 1 (the default), got {fma!r}")
    if os.environ.get("FIVEBAR_SCALAR_BUILD") == "1":
        return _SCALAR_FLAGS + _FMA_FLAGS if fma == "1" else _SCALAR_FLAGS
    return _C_FLAGS if fma == "0" else DEFAULT_FLAGS


def _cpu_identity() -> str:
    """What -march=native resolves against: the CPU's model and feature flags."""
    try:
        text = Path("/proc/cpuinfo").read_text(errors="replace")
    except OSError:
        import platform
        return platform.processor() or platform.machine()
    wanted = [line for line in text.splitlines() if line.startswith(("model name", "flags"))][:2]
    return hashlib.sha256("\n".join(wanted).encode()).hexdigest()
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
    if os.environ.get("FIVEBAR_SKIP_HASH_CHECK") != "1":
        if module.INPUTS_HASH != _current_hash():
            raise StaleGeneratedCodeError(
                f"generated/{model}_model.py was made from other sources (inputs hash {module.INPUTS_HASH[:12]}..., "
                f"installed sources {_current_hash()[:12]}...): derive/, the model templates or the parameter order "
                f"changed since generated/ was written (a comment counts); {FIX_CHECKOUT}; {FIX_INSTALLED}; "
                "while editing, FIVEBAR_SKIP_HASH_CHECK=1 loads the stale code")
        # The file itself is what `make regenerate` wrote (not edited by hand, not damaged).
        verify_generated(f"{model}_model.py", current_hash=_current_hash())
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
    try:
        home = Path(os.environ.get("XDG_CACHE_HOME") or (Path.home() / ".cache"))
    except RuntimeError:  # no home directory at all
        home = Path(tempfile.gettempdir())
    return home / "fivebar"


def find_compiler() -> str:
    """$CC, else cc, gcc or clang on PATH; CompilerNotFoundError otherwise."""
    for candidate in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if candidate and shutil.which(candidate):
            return shutil.which(candidate)
    raise CompilerNotFoundError(
        "backend='c' needs a C compiler: none of $CC, cc, gcc, clang is on PATH "
        "(install gcc, or use backend='numpy' or 'auto')")


_private_cache: Path | None = None


def _usable_cache(required: bool) -> Path:
    """The cache folder, created and writable -- else a private temporary one (one warning),
    or, for backend='c' when even that fails, BackendError naming FIVEBAR_CACHE_DIR."""
    global _private_cache
    root = cache_dir()
    try:
        root.mkdir(parents=True, exist_ok=True)
        if not root.is_dir():
            raise NotADirectoryError(str(root))
        probe = tempfile.NamedTemporaryFile(dir=root, prefix=".probe-", delete=True)
        probe.close()
        return root
    except OSError as exc:
        problem = f"the compile cache {root} is unusable ({exc.__class__.__name__}: {exc}); set FIVEBAR_CACHE_DIR to a writable folder"
    if required:
        raise BackendError(f"backend='c': {problem} (or use backend='auto', which falls back to a private temporary cache)")
    if _private_cache is None:
        try:
            _private_cache = Path(tempfile.mkdtemp(prefix="fivebar-cache-"))
        except OSError as exc:
            raise BackendError(f"{problem}, and no private temporary cache could be made ({exc})") from None
        warnings.warn(f"fivebar: {problem}; using the private temporary cache {_private_cache}", RuntimeWarning,
                      stacklevel=4)
    return _private_cache


#: The manifest of the artefacts setup.py's build step put into the package (runtime/prebuilt.py).
PREBUILT_MANIFEST = "MANIFEST.json"


def prebuilt_dir() -> Path:
    """The installed package's folder of prebuilt artefacts (it may not exist);
    $FIVEBAR_PREBUILT_DIR points elsewhere (the cold-start benchmark, the tests)."""
    root = os.environ.get("FIVEBAR_PREBUILT_DIR")
    return Path(root) if root else Path(__file__).resolve().parent / "_prebuilt"


def prebuilt_entries() -> tuple:
    """The prebuilt artefacts' manifest entries (empty without a manifest)."""
    return _read_prebuilt_entries(str(prebuilt_dir()))


@lru_cache(maxsize=4)
def _read_prebuilt_entries(root: str) -> tuple:
    try:
        data = json.loads((Path(root) / PREBUILT_MANIFEST).read_text(encoding="utf-8"))
        return tuple(data.get("artefacts", ()))
    except (OSError, ValueError, AttributeError):
        return ()


def prebuilt_intact(entry: dict) -> Path | None:
    """The file of a manifest entry when its bytes match the recorded SHA-256."""
    path = prebuilt_dir() / entry.get("file", "")
    try:
        return path if path.is_file() and _file_sha256(path) == entry.get("sha256") else None
    except OSError:
        return None


def find_prebuilt_library(model: str, flags) -> Path | None:
    """The prebuilt C library of ``model`` when it is valid for this process and ``flags``: the
    build key recomputed here (sources, the recorded compiler, flags, ABI, CPU) equals its own."""
    for entry in prebuilt_entries():
        if entry.get("kind") != "library" or entry.get("model") != model or list(entry.get("flags", ())) != list(flags):
            continue
        try:
            key = _build_key(model, entry["compiler"], flags)
        except Exception:  # noqa: BLE001 - sources missing: the caller reports that
            return None
        if key == entry.get("key"):
            return prebuilt_intact(entry)
    return None


def _file_sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def library_sources(model: str) -> list[Path]:
    """The generated C files the library of ``model`` is built from (loop, model source, header)."""
    root = Path(str(resources.files("fivebar.generated")))
    return [root / f"{model}_loop.c", root / f"{model}_model.c", root / f"{model}_model.h"]


def _build_key(model: str, compiler: str, flags) -> str:
    digest = hashlib.sha256()
    for src in library_sources(model):
        if not src.exists():
            raise StaleGeneratedCodeError(f"generated/{src.name} is missing: {FIX_CHECKOUT}; {FIX_INSTALLED}")
        digest.update(src.name.encode() + b"\0" + _file_sha256(src).encode())
    digest.update(compiler.encode() + b"\0" + " ".join(flags).encode())
    digest.update((sysconfig.get_config_var("SOABI") or sys.platform).encode())
    if "-march=native" in flags:
        digest.update(_cpu_identity().encode())
    return digest.hexdigest()


def _verified(target: Path, sidecar: Path, key: str) -> bool:
    """A cached library is used only when its sidecar names this build and its bytes match."""
    try:
        meta = json.loads(sidecar.read_text(encoding="utf-8"))
        return meta.get("key") == key and meta.get("sha256") == _file_sha256(target)
    except (OSError, ValueError, AttributeError):
        return False


def _install(built: Path, target: Path, meta: dict) -> None:
    """Move a freshly built file to ``target`` with its sidecar (``target`` with .json):
    the sidecar records ``meta`` and the file's SHA-256; both readable by every user of a
    shared cache, both renamed into place atomically (the library first)."""
    os.chmod(built, 0o644)
    meta = dict(meta, sha256=_file_sha256(built))
    fd, tmp_meta = tempfile.mkstemp(suffix=".json", prefix=".meta-", dir=target.parent)
    with os.fdopen(fd, "w", encoding="utf-8") as fh:
        json.dump(meta, fh, indent=1)
    os.chmod(tmp_meta, 0o644)
    os.replace(built, target)  # atomic: a concurrent build never sees half a library
    os.replace(tmp_meta, target.with_suffix(".json"))


#: What the first compile of a variant's library takes, for the progress line (seen: 6-7 s
#: on 2 cores at load 1.7, 46 s niced at load 8; the extension for single calls 1-7 s more).
COMPILE_SECONDS_HINT = "10 s on an idle machine, up to a minute on a busy one"


def _progress(text: str) -> float:
    """One line on stderr for a step that takes seconds (``FIVEBAR_QUIET=1`` silences it);
    returns the start time (time.perf_counter)."""
    if os.environ.get("FIVEBAR_QUIET") != "1":
        print(f"fivebar: {text}", file=sys.stderr, flush=True)
    return time.perf_counter()


def compile_library(model: str, required: bool = True) -> Path:
    """Compile generated/<model>_loop.c (the kernels and the closed loop) into the cache.

    The cache is keyed by the sources' hash, the compiler and its flags; a sidecar JSON names
    the build and the library's own SHA-256, checked before every load, so a damaged,
    truncated, foreign or other-variant file is rebuilt, never loaded. Writes are atomic
    (temporary file, then rename) and libraries are readable by every user of a shared cache.
    """
    generated_module(model)  # refuse stale generated code first
    if os.environ.get("FIVEBAR_SKIP_HASH_CHECK") != "1":
        for src in library_sources(model):
            verify_generated(src.name, current_hash=_current_hash())
    flags = build_flags()
    prebuilt = find_prebuilt_library(model, flags)  # built when the package was installed (setup.py)
    if prebuilt is not None:
        return prebuilt
    compiler = find_compiler()
    key = _build_key(model, compiler, flags)
    root = _usable_cache(required)
    target = root / f"{model}-{key[:24]}.so"
    sidecar = target.with_suffix(".json")
    if target.exists() and _verified(target, sidecar, key):
        return target
    src = library_sources(model)[0]
    fd, tmp = tempfile.mkstemp(suffix=".so", prefix=f".{model}-", dir=root)
    os.close(fd)
    cmd = [compiler, *flags, "-I", str(src.parent), "-o", tmp, str(src), "-lm"]
    start = _progress(f"compiling the C backend ({model}) once into {root} (about {COMPILE_SECONDS_HINT}; "
                      "later runs load it from there; `pip install .` with a compiler prebuilds it)...")
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise BackendError(f"compiling {src.name} failed ({' '.join(cmd)}):\n{proc.stderr.strip()}")
        _install(Path(tmp), target, {"key": key, "model": model, "compiler": compiler, "flags": list(flags),
                                     "sources": {p.name: _file_sha256(p) for p in library_sources(model)}})
    finally:
        for leftover in (tmp,):
            if os.path.exists(leftover):
                os.unlink(leftover)
    _progress(f"compiled the C backend ({model}) in {time.perf_counter() - start:.1f} s")
    return target


class CBackend:
    """The generated C, compiled and called through ctypes on contiguous batches."""

    name = "c"

    def __init__(self, model: str, required: bool = True):
        self.module = generated_module(model)
        self.model = model
        self.library_path = compile_library(model, required=required)
        try:
            self._lib = ctypes.CDLL(str(self.library_path))
            reported = getattr(self._lib, f"fivebar_{model}_library_inputs_hash")
        except (OSError, AttributeError) as exc:
            raise BackendError(f"the compiled library {self.library_path} cannot be used ({exc}); "
                               "delete it and retry") from None
        reported.restype = ctypes.c_char_p
        if reported().decode() != self.module.INPUTS_HASH:
            raise BackendError(f"the compiled library {self.library_path} was built from other sources "
                               f"({reported().decode()[:12]}...); delete it and retry")
        self._functions = {}
        self._singles = {}
        self._ffi = self._clib = None
        try:  # cffi (ABI mode) for lean single-state calls; ctypes alone works without it
            import cffi
        except ImportError:
            cffi = None
        if cffi is not None:
            ffi = cffi.FFI()
            decls = []
            for fname in self.module.FUNCTIONS:
                args = ["const double *"] * len(self.module.ARRAY_INPUTS[fname])
                args += ["double"] * len(self.module.SCALAR_INPUTS[fname]) + ["double *"]
                decls.append(f"int fivebar_{model}_{fname}({', '.join(args)});")
            ffi.cdef("\n".join(decls))
            self._ffi, self._clib = ffi, ffi.dlopen(str(self.library_path))
            self._cdecls = "\n".join(decls)
        self._api = None  # the API-mode extension, built on the first single call
        self._fastcall = None  # the METH_FASTCALL extension (runtime/single_call.py), on first use


    def function(self, name: str):
        if name not in self._functions:
            self._functions[name] = self._bind(name)
        return self._functions[name]

    def single(self, name: str, p: np.ndarray):
        """A lean single-state call ``fn(values, scalars) -> (status, out list)`` for the
        scalar C function (cffi), or None without cffi. ``values`` are the per-state inputs
        (not p) concatenated in argument order, as a list of floats; ``p`` must stay alive
        while the callable is used."""
        if self._ffi is None:
            return None
        key = (name, p.ctypes.data)
        if key in self._singles:
            return self._singles[key]
        if self._api is None:
            self._api = _api_module(self) or False
        if self._api:
            ffi, clib = self._api.ffi, self._api.lib
        else:
            ffi, clib = self._ffi, self._clib
        arrays = self.module.ARRAY_INPUTS[name]
        size = int(np.prod(self.module.OUTPUT_SHAPES[name]))
        cfn = getattr(clib, f"fivebar_{self.model}_{name}")
        p_ptr = ffi.cast("double *", p.ctypes.data)
        # All per-state inputs in one block (one slice assignment per call), p by address.
        total = sum(n for a, n in arrays if a != "p")
        block = ffi.new(f"double[{total}]")
        bufs, offset = [], 0
        for a, n in arrays:
            if a == "p":
                bufs.append(p_ptr)
            else:
                bufs.append(block + offset)
                offset += n
        out = ffi.new(f"double[{size}]")
        unpack = ffi.unpack

        def call(values, scalars):
            """values: every per-state input, concatenated (a list of floats)."""
            block[0:total] = values
            status = cfn(*bufs, *scalars, out)
            return status, unpack(out, size)

        self._singles[key] = call
        return call

    def _bind(self, name: str):
        arrays = self.module.ARRAY_INPUTS[name]
        scalars = self.module.SCALAR_INPUTS[name]
        out_shape = tuple(self.module.OUTPUT_SHAPES[name])
        # The lanes form (vectorised across states) where the loop library has one.
        cfn = getattr(self._lib, f"fivebar_{self.model}_{name}_lanes", None) or \
            getattr(self._lib, f"fivebar_{self.model}_{name}_batch")
        cfn.restype = ctypes.c_long
        # Raw addresses (c_void_p) are much cheaper to pass than ctypes pointer objects.
        cfn.argtypes = [ctypes.c_long] + [ctypes.c_void_p] * len(arrays) + [ctypes.c_double] * len(scalars) + [ctypes.c_void_p] * 2
        # The kernel that also counts |first input| > L (Robot's degrees hint) on the groups it
        # loads, so the input is read once; NumPy's max and min passes where there is none.
        cfn_beyond = getattr(self._lib, f"fivebar_{self.model}_{name}_lanes_beyond", None)
        if cfn_beyond is not None:
            cfn_beyond.restype = ctypes.c_long
            cfn_beyond.argtypes = cfn.argtypes + [ctypes.c_double, ctypes.c_void_p]
        n_arrays = len(arrays)
        sizes = [size for _, size in arrays]
        is_param = [n == "p" for n, _ in arrays]
        out_size = int(np.prod(out_shape))

        def call(*args, beyond=None):
            """``(out, status)``; with ``beyond=L`` ``(out, status, any |first input| > L, number of
            failed states)``, that test made per group on the threads (Robot's degrees hint, off
            the calling thread) and the count the kernels return (no pass over status)."""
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
            o_addr, s_addr = out.ctypes.data, status.ctypes.data
            scal = args[n_arrays:]
            first = arrs[0].reshape(-1)

            def over(start, stop):  # NaN compares false: not beyond
                part = first[start * sizes[0]:stop * sizes[0]]
                return bool(part.size) and bool(part.max() > beyond or part.min() < -beyond)

            def group(start, stop):  # a lane-aligned slice of the batch (ctypes releases the GIL)
                ptrs = [a if p else a + 8 * start * n for a, p, n in zip(addrs, is_param, sizes)]
                outs = (o_addr + 8 * start * out_size, s_addr + status.itemsize * start)
                if beyond is None:
                    return cfn(stop - start, *ptrs, *scal, *outs), False
                if cfn_beyond is None:
                    return cfn(stop - start, *ptrs, *scal, *outs), over(start, stop)
                far = ctypes.c_long(0)
                failed = cfn_beyond(stop - start, *ptrs, *scal, *outs, beyond, ctypes.addressof(far))
                return failed, far.value > 0

            if count < THREADED_MIN_STATES:
                failed, flag = group(0, count)
                return (out, status) if beyond is None else (out, status, flag, failed)

            results = run_groups(group, count, min_per_thread=THREADED_MIN_STATES // 2)
            if beyond is None:
                return out, status
            return out, status, any(flag for _, flag in results), sum(failed for failed, _ in results)

        call.__name__ = name
        return call


_C_BACKENDS: dict = {}

#: Batches of at least this many states are split over threads (runtime/threads.py): below
#: it, handing groups to the pool costs more than the second core gives.
THREADED_MIN_STATES = 8192


def _api_module(backend: "CBackend"):
    """The model's scalar functions as a CPython extension (cffi API mode, ~0.2 us a call
    instead of ~1 us through libffi), built once into the compile cache next to the library
    and keyed the same way; None when it cannot be built (no Python headers, ...): the
    ABI-mode calls then serve."""
    try:
        import importlib.util

        import cffi
        lib_path = backend.library_path
        meta = json.loads(lib_path.with_suffix(".json").read_text(encoding="utf-8"))
        name = f"_fivebar_api_{backend.model}_{meta['key'][:16]}"
        suffix = sysconfig.get_config_var("EXT_SUFFIX") or ".so"
        target = lib_path.parent / f"{name}{suffix}"
        sidecar = target.with_suffix(".json")
        if not (target.exists() and _verified(target, sidecar, meta["key"])):
            ffi = cffi.FFI()
            ffi.cdef(backend._cdecls)
            src = library_sources(backend.model)[1]
            ffi.set_source(name, f'#include "{src.name}"', include_dirs=[str(src.parent)],
                           extra_compile_args=["-O2", "-std=c99"])
            start = _progress(f"building the single-call extension ({backend.model}) once into {lib_path.parent} "
                              "(about 2 s)...")
            with tempfile.TemporaryDirectory(dir=lib_path.parent) as tmp:
                _install(Path(ffi.compile(tmpdir=tmp, verbose=False)), target,
                         {"key": meta["key"], "model": backend.model})
            _progress(f"built the single-call extension in {time.perf_counter() - start:.1f} s")
            if not _verified(target, sidecar, meta["key"]):
                return None
        spec = importlib.util.spec_from_file_location(name, target)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module
    except Exception:  # noqa: BLE001 - any failure leaves the ABI-mode path in charge
        return None


def _c_backend(model: str, required: bool = True) -> "CBackend":
    """One loaded C library per model variant and process."""
    if model not in _C_BACKENDS:
        _C_BACKENDS[model] = CBackend(model, required=required)
    return _C_BACKENDS[model]


def load_backend(backend: str, model: str):
    """A backend object for ``backend`` in ("auto", "c", "numpy") and a model variant.

    "auto" uses C when it can be compiled, else NumPy with one warning per process.
    """
    global _warned_fallback
    if backend not in BACKENDS:
        raise InputError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    if backend == "numpy":
        return NumpyBackend(model)
    if backend == "c":
        return _c_backend(model)
    # The NumPy module first: when it is stale (derive/ or templates/ edited since the last
    # regenerate -- a comment counts), the C code is stale for the same reason and falling
    # back would only fail a second time; say it once, with what to do.
    generated_module(model)
    try:
        return _c_backend(model, required=False)
    except (BackendError, StaleGeneratedCodeError) as exc:
        if not _warned_fallback:
            warnings.warn(f"fivebar: C backend unavailable, using NumPy ({exc})", RuntimeWarning, stacklevel=3)
            _warned_fallback = True
        return NumpyBackend(model)
