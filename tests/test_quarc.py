"""The emulated Q4 board: the HIL API's behaviour and every error path with its code."""
import array
import runpy
import sys
from pathlib import Path

import numpy as np
import pytest

from fivebar.runtime import quarc
from fivebar.runtime.quarc import HIL, Clock, ErrorCode, HILError

CH = np.array([0, 1], dtype=np.uint32)


@pytest.fixture
def card():
    quarc.configure()
    c = HIL("q4", "0")
    yield c
    c.close()


def code(exc_info):
    return -exc_info.value.error_code


def test_error_object_shape():
    e = HILError(ErrorCode.BUFFER_OVERFLOW)
    assert e.error_code == -111 and str(e) == "-111" and "overflow" in e.get_error_message()


def test_open_close_and_board_errors():
    quarc.configure()
    c = HIL()
    assert not c.is_valid()
    with pytest.raises(HILError) as e:
        c.open("q8", "0")
    assert code(e) == ErrorCode.UNRECOGNIZED_BOARD_TYPE
    with pytest.raises(HILError) as e:
        c.open("q4", "3")
    assert code(e) == ErrorCode.BOARD_NOT_FOUND
    c.open("q4", "0")
    assert c.is_valid()
    with pytest.raises(HILError) as e:
        c.open("q4", "0")
    assert code(e) == ErrorCode.BOARD_ALREADY_OPEN
    with pytest.raises(HILError) as e:
        HIL("q4", "0")
    assert code(e) == ErrorCode.BOARD_IN_USE
    c.close()
    c.close()  # safe to repeat
    with pytest.raises(HILError) as e:
        c.read_encoder(CH, 2, np.zeros(2, np.int32))
    assert code(e) == ErrorCode.INVALID_CARD_HANDLE


def test_channel_and_buffer_errors(card):
    buf = np.zeros(4, np.int32)
    with pytest.raises(HILError) as e:
        card.read_encoder(np.array([0, 7], np.uint32), 2, buf)
    assert code(e) == ErrorCode.INVALID_ENCODER_INPUT_CHANNEL
    with pytest.raises(HILError) as e:
        card.read_encoder(np.arange(5, dtype=np.uint32), 5, np.zeros(5, np.int32))
    assert code(e) == ErrorCode.TOO_MANY_ENCODER_INPUT_CHANNELS
    with pytest.raises(HILError) as e:
        card.write_analog(np.array([4], np.uint32), 1, np.zeros(1))
    assert code(e) == ErrorCode.INVALID_ANALOG_OUTPUT_CHANNEL
    with pytest.raises(HILError) as e:
        card.write_analog(np.arange(5, dtype=np.uint32), 5, np.zeros(5))
    assert code(e) == ErrorCode.TOO_MANY_ANALOG_OUTPUT_CHANNELS
    with pytest.raises(HILError) as e:
        card.read_encoder(CH, 2, np.zeros(1, np.int32))
    assert code(e) == ErrorCode.INVALID_BUFFER_SIZE
    with pytest.raises(HILError) as e:  # wrong dtype: refused, not reinterpreted
        card.read_encoder(CH, 2, np.zeros(2, np.float64))
    assert code(e) == ErrorCode.INVALID_BUFFER_SIZE
    with pytest.raises(HILError) as e:
        card.write_analog(CH, 2, np.zeros(2, np.float32))
    assert code(e) == ErrorCode.INVALID_BUFFER_SIZE
    with pytest.raises(HILError) as e:
        card.read_encoder(CH, 2, None)
    assert code(e) == ErrorCode.BUFFER_IS_NULL
    with pytest.raises(TypeError, match="buffer protocol"):
        card.read_encoder([0, 1], 2, buf)
    with pytest.raises(HILError) as e:
        card.set_analog_output_ranges(CH, 2, np.array([-5.0, -5.0]), np.array([5.0, 5.0]))
    assert code(e) == ErrorCode.INVALID_ANALOG_OUTPUT_RANGE
    with pytest.raises(HILError) as e:
        card.set_encoder_quadrature_mode(CH, 2, np.array([3, 4], np.uint32))
    assert code(e) == ErrorCode.INVALID_ENCODER_QUADRATURE_MODE
    with pytest.raises(HILError) as e:
        card.write_analog(CH, 2, np.array([np.nan, 0.0]))
    assert code(e) == ErrorCode.INVALID_ARGUMENT
    # array.array works like numpy (buffer protocol)
    card.read_encoder(array.array("I", [0, 1]), 2, array.array("i", [0, 0]))


def test_task_errors(card):
    buf = np.zeros(2, np.int32)
    with pytest.raises(HILError) as e:
        card.task_create_encoder_reader(0, CH, 2)
    assert code(e) == ErrorCode.INVALID_NUMBER_OF_SAMPLES_IN_BUFFER
    task = card.task_create_encoder_reader(10, CH, 2)
    for clock, freq, n, err in [(7, 1000.0, 10, ErrorCode.CLOCK_NOT_SUPPORTED),
                                (Clock.HARDWARE_CLOCK_0, 0.0, 10, ErrorCode.CLOCK_FREQUENCY_NOT_POSITIVE),
                                (Clock.HARDWARE_CLOCK_0, 1e9, 10, ErrorCode.CLOCK_FREQUENCY_TOO_HIGH),
                                (Clock.HARDWARE_CLOCK_0, 1000.0, 0, ErrorCode.INVALID_NUMBER_OF_SAMPLES)]:
        with pytest.raises(HILError) as e:
            card.task_start(task, clock, freq, n)
        assert code(e) == err
    card.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, 5)
    other = card.task_create_encoder_reader(10, CH, 2)
    with pytest.raises(HILError) as e:
        card.task_start(other, Clock.HARDWARE_CLOCK_0, 1000.0, 5)
    assert code(e) == ErrorCode.HARDWARE_CLOCK_IN_USE
    with pytest.raises(HILError) as e:
        card.task_read_encoder(task, 11, np.zeros(22, np.int32))
    assert code(e) == ErrorCode.TOO_MANY_SAMPLES_FOR_BUFFER
    with pytest.raises(HILError) as e:
        card.task_read_encoder(task, 2, buf)  # 2 samples x 2 channels do not fit
    assert code(e) == ErrorCode.INVALID_BUFFER_SIZE
    # It delivers exactly num_samples, then 0.
    assert [card.task_read_encoder(task, 1, buf) for _ in range(7)] == [1] * 5 + [0, 0]
    card.task_stop(task)
    card.task_delete(task)
    with pytest.raises(HILError) as e:
        card.task_read_encoder(task, 1, buf)
    assert code(e) == ErrorCode.INVALID_TASK_HANDLE
    with pytest.raises(HILError) as e:
        card.task_start("not a task", Clock.HARDWARE_CLOCK_1, 1000.0, 1)
    assert code(e) == ErrorCode.INVALID_TASK_HANDLE


def test_lockstep_task_advances_the_rig_one_period_per_sample(card):
    task = card.task_create_encoder_reader(100, CH, 2)
    card.task_start(task, Clock.HARDWARE_CLOCK_0, 500.0, HIL.INFINITE)
    card.write_analog(CH, 2, np.array([6.0, -6.0]))  # above the breakaway torque
    buf = np.zeros(20, np.int32)
    t0 = card.rig.t
    assert card.task_read_encoder(task, 10, buf) == 10
    assert card.rig.t - t0 == pytest.approx(10 / 500.0)
    counts = buf.reshape(10, 2)  # sample-major [c0, c1, c0, c1, ...]
    assert counts[-1, 0] > 0 and counts[-1, 1] < 0  # + volts turn joint 11 positive, - volts joint 21 negative
    assert np.all(np.diff(counts[:, 0]) >= 0)


def test_encoders_zero_at_open_and_set_counts(card):
    buf = np.zeros(2, np.int32)
    card.read_encoder(CH, 2, buf)
    assert list(buf) == [0, 0]
    card.set_encoder_counts(CH, 2, np.array([100, -5], np.int32))
    card.read_encoder(CH, 2, buf)
    assert list(buf) == [100, -5]
    card.set_encoder_quadrature_mode(CH, 2, np.array([1, 1], np.uint32))  # X1: a quarter of the counts
    card.read_encoder(CH, 2, buf)
    assert list(buf) == [100, -5]  # switching the mode keeps the reading, then counts slower


def test_realtime_overflow():
    quarc.configure(realtime=True)
    c = HIL("q4", "0")
    try:
        task = c.task_create_encoder_reader(5, CH, 2)
        c.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, 1000)
        import time
        time.sleep(0.05)  # 50 samples due, the buffer holds 5
        with pytest.raises(HILError) as e:
            c.task_read_encoder(task, 1, np.zeros(2, np.int32))
        assert code(e) == ErrorCode.BUFFER_OVERFLOW
    finally:
        c.close()
        quarc.configure()


def test_watchdog(card):
    card.watchdog_set_analog_expiration_state(CH, 2, np.zeros(2))
    card.watchdog_start(0.005)
    task = card.task_create_encoder_reader(100, CH, 2)
    card.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, 100)
    card.write_analog(CH, 2, np.array([3.0, 3.0]))
    buf = np.zeros(2, np.int32)
    for _ in range(3):
        card.task_read_encoder(task, 1, buf)
        assert card.watchdog_reload()
    for _ in range(10):  # stop reloading: it expires and the outputs fall to 0 V
        card.task_read_encoder(task, 1, buf)
    assert card.watchdog_is_expired() and not card.watchdog_reload()
    assert np.all(card.rig.volts == 0.0)
    card.write_analog(CH, 2, np.array([3.0, 3.0]))
    assert np.all(card.rig.volts == 0.0)  # held in the expiration state
    card.watchdog_clear()
    card.write_analog(CH, 2, np.array([3.0, 3.0]))
    assert card.rig.volts[0] == pytest.approx(3.0, abs=0.01)
    card.watchdog_stop()
    with pytest.raises(HILError) as e:
        card.watchdog_start(0.0)
    assert code(e) == ErrorCode.INVALID_ARGUMENT


def test_example_script_reaches_120_60_within_half_a_degree():
    quarc.configure()
    script = Path(__file__).resolve().parents[1] / "examples" / "hil_position_control.py"
    mod = runpy.run_path(str(script))
    log = []
    mod["run"]((120.0, 60.0), 2.0, log=log)
    after = np.array(log[1500:])  # from 1.5 s on
    assert len(after) >= 400
    assert np.abs(after - [120.0, 60.0]).max() < 0.5


def test_install_as_quanser_never_shadows(monkeypatch):
    monkeypatch.delitem(sys.modules, "quanser", raising=False)
    monkeypatch.delitem(sys.modules, "quanser.hardware", raising=False)
    assert quarc.install_as_quanser()
    from quanser.hardware import HIL as Aliased
    assert Aliased is HIL
    monkeypatch.delitem(sys.modules, "quanser")
    monkeypatch.delitem(sys.modules, "quanser.hardware")
    import importlib.util
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: object() if name == "quanser" else None)
    assert not quarc.install_as_quanser()
    assert "quanser" not in sys.modules
