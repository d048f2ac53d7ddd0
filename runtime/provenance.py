"""What the generated code is made from, and the check that it is what was generated.

The model files (generated/<variant>_model.py/.c/.h, opcount.md) are made from the
derivation (derive/, without derive/appendix, which only writes the errata report), the
templates that render them and the parameter order of runtime/description.py. Their
header names those inputs and a SHA-256 over them (:func:`inputs_hash`). They are *not*
made from robots/*.toml: the generated code takes the parameters at run time, so editing
a mass or a sample rate never asks for a regeneration. The default parameter vector is a
file of its own (generated/default_parameters.json), stamped with the TOML's hash.

generated/MANIFEST.json records, per generated file, its SHA-256 and the hash of its
inputs. :func:`verify_generated` refuses a generated file that is missing, hand-edited or
made from other sources. Only hashlib, json and importlib are used here: the runtime
never imports SymPy.
"""
from __future__ import annotations

import hashlib
import json
from importlib import resources
from pathlib import Path

from .errors import StaleGeneratedCodeError

__all__ = ["input_files", "inputs_hash", "file_hash", "manifest", "verify_generated", "verify_model_files",
           "MODEL_TEMPLATES",
           "MANIFEST_NAME", "FIX_CHECKOUT", "FIX_INSTALLED"]

#: The templates that render the model files and the closed loop (not templates/errata.md.j2).
MODEL_TEMPLATES = (
    "c_header.h.j2", "c_source.c.j2", "header_comment.j2", "loop.c.j2", "matlab_computed_torque.m.j2",
    "matlab_default_parameters.m.j2", "matlab_function.m.j2", "matlab_pid_step.m.j2", "numpy_module.py.j2",
    "opcount.md.j2", "regressor_lanes.c.j2",
)
MANIFEST_NAME = "MANIFEST.json"
FIX_CHECKOUT = "in a source checkout run `make regenerate` (and commit generated/)"
FIX_INSTALLED = "for an installed package reinstall it (pip install --force-reinstall fivebar-codegen)"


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
    return sorted(found)


def _parameter_order_entry() -> bytes:
    from .description import PARAMETER_ORDER  # the only part of description.py the models use

    return " ".join(PARAMETER_ORDER).encode()


def file_hash(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def inputs_hash(files=None) -> str:
    """SHA-256 (hex) over the names and contents of the model files' inputs.

    The inputs are :func:`input_files` and the parameter order (PARAMETER_ORDER of
    runtime/description.py, the layout of the parameter vector).
    """
    digest = hashlib.sha256()
    entries = [(name, file_hash(path)) for name, path in (files if files is not None else input_files())]
    entries.append(("runtime/description.py:PARAMETER_ORDER", hashlib.sha256(_parameter_order_entry()).hexdigest()))
    for name, sha in sorted(entries):
        digest.update(name.encode())
        digest.update(b"\0")
        digest.update(sha.encode())
        digest.update(b"\n")
    return digest.hexdigest()


def manifest(folder=None) -> dict:
    """The parsed generated/MANIFEST.json (StaleGeneratedCodeError if missing or unreadable)."""
    path = Path(folder) / MANIFEST_NAME if folder is not None else _root("fivebar.generated") / MANIFEST_NAME
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        files = data["files"]
        if not isinstance(files, dict):
            raise TypeError("files is not a table")
    except FileNotFoundError:
        raise StaleGeneratedCodeError(
            f"generated/{MANIFEST_NAME} is missing: {FIX_CHECKOUT}; {FIX_INSTALLED}") from None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise StaleGeneratedCodeError(
            f"generated/{MANIFEST_NAME} is unreadable ({exc}): {FIX_CHECKOUT}; {FIX_INSTALLED}") from None
    return data


def verify_generated(name: str, folder=None, current_hash: str | None = None) -> None:
    """Refuse generated/<name> unless it is exactly what `make regenerate` wrote.

    Checks that the file exists, that its SHA-256 is the one MANIFEST.json records and,
    for the model files, that the manifest's inputs hash is the hash of the installed
    sources. ``folder`` (default: the package's generated/) and ``current_hash`` (default:
    :func:`inputs_hash`) are for tests. Raises StaleGeneratedCodeError saying what to do.
    """
    root = Path(folder) if folder is not None else _root("fivebar.generated")
    data = manifest(root)
    entry = data["files"].get(name)
    if entry is None:
        raise StaleGeneratedCodeError(
            f"generated/{name} is not listed in generated/{MANIFEST_NAME}: {FIX_CHECKOUT}; {FIX_INSTALLED}")
    path = root / name
    if not path.is_file():
        raise StaleGeneratedCodeError(f"generated/{name} is missing: {FIX_CHECKOUT}; {FIX_INSTALLED}")
    if file_hash(path) != entry.get("sha256"):
        raise StaleGeneratedCodeError(
            f"generated/{name} differs from what `make regenerate` wrote (edited by hand or damaged; "
            f"its SHA-256 is not the one in generated/{MANIFEST_NAME}): {FIX_CHECKOUT}; {FIX_INSTALLED}")
    if entry.get("kind") == "model":
        expected = current_hash if current_hash is not None else inputs_hash()
        if entry.get("inputs_hash") != expected:
            raise StaleGeneratedCodeError(
                f"generated/{name} was made from other sources (inputs hash {str(entry.get('inputs_hash'))[:12]}..., "
                f"installed sources {expected[:12]}...): {FIX_CHECKOUT}; {FIX_INSTALLED}")


def verify_model_files(model: str, folder=None, current_hash: str | None = None) -> None:
    """:func:`verify_generated` for every file of one model variant the runtime loads:
    <model>_model.py, .c, .h and <model>_loop.c (those the manifest lists)."""
    root = Path(folder) if folder is not None else _root("fivebar.generated")
    listed = manifest(root)["files"]
    names = [f"{model}_model.py", f"{model}_model.c", f"{model}_model.h", f"{model}_loop.c"]
    if f"{model}_model.py" not in listed:
        raise StaleGeneratedCodeError(
            f"model {model!r} is not in generated/{MANIFEST_NAME}: {FIX_CHECKOUT}; {FIX_INSTALLED}")
    for name in names:
        if name in listed or name.endswith(("_model.py", "_model.c", "_model.h")):
            verify_generated(name, root, current_hash)
