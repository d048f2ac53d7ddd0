"""Running a drawing: the pen lift (outputs written at the pen changes, its delay held still),
an interrupted run resumed from its last completed stroke, and the preview (no robot)."""
import json
import types
import warnings

import numpy as np
import pytest

ezdxf = pytest.importorskip("ezdxf")

from fivebar.runtime import quarc  # noqa: E402
from fivebar.runtime.drawing import draw  # noqa: E402
from fivebar.runtime.drawing.api import DrawingRunError  # noqa: E402
from fivebar.runtime.drawing.cli import main  # noqa: E402
from fivebar.runtime.drawing.dxf import DrawingError, DrawingWarning  # noqa: E402
from fivebar.runtime.drawing.pen import PenLift, parse_pen_lift  # noqa: E402


@pytest.fixture(scope="module")
def squares(tmp_path_factory):
    """Three 4 mm squares 8 mm apart: three strokes, two travels between them."""
    path = tmp_path_factory.mktemp("dxf") / "squares.dxf"
    doc = ezdxf.new("R2010", setup=False)
    doc.header["$INSUNITS"] = 4
    for k in range(3):
        doc.modelspace().add_lwpolyline([(8 * k, 0), (8 * k + 4, 0), (8 * k + 4, 4), (8 * k, 4)], close=True)
    doc.saveas(path)
    return path


class _Recorder:
    """A HIL module: the emulated board, recording digital writes (sample, channel, value)
    and raising KeyboardInterrupt after ``stop_after`` encoder reads."""

    def __init__(self, stop_after=None):
        self.writes, self.reads = [], 0
        rec = self

        class HIL(quarc.HIL):
            def write_digital(self, channels, num_channels, buffer):
                rec.writes.append((rec.reads, int(channels[0]), int(buffer[0])))
                return super().write_digital(channels, num_channels, buffer)

            def task_read_encoder(self, task, num_samples, buffer):
                rec.reads += 1
                if stop_after is not None and rec.reads > stop_after:
                    raise KeyboardInterrupt
                return super().task_read_encoder(task, num_samples, buffer)

        self.module = types.SimpleNamespace(HIL=HIL, HILError=quarc.HILError, Clock=quarc.Clock)


def _draw(path, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DrawingWarning)
        return draw(path, scale=1.0, gif=False, **kw)


def test_pen_lift_written_at_every_change_and_its_delay_held(squares):
    from fivebar.runtime import Robot
    robot = Robot.default()
    quarc.configure(robot=robot)
    rec = _Recorder()
    lift = PenLift("digital", 5, up=1, down=0, delay_s=0.05)
    r = _draw(squares, robot=robot, hil_module=rec.module, pen_lift=lift)
    pen = r.plan.pen
    changes = np.flatnonzero(np.diff(pen) != 0) + 1           # samples where the pen changes
    assert r.summary["strokes"] == 3 and len(changes) == 6     # down, up, down, up, down, up (settle)
    # One write at the start (pen up: travel from the start pose), one per change, up at the end.
    values = [v for _, c, v in rec.writes if c == 5]
    assert values[0] == 1 and values[-1] == 1
    at = [k for k, c, v in rec.writes if c == 5][1:-1]
    assert at == changes.tolist()                              # written in the sample of the change
    assert values[1:-1] == [0 if pen[k] else 1 for k in changes]
    # The tool holds still over the delay after each change (the pen moving).
    n = int(round(0.05 / r.plan.dt))
    for k in changes[:-1]:
        assert np.ptp(r.plan.xy[k - 1:k + n], axis=0).max() < 1e-12
    assert r.summary["pen"]["travel_drawn"] is False
    assert r.summary["max_tracking_error_mm"] <= 1.0


def test_pen_lift_parsing_refuses_by_name():
    assert parse_pen_lift("pwm:2:0.2").kind == "pwm"
    for bad in ("digital", "servo:1", "digital:x", "digital:1:9", "pwm:1:0.1:2:0"):
        with pytest.raises(DrawingError, match="pen.lift"):
            parse_pen_lift(bad)


def test_interrupted_run_resumes_from_its_last_completed_stroke(squares, tmp_path):
    from fivebar.runtime import Robot
    robot = Robot.default()
    quarc.configure(robot=robot)
    out = tmp_path / "out"
    full = _draw(squares, robot=robot, controller=None)
    # Stop half-way through the run: past the first stroke's end, before the last's.
    ends = [int(np.flatnonzero(full.plan.stroke == i).max()) for i in range(3)]
    stop = (ends[0] + ends[1]) // 2
    with pytest.raises(DrawingRunError, match="interrupted.*1 of 3 strokes completed.*--resume"):
        _draw(squares, robot=robot, out=out, hil_module=_Recorder(stop_after=stop).module)
    first = json.loads((out / "summary.json").read_text())
    assert first["completed_strokes"] == 1 and first["total_strokes"] == 3
    quarc.configure(robot=robot)
    rest = _draw(squares, robot=robot, out=out, resume=True)
    assert rest.summary["resumed_from"] == 1 and rest.summary["completed_strokes"] == 3
    assert len(rest.strokes_m) == 2
    for a, b in zip(rest.strokes_m, full.strokes_m[1:]):
        np.testing.assert_allclose(a, b)
    assert rest.summary["max_tracking_error_mm"] <= 1.0
    with pytest.raises(DrawingError, match="finished drawing"):
        _draw(squares, robot=robot, out=out, resume=True)


def test_preview_plans_without_the_robot(squares, tmp_path, capsys):
    out = tmp_path / "p"
    assert main(["draw", str(squares), "--preview", "--scale", "1", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "preview:" in text and "s of robot time estimated" in text and "nothing was drawn" in text
    assert any(0x2800 < ord(ch) <= 0x28FF for ch in text)              # the braille sketch
    summary = json.loads((out / "summary.json").read_text())
    assert summary["controller"].startswith("none")
    assert not (out / "drawing.gif").exists() and (out / "drawing.png").exists()
