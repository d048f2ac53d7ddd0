"""The inputs' hash that stamps generated code.

Generated files name their inputs (the embedded robot description, the derivation
sources, the templates) and a SHA-256 over them. The runtime recomputes the hash from the
installed sources and refuses generated code made from anything else. Only hashlib and
importlib are used here: the runtime never imports SymPy.
"""
from __future__ import annotations

import hashlib
from importlib import resources
from pathlib import Path

__all__ = ["input_files", "inputs_hash"]

# (package, folder name in the repository, file suffixes)
_INPUT_PACKAGES = (
    ("fivebar.robots", "robots", (".toml",)),
    ("fivebar.derive", "derive", (".py",)),
    ("fivebar.templates", "templates", (".j2",)),
)


def input_files() -> list[tuple[str, Path]]:
    """(name as in the repository, path) of every input of code generation, sorted."""
    found = []
    for package, folder, suffixes in _INPUT_PACKAGES:
        root = Path(str(resources.files(package)))
        for path in root.rglob("*"):
            if path.is_file() and path.suffix in suffixes and "__pycache__" not in path.parts:
                found.append((f"{folder}/{path.relative_to(root).as_posix()}", path))
    return sorted(found)


def inputs_hash(files=None) -> str:
    """SHA-256 (hex) over the names and contents of the generation inputs."""
    digest = hashlib.sha256()
    for name, path in files if files is not None else input_files():
        digest.update(name.encode())
        digest.update(b"\0")
        digest.update(hashlib.sha256(Path(path).read_bytes()).hexdigest().encode())
        digest.update(b"\n")
    return digest.hexdigest()
