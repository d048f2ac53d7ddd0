"""C artefacts built when the package is installed, so that a first use need not compile.

``pip install .`` (and the wheel build) runs :func:`build_all` from setup.py's build step: it
compiles each model variant's C library (the flags of :func:`fivebar.runtime.backend.build_flags`)
and its single-call extension (:mod:`fivebar.runtime.single_call`) into the installed package's
``runtime/_prebuilt/`` folder, with ``MANIFEST.json`` naming per file the compiler, the flags
and the file's SHA-256. At run time an artefact is used only when the build key recomputed
for *this* process (sources, compiler and flags, interpreter ABI, CPU for -march=native) equals
the one it was built under and its bytes match -- the same checks as the compile cache, which
stays for other flags (FIVEBAR_SCALAR_BUILD=1, ...), another CPU, and as the fallback.

    python -m fivebar.runtime.prebuilt DEST   # what setup.py runs (DEST: the package's _prebuilt/)
"""
from __future__ import annotations

import hashlib
import json
import sys
import time
from pathlib import Path

from .backend import PREBUILT_MANIFEST as MANIFEST
from .backend import find_prebuilt_library as find_library
from .backend import prebuilt_dir

__all__ = ["prebuilt_dir", "find_library", "build_all", "MANIFEST"]


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _say(text: str) -> None:
    print(f"fivebar prebuild: {text}", file=sys.stderr, flush=True)


def build_all(dest: Path, models=None) -> dict:
    """Compile every generated variant's (or ``models``') library and single-call extension
    into ``dest``; write ``dest/MANIFEST.json``. A variant that fails is left to the run-time
    cache (said)."""
    import subprocess
    import sysconfig

    from . import backend as bk
    from . import single_call as sc
    from .robot import ANGLE_HINT_LIMIT
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    compiler = bk.find_compiler()
    flags = bk.DEFAULT_FLAGS
    artefacts, seconds = [], {}
    found = sorted(p.name[: -len("_loop.c")] for p in bk.library_sources("physical")[0].parent.glob("*_loop.c")
                    if not p.name.endswith("_fullcoord_loop.c"))
    for model in (found if models is None else [m for m in found if m in models]):
        start = time.perf_counter()
        src = bk.library_sources(model)[0]
        lib = dest / f"{model}.so"
        cmd = [compiler, *flags, "-I", str(src.parent), "-o", str(lib), str(src), "-lm"]
        _say(f"compiling the {model} C library (a minute on a busy machine)...")
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            _say(f"the {model} library did not compile; the first use will compile it:\n{proc.stderr.strip()}")
            continue
        artefacts.append({"kind": "library", "model": model, "file": lib.name, "compiler": compiler, "flags": list(flags),
                          "key": bk._build_key(model, compiler, flags), "sha256": _sha256(lib)})
        module = bk.generated_module(model)
        probe = sc.render_source(module, model, "_fivebar_fc_probe", ANGLE_HINT_LIMIT)
        key = sc.extension_key(probe, bk.library_sources(model)[1:], compiler, sc.extension_flags())
        name = f"_fivebar_fc_{model}_{key[:16]}"
        target = dest / f"{name}{sysconfig.get_config_var('EXT_SUFFIX') or '.so'}"
        try:
            sc.build_extension(sc.render_source(module, model, name, ANGLE_HINT_LIMIT), name, src.parent, target,
                               compiler, sc.extension_flags())
            target.with_name(f".{target.name}.new").rename(target)
            artefacts.append({"kind": "extension", "model": model, "file": target.name, "module_name": name,
                              "compiler": compiler, "key": key, "sha256": _sha256(target)})
        except Exception as exc:  # noqa: BLE001 - no Python/NumPy headers: the cffi path serves
            _say(f"the {model} single-call extension was not built ({exc}); the first single call will try")
        seconds[model] = round(time.perf_counter() - start, 1)
        _say(f"{model}: {seconds[model]} s")
    manifest = {"made_by": "python -m fivebar.runtime.prebuilt (setup.py build step)", "seconds": seconds,
                "artefacts": artefacts}
    (dest / MANIFEST).write_text(json.dumps(manifest, indent=1) + "\n", encoding="utf-8")
    return manifest


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python -m fivebar.runtime.prebuilt DEST")
    build_all(Path(sys.argv[1]))
