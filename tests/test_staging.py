"""Generated code under hostile numbers, the staged derivation, determinism and provenance."""
import shutil
import subprocess
from importlib import resources as _resources
from pathlib import Path

import numpy as np
import pytest

from fivebar.runtime import Robot, provenance
from fivebar.runtime.backend import load_backend
from fivebar.runtime.errors import StaleGeneratedCodeError

from reference import ReferenceModel, sample_states

GENERATED = Path(str(_resources.files("fivebar.generated")))
NONFINITE = 4
BAD_VALUES = (np.nan, np.inf, -np.inf)


def _valid_inputs(robot, rng):
    """One valid state per kind of per-state array the generated functions take."""
    ref = ReferenceModel(robot.parameters)
    q, qd, tau = sample_states(robot, 1, rng)
    qt, qtd = ref.full_state(q[0], qd[0], robot.assembly)
    x = robot.tool_position(q[0])
    return {"q": q[0], "qd": qd[0], "tau": tau[0], "qt": qt, "qtd": qtd, "x": x}


@pytest.fixture(scope="module", params=[("c", "physical"), ("numpy", "physical"), ("c", "thesis"), ("numpy", "thesis")],
                ids=lambda p: "-".join(p))
def backend(request):
    return load_backend(*request.param)


@pytest.fixture(scope="module")
def states(robot):
    return _valid_inputs(robot, np.random.default_rng(7))


def _pk(robot, be):
    """The extended parameter vector of ``be``'s model (the variants hoist different constants)."""
    return be.module.extended_parameters(robot.parameters.vector())


def _call(robot, be, name, arrays):
    fn = be.function(name)
    return fn(*arrays, _pk(robot, be), *robot.module_scalars(name))


def _arrays(be, name, states, override=None):
    out = []
    for arr, size in be.module.ARRAY_INPUTS[name]:
        if arr == "p":
            continue
        a = np.array(states[arr], dtype=np.float64)
        assert a.shape == (size,)
        if override and override[0] == arr:
            a[override[1]] = override[2]
        out.append(a)
    return out


def test_valid_state_is_evaluated_by_every_function(robot, backend, states):
    for name in backend.module.FUNCTIONS:
        out, status = _call(robot, backend, name, _arrays(backend, name, states))
        assert int(status) == 0, name
        assert np.all(np.isfinite(out)), name


def test_non_finite_inputs_give_status_nonfinite(robot, backend, states):
    """NaN and inf in any entry of any per-state input: status 4, from every function."""
    for name in backend.module.FUNCTIONS:
        for arr, size in backend.module.ARRAY_INPUTS[name]:
            if arr == "p":
                continue
            for k in range(size):
                for bad in BAD_VALUES:
                    out, status = _call(robot, backend, name, _arrays(backend, name, states, (arr, k, bad)))
                    assert int(status) == NONFINITE, (name, arr, k, bad, int(status))


def test_huge_inputs_never_give_a_nan_with_status_ok(robot, backend, states):
    """1e300 anywhere: a status (geometric or non-finite), or a finite result."""
    for name in backend.module.FUNCTIONS:
        for arr, size in backend.module.ARRAY_INPUTS[name]:
            if arr == "p":
                continue
            for k in range(size):
                for huge in (1e300, -1e300, 1e155):
                    out, status = _call(robot, backend, name, _arrays(backend, name, states, (arr, k, huge)))
                    assert int(status) in (0, 1, 2, 3, NONFINITE), (name, arr, k)
                    if int(status) == 0:
                        assert np.all(np.isfinite(out)), (name, arr, k, huge, out)


def test_huge_rates_overflow_to_status_nonfinite(robot, backend, states):
    """|q'| ~ 1e200: the velocity products overflow to inf, reported as status 4."""
    for name in ("forward_dynamics", "reduced_terms", "gamma_dot_qd"):  # quadratic in q'
        arrays = _arrays(backend, name, states, ("qd", 0, 1e200))
        out, status = _call(robot, backend, name, arrays)
        assert int(status) == NONFINITE, name


def test_batches_mix_statuses(robot, backend, states):
    """A batch with a NaN state, an unclosable state and good states keeps them apart."""
    q = np.array([states["q"], [np.nan, 0.0], [np.pi, 0.0], states["q"]])
    qd = np.array([states["qd"]] * 4)
    tau = np.array([states["tau"]] * 4)
    out, status = backend.function("forward_dynamics")(q, qd, tau, _pk(robot, backend),
                                                        *robot.module_scalars("forward_dynamics"))
    assert status.tolist() == [0, NONFINITE, 1, 0]
    assert np.all(np.isfinite(out[[0, 3]]))
    assert np.array_equal(out[0], out[3])


def test_non_finite_parameters_are_caught_on_the_result(robot, backend, states):
    p = _pk(robot, backend)
    p[-1] = np.nan  # the last entry feeds the result (gravity, or a hoisted constant)
    name = "forward_dynamics"
    out, status = backend.function(name)(*_arrays(backend, name, states), p, *robot.module_scalars(name))
    assert int(status) != 0


def test_robot_reports_overflow_as_a_typed_error(robot):
    """Through Robot (validated and fast paths): an overflowing result is NonFiniteError."""
    from fivebar.runtime.errors import NonFiniteError

    q, qd, tau = sample_states(robot, 3, np.random.default_rng(11))
    qd[1] = [1e200, 0.0]
    with pytest.raises(NonFiniteError) as info:
        robot.forward_dynamics(q, qd, tau)
    assert info.value.index == (1,)
    fast = robot.fast("forward_dynamics")
    with pytest.raises(NonFiniteError):
        fast(q, qd, tau)


@pytest.mark.skipif(shutil.which("cc") is None, reason="no C compiler on PATH (install gcc, or set CC)")
def test_generated_c_is_sanitizer_clean_on_hostile_inputs(robot, tmp_path):
    """The standalone program under AddressSanitizer and UBSan, fed NaN, inf, 1e300 and
    out-of-workspace states: no report, and the statuses the NumPy backend gives."""
    gen = GENERATED
    exe = tmp_path / "standalone_san"
    # -g1: line tables, so the reports name file:line (full -g: GCC's variable tracking, slow).
    cmd = ["cc", "-std=c99", "-O1", "-g1", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
           "-I", str(gen), str(Path(__file__).parent / "c" / "standalone.c"), str(gen / "physical_model.c"),
           "-o", str(exe), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    q, qd, tau = sample_states(robot, 1, np.random.default_rng(5))
    rows = []
    for bad in (np.nan, np.inf, -np.inf, 1e300, 1e200):
        for k in range(6):
            row = np.concatenate([q[0], qd[0], tau[0]])
            row[k] = bad
            rows.append(row)
    rows.append([np.pi, 0.0, 0.0, 0.0, 0.0, 0.0])
    text = " ".join(repr(float(v)) for v in robot.parameters.vector()) + "\n"
    text += "\n".join(" ".join(repr(float(v)) for v in row) for row in rows) + "\n"
    run = subprocess.run([str(exe)], input=text, capture_output=True, text=True)
    assert run.returncode == 0 and run.stderr == "", run.stderr
    status = [int(line.split()[0]) for line in run.stdout.splitlines()]
    assert len(status) == len(rows)
    rows = np.array(rows)
    rn = load_backend("numpy", "physical")
    pk = _pk(robot, rn)
    # The program stops at the first failing function: tool position, then M, then q''.
    _, s_tool = rn.function("tool_position")(rows[:, :2], pk, 1.0)
    _, s_m = rn.function("reduced_inertia")(rows[:, :2], pk, 1.0, 1e-4)
    _, s_fd = rn.function("forward_dynamics")(rows[:, :2], rows[:, 2:4], rows[:, 4:6], pk, 1.0, 1e-4)
    expected = np.where(s_tool != 0, s_tool, np.where(s_m != 0, s_m, s_fd))
    assert status == expected.tolist()
    assert NONFINITE in status and 1 in status


# --- the staged model with other parameters --------------------------------------------

def test_extended_parameters_follow_the_robot(robot):
    """Other lengths, masses and inertias: the hoisted constants are recomputed per robot and
    the dynamics still agree with the independent Lagrange-multiplier model."""
    import dataclasses

    params = dataclasses.replace(robot.parameters.with_gravity((2.0, -9.81)), a12=0.11, a13=0.13, a23=0.12,
                                 m13=0.09, a13g=0.05, m23=0.2, a23g=0.07, I13=3e-4, I22=2e-5)
    for backend in ("c", "numpy"):
        r = Robot(params, backend=backend)
        assert r._p.shape == (len(r._backend.module.EXTENDED_PARAMETER_NAMES),)
        assert np.array_equal(r._p[:21], params.vector())
        ref = ReferenceModel(params)
        q, qd, tau = sample_states(r, 100, np.random.default_rng(3))
        got = r.forward_dynamics(q, qd, tau)
        expected = np.array([ref.accelerations(*s, r.assembly) for s in zip(q, qd, tau)])
        rel = np.linalg.norm(got - expected, axis=-1) / np.linalg.norm(expected, axis=-1)
        assert rel.max() < 1e-9, backend


def test_c_extended_parameters_match_numpy(robot):
    import ctypes

    be = load_backend("c", "physical")
    fn = be._lib.fivebar_physical_extended_parameters
    fn.restype = ctypes.c_int
    p = np.array(robot.parameters.vector(), dtype=np.float64)
    n = len(be.module.EXTENDED_PARAMETER_NAMES)
    pk = np.zeros(n)
    assert fn(p.ctypes.data_as(ctypes.c_void_p), pk.ctypes.data_as(ctypes.c_void_p)) == 0
    assert np.allclose(pk, be.module.extended_parameters(p), rtol=1e-15, atol=0)
    p[8] = np.nan
    untouched = np.full(n, 7.0)
    assert fn(p.ctypes.data_as(ctypes.c_void_p), untouched.ctypes.data_as(ctypes.c_void_p)) == NONFINITE
    assert np.all(untouched == 7.0)
    with pytest.raises(ValueError, match=r"p must have shape \(\.\.\., 21\)"):
        be.module.extended_parameters(np.zeros(20))


def test_forward_dynamics_within_200_operations():
    """The committed operation counts: <= 200 after CSE for the forward dynamics."""
    import re

    text = (GENERATED / "opcount.md").read_text()
    for variant in ("physical", "thesis"):
        row = re.search(rf"\| {variant} \| `forward_dynamics` \| (\d+) \| (\d+) \| (\d+) \| (\d+) \|", text)
        assert row, variant
        before_staging, after_staging = int(row.group(2)), int(row.group(4))
        assert after_staging <= 200 < before_staging


# --- provenance: the manifest and verify_generated --------------------------------------

def _copy_generated(tmp_path):
    out = tmp_path / "generated"
    shutil.copytree(GENERATED, out, ignore=shutil.ignore_patterns("__pycache__"))
    return out


def test_every_generated_file_verifies():
    data = provenance.manifest()
    assert {"physical_model.py", "physical_model.c", "physical_model.h", "thesis_model.c",
            "opcount.md", "default_parameters.json"} <= set(data["files"])
    for name in data["files"]:
        provenance.verify_generated(name)


def test_hand_edited_generated_file_is_refused(tmp_path):
    folder = _copy_generated(tmp_path)
    path = folder / "physical_model.c"
    data = bytearray(path.read_bytes())
    k = data.index(b"sqrt(")
    data[k] = ord("t")  # one byte
    path.write_bytes(bytes(data))
    with pytest.raises(StaleGeneratedCodeError) as exc:
        provenance.verify_generated("physical_model.c", folder=folder)
    msg = str(exc.value)
    assert "physical_model.c differs from what `make regenerate` wrote" in msg
    assert "make regenerate" in msg and "reinstall" in msg
    provenance.verify_generated("physical_model.py", folder=folder)  # the others still pass


def test_missing_generated_file_is_refused(tmp_path):
    folder = _copy_generated(tmp_path)
    (folder / "thesis_model.h").unlink()
    with pytest.raises(StaleGeneratedCodeError, match=r"generated/thesis_model.h is missing: in a source checkout "
                                                      r"run `make regenerate`.*reinstall"):
        provenance.verify_generated("thesis_model.h", folder=folder)
    with pytest.raises(StaleGeneratedCodeError, match="not listed in generated/MANIFEST.json"):
        provenance.verify_generated("nonsense_model.c", folder=folder)
    (folder / "MANIFEST.json").unlink()
    with pytest.raises(StaleGeneratedCodeError, match="MANIFEST.json is missing.*make regenerate.*reinstall"):
        provenance.verify_generated("physical_model.py", folder=folder)
    (folder / "MANIFEST.json").write_text("{not json")
    with pytest.raises(StaleGeneratedCodeError, match="MANIFEST.json is unreadable"):
        provenance.verify_generated("physical_model.py", folder=folder)


def test_model_files_from_other_sources_are_refused_but_parameters_never_are(tmp_path):
    folder = _copy_generated(tmp_path)
    with pytest.raises(StaleGeneratedCodeError, match="was made from other sources"):
        provenance.verify_generated("physical_model.py", folder=folder, current_hash="0" * 64)
    # The default parameter vector is stamped with the TOML's hash, not the model inputs'.
    provenance.verify_generated("default_parameters.json", folder=folder, current_hash="0" * 64)


def test_model_inputs_are_the_derivation_and_templates_only():
    names = [n for n, _ in provenance.input_files()]
    assert names == sorted(names)
    assert "derive/reduction.py" in names and "templates/c_source.c.j2" in names
    assert not [n for n in names if n.startswith(("robots/", "derive/appendix"))]
    assert "templates/errata.md.j2" not in names


def test_editing_a_robot_file_does_not_change_the_model_hash(tmp_path):
    """The hash is computed from files: a changed derive file changes it, a TOML does not."""
    files = provenance.input_files()
    h = provenance.inputs_hash(files)
    edited = []
    for name, path in files:
        if name == "derive/kinematics.py":
            copy = tmp_path / "kinematics.py"
            copy.write_bytes(path.read_bytes() + b"\n# edited\n")
            path = copy
        edited.append((name, path))
    assert provenance.inputs_hash(edited) != h
    assert provenance.inputs_hash(files) == h == provenance.inputs_hash()


def test_default_parameters_file_is_the_default_description():
    import hashlib
    import json

    from fivebar.runtime.description import PARAMETER_ORDER, default_description_path, load_description

    data = json.loads((GENERATED / "default_parameters.json").read_text())
    assert data["parameter_names"] == list(PARAMETER_ORDER)
    assert data["values"] == load_description().vector()
    assert data["source_sha256"] == hashlib.sha256(default_description_path().read_bytes()).hexdigest()
    for name in ("physical_model.py", "physical_model.h"):
        assert "DEFAULT_PARAMETERS" not in (GENERATED / name).read_text()


def test_verify_model_files(tmp_path):
    for model in ("physical", "thesis"):
        provenance.verify_model_files(model)
    folder = _copy_generated(tmp_path)
    (folder / "thesis_loop.c").write_text((folder / "thesis_loop.c").read_text() + "\n")
    provenance.verify_model_files("physical", folder=folder)
    with pytest.raises(StaleGeneratedCodeError, match="thesis_loop.c differs"):
        provenance.verify_model_files("thesis", folder=folder)
    with pytest.raises(StaleGeneratedCodeError, match="model 'nonsense' is not in generated/MANIFEST.json"):
        provenance.verify_model_files("nonsense", folder=folder)
