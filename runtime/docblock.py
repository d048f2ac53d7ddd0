"""A block of a text file rendered from a committed record, between two marker lines.

The measured numbers of the README and docs/ are never typed by hand: each is rendered from
its record (a JSON file a make target regenerates) into the text between a begin and an end
marker, and ``make check-docs`` fails when the text is not what the record renders. This is
the one splice and the one stale/fresh report those renderers share (runtime/docrecords.py,
rigdoc.py, crossing/doc.py, quarc/timingdoc.py, identification/doc.py, viewer/benchdoc.py,
bench/perf_table.py).
"""
from __future__ import annotations

import argparse
import os
import sys

__all__ = ["splice", "wrapped", "report", "write_or_check", "rewrite_block"]


def splice(text: str, begin: str, end: str, block: str, where: str) -> str:
    """``text`` with everything from ``begin`` through the next ``end`` replaced by ``block``
    (which carries the markers itself: see :func:`wrapped`). ``where`` names the file in
    the error raised when a marker is missing."""
    i = text.find(begin)
    k = text.find(end, i + len(begin)) if i >= 0 else -1
    if k < 0:
        raise ValueError(f"{where}: the markers {begin!r} ... {end!r} are missing")
    return text[:i] + block + text[k + len(end):]


def wrapped(begin: str, body: str, end: str) -> str:
    """The block ``begin``, ``body``, ``end`` on lines of their own."""
    return f"{begin}\n{body}\n{end}"


def report(problems: list[str], fix: str, fresh: str) -> int:
    """Print each stale text with how to fix it (or that ``fresh`` is fresh); the exit code."""
    for p in problems:
        print(f"stale: {p} ({fix})", file=sys.stderr)
    if not problems:
        print(f"fresh: {fresh}", file=sys.stderr)
    return 1 if problems else 0


def write_or_check(argv, prog: str, description: str, write, check, fix: str, fresh: str) -> int:
    """The ``--write`` / ``--check`` command line of a renderer: ``write()`` re-renders and
    returns the paths it wrote, ``check()`` returns the stale texts (see :func:`report`)."""
    parser = argparse.ArgumentParser(prog=prog, description=description)
    group = parser.add_mutually_exclusive_group(required=True)
    group.add_argument("--write", action="store_true", help=f"re-render {fresh} from the record")
    group.add_argument("--check", action="store_true", help="exit 1 when they differ from the record (make check-docs)")
    args = parser.parse_args(argv)
    if args.write:
        for path in write():
            print(f"wrote {os.path.relpath(path)}", file=sys.stderr)
        return 0
    return report(check(), fix, fresh)


def rewrite_block(path, begin: str, end: str, block: str, check: bool, stale: str) -> int:
    """Put ``block`` (markers included) between the markers of the file ``path``; with
    ``check``, only compare: print ``stale`` and return 1 when the file differs."""
    text = path.read_text(encoding="utf-8")
    new = splice(text, begin, end, block, path.name)
    if check:
        if new != text:
            print(stale, file=sys.stderr)
            return 1
        return 0
    path.write_text(new, encoding="utf-8")
    return 0
