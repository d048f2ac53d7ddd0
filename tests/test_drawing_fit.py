"""The fit checked independently: link geometry from the joint angles, segments not only vertices."""
import numpy as np
import pytest

from fivebar.runtime import Robot
from fivebar.runtime.drawing.dxf import DrawingError
from fivebar.runtime.drawing.fit import DEFAULT_CONDITIONING, check_placement, densify, fit_drawing


@pytest.fixture(scope="module")
def robot():
    return Robot.default()


def _geometry_sines(robot, q):
    """|sin| of the three singular angles from the link vectors (cross products), not psi12/psi22."""
    P = robot.parameters
    qt = robot.full_coordinates(q)
    e1 = np.stack([P.a11 + P.a12 * np.cos(qt[:, 0]), P.a12 * np.sin(qt[:, 0])], -1)
    e2 = np.stack([P.a21 + P.a22 * np.cos(qt[:, 1]), P.a22 * np.sin(qt[:, 1])], -1)
    tool = robot.tool_position(q)
    c = e1 + (tool - e1) * P.a13 / (P.a13 + P.b)
    u12 = (e1 - [P.a11, 0]) / P.a12
    u13 = (c - e1) / np.linalg.norm(c - e1, axis=1)[:, None]
    u22 = (e2 - [P.a21, 0]) / P.a22
    u23 = (c - e2) / np.linalg.norm(c - e2, axis=1)[:, None]
    cross = lambda a, b: np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0])  # noqa: E731
    np.testing.assert_allclose(np.linalg.norm(c - e2, axis=1), P.a23, atol=1e-9)  # the loop closes
    return cross(u12, u13), cross(u22, u23), cross(u13, u23)


def test_whole_circle_path_usable_at_the_fit(robot):
    th = np.linspace(0, 2 * np.pi, 73)
    circle = np.stack([np.cos(th), np.sin(th)], -1) * 7.0
    tr, info = fit_drawing(robot, circle)
    placed = tr.apply(circle)
    dense = densify(placed, 1e-4)          # along the chords, every 0.1 mm
    q = robot.inverse_kinematics(dense)
    np.testing.assert_allclose(robot.tool_position(q), dense, atol=1e-9)
    for s in _geometry_sines(robot, q):
        assert s.min() >= DEFAULT_CONDITIONING - 1e-9
    # Largest: 5 % larger about the same centre is refused (and the error names the largest scale).
    with pytest.raises(DrawingError, match="largest scale that fits"):
        fit_drawing(robot, circle, scale=tr.scale * 1.05)
    # A smaller requested scale is honoured exactly.
    tr2, _ = fit_drawing(robot, circle, scale=tr.scale * 0.5)
    assert tr2.scale == pytest.approx(tr.scale * 0.5)


def test_segments_are_checked_not_only_vertices(robot):
    # Without joint ranges (not even the board's assumed stops) the workspace is a ring about the base.
    import dataclasses
    robot = Robot(dataclasses.replace(robot.parameters, joint_limits=((-7.0, 7.0), (-7.0, 7.0))), backend=robot.backend)
    # Two usable points whose straight segment crosses the unusable region about the base.
    a, b = np.array([-0.10, 0.12]), np.array([0.12, -0.04])
    assert check_placement(robot, a[None], spacing=1e-3)[0]
    assert check_placement(robot, b[None], spacing=1e-3)[0]
    ok, reasons = check_placement(robot, np.stack([a, b]), spacing=1e-3)
    assert not ok and reasons


def test_transform_contract(robot):
    sq = np.array([[0, 0], [10, 0], [10, 5], [0, 5], [0, 0]], float)
    tr, _ = fit_drawing(robot, sq, rotation=0.3)
    c, s = np.cos(0.3), np.sin(0.3)
    expect = tr.scale * sq @ np.array([[c, -s], [s, c]]).T + np.array(tr.offset_m)
    np.testing.assert_allclose(tr.apply(sq), expect)
    assert set(tr.as_dict()) == {"scale", "rotation_rad", "offset_m"}


def test_joint_limits_shrink_the_fit(robot):
    th = np.linspace(0, 2 * np.pi, 73)
    circle = np.stack([np.cos(th), np.sin(th)], -1)
    free, _ = fit_drawing(robot, circle)
    q0 = robot.parameters.calibration_pose
    limits = ((q0[0] - 0.4, q0[0] + 0.4), (q0[1] - 0.4, q0[1] + 0.4))
    tight, _ = fit_drawing(robot, circle, joint_limits=limits)
    assert tight.scale < free.scale
    q = robot.inverse_kinematics(densify(tight.apply(circle), 2e-4))
    for j in range(2):
        assert np.all((q[:, j] >= limits[j][0]) & (q[:, j] <= limits[j][1]))


def test_auto_rotation_is_at_least_as_large(robot):
    bar = np.array([[0, 0], [30, 0], [30, 2], [0, 2], [0, 0]], float)
    fixed, _ = fit_drawing(robot, bar, rotation=0.0)
    auto, _ = fit_drawing(robot, bar, rotation="auto")
    assert auto.scale >= 0.99 * fixed.scale
    q = robot.inverse_kinematics(densify(auto.apply(bar), 2e-4))   # and usable along the whole path
    assert np.all(np.isfinite(q))


def test_best_rotation_keeps_farthest_from_the_singularities(robot):
    # A tall frame: of the four right-angle rotations the chosen one is within 5 % of the
    # largest fit, and its placed path keeps at least as far from the singularities (the
    # three sines from the link geometry) as every other candidate of that size.
    tall = np.array([[0, 0], [30, 0], [30, 100], [0, 100], [0, 0]], float)
    best, _ = fit_drawing(robot, tall, rotation="best")
    fits = {k: fit_drawing(robot, tall, rotation=k * np.pi / 2)[0] for k in range(4)}
    s_top = max(t.scale for t in fits.values())
    assert best.scale >= 0.95 * s_top * 0.99

    def margin(tr):
        q = robot.inverse_kinematics(densify(tr.apply(tall), 1e-3))
        return min(s.min() for s in _geometry_sines(robot, q))

    k_best = int(round(best.rotation_rad / (np.pi / 2))) % 4
    rivals = [k for k, t in fits.items() if t.scale >= 0.95 * s_top and k != k_best]
    assert k_best != 0                                          # turned: upright is more than 5 % smaller
    assert all(margin(fits[k_best]) >= margin(fits[k]) - 0.07 for k in rivals)   # (upright preferred by 0.05)
    # A square stays upright (no rotation is clearly better).
    sq, _ = fit_drawing(robot, np.array([[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]], float), rotation="best")
    assert sq.rotation_rad == 0.0


def test_feasible_offsets_by_fft_match_brute_force():
    from fivebar.runtime.drawing.fit import _feasible_offsets
    rng = np.random.default_rng(3)
    ok = rng.random((40, 50)) > 0.03
    cells = np.unique(rng.integers(-4, 6, (60, 2)), axis=0)        # many cells: the FFT path
    acc, (dr, dc) = _feasible_offsets(ok, cells)
    brute = np.zeros_like(acc)
    for a in range(acc.shape[0]):
        for b in range(acc.shape[1]):
            r, c = cells[:, 0] + a + dr, cells[:, 1] + b + dc
            brute[a, b] = ok[r, c].all()
    assert brute.any() and np.array_equal(acc, brute)
