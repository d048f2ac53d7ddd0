"""The generated base regressor (generated/<variant>_regressor.*, derive/regressor.py).

- Y(q, q', q'') @ base_parameters() equals M q'' + C q' + G from the model functions
  (an independent path: the staged reduction of the rigid-body model), both variants,
  with and without gravity, for perturbed descriptions, NumPy and C, any batch shape;
- the number of base parameters equals the numerical rank (SVD, 1e-10) of the *standard*
  regressor (every link's m, mx, my, zz[, ir]) stacked over random consistent states, and
  the base columns alone have that rank;
- the energy written with first moments reproduces the full model of derive/dynamics.py;
- MATLAB/Octave equals NumPy to 1e-12; typed errors as every model function.
"""
from __future__ import annotations

import dataclasses
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from fivebar.runtime import NonFiniteError, Robot, SingularityError

ROOT = Path(__file__).resolve().parent.parent
VARIANTS = ("physical", "thesis")
GRAVITIES = (None, (2.5, -9.5))


def states(robot, rng, n):
    x = rng.uniform([-0.05, 0.12], [0.08, 0.2], (4 * n, 2))
    q = robot.inverse_kinematics(x, masked=True)
    q = np.ma.getdata(q)[~np.ma.getmaskarray(q)[:, 0]][:n]
    assert len(q) == n
    return q, rng.uniform(-4, 4, q.shape), rng.uniform(-40, 40, q.shape)


def perturbed(params, rng):
    """The description with every mass, centre of mass and inertia changed by up to 50 %."""
    change = {}
    for link in ("12", "13", "22", "23"):
        change[f"m{link}"] = getattr(params, f"m{link}") * rng.uniform(0.5, 1.5)
        change[f"a{link}g"] = getattr(params, f"a{link}") * rng.uniform(0.1, 0.9)
        change[f"I{link}"] = getattr(params, f"I{link}") * rng.uniform(0.5, 1.5)
    return dataclasses.replace(params, **change)


def inverse_dynamics(robot, q, qd, qdd):
    M, C, G = robot.reduced_inertia(q), robot.reduced_coriolis(q, qd), robot.reduced_gravity(q)
    return np.einsum("...ij,...j->...i", M, qdd) + np.einsum("...ij,...j->...i", C, qd) + G


@pytest.mark.parametrize("model", VARIANTS)
@pytest.mark.parametrize("gravity", GRAVITIES)
@pytest.mark.parametrize("backend", ("c", "numpy"))
def test_regressor_times_base_parameters_is_the_inverse_dynamics(model, gravity, backend, rng):
    base = Robot.default(backend=backend, model=model, gravity=gravity)
    for trial in range(3):
        params = base.parameters if trial == 0 else perturbed(base.parameters, rng)
        robot = Robot(params, backend=backend, model=model)
        q, qd, qdd = states(robot, rng, 300)
        Y = robot.regressor(q, qd, qdd)
        assert Y.shape == (300, 2, len(robot.base_parameter_names))
        tau = inverse_dynamics(robot, q, qd, qdd)
        err = np.abs(Y @ robot.base_parameters() - tau).max() / np.abs(tau).max()
        assert err < 1e-12, (trial, err)
    # Any batch shape; a single state.
    Yb = robot.regressor(q.reshape(3, 100, 2), qd.reshape(3, 100, 2), qdd.reshape(3, 100, 2))
    np.testing.assert_allclose(Yb.reshape(Y.shape), Y, rtol=0, atol=1e-15 * np.abs(Y).max())
    np.testing.assert_allclose(robot.regressor(list(q[7]), list(qd[7]), list(qdd[7])), Y[7], rtol=1e-14, atol=0)


def test_c_and_numpy_regressors_agree(rng):
    for model in VARIANTS:
        rc = Robot.default(backend="c", model=model, gravity=(1.0, -9.81))
        rn = Robot.default(backend="numpy", model=model, gravity=(1.0, -9.81))
        q, qd, qdd = states(rc, rng, 200)
        a, b = rc.regressor(q, qd, qdd), rn.regressor(q, qd, qdd)
        assert np.abs(a - b).max() <= 1e-13 * np.abs(b).max()


def _standard_regressor(model, robot, q, qd, qdd):
    """gamma^T dtau~/dpi over every standard parameter, from derive (SymPy, lambdified)."""
    import sympy as sp

    from fivebar.derive.regressor import ACCELERATIONS, full_torque, standard_parameters
    from fivebar.derive.symbols import FULL, FULL_RATES, PARAMETERS
    pis = [s.symbol for s in standard_parameters(model)]
    Yfull = full_torque(model).jacobian(sp.Matrix(pis))
    fn = sp.lambdify([FULL, FULL_RATES, ACCELERATIONS, PARAMETERS], Yfull, "numpy")
    qt = robot.full_coordinates(q)
    gamma = robot.gamma(q)
    qtd = np.einsum("nij,nj->ni", gamma, qd)
    qtdd = np.einsum("nij,nj->ni", gamma, qdd) + robot.gamma_dot_qd(q, qd)
    p = robot.parameters.vector()
    out = np.empty((len(q), 2, len(pis)))
    for k in range(len(q)):
        yf = np.array(fn(qt[k], qtd[k], qtdd[k], p), dtype=float)
        out[k] = gamma[k].T @ yf
    return out, [s.name for s in standard_parameters(model)]


@pytest.mark.parametrize("model", VARIANTS)
@pytest.mark.parametrize("gravity", GRAVITIES)
def test_base_parameter_count_is_the_numerical_rank(model, gravity, rng):
    robot = Robot.default(backend="c", model=model, gravity=gravity)
    q, qd, qdd = states(robot, rng, 150)
    Ys, names = _standard_regressor(model, robot, q, qd, qdd)
    A = Ys.reshape(-1, Ys.shape[-1])
    norms = np.linalg.norm(A, axis=0)
    A = A[:, norms > 1e-14 * norms.max()]  # the masses of the proximal links have no column at all
    s = np.linalg.svd(A / np.linalg.norm(A, axis=0), compute_uv=False)
    rank = int(np.sum(s > 1e-10 * s[0]))
    nb = len(robot.base_parameter_names)
    assert rank == nb, (rank, nb, s)
    Yb = robot.regressor(q, qd, qdd).reshape(-1, nb)
    sb = np.linalg.svd(Yb / np.linalg.norm(Yb, axis=0), compute_uv=False)
    assert sb[-1] > 1e-6 * sb[0]
    # The standard regressor times the standard parameters is the same torque.
    from fivebar.derive.regressor import description_values, standard_parameters
    from fivebar.derive.symbols import PARAMETERS
    subs = dict(zip(PARAMETERS, robot.parameters.vector()))
    pi = np.array([float(description_values(model)[s.symbol].xreplace(subs)) for s in standard_parameters(model)])
    tau = inverse_dynamics(robot, q, qd, qdd)
    assert np.abs(Ys @ pi - tau).max() < 1e-12 * np.abs(tau).max()


def test_first_moment_energy_is_the_full_model(rng):
    """derive/regressor.py's tau~ (first moments) against derive/dynamics.py's M~, C~, G~."""
    import sympy as sp

    from fivebar.derive.dynamics import full_model
    from fivebar.derive.regressor import ACCELERATIONS, description_values, full_torque
    from fivebar.derive.symbols import FULL, FULL_RATES, PARAMETERS
    for model in VARIANTS:
        fm = full_model(model)
        ref = fm.inertia * sp.Matrix(ACCELERATIONS) + fm.coriolis * sp.Matrix(FULL_RATES) + fm.gravity
        mine = full_torque(model).xreplace(description_values(model))
        f_ref = sp.lambdify([FULL, FULL_RATES, ACCELERATIONS, PARAMETERS], ref, "numpy")
        f_mine = sp.lambdify([FULL, FULL_RATES, ACCELERATIONS, PARAMETERS], mine, "numpy")
        p = Robot.default(backend="numpy", gravity=(3.0, -9.0)).parameters.vector()
        for _ in range(20):
            args = (rng.uniform(-3, 3, 4), rng.uniform(-3, 3, 4), rng.uniform(-30, 30, 4), p)
            a, b = np.array(f_mine(*args), float), np.array(f_ref(*args), float)
            assert np.abs(a - b).max() < 1e-13 * np.abs(b).max()


def test_base_parameter_names_and_expressions():
    horizontal = Robot.default(backend="numpy")
    vertical = Robot.default(backend="numpy", gravity=(0.0, -9.81))
    assert horizontal.base_parameter_names == ("zz12R", "mx13R", "my13", "zz13R", "zz22R", "my23", "zz23R")
    assert len(vertical.base_parameter_names) == 11
    info = {b.name: b for b in vertical.base_parameter_info()}
    # zz12R: the proximal link's inertia about its joint, the distal mass at the elbow, and
    # the closure's share of link 23's first moment.
    assert info["zz12R"].in_description.replace(" ", "") == "I12+a12**2*m13+a12**2*a23g*m23/a23+a12g**2*m12"
    assert info["zz12R"].unit == "kg*m^2" and not info["zz12R"].gravity_only and info["mx12R"].gravity_only
    beta = dict(zip(vertical.base_parameter_names, vertical.base_parameters()))
    P = vertical.parameters
    assert beta["zz12R"] == pytest.approx(P.I12 + P.a12g**2 * P.m12 + P.a12**2 * P.m13 + P.a12**2 * P.a23g * P.m23 / P.a23,
                                          rel=1e-14)
    assert beta["my13"] == 0.0 and beta["my23"] == 0.0


def test_regressor_errors_are_typed(robot):
    q, qd = robot.parameters.calibration_pose, [0.0, 0.0]
    with pytest.raises(ValueError, match="qdd must have shape"):
        robot.regressor(q, qd, [0.0])
    with pytest.raises(ValueError, match="qdd must be finite"):
        robot.regressor(q, qd, [np.nan, 0.0])
    # Within singular_tol of the parallel singularity: refused as by the model functions.
    strict = Robot(robot.parameters, backend=robot.backend, singular_tol=0.999)
    with pytest.raises(SingularityError):
        strict.regressor(q, qd, [0.0, 0.0])
    with pytest.raises(NonFiniteError):
        robot.regressor(q, [1e200, 1e200], [0.0, 0.0])


OCTAVE = shutil.which("octave-cli") or shutil.which("octave")


@pytest.mark.skipif(OCTAVE is None, reason="GNU Octave is not installed (Debian/Ubuntu: apt-get install octave)")
def test_octave_regressor_equals_numpy(tmp_path, rng):
    lines = [f"addpath('{ROOT / 'generated' / 'matlab'}');", "fid = fopen('out.bin', 'w');"]
    expected = []
    for model in VARIANTS:
        robot = Robot.default(backend="numpy", model=model, gravity=(2.5, -9.5))
        q, qd, qdd = states(robot, rng, 60)
        p = robot.parameters.vector()
        full = robot._identification().regressor(q, qd, qdd, robot._id_pk, float(robot.assembly), robot.singular_tol)[0]
        expected.append(full.reshape(len(q), -1))
        expected.append(robot._identification().base_values(robot._id_pk)[None, :])
        pv = "[" + "; ".join(repr(v) for v in p) + "]"
        for k in range(len(q)):
            args = ", ".join("[" + "; ".join(repr(float(v)) for v in a[k]) + "]" for a in (q, qd, qdd))
            lines.append(f"y = {model}_regressor({args}, {pv}); fwrite(fid, reshape(y.', [], 1), 'double');")
        lines.append(f"b = {model}_base_parameters({pv}); fwrite(fid, b, 'double');")
    lines.append("fclose(fid);")
    (tmp_path / "driver.m").write_text("\n".join(lines) + "\n", encoding="utf-8")
    proc = subprocess.run([OCTAVE, "--no-gui", "--no-window-system", "--quiet", "--norc", "driver.m"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    got = np.fromfile(tmp_path / "out.bin", dtype=np.float64)
    want = np.concatenate([e.ravel() for e in expected])
    assert got.shape == want.shape
    scale = np.maximum(np.abs(want), 1e-300)
    big = np.abs(want) > 1e-9 * np.abs(want).max()
    assert np.max(np.abs(got - want)[big] / scale[big]) < 1e-12
    assert np.max(np.abs(got - want)) < 1e-12 * np.abs(want).max()
