"""Stroke ordering (k-d tree nearest neighbour + 2-opt): every stroke drawn once, travel
against brute-force optima and known layouts, joins within the tolerance."""
import itertools

import numpy as np
import pytest

from fivebar.runtime.drawing.order import apply_order, plan_order, travel_length


def _random_segments(n, seed):
    rng = np.random.default_rng(seed)
    a = rng.uniform(0, 10, (n, 2))
    return [(np.array([p, p + rng.uniform(-1, 1, 2)]), False) for p in a]


def _optimal_travel(strokes, start):
    """Brute force over orders and orientations (small n)."""
    best = np.inf
    n = len(strokes)
    for perm in itertools.permutations(range(n)):
        for flips in itertools.product((False, True), repeat=n):
            seq = [strokes[k][0][::-1] if f else strokes[k][0] for k, f in zip(perm, flips)]
            best = min(best, travel_length(seq, start))
    return best


def _as_set(strokes):
    """Each stroke as a direction-free frozenset of rounded end points."""
    return sorted(tuple(sorted(map(tuple, np.round(s[[0, -1]], 9).tolist()))) for s in strokes)


@pytest.mark.parametrize("seed", range(4))
def test_every_stroke_once_and_near_the_optimum(seed):
    strokes = _random_segments(5, seed)
    start = (0.0, 0.0)
    steps, stats = plan_order(strokes, start=start, join_tol=1e-12, two_opt_evaluations=10**6)
    out = apply_order(strokes, steps, 1e-12)
    assert sorted(st.index for st in steps) == list(range(5))
    assert _as_set(out) == _as_set([s for s, _ in strokes])
    assert stats["travel"] == pytest.approx(travel_length(out, start), rel=1e-12)
    assert stats["travel"] <= stats["travel_nearest_neighbour"] + 1e-12
    opt = _optimal_travel(strokes, start)
    assert stats["travel"] <= 1.3 * opt + 1e-9


def test_shuffled_collinear_segments_are_drawn_in_a_row():
    # Segments [2k, 2k+1] on the x axis, shuffled and half of them reversed: the optimum
    # from (-1, 0) is left to right, travel = 1 (to the first) + 19 gaps of 1.
    rng = np.random.default_rng(0)
    segs = [np.array([[2.0 * k, 0.0], [2.0 * k + 1, 0.0]]) for k in range(20)]
    segs = [s[::-1] if rng.random() < 0.5 else s for s in segs]
    order = rng.permutation(20)
    strokes = [(segs[k], False) for k in order]
    steps, stats = plan_order(strokes, start=(-1.0, 0.0), join_tol=1e-9)
    assert stats["travel_file_order"] > 50
    assert stats["travel"] == pytest.approx(20.0)
    out = apply_order(strokes, steps, 1e-9)
    assert [s[0, 0] for s in out] == [2.0 * k for k in range(20)]


def test_two_opt_improves_on_nearest_neighbour():
    strokes = _random_segments(400, 7)
    _, nn = plan_order(strokes, start=(0, 0), two_opt_evaluations=0)
    _, opt = plan_order(strokes, start=(0, 0), two_opt_evaluations=10**6)
    assert nn["travel"] == pytest.approx(nn["travel_nearest_neighbour"])
    assert opt["travel"] < 0.97 * nn["travel"]
    assert opt["travel_file_order"] > 2 * opt["travel"]


def test_ends_within_the_tolerance_are_joined_and_closed_strokes_rotate():
    tol = 1e-3
    a = np.array([[0, 0], [1, 0]], float)
    b = np.array([[1 + 0.5 * tol, 0], [1, 1]], float)          # starts within tol of a's end
    c = np.array([[5, 5], [6, 5], [6, 6], [5, 6], [5, 5]], float)  # closed; nearest vertex to b's end... (5, 5)
    steps, stats = plan_order([(b, False), (c, True), (a, False)], start=(0, 0), join_tol=tol)
    out = apply_order([(b, False), (c, True), (a, False)], steps, tol)
    assert stats["strokes_in"] == 3 and stats["strokes"] == 2
    np.testing.assert_allclose(out[0], np.concatenate([a, b[1:]]))
    np.testing.assert_allclose(out[1][0], out[1][-1])
    assert len(out[1]) == 5


def test_the_order_is_the_same_every_run_and_bounded_by_work():
    # A bound that stops the 2-opt mid-pass: the order is then decided by the work done,
    # not by the wall clock -- two plans of the same strokes are identical, and a larger
    # bound (more work) never gives a longer travel.
    strokes = _random_segments(1200, 3)
    small = 8_000
    a_steps, a = plan_order(strokes, start=(0, 0), two_opt_evaluations=small)
    b_steps, b = plan_order(strokes, start=(0, 0), two_opt_evaluations=small)
    assert a_steps == b_steps
    assert a["two_opt_evaluations"] >= small and not a["two_opt_converged"]
    assert a["two_opt_evaluations"] < small + 40          # stops at the first check past the bound
    _, full = plan_order(strokes, start=(0, 0), two_opt_evaluations=10**7)
    assert full["two_opt_converged"] and full["travel"] < a["travel"] <= a["travel_nearest_neighbour"]
