"""What the generated code is made from: the input files and the hash over them.

The model files (generated/<variant>_model.py/.c/.h, <variant>_loop.c, matlab/, opcount.md)
are made from the derivation (derive/, without derive/appendix, which only writes the
errata report), the templates that render them and the contract both sides share
(fivebar/contract.py: the parameter order and the status codes). Their header names those
inputs and a SHA-256 over them (:func:`inputs_hash`). They are *not* made from
robots/*.toml: the generated code takes the parameters at run time.

Light (hashlib and importlib only): ``derive/`` stamps what it writes with it, and
:mod:`fivebar.runtime.provenance` checks what it loads against it.
"""
from __future__ import annotations

import hashlib
from importlib import resources
from pathlib import Path

__all__ = ["input_files", "inputs_hash", "file_hash", "MODEL_TEMPLATES", "SHARED_FILES", "MANIFEST_NAME"]

#: The templates that render the model files and the closed loop (not templates/errata.md.j2).
MODEL_TEMPLATES = (
    "c_header.h.j2", "c_source.c.j2", "header_comment.j2", "js_kinematics.js.j2", "laws.c.j2", "laws.py.j2", "loop.c.j2",
    "loop_abi.c.j2", "loop_abi.py.j2", "matlab_computed_torque.m.j2",
    "matlab_default_parameters.m.j2", "matlab_function.m.j2", "matlab_pid_step.m.j2", "numpy_module.py.j2",
    "opcount.md.j2", "fullcoord_loop.c.j2", "viewer.html.j2", "regressor_lanes.c.j2", "lane_trig.c.j2", "batch_lanes.c.j2",
    "board_step.c.j2", "controllers.py.j2",
)
#: Files of the light top-level package the generated code is made from.
SHARED_FILES = ("contract.py",)
MANIFEST_NAME = "MANIFEST.json"


def _root(package: str) -> Path:
    return Path(str(resources.files(package)))


def input_files() -> list[tuple[str, Path]]:
    """(name as in the repository, path) of every file the model files are made from, sorted."""
    found = []
    derive = _root("fivebar.derive")
    for path in derive.rglob("*.py"):
        rel = path.relative_to(derive)
        if "__pycache__" in rel.parts or rel.parts[0] == "appendix":
            continue
        found.append((f"derive/{rel.as_posix()}", path))
    templates = _root("fivebar.templates")
    found += [(f"templates/{name}", templates / name) for name in MODEL_TEMPLATES]
    shared = _root("fivebar")
    found += [(f"fivebar/{name}", shared / name) for name in SHARED_FILES]
    return sorted(found)


def file_hash(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def inputs_hash(files=None) -> str:
    """SHA-256 (hex) over the names and contents of the model files' inputs (:func:`input_files`)."""
    digest = hashlib.sha256()
    entries = [(name, file_hash(path)) for name, path in (files if files is not None else input_files())]
    for name, sha in sorted(entries):
        digest.update(name.encode())
        digest.update(b"\0")
        digest.update(sha.encode())
        digest.update(b"\n")
    return digest.hexdigest()
