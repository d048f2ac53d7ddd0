"""The HIL client: controllers on a small circle near the start pose, and a board failure."""
import types

import numpy as np
import pytest

from fivebar.runtime import Robot, quarc
from fivebar.runtime.drawing.client import stream
from fivebar.runtime.drawing.evaluate import tracking_errors
from fivebar.runtime.drawing.trajectory import plan


@pytest.fixture(scope="module")
def setup():
    robot = Robot.default()
    th = np.linspace(0, 2 * np.pi, 121)
    circle = np.array([0.050, 0.112]) + 0.004 * np.stack([np.cos(th), np.sin(th)], -1)  # r 4 mm, near the start
    return robot, [circle], plan(robot, [circle])


def _errors(robot, strokes, p, trace):
    xy = robot.tool_position(trace.q)
    err, gaps = tracking_errors(strokes, xy, p.pen[:len(xy)], p.stroke[:len(xy)])
    return np.nanmax(err) * 1e3, gaps.max() * 1e3


def test_controllers_follow_the_circle(setup):
    robot, strokes, p = setup
    quarc.configure(robot=robot)
    results = {c: _errors(robot, strokes, p, stream(robot, p, controller=c)) for c in ("pid+ff", "computed-torque", "pid")}
    for c in ("pid+ff", "computed-torque"):
        worst, gap = results[c]
        assert worst <= 1.0 and gap <= 1.0, (c, results[c])
    # Table 13's PID alone lags further behind in the joints' friction than with the feedforward.
    assert results["pid"][0] > results["pid+ff"][0]


def test_board_failure_keeps_the_trace(setup):
    robot, strokes, p = setup
    quarc.configure(robot=robot)

    class FailingHIL(quarc.HIL):
        reads = 0

        def task_read_encoder(self, task, num_samples, buffer):
            FailingHIL.reads += 1
            if FailingHIL.reads > 200:
                raise quarc.HILError(-quarc.ErrorCode.BUFFER_OVERFLOW)  # codes are raised negative
            return super().task_read_encoder(task, num_samples, buffer)

    fake = types.SimpleNamespace(HIL=FailingHIL, HILError=quarc.HILError, Clock=quarc.Clock)
    trace = stream(robot, p, hil_module=fake)
    assert trace.failure and "-111" in trace.failure
    assert len(trace.t) == 201 and np.all(np.isfinite(trace.q))
    # The board was closed again: a new card opens.
    card = quarc.HIL("q4", "0")
    card.close()


def test_progress_reported_while_streaming(setup):
    robot, strokes, p = setup
    quarc.configure(robot=robot)
    calls = []
    trace = stream(robot, p, progress=lambda k, n: calls.append((k, n)))
    n = len(p.t)
    assert trace.failure is None and len(trace.t) == n
    assert [k for k, _ in calls] == list(range(500, n + 1, 500)) and all(m == n for _, m in calls)
