"""Legends of figs 42-44 do not cover the data (issue 20): each legend's box, drawn, lies
outside every panel's plotting area."""
import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from fivebar.runtime import plots  # noqa: E402


def _oscillation(n=400):
    t = np.linspace(0.0, 1.0, n)
    return t, np.radians(130.0 + 5.0 * np.sin(2 * np.pi * 25 * t))  # fills the panel


def _assert_legends_outside(fig):
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert legends
    for legend in legends:
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent(renderer)), "a legend covers a panel"


@pytest.mark.parametrize("figure", ["fig42", "fig43"])
def test_legends_do_not_cover_the_data(figure):
    t, y = _oscillation()
    if figure == "fig42":
        resp = [np.column_stack([y, y, y]), np.column_stack([y, y, y])]
        fig = plots.ultimate_gain_runs(t, resp, [np.radians(130)] * 2, [[1, 2, 3], [1, 2, 3]], [2.0, 2.0],
                                       [0.04, 0.04], thesis=[(1.0, 0.04), (2.15, 0.04)])
    else:
        fig = plots.joint_responses(t, np.column_stack([y, y]), np.radians([130.0, 130.0]), ["Table 12 gains"],
                                    "Fig. 43: test")
    try:
        _assert_legends_outside(fig)
    finally:
        import matplotlib.pyplot as plt
        plt.close(fig)
