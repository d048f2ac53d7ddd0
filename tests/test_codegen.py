"""Generated code: deterministic, stamped, warning-free C99 without heap, loadable."""
import os
import re
import shutil
import subprocess
import sys
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from fivebar.runtime import Robot, StaleGeneratedCodeError
from fivebar.runtime import backend as backend_mod
from fivebar.runtime.errors import CompilerNotFoundError, ModelNotAvailableError
from fivebar.runtime.provenance import inputs_hash

from reference import sample_states

GENERATED = Path(str(resources.files("fivebar.generated")))
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]
needs_cc = pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler on PATH (install gcc, or set CC)")


def test_generation_is_deterministic_under_any_hash_seed(tmp_path):
    """`make regenerate` into two folders under PYTHONHASHSEED=1 and =2: the same bytes, and
    the same as the committed generated/ (one interpreter each: no re-execution). The first
    derives in one process (FIVEBAR_REGEN_JOBS=1), the second in a worker process per
    variant: the parallel regeneration writes the same bytes as the sequential one."""
    outs = []
    for seed, jobs in (("1", "1"), ("2", "2")):
        out = tmp_path / f"seed{seed}"
        env = dict(os.environ, PYTHONHASHSEED=seed, FIVEBAR_REGEN_JOBS=jobs)
        subprocess.run([sys.executable, "-m", "fivebar.derive.regenerate", "--quiet", "--out", str(out)],
                       env=env, check=True, capture_output=True, text=True)
        outs.append(out)
    names = sorted(p.relative_to(outs[0]).as_posix() for p in outs[0].rglob("*") if p.is_file())
    assert names == sorted(p.relative_to(outs[1]).as_posix() for p in outs[1].rglob("*") if p.is_file())
    assert "matlab/physical_forward_dynamics.m" in names
    assert {"MANIFEST.json", "default_parameters.json", "physical_model.c", "opcount.md"} <= set(names)
    for name in names:
        data = (outs[0] / name).read_bytes()
        assert data == (outs[1] / name).read_bytes(), f"{name} depends on the hash seed"
        assert (GENERATED / name).read_bytes() == data, f"generated/{name} is stale: make regenerate"


def test_headers_name_inputs_and_hash():
    h = inputs_hash()
    for name in ("physical_model.py", "physical_model.c", "physical_model.h", "opcount.md"):
        head = (GENERATED / name).read_text(encoding="utf-8")[:4000]
        assert f"Inputs hash (SHA-256 over the files below): {h}" in head
        assert "derive/reduction.py" in head and "fivebar/contract.py" in head
        # Made from the derivation, not from a robot's numbers nor from the errata report.
        assert "robots/" not in head and "derive/appendix" not in head and "errata.md.j2" not in head
        assert "templates/c_source.c.j2" in head and "SymPy 1.14.0" in head


def test_c_has_no_heap_and_inputs_are_const():
    src = (GENERATED / "physical_model.c").read_text()
    assert not re.search(r"\b(malloc|calloc|realloc|free|alloca)\s*\(", src)
    for sig in re.findall(r"^int fivebar_\w+\((.*)\)$", src, flags=re.M):
        args = [a.strip() for a in sig.split(",")]
        assert all(a.startswith("const double") for a in args
                   if re.search(r"\w+\[\d+\]", a) and "out[" not in a and "pk[" not in a)


@needs_cc
def test_c_compiles_warning_free(tmp_path):
    src = GENERATED / "physical_model.c"
    proc = subprocess.run(["cc", *CFLAGS, "-c", str(src), "-o", str(tmp_path / "m.o")], capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr


@needs_cc
def test_standalone_c_program_against_the_header(tmp_path, robot, rng):
    exe = tmp_path / "standalone"
    cmd = ["cc", *CFLAGS, "-I", str(GENERATED), str(Path(__file__).parent / "c" / "standalone.c"),
           str(GENERATED / "physical_model.c"), "-o", str(exe), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    q, qd, tau = sample_states(robot, 50, rng)
    q[-1] = [np.pi, 0.0]  # outside the workspace: status 1
    lines = " ".join(repr(float(v)) for v in robot.parameters.vector()) + "\n"
    lines += "\n".join(" ".join(repr(float(v)) for v in row) for row in np.hstack([q, qd, tau]))
    run = subprocess.run([str(exe)], input=lines, capture_output=True, text=True, check=True)
    rows = np.array([[float(v) for v in line.split()] for line in run.stdout.splitlines()])
    assert rows.shape == (50, 9)
    assert rows[-1, 0] == 1 and np.all(rows[:-1, 0] == 0)
    ok = slice(0, 49)
    rn = Robot(robot.parameters, backend="numpy")
    assert np.allclose(rows[ok, 1:3], rn.tool_position(q[ok]), rtol=1e-12, atol=1e-15)
    assert np.allclose(rows[ok, 3:7], rn.reduced_inertia(q[ok]).reshape(-1, 4), rtol=1e-12, atol=1e-18)
    assert np.allclose(rows[ok, 7:9], rn.forward_dynamics(q[ok], qd[ok], tau[ok]), rtol=1e-11, atol=1e-12)


def test_stale_generated_code_is_refused(monkeypatch):
    backend_mod.generated_module.cache_clear()
    monkeypatch.setattr(backend_mod, "_current_hash", lambda: "0" * 64)
    try:
        with pytest.raises(StaleGeneratedCodeError, match="make regenerate"):
            Robot.default(backend="numpy")
    finally:
        backend_mod.generated_module.cache_clear()


def test_no_compiler(monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    monkeypatch.setenv("FIVEBAR_CACHE_DIR", str(tmp_path / "cache"))
    monkeypatch.setattr(backend_mod, "_C_BACKENDS", {})
    with pytest.raises(CompilerNotFoundError, match="needs a C compiler"):
        Robot.default(backend="c")
    monkeypatch.setattr(backend_mod, "_warned_fallback", False)
    with pytest.warns(RuntimeWarning, match="C backend unavailable, using NumPy"):
        r = Robot.default(backend="auto")
    assert r.backend == "numpy"


def test_compiled_library_is_cached_by_hash(monkeypatch, tmp_path):
    monkeypatch.setenv("FIVEBAR_CACHE_DIR", str(tmp_path))
    first = backend_mod.compile_library("physical")
    assert first.parent == tmp_path and first.with_suffix(".json").exists()
    mtime = first.stat().st_mtime_ns
    assert backend_mod.compile_library("physical") == first and first.stat().st_mtime_ns == mtime


def test_unknown_model_and_backend():
    with pytest.raises(ModelNotAvailableError, match="model 'nonsense' is not generated; available: physical, thesis"):
        Robot.default(model="nonsense")
    with pytest.raises(ValueError, match="backend must be one of auto, c, numpy"):
        Robot.default(backend="fortran")


def test_opcount_report_lists_every_function():
    text = (GENERATED / "opcount.md").read_text()
    import fivebar.generated.physical_model as m
    from fivebar.derive.baseline import BEFORE_STAGING
    for name in m.FUNCTIONS:
        # A function newer than the baseline (singularity_measure) has no counts from before the staging.
        old = r"(\d+) \| (\d+)" if ("physical", name) in BEFORE_STAGING else r"- \| -"
        row = re.search(rf"\| physical \| `{name}` \| {old} \| (\d+) \|", text)
        assert row, name


def test_derive_never_imports_the_runtime():
    """derive/ (and the light top-level package) read the shared contract, not fivebar.runtime:
    no import statement names it, and importing the derivation and the errata report loads none of it."""
    import ast
    roots = [Path(str(resources.files("fivebar.derive"))), Path(str(resources.files("fivebar")))]
    offenders = []
    for root in roots:
        files = root.rglob("*.py") if root.name == "derive" else root.glob("*.py")
        for path in files:
            for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
                names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                         else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
                offenders += [f"{path.name}: {n}" for n in names if n.startswith("fivebar.runtime")]
    assert offenders == []
    code = ("import sys, fivebar.derive.regenerate, fivebar.derive.appendix.diff; "
            "print(sorted(m for m in sys.modules if m.startswith('fivebar.runtime')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_status_codes_come_from_the_contract():
    """Every status code of fivebar/contract.py, run statuses included, is emitted into the
    generated NumPy module and the C header with its number; the loop uses the names."""
    from fivebar.contract import MODEL_STATUS, RUN_STATUS
    from fivebar.generated import physical_model
    assert physical_model.STATUS_CODES == {v: k for k, v in MODEL_STATUS.items()}
    assert physical_model.RUN_STATUS_CODES == {v: k for k, v in RUN_STATUS.items()}
    header = (GENERATED / "physical_model.h").read_text()
    for name, code in {**MODEL_STATUS, **RUN_STATUS}.items():
        assert f"#define FIVEBAR_STATUS_{name.upper()} {code}\n" in header
    loop = (GENERATED / "physical_loop.c").read_text()
    assert "st_run = FIVEBAR_STATUS_STEP_REJECTED" in loop and "st_run = 5" not in loop and "st_run = 6" not in loop


def test_runtime_modules_import_no_circle():
    """The runtime's modules form no import circle (engine <-> simulate and robot <-> linear were
    two), counting imports inside functions too; only TYPE_CHECKING imports are left out."""
    import ast
    runtime = Path(str(resources.files("fivebar.runtime")))
    graph = {}
    for path in runtime.rglob("*.py"):
        rel = path.relative_to(runtime).with_suffix("")
        name = ".".join(("fivebar", "runtime") + rel.parts).removesuffix(".__init__")
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        tree = ast.parse(path.read_text(encoding="utf-8"))
        skip = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
                for n in ast.walk(node)}
        deps = set()
        for node in ast.walk(tree):
            if id(node) in skip or not isinstance(node, ast.ImportFrom):
                continue
            base = package
            for _ in range(max(node.level - 1, 0)):
                base = base.rsplit(".", 1)[0]
            module = (base + ("." + node.module if node.module else "")) if node.level else (node.module or "")
            # "from .x import y": module x, or submodule x.y (only real modules are kept below).
            deps |= {module} | {f"{module}.{alias.name}" for alias in node.names}
        graph[name] = deps
    graph = {k: {d for d in v if d in graph and d != k and not k.startswith(d + ".")} for k, v in graph.items()}
    state: dict = {}

    def visit(node, stack):
        state[node] = "open"
        for dep in sorted(graph[node]):
            if state.get(dep) == "open":
                raise AssertionError("import circle: " + " -> ".join(stack[stack.index(dep):] + [dep]))
            if dep not in state:
                visit(dep, stack + [dep])
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
