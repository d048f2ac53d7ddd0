"""The board keeps real time: the plant runs on its own clock and every call answers at once (#17).

Short runs of fivebar.runtime.quarc.timing (the bench runs the long ones, bench/hil.py); the
bounds here are behaviour (samples on the wall clock, errors only when due), not speed targets.
"""
import threading
import time
import warnings

import numpy as np
import pytest

from conftest_hil import card, raises_code
from fivebar.runtime import quarc
from fivebar.runtime.quarc import HIL, Clock, ErrorCode as E, HILError, IntegerProperty, PlantStopWarning
from fivebar.runtime.quarc import timing

CH = np.array([0, 1], dtype=np.uint32)


def test_a_read_after_a_long_sleep_answers_at_once_with_the_robot_as_it_is_now():
    with card(timing="realtime") as c:
        c.write_analog(CH, 2, np.array([2.0, 2.0]))
        before = c._board.wall_plant_time()
        time.sleep(0.5)
        buf = np.zeros(2, np.int32)
        t = time.perf_counter()
        c.read_encoder(CH, 2, buf)
        took = time.perf_counter() - t
        now = c._board.wall_plant_time()  # plant time the wall clock gives for this moment
        # the plant clock integrated the 0.5 s meanwhile: the read integrates a sample or two,
        # not 500 (which took 130-660 ms before) ...
        assert took < 0.02
        # ... and reads the robot as it is now (within a rig sample; a few ms more if this
        # process is held up between the read and the look at the clock)
        assert now - 0.005 <= c.plant.t <= now
        # the plant's clock went on by the sleep, measured from before it (its origin is not
        # the moment of the write); a plant held up by a busy machine lags the wall clock by
        # the time it was held (the board's rule: lag, never diverge), measured here at up
        # to 3.6 ms on 2 loaded cores -- 10 ms is allowed
        assert now - before >= 0.5 - 0.01 and buf.tolist() != [0, 0]


def test_the_plant_moves_and_the_watchdog_expires_without_any_call():
    with card(timing="realtime") as c:
        c.watchdog_set_analog_expiration_state(CH, 2, np.zeros(2))
        c.write_analog(CH, 2, np.array([2.0, 2.0]))
        c.watchdog_start(0.05)
        rig = c.rig  # the emulator's extra: reading it makes no HIL call
        time.sleep(0.3)
        assert rig.t >= 0.25 and rig.volts.tolist() == [0.0, 0.0]  # expired on the plant clock alone
        assert c.watchdog_is_expired()


def test_a_1khz_reader_holds_real_time_at_a_stop():
    r = timing.pacing(3.0, volts=(8.0, -8.0), buffer=1000)
    assert r["samples"] == 3000 and r["overflow_errors"] == 0
    assert r["stop_events"] > 0  # it was held at the stop most of the run
    assert 0.97 <= r["real_time_factor"] <= 1.005


def test_a_sleep_paced_client_keeps_its_rate_and_reads_the_robot_as_it_is():
    r = timing.sleep_paced(1.5, 500.0)
    assert r["reached_hz"] >= 450  # was 180-250 Hz when each call integrated the backlog itself
    assert r["state_age_median_ms"] < 1.0  # the state read is less than one rig sample old
    assert r["state_age_max_ms"] < 20.0  # (a process held up between the read and the look may see more)
    assert not r["watchdog_expired"]


def test_a_reader_overflows_only_when_the_client_falls_behind():
    assert timing.overflows(1.5, buffer=500)["overflow_errors"] == 0
    behind = timing.overflows(1.5, stall=0.3, every=500, buffer=100)  # 300 ms away from a 100 ms buffer
    assert behind["overflow_errors"] >= 2 and behind["samples"] == 1500


def test_a_writer_underflows_only_when_it_is_not_refilled_in_time():
    for _ in range(3):  # started empty, as Quanser's example does (which buffers 1 s)
        r = timing.writer_underflows(400, buffer=1000)
        assert r["underflow_errors"] == 0, r
    late = timing.writer_underflows(600, stall=0.4, buffer=200)
    assert late["underflow_errors"] == 1 and late["written"] == 300, late


def test_lockstep_and_auto_runs_are_identical_run_to_run():
    for mode in ("lockstep", "auto"):
        r = timing.lockstep(400, repeats=2, timing=mode)
        assert r["identical_runs"] and r["moved_counts"] != [0, 0]


def test_the_robot_stays_where_it_is_across_a_close_and_reopen():
    with card(timing="lockstep") as c:
        timing.thesis_loop(c, 300)
        q, counts = c.rig.q.copy(), np.zeros(2, np.int32)
        c.read_encoder(CH, 2, counts)
        c.set_encoder_counts(CH, 2, np.array([7, -7], np.int32))
        c.close()
        c.open("q4", "0")
        again = np.zeros(2, np.int32)
        c.read_encoder(CH, 2, again)
        assert c.rig.q.tolist() == q.tolist() and again.tolist() == [7, -7]  # the counters kept counting
        assert counts.tolist() != [0, 0]
    with card(timing="lockstep") as c:  # configure() sets up a new robot
        c.read_encoder(CH, 2, counts)
        assert counts.tolist() == [0, 0]


def test_a_reopened_board_lets_the_robot_coast_for_the_time_it_was_closed():
    with card(timing="realtime") as c:
        c.write_analog(CH, 2, np.array([2.0, 2.0]))
        time.sleep(0.3)
        rig = c.rig
        c.close()  # 0 V from now on: friction slows the robot down
        closed_at, t_closed, speed = time.monotonic(), rig.t, np.abs(rig.qd).max()
        time.sleep(0.4)
        again = HIL("q4", "0")
        assert again.rig is rig  # the same robot
        assert rig.t >= t_closed + (time.monotonic() - closed_at) - 0.01  # the closed time went by
        assert speed > 0.03 and np.abs(rig.qd).max() < speed  # coasting down
        again.close()


def test_two_client_threads_read_and_write_at_once():
    with card(timing="realtime") as c:
        task = c.task_create_encoder_reader(200, CH, 2)
        c.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, 800)
        got, errors = [], []

        def reader():
            buf = np.zeros(2, np.int32)
            try:
                while c.task_read_encoder(task, 1, buf):
                    got.append(buf.tolist())
            except HILError as e:  # pragma: no cover - the failure is reported below
                errors.append(e)

        th = threading.Thread(target=reader)
        th.start()
        buf = np.zeros(2, np.int32)
        v = np.zeros(2)
        while th.is_alive():
            v[:] = (2.0, 2.0)
            c.write_analog(CH, 2, v)
            c.read_encoder(CH, 2, buf)
            time.sleep(0.002)
        th.join()
        assert not errors and len(got) == 800
        assert got[-1] != got[0]  # the writer's volts moved the robot


def test_stopping_a_task_from_another_thread_ends_a_blocked_read():
    with card(timing="realtime") as c:
        task = c.task_create_encoder_reader(100, CH, 2)
        c.task_start(task, Clock.HARDWARE_CLOCK_0, 10.0, HIL.INFINITE)  # 100 ms per sample
        buf = np.zeros(20, np.int32)
        threading.Timer(0.15, c.task_stop, (task,)).start()
        t = time.monotonic()
        assert c.task_read_encoder(task, 10, buf) < 10  # returns the samples it had when stopped
        assert time.monotonic() - t < 0.5


def test_firmware_and_date_integer_properties_are_answered():
    with card("q8_usb") as c:
        codes = np.array([IntegerProperty.FIRMWARE_MAJOR_VERSION, IntegerProperty.FIRMWARE_MINOR_VERSION,
                          IntegerProperty.FIRMWARE_BUILD, IntegerProperty.FIRMWARE_REVISION,
                          IntegerProperty.FIRMWARE_DATE, IntegerProperty.FIRMWARE_TIME, IntegerProperty.DATE,
                          IntegerProperty.TIME], np.int32)
        out = np.zeros(len(codes), np.int32)
        c.get_integer_property(codes, len(codes), out)
        assert out[0] >= 1 and 19700101 <= out[4] <= 99991231 and out[6] == out[4]


def test_an_uncaught_invalid_channel_error_names_the_channel():
    with card("q8_usb") as c:
        e = raises_code(E.INVALID_ENCODER_INPUT_CHANNEL, c.read_encoder, np.array([9], np.uint32), 1,
                        np.zeros(1, np.int32))
        assert str(e) == "-124"  # as Quanser's
        assert any("encoder channel 9" in n and "0-7" in n for n in e.__notes__)  # shown under the traceback


def test_the_lean_per_sample_path_refuses_what_the_general_one_refuses():
    with card(timing="lockstep") as c:
        task = c.task_create_encoder_reader(10, CH, 2)
        c.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, 20)
        raises_code(E.INVALID_BUFFER_SIZE, c.task_read_encoder, task, 1, np.zeros(2, ">i4"))  # foreign byte order
        raises_code(E.INVALID_BUFFER_SIZE, c.task_read_encoder, task, 1, np.zeros(1, np.int32))  # too short
        raises_code(E.INVALID_BUFFER_SIZE, c.write_analog, CH, 2, np.zeros(2, ">f8"))
        raises_code(E.INVALID_ARGUMENT, c.write_analog, CH, 2, np.array([np.nan, 0.0]))
        raises_code(E.INVALID_ANALOG_OUTPUT_CHANNEL, c.write_analog, np.array([0, 9], np.uint32), 2, np.zeros(2))
        ch = np.array([0, 1], np.uint32)
        c.write_analog(ch, 2, np.array([1.0, 2.0]))  # validated once, remembered by content ...
        ch[1] = 9
        raises_code(E.INVALID_ANALOG_OUTPUT_CHANNEL, c.write_analog, ch, 2, np.zeros(2))  # ... so a change is seen
        unsigned = np.zeros(2, np.uint32)
        c.set_encoder_counts(CH, 2, np.array([-5, 5], np.int32))
        assert c.task_read_encoder(task, 1, unsigned) == 1
        assert unsigned.view(np.int32).tolist() == [-5, 5]  # the same 32 bits, as the card writes them
