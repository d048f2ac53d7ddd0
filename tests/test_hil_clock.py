"""One plant clock: lockstep tasks, wall-clock immediate I/O and watchdog, realtime tasks."""
import time

import numpy as np
import pytest

from conftest_hil import card, raises_code
from fivebar.runtime import Robot, quarc
from fivebar.runtime.quarc import HIL, Clock, ErrorCode as E
from fivebar.runtime.rig import Rig

CH = np.array([0, 1], dtype=np.uint32)


def _counts(c):
    buf = np.zeros(2, np.int32)
    c.read_encoder(CH, 2, buf)
    return buf.tolist()


@pytest.mark.parametrize("timing", ["realtime", "auto"])
def test_a_client_paced_by_sleep_sees_the_robot_move(timing):
    with card(timing=timing) as c:
        c.write_analog(CH, 2, np.array([6.0, -6.0]))
        time.sleep(0.3)
        moved = _counts(c)
        assert moved[0] > 100 and moved[1] < 0  # 6 V for 0.3 s moves both joints
        assert 0.29 <= c.plant.t <= 0.36


def test_wall_clock_motion_matches_the_rig_run_for_the_same_time():
    with card(timing="realtime") as c:
        c.write_analog(CH, 2, np.array([2.0, 2.0]))
        t_start = c.plant.t
        time.sleep(0.2)
        got = _counts(c)
        span = c.plant.t - t_start
    rig = Rig(Robot.default())  # independent: the rig alone, the same volts for the same span
    rig.write_volts(np.array([2.0, 2.0]))
    rig.step(int(round(span * rig.sample_rate)))
    want = rig.encoder_counts().tolist()
    assert got == pytest.approx(want, abs=max(3, 0.02 * abs(want[0])))


def test_lockstep_immediate_io_alone_never_moves_the_robot():
    with card(timing="lockstep") as c:
        c.write_analog(CH, 2, np.array([6.0, -6.0]))
        time.sleep(0.05)
        assert _counts(c) == [0, 0] and c.plant.t == 0.0


@pytest.mark.parametrize("timing", ["realtime", "auto"])
def test_the_watchdog_expires_during_a_sleep(timing):
    with card(timing=timing) as c:
        c.watchdog_set_analog_expiration_state(CH, 2, np.zeros(2))
        c.write_analog(CH, 2, np.array([2.0, 2.0]))
        c.watchdog_start(0.05)
        time.sleep(0.5)
        assert c.watchdog_is_expired()
        assert c.rig.volts.tolist() == [0.0, 0.0]
        assert not c.watchdog_reload()


def test_a_reloaded_watchdog_does_not_expire():
    with card(timing="realtime") as c:
        c.watchdog_start(0.05)
        for _ in range(8):
            time.sleep(0.01)
            assert c.watchdog_reload()
        assert not c.watchdog_is_expired()


def test_lockstep_task_time_is_samples_over_frequency_whatever_the_wall_clock():
    with card(timing="lockstep") as c:
        t = c.task_create_encoder_reader(100, CH, 2)
        c.task_start(t, Clock.HARDWARE_CLOCK_0, 500.0, HIL.INFINITE)
        c.write_analog(CH, 2, np.array([6.0, -6.0]))
        buf = np.zeros(20, np.int32)
        assert c.task_read_encoder(t, 10, buf) == 10
        time.sleep(0.05)  # does not count
        assert c.task_read_encoder(t, 10, buf) == 10
        assert c.plant.t == pytest.approx(20 / 500.0)
        counts = buf.reshape(10, 2)  # sample-major [c0, c1, c0, c1, ...]
        assert counts[-1, 0] > 0 and counts[-1, 1] < 0


def test_lockstep_task_at_a_rate_the_rig_does_not_divide():
    with card(timing="lockstep") as c:
        t = c.task_create_encoder_reader(10, CH, 2)
        c.task_start(t, Clock.HARDWARE_CLOCK_1, 3000.0, 7)
        buf = np.zeros(2, np.int32)
        while c.task_read_encoder(t, 1, buf):
            pass
        assert c.plant.t == pytest.approx(7 / 3000.0) and c.rig.t == pytest.approx(7 / 3000.0)


def test_auto_runs_task_paced_clients_in_lockstep_then_resumes_the_wall_clock():
    with card(timing="auto") as c:
        t = c.task_create_encoder_reader(100, CH, 2)
        c.task_start(t, Clock.HARDWARE_CLOCK_0, 1000.0, 50)
        t0 = c.plant.t  # the wall clock counted from the open to the start
        buf = np.zeros(2, np.int32)
        time.sleep(0.2)  # a running task: the wall clock does not count
        while c.task_read_encoder(t, 1, buf):
            pass
        assert c.plant.t == pytest.approx(t0 + 0.05)
        c.task_stop(t)
        time.sleep(0.1)
        _counts(c)
        assert t0 + 0.05 + 0.09 <= c.plant.t <= t0 + 0.05 + 0.2


def test_auto_counts_the_wall_clock_from_the_moment_a_task_stops():
    with card(timing="auto") as c:
        t = c.task_create_encoder_reader(100, CH, 2)
        c.task_start(t, Clock.HARDWARE_CLOCK_0, 1000.0, HIL.INFINITE)
        t0 = c.plant.t
        buf = np.zeros(2, np.int32)
        for _ in range(20):
            c.task_read_encoder(t, 1, buf)
        c.task_stop(t)
        time.sleep(0.1)
        _counts(c)
        assert t0 + 0.02 + 0.09 <= c.plant.t <= t0 + 0.02 + 0.2


def test_realtime_task_samples_come_by_the_wall_clock_and_overflow():
    with card(timing="realtime") as c:
        t = c.task_create_encoder_reader(100, CH, 2)
        c.task_start(t, Clock.HARDWARE_CLOCK_0, 1000.0, 40)
        buf = np.zeros(2, np.int32)
        t0 = time.monotonic()
        n = 0
        while c.task_read_encoder(t, 1, buf):
            n += 1
        assert n == 40 and time.monotonic() - t0 >= 0.035
        small = c.task_create_encoder_reader(5, CH, 2)
        c.task_start(small, Clock.HARDWARE_CLOCK_1, 1000.0, 1000)
        time.sleep(0.05)  # 50 samples due, the buffer holds 5
        raises_code(E.BUFFER_OVERFLOW, c.task_read_encoder, small, 1, buf)
        assert c.task_get_buffer_overflows(small) >= 1


def test_a_plant_slower_than_real_time_lags_instead_of_diverging():
    # The NumPy rig integrates a 1 ms sample of a moving robot in more than 1 ms of CPU time.
    with card(timing="realtime", engine="numpy", substeps=4) as c:
        c.write_analog(CH, 2, np.array([2.0, 2.0]))
        calls, t0 = 0, time.monotonic()
        while time.monotonic() - t0 < 0.4:
            _counts(c)
            calls += 1
        board = c._board
        assert c.plant.t <= board.wall_plant_time()  # never ahead of the wall clock
        assert board.lag > 0.05  # the time spent integrating was not counted ...
        assert c.plant.t < time.monotonic() - t0  # ... so plant time runs slower than the wall clock
        assert calls > 5  # and the client still gets its calls answered


def test_configure_checks_its_arguments():
    with pytest.raises(ValueError, match="timing"):
        quarc.configure(timing="fast")
    with pytest.raises(ValueError, match="board"):
        quarc.configure(board="q9")
    with pytest.raises(ValueError, match="amplifier_enable"):
        quarc.configure(amplifier_enable=-1)
    with pytest.raises(ValueError, match="joint_limits"):
        quarc.configure(joint_limits=((1.0, 0.0), (0.0, 1.0)))
    quarc.configure(realtime=True)
    assert quarc.current_configuration()["timing"] == "realtime"
    quarc.configure()
    assert quarc.current_configuration()["timing"] == "auto"
