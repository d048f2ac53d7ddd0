"""`make regenerate`: derive every model variant and write generated/.

    python -m fivebar.derive.regenerate [--out DIR] [--check] [--quiet] [--jobs N]

Writes, per variant, ``<variant>_model.py`` (NumPy), ``<variant>_model.c`` and
``<variant>_model.h`` (C99), ``<variant>_loop.c`` (the closed loop), ``matlab/<variant>_<function>.m``
(MATLAB/Octave, see derive/matlab.py), ``js/<variant>_kinematics.js`` (the viewer's kinematics,
see derive/javascript.py); one ``opcount.md``; ``default_parameters.json`` (the default
description's parameter vector, stamped with the TOML's hash -- the model files do not
depend on it) and ``MANIFEST.json`` (per file its SHA-256 and the hash of its inputs, for
:func:`fivebar.runtime.provenance.verify_generated`). Output is deterministic and
independent of the hash seed: nothing iterates a set unsorted. ``--check`` writes nothing
and exits 1 when a file in the output folder differs from a fresh regeneration (``make
check-generated``).

The work runs in parallel (``--jobs``, or FIVEBAR_REGEN_JOBS; 1 runs everything in this
process): with two processes this one derives the models of both variants while a forked
worker derives their companions (identification and full-coordinate models); the same
bytes either way.
Nothing derived is cached between runs, so ``--check`` always derives from scratch.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing
import os
import pickle
import sys
import threading
import time
import traceback
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path

try:
    import resource
except ImportError:  # Windows: no CPU figure in the progress output
    resource = None

import sympy as sp

from fivebar.contract import DEFAULT_SINGULAR_TOL, PARAMETER_ORDER, RUN_STATUS, SINGULAR_TOL_MIN
from fivebar.description import default_description_path, load_description
from fivebar.errors import FivebarError
from fivebar.provenance import MANIFEST_NAME, input_files, inputs_hash

from .baseline import BASELINE_COMMIT, BEFORE_STAGING
from .codegen import compile_module, extended_data, function_data, render
from .dynamics import VARIANTS
from .functions import extended_parameters, model_functions
from .fullcoord_files import fullcoord_abi_file, fullcoord_files
from .kinematics import STATUS
from .javascript import javascript_files
from .laws import LAWS, RK4_NODES, law_data
from .controllers import controller_laws, controllers_data
from .loop_abi import abi_data
from .rig_laws import rig_data
from .matlab import matlab_files
from .outputs import write_or_check
from .regressor_codegen import regressor_files

PREFIX = "fivebar"


def _progress(quiet: bool, start: float, text: str) -> None:
    if not quiet:
        print(f"[{time.perf_counter() - start:6.1f} s] {text}", file=sys.stderr, flush=True)


def _extension_function(variant: str):
    """extended_parameters as a compiled function (plain p in, pk out), for the MATLAB printer:
    the MATLAB functions take the plain 21-entry p and extend it themselves."""
    from .functions import P, FunctionSpec
    from .symbols import PARAMETERS
    constants = extended_parameters(variant)
    spec = FunctionSpec("extended_parameters", "The extended parameter vector pk: p, then the hoisted constants.",
                        [P], [], [], sp.Matrix([*PARAMETERS, *(c.expr for c in constants)]),
                        f"{len(PARAMETERS) + len(constants)}: p, then the constants of EXTENDED_PARAMETER_NAMES")
    return compile_module([spec])


class RegenerationError(FivebarError):
    """A regeneration could not run: a bad job count, a worker process that died, or a
    worker's exception that could not travel back (then its type, message and traceback,
    and the part and variant it was generating)."""


def _tasks() -> list[tuple[str, str]]:
    """Every (part, variant), the models first: a process that runs a part for two variants
    in a row finds the second much cheaper (SymPy's cache and the printers' caches are warm)."""
    return [(part, variant) for part in PARTS for variant in VARIANTS]


def _jobs(jobs: int | None) -> int:
    """Processes (this one included): ``jobs``, else $FIVEBAR_REGEN_JOBS, else one per CPU up
    to the number of tasks. 1: everything in this process."""
    if jobs is None:
        text = os.environ.get("FIVEBAR_REGEN_JOBS", "").strip()
        if not text:
            return min(len(_tasks()), os.cpu_count() or 1)
        try:
            jobs = int(text)
        except ValueError:
            raise RegenerationError(f"FIVEBAR_REGEN_JOBS={text!r}: expected a whole number >= 1 "
                                    "(1: no worker processes)") from None
    if jobs < 1:
        raise RegenerationError(f"jobs={jobs}: expected a whole number >= 1 (1: no worker processes)")
    return min(jobs, len(_tasks()))


def _lanes(jobs: int) -> list[list[tuple[str, str]]]:
    """The tasks in ``jobs`` consecutive runs, one per process, as even as they go. With 2:
    this process the models of every variant, the worker their companions."""
    tasks = _tasks()
    size, extra = divmod(len(tasks), jobs)
    lanes, first = [], 0
    for k in range(jobs):
        n = size + (k < extra)
        lanes.append(tasks[first:first + n])
        first += n
    return lanes


def _common() -> dict:
    """The template data every generated file shares: the inputs and their hash, the
    contract's names and codes, the laws printed in every language."""
    files = input_files()
    return {
        "inputs_hash": inputs_hash(files),
        "inputs": [{"name": n, "sha256": hashlib.sha256(Path(p).read_bytes()).hexdigest()} for n, p in files],
        "sympy_version": sp.__version__,
        "parameter_names": list(PARAMETER_ORDER),
        "status_codes": sorted(STATUS.items(), key=lambda kv: kv[1]),
        "run_status_codes": sorted(RUN_STATUS.items(), key=lambda kv: kv[1]),
        "n_params": len(PARAMETER_ORDER),
        "nonfinite": STATUS["nonfinite"],
        "laws": [law_data(law) for law in LAWS + controller_laws()],
        "rk4_nodes": [repr(float(c)) for c in RK4_NODES],
    }


#: What is generated per variant, in two parts that can run in different processes: the
#: model (NumPy, C, the closed loop, MATLAB, the viewer's JavaScript) and its companions
#: (the identification model and the full-coordinate model).
PARTS = ("model", "companions")


def _part_files(part: str, variant: str, common: dict, params, quiet: bool, start: float):
    """One part (of PARTS) of one variant: ({file name: text}, op-count rows, the summary
    of the hoisted constants or None). Independent of every other part."""
    if part == "model":
        return _model_files(variant, common, params, quiet, start)
    return _companion_files(variant, common, params, quiet, start)


def _model_files(variant: str, common: dict, params, quiet: bool, start: float):
    out: dict[str, str] = {}
    _progress(quiet, start, f"deriving the {variant} model")
    specs = model_functions(variant)
    _progress(quiet, start, f"{variant}: common subexpressions over {len(specs)} functions")
    compiled = compile_module(specs)
    prefix = f"{PREFIX}_{variant}"
    fdata = [function_data(cf, prefix) for cf in compiled]
    rows = [{"variant": variant, "name": f["name"], "before": f["ops_before"], "after": f["ops_after"],
             "steps": len(f["steps"]),
             "old_before": BEFORE_STAGING.get((variant, f["name"]), ("-",) * 3)[0],
             "old_after": BEFORE_STAGING.get((variant, f["name"]), ("-",) * 3)[1]} for f in fdata]
    base = f"{variant}_model"
    title = f"fivebar {variant} five-bar model"
    extended = extended_data(extended_parameters(variant), len(PARAMETER_ORDER))
    summary = f"{variant}: {len(extended)} constants"
    data = dict(common, variant=variant, functions=fdata, prefix=prefix, title=title, extended=extended,
                n_extended=len(PARAMETER_ORDER) + len(extended),
                used_parameters=[{"name": n, "index": k} for k, n in enumerate(PARAMETER_ORDER)
                                 if any(n in c["uses"] for c in extended)])
    _progress(quiet, start, f"printing {base}.py, {base}.c, {base}.h")
    out[f"{base}.py"] = render("numpy_module.py.j2", lead="#", **data)
    out[f"{base}.h"] = render("c_header.h.j2", lead="//", guard=f"{prefix.upper()}_MODEL_H", **data)
    out[f"{base}.c"] = render("c_source.c.j2", lead="//", header_name=f"{base}.h", **data)
    # The closed loop (RK4, rig, controllers) over this variant's kernels, one translation unit.
    out[f"{variant}_loop.c"] = render("loop.c.j2", lead="//", model_c=f"{base}.c", abi=abi_data(prefix),
                                      rig=rig_data(prefix), ctrls=controllers_data(), **dict(data, title=f"fivebar {variant} closed loop"))
    _progress(quiet, start, f"printing matlab/{variant}_*.m")
    matlab_common = dict(common, default_parameters=[repr(v) for v in params.vector()],
                         default_source=f"robots/{default_description_path().name}")
    extension = _extension_function(variant)
    out.update(matlab_files(compiled + extension, variant, matlab_common, render, params,
                            DEFAULT_SINGULAR_TOL, SINGULAR_TOL_MIN))
    _progress(quiet, start, f"printing js/{variant}_kinematics.js")
    out.update(javascript_files(compiled, extension, variant, common, render))
    return out, rows, summary


def _companion_files(variant: str, common: dict, params, quiet: bool, start: float):
    out: dict[str, str] = {}
    _progress(quiet, start, f"the {variant} identification model ({variant}_regressor.*)")
    out.update(regressor_files(variant, common, params, DEFAULT_SINGULAR_TOL))
    # The full-coordinate constrained model (the crossing of the parallel singularity, issue 18).
    _progress(quiet, start, f"full-coordinate model {variant}_fullcoord.*")
    full_files, full_rows = fullcoord_files(variant, common, render, len(PARAMETER_ORDER), DEFAULT_SINGULAR_TOL,
                                            params.assembly)
    out.update(full_files)
    return out, full_rows, None


def _shared_files(common: dict) -> dict[str, str]:
    """The files common to every variant (the viewer page, the loop's Python interfaces)."""
    out = {}
    # The viewer page's skeleton: `fivebar view` inlines a variant's kinematics and the data.
    out["js/viewer.html"] = render("viewer.html.j2", lead=" ", variant="any (fivebar view inlines the robot's)",
                                   title="fivebar viewer page", **common)
    # The loop's interface on the Python side (one file; the structs are the same for every variant).
    out["laws.py"] = render("laws.py.j2", lead="#", rig=rig_data(), **dict(common, variant="all", title="fivebar closed-loop laws"))
    out["controllers.py"] = render("controllers.py.j2", lead="#", ctrls=controllers_data(),
                                   **dict(common, variant="all", title="fivebar registered controllers"))
    out["loop_abi.py"] = render("loop_abi.py.j2", lead="#", abi=abi_data("{prefix}"),
                                **dict(common, variant="all", title="fivebar closed-loop interface"))
    out.update(fullcoord_abi_file(common, render))
    return out


def _run_lane(lane, common: dict, params, quiet: bool, start: float) -> list:
    """The results of :func:`_part_files` for each (part, variant) of ``lane``, in order. A
    failing task's exception says which task it was (a note); in a worker process, one
    that cannot travel back (not picklable) becomes a RegenerationError with its type and
    message."""
    results = []
    for part, variant in lane:
        try:
            results.append(_part_files(part, variant, common, params, quiet, start))
        except Exception as exc:
            exc.add_note(f"while generating the {part} of the {variant} variant")
            if multiprocessing.parent_process() is not None:
                try:
                    pickle.loads(pickle.dumps(exc))
                except Exception:
                    raise RegenerationError(f"{part} of the {variant} variant: {type(exc).__name__}: {exc}\n"
                                            f"{traceback.format_exc()}") from None
            raise
    return results


def _pool_context():
    """Fork where the platform has it and this process runs no other thread (forking a
    threaded process can deadlock the child): the worker inherits SymPy and the derivation
    already imported and the laws already printed. Otherwise forkserver or spawn, whose
    workers import them again (slower, the same output)."""
    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def _cpu_seconds() -> float:
    """User + system CPU time of this process and of its finished children (the workers)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _result(future, lane):
    """A worker's results; its failure re-raised here, with what it was generating."""
    try:
        return future.result()
    except BrokenProcessPool as exc:
        what = ", ".join(f"the {part} of {variant}" for part, variant in lane)
        raise RegenerationError(f"the worker generating {what} died ({exc}); "
                                "FIVEBAR_REGEN_JOBS=1 runs everything in this process") from None
    except Exception as exc:
        where = " ".join(getattr(exc, "__notes__", ()))
        print(f"regenerate: a worker failed {where}: {type(exc).__name__}: {exc}", file=sys.stderr, flush=True)
        raise


def generate(quiet: bool = False, jobs: int | None = None) -> dict[str, str]:
    """Derive all variants; return {file name: contents}.

    The parts of the variants are independent: with ``jobs`` > 1 (processes, this one
    included; default: :func:`_jobs`) they run in :func:`_lanes`, this process taking the
    first and then rendering the files all variants share, worker processes (forked after
    the imports and the laws) the others. The result is assembled in the order of VARIANTS
    whoever finishes first, and is the same, byte for byte, as with ``jobs=1``
    (tests/test_codegen.py).
    """
    start = time.perf_counter()
    cpu = _cpu_seconds() if resource else None
    jobs = _jobs(jobs)
    context = _pool_context() if jobs > 1 else None
    common = _common()
    params = load_description()  # only for the MATLAB default-parameters function
    lanes = _lanes(jobs)
    if jobs == 1:
        results = _run_lane(lanes[0], common, params, quiet, start)
        shared = _shared_files(common)
    else:
        _progress(quiet, start, f"{len(_tasks())} parts in {jobs} processes: "
                  + "; ".join(", ".join(f"{part} {variant}" for part, variant in lane) for lane in lanes))
        with ProcessPoolExecutor(max_workers=jobs - 1, mp_context=context) as pool:
            futures = [pool.submit(_run_lane, lane, common, params, quiet, start) for lane in lanes[1:]]
            results = _run_lane(lanes[0], common, params, quiet, start)
            shared = _shared_files(common)
            for future, lane in zip(futures, lanes[1:]):
                results += _result(future, lane)
    done = dict(zip([task for lane in lanes for task in lane], results))
    out: dict[str, str] = {}
    rows: list[dict] = []
    summary = []
    for variant in VARIANTS:
        for part in PARTS:
            files, part_rows, constants = done[part, variant]
            out.update(files)
            rows += part_rows
            if constants is not None:
                summary.append(constants)
    out.update(shared)
    out["opcount.md"] = render("opcount.md.j2", lead=">", title="fivebar operation counts",
                               variant=", ".join(VARIANTS), rows=rows, baseline_commit=BASELINE_COMMIT,
                               extended_summary="Hoisted parameter constants per robot: " + "; ".join(summary) + ".",
                               **common)
    out["default_parameters.json"] = _default_parameters()
    out[MANIFEST_NAME] = _manifest(out, common["inputs_hash"])
    # A forkserver's workers are not this process's children: their CPU time is not seen.
    seen = cpu is not None and (context is None or context.get_start_method() == "fork")
    _progress(quiet, start, f"done, {_cpu_seconds() - cpu:.1f} s CPU in {jobs} process{'es' if jobs > 1 else ''}"
              if seen else "done")
    return out


def _default_parameters() -> str:
    """The default description's parameter vector, stamped with the TOML's hash."""
    path = default_description_path()
    params = load_description()
    data = {
        "generated_by": "make regenerate (python -m fivebar.derive.regenerate): do not edit",
        "source": f"robots/{path.name}",
        "source_sha256": hashlib.sha256(Path(path).read_bytes()).hexdigest(),
        "parameter_names": list(PARAMETER_ORDER),
        "values": [float(v) for v in params.vector()],
    }
    return json.dumps(data, indent=2) + "\n"


def _manifest(out: dict, digest: str) -> str:
    """Per generated file: its SHA-256, what kind of file, and the hash of its inputs."""
    entries = {}
    for name in sorted(out):
        text = out[name]
        sha = hashlib.sha256(text.encode("utf-8")).hexdigest()
        if name == "default_parameters.json":
            entries[name] = {"kind": "parameters", "sha256": sha, "inputs_hash": json.loads(text)["source_sha256"]}
        else:
            entries[name] = {"kind": "model", "sha256": sha, "inputs_hash": digest}
    data = {"generated_by": "make regenerate (python -m fivebar.derive.regenerate): do not edit",
            "inputs_hash": digest, "files": entries}
    return json.dumps(data, indent=2, sort_keys=True) + "\n"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m fivebar.derive.regenerate", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent.parent / "generated",
                        help="output folder (default: the package's generated/)")
    parser.add_argument("--check", action="store_true", help="compare instead of writing; exit 1 when stale")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    parser.add_argument("--jobs", type=int, default=None,
                        help="processes, this one included (default: $FIVEBAR_REGEN_JOBS, else one per CPU up to "
                             "the number of tasks; 1: no worker processes)")
    args = parser.parse_args(argv)
    try:
        files = generate(quiet=args.quiet, jobs=args.jobs)
    except RegenerationError as exc:
        print(f"regenerate: {exc}", file=sys.stderr)
        return 2
    return write_or_check({args.out / n: t for n, t in files.items()}, args.check,
                          "run `make regenerate` and commit generated/", quiet=args.quiet)


if __name__ == "__main__":
    raise SystemExit(main())
