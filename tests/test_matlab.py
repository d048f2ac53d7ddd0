"""The MATLAB/Octave backend (generated/matlab/) against the NumPy backend, run in GNU Octave.

Every model function of both variants is evaluated at >= 1000 consistent states (from the
inverse kinematics of random reachable tool points, with a tilted gravity vector) in one
Octave process; the results must match the generated NumPy module to 1e-12 relative.
Octave also runs the PID and computed-torque functions against fivebar.runtime.control.
The tests skip, with the reason, only where no Octave is installed.
"""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fivebar.runtime import Robot
from fivebar.runtime.control import PID, ModelBased
from fivebar.runtime.description import PARAMETER_ORDER, load_description
from fivebar.runtime.provenance import inputs_hash

ROOT = Path(__file__).resolve().parent.parent
MATLAB_DIR = ROOT / "generated" / "matlab"
VARIANTS = ("physical", "thesis")
N_STATES = 1200
GRAVITY = (2.5, -9.5)  # m/s^2, tilted: both components of G~ matter
RTOL = 1e-12

OCTAVE = shutil.which("octave-cli") or shutil.which("octave")
needs_octave = pytest.mark.skipif(
    OCTAVE is None, reason="GNU Octave is not installed (Debian/Ubuntu: apt-get install octave)")


def run_octave(script: str, cwd: Path, timeout: float = 300.0) -> str:
    """Run ``script`` in one Octave process with generated/matlab on the path; its stdout."""
    path = cwd / "driver.m"
    path.write_text(f"addpath('{MATLAB_DIR}');\n" + script, encoding="utf-8")
    proc = subprocess.run([OCTAVE, "--no-gui", "--no-window-system", "--quiet", "--norc", str(path)],
                          cwd=cwd, capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise AssertionError(f"octave failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr}")
    return proc.stdout


def consistent_states(robot: Robot, rng, n: int) -> dict:
    """n states of the robot's working and assembly modes, away from singularities."""
    x = rng.uniform([-0.10, 0.05], [0.12, 0.26], (8 * n, 2))
    full, asm = robot.inverse_kinematics_with_assembly(x, masked=True)
    ok = ~np.ma.getmaskarray(full).any(-1) & (np.ma.getdata(asm) == robot.assembly)
    x, qt = x[ok], np.ma.getdata(full)[ok]
    q = qt[:, :2]
    gamma = robot._backend.function("gamma")(q, robot._p, float(robot.assembly), robot.singular_tol)
    keep = gamma[1] == 0
    x, qt, q, gamma = x[keep][:n], qt[keep][:n], q[keep][:n], gamma[0][keep][:n]
    assert len(q) == n, f"only {len(q)} consistent states"
    qd = rng.uniform(-3.0, 3.0, (n, 2))
    return {"x": x, "q": q, "qt": qt, "qd": qd, "qtd": np.einsum("nij,nj->ni", gamma, qd),
            "tau": rng.uniform(-0.5, 0.5, (n, 2))}


def plain_p(robot: Robot) -> np.ndarray:
    """The 21-entry parameter vector in PARAMETER_ORDER (the robot may store an extended one)."""
    return np.array(robot.parameters.vector(PARAMETER_ORDER), dtype=np.float64)


def _vec(values) -> str:
    """A column vector literal that Octave reads back to the same doubles."""
    return "[" + "; ".join(repr(float(v)) for v in np.ravel(values)) + "]"


def _read(fh, count):
    return np.fromfile(fh, dtype=np.float64, count=count)


@pytest.fixture(scope="module")
def octave_model_run(tmp_path_factory):
    """Every function of both variants at N_STATES states, one Octave run; NumPy beside it."""
    if OCTAVE is None:
        pytest.skip("GNU Octave is not installed (Debian/Ubuntu: apt-get install octave)")
    tmp = tmp_path_factory.mktemp("octave_model")
    rng = np.random.default_rng(1213)
    lines, plan = [], []
    for variant in VARIANTS:
        robot = Robot.default(backend="numpy", model=variant, gravity=GRAVITY)
        mod = robot._backend.module
        states = consistent_states(robot, rng, N_STATES)
        for name, arr in states.items():
            arr.astype(np.float64).tofile(tmp / f"{variant}_{name}.bin")
            lines.append(f"fid = fopen('{variant}_{name}.bin'); {variant}_{name} = fread(fid, [{arr.shape[1]}, {N_STATES}], "
                         f"'double'); fclose(fid);")
        plain_p(robot).tofile(tmp / f"{variant}_p.bin")  # MATLAB takes the plain vector
        lines.append(f"fid = fopen('{variant}_p.bin'); {variant}_p = fread(fid, [{len(PARAMETER_ORDER)}, 1], 'double'); fclose(fid);")
        lines.append(f"fo = fopen('{variant}_out.bin', 'w');")
        for fn in mod.FUNCTIONS:
            arrays = [a for a, _ in mod.ARRAY_INPUTS[fn]]
            size = int(np.prod(mod.OUTPUT_SHAPES[fn]))
            args = ", ".join(f"{variant}_p" if a == "p" else f"{variant}_{a}(:, k)" for a in arrays)
            lines += [f"O = zeros({size}, {N_STATES}); S = zeros(1, {N_STATES});",
                      f"for k = 1:{N_STATES}",
                      f"  [o, s] = {variant}_{fn}({args});",  # the optional modes take their defaults
                      "  O(:, k) = reshape(o.', [], 1); S(k) = double(s);",
                      "end",
                      "fwrite(fo, O, 'double'); fwrite(fo, S, 'double');"]
            args_np = [robot._p if a == "p" else states[a] for a in arrays]
            out, status = getattr(mod, fn)(*args_np, *robot.module_scalars(fn))
            plan.append((variant, fn, size, out.reshape(N_STATES, size), status))
        lines.append("fclose(fo);")
    run_octave("\n".join(lines) + "\n", tmp)
    results = {}
    handles = {v: open(tmp / f"{v}_out.bin", "rb") for v in VARIANTS}
    for variant, fn, size, ref, ref_status in plan:
        got = _read(handles[variant], size * N_STATES).reshape(N_STATES, size)
        got_status = _read(handles[variant], N_STATES)
        results[(variant, fn)] = (got, got_status, ref, ref_status)
    for h in handles.values():
        h.close()
    return results


def _functions(variant):
    return Robot.default(backend="numpy", model=variant)._backend.module.FUNCTIONS


@needs_octave
@pytest.mark.parametrize("variant", VARIANTS)
def test_octave_matches_numpy_at_consistent_states(octave_model_run, variant):
    worst = {}
    for fn in _functions(variant):
        got, got_status, ref, ref_status = octave_model_run[(variant, fn)]
        assert np.all(ref_status == 0) and np.all(got_status == 0), f"{fn}: a state failed"
        assert got.shape[0] >= 1000
        scale = np.max(np.abs(ref), axis=1, keepdims=True)
        rel = np.max(np.abs(got - ref) / np.where(scale > 0, scale, 1.0))
        worst[fn] = rel
    bad = {fn: r for fn, r in worst.items() if not r <= RTOL}
    assert not bad, f"relative error above {RTOL:g}: {bad}"


@needs_octave
def test_gravity_is_exercised(octave_model_run):
    # The comparison means something for G only if G is far from zero.
    for variant in VARIANTS:
        got, _, ref, _ = octave_model_run[(variant, "reduced_gravity")]
        assert np.median(np.abs(ref)) > 0.05  # N m


def test_generated_files_are_complete_and_stamped():
    """One file per function and variant, plus the helpers; each stamped with today's hash."""
    digest = inputs_hash()
    expected = set()
    for variant in VARIANTS:
        names = list(_functions(variant)) + ["default_parameters", "pid_step", "computed_torque"]
        # The identification model (derive/regressor.py), with its own parameter extension.
        names += ["regressor", "base_parameters", "regressor_extended_parameters"]
        expected |= {f"{variant}_{n}.m" for n in names}
    present = {p.name for p in MATLAB_DIR.glob("*.m")}
    # Beside them only the parameter extension the kernels may call, the full-coordinate
    # model's files (tests/test_fullcoord_codegen.py checks those) and the identification
    # model's (tests/test_regressor.py).
    identification = {f"{v}_{n}.m" for v in VARIANTS for n in ("regressor", "base_parameters", "regressor_extended_parameters")}
    extra = {n for n in present - expected - identification if not any(n.startswith(f"{v}_fullcoord_") for v in VARIANTS)}
    assert expected <= present and extra <= {f"{v}_extended_parameters.m" for v in VARIANTS}
    for name in sorted(expected):
        text = (MATLAB_DIR / name).read_text(encoding="utf-8")
        fn = name[:-2]
        assert text.startswith("function "), name
        assert re.search(rf"\b{fn}\(", text.splitlines()[0]), f"{name}: function name must match the file"
        assert f"Inputs hash: {digest}" in text, f"{name} is stale: run `make regenerate`"
        body = "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("%"))
        # Code-generation friendly: fixed sizes, no growing arrays, no toolboxes, no cells.
        for banned in ("end+1", "{", "cell(", "inv(", "\\", "eval(", "persistent", "global", "fzero", "ode45"):
            assert banned not in body, f"{name} uses {banned!r}"


def test_default_parameters_file_is_the_embedded_description():
    params = load_description()
    text = (MATLAB_DIR / "physical_default_parameters.m").read_text(encoding="utf-8")
    vector = re.search(r"^p = \[(.*)\];$", text, re.M).group(1)
    values = [float(v) for v in vector.split(";")]
    assert values == params.vector(PARAMETER_ORDER)


@needs_octave
def test_help_text_names_arguments_units_and_hash(tmp_path):
    out = run_octave("help physical_forward_dynamics\nhelp thesis_inverse_kinematics\n", tmp_path)
    digest = inputs_hash()
    assert "[out, status] = physical_forward_dynamics(q, qd, tau, p, assembly, singular_tol)" in out
    assert "[out, status] = thesis_inverse_kinematics(x, p, working1, working2)" in out
    assert "rad/s^2" in out and "N*m" in out and "(21x1)" in out
    assert out.count(digest) == 2


@needs_octave
def test_failed_states_give_the_numpy_status_and_raise_with_one_output(tmp_path):
    robot = Robot.default(backend="numpy", gravity=GRAVITY)
    mod = robot._backend.module
    # Outside the workspace (elbows too far apart), near a parallel singularity (the
    # distal links nearly aligned), an unreachable tool point.
    q_far = np.array([np.pi, 0.0])
    # A state within a wide singular_tol = 0.2 of a singularity, found on a grid.
    grid = np.stack(np.meshgrid(np.linspace(0, np.pi, 181), np.linspace(0, np.pi, 181)), -1).reshape(-1, 2)
    _, st = mod.reduced_inertia(grid, robot._p, 1.0, 0.2)
    q_sing = grid[np.nonzero(st == 2)[0][0]]
    x_far = np.array([0.5, 0.5])
    p = _vec(plain_p(robot))
    script = f"""
p = {p};
[o, s] = physical_reduced_inertia({_vec(q_far)}, p); printf('far %d %g\\n', s, max(abs(o(:))));
[o, s] = physical_reduced_inertia({_vec(q_sing)}, p, 1, 0.2); printf('sing %d %g\\n', s, max(abs(o(:))));
[o, s] = physical_inverse_kinematics({_vec(x_far)}, p); printf('unreach %d %g\\n', s, max(abs(o(:))));
try
  physical_forward_dynamics({_vec(q_far)}, [0; 0], [0; 0], p);
  disp('no error');
catch err
  printf('raised %s\\n', err.identifier);
end
try
  physical_reduced_inertia([1; 2; 3], p);
catch err
  printf('raised %s: %s\\n', err.identifier, err.message);
end
"""
    out = run_octave(script, tmp_path)
    ref = {
        "far": int(mod.reduced_inertia(q_far, robot._p, 1.0, 1e-4)[1]),
        "sing": int(mod.reduced_inertia(q_sing, robot._p, 1.0, 0.2)[1]),
        "unreach": int(mod.inverse_kinematics(x_far, robot._p, 1.0, -1.0)[1]),
    }
    assert ref == {"far": 1, "sing": 2, "unreach": 3}
    for key, code in ref.items():
        assert f"{key} {code} 0\n" in out, out  # the numpy status; out all zeros, not NaN
    assert "raised fivebar:no_closure" in out
    assert "raised fivebar:size: physical_reduced_inertia: q must have 2 entries, got 3" in out


@needs_octave
def test_non_default_modes_match_numpy(tmp_path):
    """The optional mode arguments: the other assembly and working modes, a custom tolerance."""
    robot = Robot.default(backend="numpy", model="thesis", gravity=GRAVITY, working_mode=(-1, 1))
    mod = robot._backend.module
    rng = np.random.default_rng(7)
    x = rng.uniform([-0.10, 0.05], [0.12, 0.26], (400, 2))
    full, st = mod.inverse_kinematics(x, robot._p, -1.0, 1.0)
    ok = st == 0
    x, q, asm = x[ok][:40], full[ok][:40, :2], full[ok][:40, 4]
    assert len(q) == 40
    p = _vec(plain_p(robot))
    lines = [f"p = {p};"]
    for k in range(len(q)):
        lines.append(f"[o, s] = thesis_inverse_kinematics({_vec(x[k])}, p, -1, 1); "
                     "printf('%.17g ', o); printf('%d\\n', s);")
        lines.append(f"[o, s] = thesis_reduced_gravity({_vec(q[k])}, p, {asm[k]:.0f}, 0.001); "
                     "printf('%.17g ', o); printf('%d\\n', s);")
    rows = [np.array(r.split(), float) for r in run_octave("\n".join(lines) + "\n", tmp_path).strip().splitlines()]
    for k in range(len(q)):
        ik, g = rows[2 * k], rows[2 * k + 1]
        ref_g, st_g = mod.reduced_gravity(q[k], robot._p, float(asm[k]), 1e-3)
        assert ik[-1] == 0 and g[-1] == st_g
        np.testing.assert_allclose(ik[:-1], full[ok][k], rtol=RTOL, atol=1e-15)
        np.testing.assert_allclose(g[:-1], ref_g, rtol=RTOL, atol=1e-15 if st_g == 0 else 0)


@needs_octave
@pytest.mark.parametrize("cutoff, per_joint", [(200.0, True), (None, True), (200.0, False)])
def test_pid_step_matches_runtime_pid(tmp_path, cutoff, per_joint):
    """A run of samples through saturation and back: volts, motor torque and state agree."""
    rng = np.random.default_rng(3)
    n = 300
    setpoints = np.repeat(rng.uniform(-1, 1, (6, 2)), n // 6, axis=0)
    q = np.cumsum(rng.normal(0, 0.02, (n, 2)), axis=0)
    kp, ki, kd = np.array([1.7, 2.3]), np.array([30.0, 64.5]), np.array([0.1, 0.003])
    if not per_joint:
        kp, ki, kd = kp[:1], ki[:1], kd[:1]  # one gain for both joints
    pid = PID(kp, ki, kd, dt=1e-3, derivative_cutoff=cutoff)
    ref_v, ref_u = [], []
    for k in range(n):
        ref_u.append(pid.motor_torque(setpoints[k], q[k]))
        ref_v.append(np.clip(ref_u[-1] * pid.ktt, -pid.v_limit, pid.v_limit))
    ref_v, ref_u = np.array(ref_v), np.array(ref_u)
    assert np.any(np.abs(ref_v) == 10.0) and np.any(np.abs(ref_v) < 10.0)  # saturation happens, and not always
    (tmp_path / "sp.bin").write_bytes(setpoints.tobytes())
    (tmp_path / "q.bin").write_bytes(q.tobytes())
    fc = "Inf" if cutoff is None else repr(cutoff)
    script = f"""
fid = fopen('sp.bin'); sp = fread(fid, [2, {n}], 'double'); fclose(fid);
fid = fopen('q.bin'); q = fread(fid, [2, {n}], 'double'); fclose(fid);
state = zeros(7, 1); V = zeros(2, {n}); U = zeros(2, {n});
for k = 1:{n}
  [v, state, u] = physical_pid_step(sp(:, k), q(:, k), state, {_vec(kp)}, {_vec(ki)}, {_vec(kd)}, 1e-3, 98.7745, 10, {fc});
  V(:, k) = v; U(:, k) = u;
end
fo = fopen('out.bin', 'w'); fwrite(fo, [V; U], 'double'); fwrite(fo, state, 'double'); fclose(fo);
"""
    run_octave(script, tmp_path)
    data = np.fromfile(tmp_path / "out.bin")
    got = data[: 4 * n].reshape(n, 4)
    np.testing.assert_allclose(got[:, :2], ref_v, rtol=RTOL, atol=1e-12)
    np.testing.assert_allclose(got[:, 2:], ref_u, rtol=RTOL, atol=1e-14)
    np.testing.assert_allclose(data[4 * n:4 * n + 2], pid.integral, rtol=RTOL, atol=1e-15)


@needs_octave
def test_computed_torque_matches_model_based(tmp_path):
    robot = Robot.default(backend="numpy", gravity=GRAVITY)
    P = robot.parameters
    rng = np.random.default_rng(11)
    states = consistent_states(robot, rng, 60)
    q, qd = states["q"], states["qd"]
    sp = q + rng.normal(0, 0.2, q.shape)
    kp, kd = np.array([1500.0, 1000.0]), np.array([80.0, 60.0])
    refl = P.gear_ratio**2 * P.rotor_inertia
    ctl = ModelBased(robot, kp, kd, mode="computed-torque", gear_ratio=P.gear_ratio,
                     torque_to_voltage=P.torque_to_voltage, v_limit=P.dac_range, rotor_inertia_reflected=refl)
    ref_tau = ctl.joint_torque(sp, q, qd)
    ref_v = ctl.volts(sp, q, qd)
    assert np.any(np.abs(ref_v) == P.dac_range) and np.any(np.abs(ref_v) < P.dac_range)
    p = _vec(plain_p(robot))
    lines = [f"p = {p};"]
    for k in range(len(q)):
        lines.append(f"[v, s, tau] = physical_computed_torque({_vec(sp[k])}, {_vec(q[k])}, "
                     f"{_vec(qd[k])}, [1500; 1000], [80; 60], p); printf('%.17g ', [v; tau]); printf('%d\\n', s);")
    rows = np.array([r.split() for r in run_octave("\n".join(lines) + "\n", tmp_path).strip().splitlines()], float)
    assert np.all(rows[:, 4] == 0)
    np.testing.assert_allclose(rows[:, :2], ref_v, rtol=RTOL, atol=1e-12)
    np.testing.assert_allclose(rows[:, 2:4], ref_tau, rtol=RTOL, atol=1e-14)


def _extended_demo_module():
    """A tiny module as derive/ may emit it with hoisted parameter terms: kernels take an
    extended "p" (21 + 2 entries), computed by an ``extended_parameters`` function."""
    import sympy as sp

    from fivebar.derive.codegen import compile_module
    from fivebar.derive.functions import P, Q, ArrayInput, FunctionSpec
    from fivebar.derive.symbols import PARAMETERS, a13, a13g, b, m13, psi11, psi21

    k1, k2 = sp.Symbol("k_a13b", real=True), sp.Symbol("k_m13a13g", real=True)
    ext = FunctionSpec("extended_parameters", "Plain parameters plus hoisted terms.", [P], [], [],
                       sp.Matrix([*PARAMETERS, a13 + b, m13 * a13g]), "23: p, then a13 + b, m13 a13g")
    pk = ArrayInput("p", tuple(PARAMETERS) + (k1, k2), "extended parameters")
    demo = FunctionSpec("demo", "A kernel on the extended vector.", [Q, pk], [], [],
                        sp.Matrix([k1 * sp.cos(psi11), k2 * sp.sin(psi21) + a13]), "2, m and kg*m")
    return compile_module([ext, demo]), (ext, demo)


def _render_demo(compiled):
    import sympy as sp

    from fivebar.derive.codegen import render
    from fivebar.derive.kinematics import STATUS
    from fivebar.derive.laws import LAWS, law_data
    from fivebar.derive.matlab import matlab_files

    params = load_description()
    common = {"laws": [law_data(law) for law in LAWS], "inputs_hash": "0" * 64, "inputs": [], "sympy_version": sp.__version__,
              "parameter_names": list(PARAMETER_ORDER), "default_parameters": [repr(v) for v in params.vector()],
              "default_source": "robots/quanser_2dof.toml", "status_codes": sorted(STATUS.items(), key=lambda kv: kv[1]),
              "n_params": len(PARAMETER_ORDER)}
    return matlab_files(compiled, "demo", common, render, params, 1e-4)


def test_printer_refuses_an_extended_vector_without_its_function():
    from fivebar.derive.matlab import matlab_function_data

    compiled, _ = _extended_demo_module()
    with pytest.raises(ValueError, match="extended_parameters"):
        matlab_function_data(compiled[1], "demo", {}, len(PARAMETER_ORDER), None)


@needs_octave
def test_kernels_on_an_extended_parameter_vector_take_the_plain_one(tmp_path):
    compiled, _ = _extended_demo_module()
    files = _render_demo(compiled)
    text = files["matlab/demo_demo.m"]
    assert text.startswith("function [out, status] = demo_demo(q, p)")
    assert "[pk, pk_status] = demo_extended_parameters(p);" in text
    folder = tmp_path / "m"
    folder.mkdir()
    for name, body in files.items():
        (folder / Path(name).name).write_text(body, encoding="utf-8")
    params = load_description()
    p = np.array(params.vector())
    q = np.array([0.7, -1.1])
    out = run_octave(f"addpath('{folder}');\n[o, s] = demo_demo({_vec(q)}, {_vec(p)}); printf('%.17g %.17g %d\\n', o, s);\n",
                     tmp_path)
    got = np.array(out.split(), float)
    a13, b, m13, a13g = params.a13, params.b, params.m13, params.a13g
    expected = [(a13 + b) * np.cos(q[0]), m13 * a13g * np.sin(q[1]) + a13]
    np.testing.assert_allclose(got[:2], expected, rtol=1e-15)
    assert got[2] == 0


@needs_octave
def test_block_example_reproduces_the_emulated_rig(tmp_path):
    """examples/matlab: the MATLAB Function block's PID (encoder counts in, volts out)
    driving the example plant (DAC, encoders, RK4) follows fivebar.runtime's Rig under
    the runtime's PID -- the same volts at every sample, the same trajectory."""
    from fivebar.runtime.experiment import run_on_rig
    from fivebar.runtime.rig import Rig
    from fivebar.runtime.tuning import TABLE13_GAINS

    examples = ROOT / "examples" / "matlab"
    csv = tmp_path / "pid_step.csv"
    robot = Robot.default(backend="numpy")
    P = robot.parameters
    run_octave(f"addpath('{examples}');\ncd('{examples}');\nout_csv = '{csv}';\nn = 250;\n"
               f"viscous = {_vec(np.asarray(P.viscous))};\nsimulate_pid_step\n", tmp_path)
    sim = np.loadtxt(csv, delimiter=",")
    rig = Rig(robot, viscous=P.viscous, coulomb=0.0, stiction=0.0)
    traj = run_on_rig(rig, PID(*TABLE13_GAINS, dt=1.0 / P.sample_rate), np.radians([133.4, 41.7]), 0.25)
    assert np.any(np.abs(traj.u) >= 9.99)  # the move saturates the DAC: anti-windup matters
    np.testing.assert_allclose(sim[:, 0], traj.t, atol=1e-12)
    np.testing.assert_allclose(sim[:, 3:5], traj.u, atol=1e-9)
    np.testing.assert_allclose(sim[:, 1:3], traj.q, atol=1e-9)


@needs_octave
def test_docs_matlab_blocks_run(tmp_path):
    """docs/matlab.md: its ```matlab blocks run as printed, from the repository root."""
    text = (ROOT / "docs" / "matlab.md").read_text(encoding="utf-8")
    blocks = re.findall(r"^```matlab\n(.*?)^```", text, flags=re.S | re.M)
    assert len(blocks) >= 2
    checks = ("printf('x %.15g %.15g\\n', x); printf('status %d\\n', status);\n"
              "printf('qdd %d\\n', all(isfinite(qdd)) && numel(qdd) == 2);\n")
    out = run_octave(f"cd('{ROOT}');\n" + blocks[0] + checks + "\n".join(blocks[1:]), tmp_path)
    x = [float(v) for v in re.search(r"^x (\S+) (\S+)$", out, re.M).groups()]
    np.testing.assert_allclose(x, [0.05, 0.17], atol=1e-12)
    assert "status 1\n" in out and "qdd 1\n" in out
    assert re.search(r"final error \[deg\]: \S+ \S+", out)


@needs_octave
def test_non_finite_input_is_refused_never_nan(tmp_path):
    p = _vec(plain_p(Robot.default(backend="numpy")))
    script = f"""
p = {p};
[o, s] = physical_forward_dynamics([NaN; 1], [0; 0], [0; 0], p); printf('fd %d %g\\n', s, max(abs(o)));
q = physical_inverse_kinematics([0.05; 0.17], p); q = q(1:2);
[o, s] = physical_reduced_gravity(q, [p(1:19); Inf; 0]); printf('g %d %g\\n', s, max(abs(o)));
[v, s] = physical_computed_torque([NaN; 0], q, [0; 0], 100, 10, p); printf('ct %d %g\\n', s, max(abs(v)));
try
  physical_tool_position([Inf; 0], p);
catch err
  printf('raised %s\\n', err.identifier);
end
try
  physical_pid_step([NaN; 0], q, zeros(7, 1), 1, 1, 0.1);
catch err
  printf('raised %s\\n', err.identifier);
end
"""
    out = run_octave(script, tmp_path)
    assert "fd 4 0\n" in out and "g 4 0\n" in out and "ct 4 0\n" in out
    assert out.count("raised fivebar:nonfinite") == 2
