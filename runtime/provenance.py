"""The check that the generated code the runtime loads is what `make regenerate` wrote.

What the generated files are made from, and the hash over those inputs, is defined in
:mod:`fivebar.provenance` (shared with derive/, re-exported here). generated/MANIFEST.json
records, per generated file, its SHA-256 and the hash of its inputs. :func:`verify_generated`
refuses a generated file that is missing, hand-edited or made from other sources. Only
hashlib, json and importlib are used here: the runtime never imports SymPy.
"""
from __future__ import annotations

import json
from importlib import resources
from pathlib import Path

from fivebar.provenance import MANIFEST_NAME, MODEL_TEMPLATES, file_hash, input_files, inputs_hash

from .errors import StaleGeneratedCodeError

__all__ = ["input_files", "inputs_hash", "file_hash", "manifest", "verify_generated", "verify_model_files",
           "MODEL_TEMPLATES",
           "MANIFEST_NAME", "FIX_CHECKOUT", "FIX_INSTALLED"]

FIX_CHECKOUT = "in a source checkout run `make regenerate` (and commit generated/)"
FIX_INSTALLED = "for an installed package reinstall it (pip install --force-reinstall fivebar-codegen)"


def _root(package: str) -> Path:
    return Path(str(resources.files(package)))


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
    <model>_model.py, .c, .h, <model>_loop.c and the loop's declaration loop_abi.py (those the manifest lists)."""
    root = Path(folder) if folder is not None else _root("fivebar.generated")
    listed = manifest(root)["files"]
    names = [f"{model}_model.py", f"{model}_model.c", f"{model}_model.h", f"{model}_loop.c", "loop_abi.py", "laws.py"]
    if f"{model}_model.py" not in listed:
        raise StaleGeneratedCodeError(
            f"model {model!r} is not in generated/{MANIFEST_NAME}: {FIX_CHECKOUT}; {FIX_INSTALLED}")
    for name in names:
        if name in listed or name.endswith(("_model.py", "_model.c", "_model.h")):
            verify_generated(name, root, current_hash)
