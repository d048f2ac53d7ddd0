"""The generated identification model: base regressor and base parameters, NumPy or C.

``generated/<variant>_regressor.py`` / ``.c`` / ``.h`` / ``.json`` come from
derive/regressor.py through the model's code generator. Here they are loaded (checked
against MANIFEST.json and the sources' hash like the model itself), the C source compiled
into the compile cache on first use, and exposed to :class:`~fivebar.runtime.robot.Robot`
as ``regressor``, ``base_parameters``, ``base_parameter_names``.

Without gravity the four base parameters that act only through gravity (the proximal
links' first moments) have all-zero columns: a horizontal robot has fewer base parameters,
and :func:`columns` keeps only those its gravity lets act.
"""
from __future__ import annotations

import ctypes
import importlib
import json
import os
import subprocess
import tempfile
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from .. import backend as B
from ..errors import BackendError, ModelNotAvailableError
from ..provenance import verify_generated

__all__ = ["IdentificationModel", "identification_model", "BaseParameterInfo"]


@dataclass(frozen=True)
class BaseParameterInfo:
    """One base parameter: name, SI unit, expressions (standard parameters; description quantities)."""

    name: str
    unit: str
    column_of: str
    gravity_only: bool
    in_standard: str
    in_description: str


def _generated_root() -> Path:
    return Path(str(resources.files("fivebar.generated")))


def _compile(model: str, required: bool) -> Path:
    """generated/<model>_regressor.c compiled into the cache (keyed like the model library)."""
    root = _generated_root()
    sources = [root / f"{model}_regressor.c", root / f"{model}_regressor.h"]
    compiler = B.find_compiler()
    flags = B.build_flags()
    import hashlib
    digest = hashlib.sha256()
    for src in sources:
        digest.update(src.name.encode() + b"\0" + B._file_sha256(src).encode())
    digest.update(compiler.encode() + b"\0" + " ".join(flags).encode())
    if "-march=native" in flags:
        digest.update(B._cpu_identity().encode())
    key = digest.hexdigest()
    cache = B._usable_cache(required)
    target = cache / f"{model}-regressor-{key[:24]}.so"
    if target.exists() and B._verified(target, target.with_suffix(".json"), key):
        return target
    fd, tmp = tempfile.mkstemp(suffix=".so", prefix=f".{model}-regressor-", dir=cache)
    os.close(fd)
    cmd = [compiler, *flags, "-I", str(root), "-o", tmp, str(sources[0]), "-lm"]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise BackendError(f"compiling {sources[0].name} failed ({' '.join(cmd)}):\n{proc.stderr.strip()}")
        B._install(Path(tmp), target, {"key": key, "model": f"{model}_regressor", "compiler": compiler,
                                       "flags": list(flags)})
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return target


class IdentificationModel:
    """The generated regressor of one model variant on one backend ("c" or "numpy")."""

    def __init__(self, model: str, backend: str):
        try:
            self.module = importlib.import_module(f"fivebar.generated.{model}_regressor")
        except ModuleNotFoundError:
            raise ModelNotAvailableError(f"the identification model of {model!r} is not generated "
                                         "(run `make regenerate`)") from None
        if os.environ.get("FIVEBAR_SKIP_HASH_CHECK") != "1":
            for suffix in (".py", ".c", ".h", ".json"):
                verify_generated(f"{model}_regressor{suffix}", current_hash=B._current_hash())
        info = json.loads((_generated_root() / f"{model}_regressor.json").read_text(encoding="utf-8"))
        self.standard = info["standard_parameters"]
        self.base = tuple(BaseParameterInfo(b["name"], b["unit"], b["column_of"], b["gravity_only"],
                                            b["in_standard"], b["in_description"]) for b in info["base_parameters"])
        self.model = model
        self.name = backend
        self._lib = None
        if backend == "c":
            lib = ctypes.CDLL(str(_compile(model, required=True)))
            self._lib = lib
            self._regressor_c = lib[f"fivebar_{model}_id_regressor_lanes"]
            self._regressor_c.restype = ctypes.c_long
            self._regressor_c.argtypes = [ctypes.c_long] + [ctypes.c_void_p] * 4 + [ctypes.c_double] * 2 \
                + [ctypes.c_void_p] * 2

    def extended(self, p_physical) -> np.ndarray:
        return np.array(self.module.extended_parameters(p_physical), dtype=np.float64)

    def regressor(self, q, qd, qdd, pk, assembly: float, singular_tol: float):
        """(out (..., 2, nb_all), status (...,)) for float64 arrays of one common batch shape."""
        if self._lib is None:
            return self.module.regressor(q, qd, qdd, pk, assembly, singular_tol)
        shape = np.broadcast_shapes(q.shape[:-1], qd.shape[:-1], qdd.shape[:-1])
        arrs = [np.ascontiguousarray(np.broadcast_to(a, shape + (2,))) for a in (q, qd, qdd)]
        n = int(np.prod(shape, dtype=np.int64))
        out = np.empty(shape + tuple(self.module.OUTPUT_SHAPES["regressor"]))
        status = np.empty(shape, dtype=np.intc)
        self._regressor_c(n, *(a.ctypes.data for a in arrs), pk.ctypes.data, assembly, singular_tol,
                          out.ctypes.data, status.ctypes.data)
        return out, status.astype(np.int32)

    def base_values(self, pk) -> np.ndarray:
        out, _ = self.module.base_parameters(pk)
        return np.asarray(out, dtype=np.float64)

    def columns(self, gravity) -> slice:
        """The base parameters a robot with this gravity vector can identify: all of them, or
        without gravity those that act through inertia (the generated order puts them first)."""
        on = bool(np.any(np.asarray(gravity, float) != 0.0))
        kept = [k for k, b in enumerate(self.base) if on or not b.gravity_only]
        assert kept == list(range(len(kept)))
        return slice(0, len(kept))


@lru_cache(maxsize=None)
def identification_model(model: str, backend: str) -> IdentificationModel:
    """One loaded identification model per (variant, backend) and process."""
    return IdentificationModel(model, backend)
