"""The generated full-coordinate module: its MATLAB files against NumPy (GNU Octave), the
stamps, the two kernel families (q~ and cos/sin) against each other, and the per-chain
block structure the Schur complement relies on."""
import numpy as np
import pytest

from fivebar.derive.dynamics import VARIANTS
from fivebar.runtime import Robot
from fivebar.runtime.description import PARAMETER_ORDER
from fivebar.runtime.fullcoord import fullcoord_module, parameters_of
from fivebar.runtime.provenance import inputs_hash
from test_matlab import MATLAB_DIR, needs_octave, run_octave

FUNCTIONS = ("dynamics", "constraints", "project", "measures", "settle", "dynamics_cs", "settle_cs",
             "extended_parameters")


def _states(robot, n, seed):
    rng = np.random.default_rng(seed)
    q = np.radians([120.0, 60.0]) + rng.uniform(-0.3, 0.3, (n, 2))
    qt = robot.full_coordinates(q)
    qtd = np.einsum("kij,kj->ki", robot.gamma(q), rng.uniform(-2, 2, (n, 2)))
    qt = qt + rng.normal(0, 1e-6, qt.shape)  # off the manifold a little: the projections have work
    qtd = qtd + rng.normal(0, 1e-4, qtd.shape)
    return qt, qtd, rng.uniform(-0.1, 0.1, (n, 2))


def test_files_are_stamped_and_complete():
    digest = inputs_hash()
    for variant in VARIANTS:
        for name in FUNCTIONS:
            text = (MATLAB_DIR / f"{variant}_fullcoord_{name}.m").read_text(encoding="utf-8")
            assert text.startswith(f"function [out, status] = {variant}_fullcoord_{name}(")
            assert f"Inputs hash: {digest}" in text


@pytest.mark.parametrize("variant", VARIANTS)
def test_cs_kernels_are_the_angle_kernels(variant):
    robot = Robot.default(backend="numpy", model=variant, gravity=(0.0, -9.81))
    fc, pk = fullcoord_module(variant), parameters_of(robot)
    qt, qtd, tau = _states(robot, 50, 3)
    cs = np.stack([f(qt[:, j]) for j in range(4) for f in (np.cos, np.sin)], axis=-1)
    for a, b in ((fc.dynamics(qt, qtd, tau, pk, 2.0, 3.0), fc.dynamics_cs(cs, qtd, tau, np.zeros(2), pk, 2.0, 3.0)),
                 (fc.settle(qt, qtd, pk), fc.settle_cs(cs, qt, qtd, pk))):
        assert not a[1].any() and not b[1].any()
        np.testing.assert_allclose(a[0], b[0], rtol=1e-12, atol=1e-12)
    # settle is project, then measures at the projected rate.
    s, _ = fc.settle(qt, qtd, pk)
    p, _ = fc.project(qt, qtd, pk)
    m, _ = fc.measures(qt, p[:, 4:8], pk)
    np.testing.assert_allclose(s[:, :8], p[:, :8], rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(s[:, 8:], m, rtol=1e-12, atol=1e-15)
    assert np.max(np.abs(s[:, 15:17])) < 1e-14 < np.max(np.abs(p[:, 10:12]))  # the projection did its job


def test_baumgarte_terms_pull_towards_the_manifold():
    robot = Robot.default(backend="numpy")
    fc, pk = fullcoord_module("physical"), parameters_of(robot)
    qt, qtd, tau = _states(robot, 20, 5)
    out0, _ = fc.dynamics(qt, qtd, tau, pk, 0.0, 0.0)
    out1, _ = fc.dynamics(qt, qtd, tau, pk, 10.0, 100.0)
    c, _ = fc.constraints(qt, pk)
    A = c[:, 2:].reshape(-1, 2, 4)
    # A q~'' changes by exactly -2 alpha A q~' - beta^2 Phi.
    diff = np.einsum("kij,kj->ki", A, out1[:, :4] - out0[:, :4])
    want = -2 * 10.0 * np.einsum("kij,kj->ki", A, qtd) - 100.0 ** 2 * c[:, :2]
    np.testing.assert_allclose(diff, want, atol=1e-9)


@needs_octave
def test_octave_reproduces_numpy(tmp_path):
    robot = Robot.default(backend="numpy", gravity=(0.0, -9.81))
    fc, pk = fullcoord_module("physical"), parameters_of(robot)
    qt, qtd, tau = _states(robot, 6, 11)
    p = np.array(robot.parameters.vector(PARAMETER_ORDER))
    lines = [f"p = [{'; '.join(repr(float(v)) for v in p)}];"]
    for k in range(len(qt)):
        vec = lambda a: "[" + "; ".join(repr(float(v)) for v in a) + "]"  # noqa: E731
        lines += [f"[o, s] = physical_fullcoord_dynamics({vec(qt[k])}, {vec(qtd[k])}, {vec(tau[k])}, p, 0.5, 2);",
                  "printf('D %d %s\\n', s, sprintf('%.17g ', o));",
                  f"[o, s] = physical_fullcoord_project({vec(qt[k])}, {vec(qtd[k])}, p);",
                  "printf('P %d %s\\n', s, sprintf('%.17g ', o));"]
    out = run_octave("\n".join(lines) + "\n", tmp_path)
    got = {"D": [], "P": []}
    for line in out.splitlines():
        tag, status, *values = line.split()
        assert status == "0"
        got[tag].append([float(v) for v in values])
    ref_d, _ = fc.dynamics(qt, qtd, tau, pk, 0.5, 2.0)
    ref_p, _ = fc.project(qt, qtd, pk)
    np.testing.assert_allclose(np.array(got["D"]), ref_d, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(np.array(got["P"]), ref_p, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("variant", VARIANTS)
def test_the_chains_are_coupled_only_through_the_constraint(variant):
    # M~ is block-diagonal per chain ([psi11, psi12] and [psi21, psi22]): what the generated
    # Schur complement inverts block by block.
    robot = Robot.default(backend="numpy", model=variant)
    qt, _, _ = _states(robot, 30, 8)
    M = robot.full_inertia(qt)
    assert np.max(np.abs(M[:, [0, 0, 2, 2], [1, 3, 1, 3]])) == 0.0
    assert np.min(np.abs(M[:, [0, 1], [2, 3]])) > 0.0
