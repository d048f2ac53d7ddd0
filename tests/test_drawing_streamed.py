"""``fivebar draw`` on the streamed plan and the file-backed trace (the default) against the
whole plan in memory (``streamed=False``): the same summary, trace.csv and --resume, bit for
bit; and numpy's pairwise sum reproduced over a file."""
import json
import warnings

import numpy as np
import pytest

pytest.importorskip("ezdxf")

from fivebar.runtime import Robot, quarc  # noqa: E402
from fivebar.runtime.drawing import draw  # noqa: E402
from fivebar.runtime.drawing.api import DrawingRunError  # noqa: E402
from fivebar.runtime.drawing.dxf import DrawingWarning  # noqa: E402
from fivebar.runtime.drawing.streamed import pairwise_sum  # noqa: E402
from test_drawing_run import _Recorder  # noqa: E402

HOUSE = "examples/drawings/house.dxf"
#: Keys that differ between runs by nature (wall clock).
WALL = ("wall_time_s",)


def _run(out, streamed, hil_module=quarc, **kw):
    """The house drawn on the emulated board in lockstep (the default "auto" timing runs the
    plant on the wall clock until the task starts: two runs differ under load)."""
    robot = Robot.default()
    quarc.configure(robot=robot, timing="lockstep")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DrawingWarning)
        return draw(HOUSE, out=out, robot=robot, gif=False, streamed=streamed, speed=0.05, hil_module=hil_module, **kw)


def _summary(out):
    s = json.loads((out / "summary.json").read_text())
    for k in WALL:
        s.pop(k)
    s["ordering"].pop("wall_s"), s["ordering"].pop("two_opt_s")
    return s


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    root = tmp_path_factory.mktemp("house")
    return [(_run(root / name, streamed), root / name) for name, streamed in (("whole", False), ("streamed", True))]


def test_streamed_draw_writes_the_whole_plans_outputs_bit_for_bit(both):
    (whole, wout), (st, sout) = both
    assert (wout / "trace.csv").read_bytes() == (sout / "trace.csv").read_bytes()
    sw, ss = _summary(wout), _summary(sout)
    assert ss == sw, {k: (sw[k], ss.get(k)) for k in sw if sw[k] != ss.get(k)}
    assert ss["max_tracking_error_mm"] > 0 and ss["samples"] > 1000
    np.testing.assert_array_equal(np.asarray(st.errors), whole.errors)
    np.testing.assert_array_equal(np.asarray(st.traced_xy), whole.traced_xy)
    np.testing.assert_array_equal(np.asarray(st.plan.xy), whole.plan.xy)
    np.testing.assert_array_equal(np.asarray(st.plan.stroke), whole.plan.stroke)
    assert (sout / "drawing.png").stat().st_size > 0 and (sout / "strokes.npz").exists()
    assert not [p.name for p in sout.parent.iterdir() if p.name.startswith(".")]   # no scratch left


def test_streamed_resume_matches_the_whole_plans(both, tmp_path):
    (whole, _), _ = both
    ends = [int(np.flatnonzero(whole.plan.stroke == i).max()) for i in range(2)]
    stop = (ends[0] + ends[1]) // 2
    outs = {}
    for streamed in (False, True):
        out = tmp_path / str(streamed)
        with pytest.raises(DrawingRunError, match="interrupted"):
            _run(out, streamed, hil_module=_Recorder(stop_after=stop).module)
        first = _summary(out)
        rest = _run(out, streamed, resume=True)
        outs[streamed] = (first, _summary(out), (out / "trace.csv").read_bytes(), rest.summary["resumed_from"])
    assert outs[True] == outs[False]
    assert outs[True][3] >= 1


def test_pairwise_sum_is_numpys_sum_over_a_file(tmp_path):
    rng = np.random.default_rng(7)
    for n in (0, 5, 1000, 70001, 262147, 1_000_003):
        a = rng.random(n) ** 3
        a.tofile(tmp_path / "a.bin")
        mm = np.memmap(tmp_path / "a.bin", dtype=np.float64, mode="r", shape=(n,)) if n else a
        assert pairwise_sum(mm) == np.sum(a)
        assert pairwise_sum(mm, square=True) == np.sum(a * a)
    # a plain running sum of chunks is not numpy's sum (the test above could fail)
    a = rng.random(1_000_003) ** 3
    assert sum(float(np.sum(a[k:k + 4096])) for k in range(0, len(a), 4096)) != np.sum(a)
