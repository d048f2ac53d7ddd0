"""The board's plant in one C call per sample (board_sample) and the HIL calls' lean paths (#17).

board_sample (templates/board_step.c.j2) is held to the rig's own three steps -- the DAC of
Rig.write_volts (Python), Rig.step (the loop's rig_step), Rig.encoder_counts (Python) --
bit for bit, sample by sample, through free motion, the DAC's saturation and a stop. The lean
paths of task_read_encoder / write_analog / read_encoder are held to the general paths they
shortcut (buffers the lean path does not take go the general way) and must notice what a
client changes between two calls.
"""
import math
import warnings

import numpy as np
import pytest

from conftest_hil import card, raises_code
from fivebar.runtime import quarc
from fivebar.runtime.quarc import Clock, PlantStopWarning
from fivebar.runtime.quarc.boardsample import BoardSample, board_sample_for
from fivebar.runtime.rig import Rig
from fivebar.runtime.robot import Robot

CH = np.array([0, 1], dtype=np.uint32)


def _voltages(n, seed=3):
    """A drive sequence: free motion, beyond the DAC's +-10 V, at rest, then pushed into the joint ranges."""
    rng = np.random.default_rng(seed)
    v = np.repeat(rng.uniform(-12.0, 12.0, size=(n // 20, 2)), 20, axis=0)
    v[n // 4: n // 4 + 30] = 0.0
    v[-n // 4:] = (9.0, -9.0)
    return v


@pytest.mark.parametrize("substeps", [1, 4])
def test_board_sample_is_the_rigs_dac_step_and_counts_bit_for_bit(substeps):
    robot = Robot.default(backend="c")
    limits = np.array(quarc.ASSUMED_JOINT_LIMITS)
    ref, rig = (Rig(robot, substeps=substeps) for _ in range(2))
    ref.joint_limits, rig.joint_limits = limits, limits.copy()
    call = BoardSample(rig, rig._engine)
    volts = _voltages(600)
    saturated = 0
    for k, v in enumerate(volts):
        ref.write_volts(np.array(v))
        ref.step(1)
        want = ref.encoder_counts().tolist()
        call.ao[:] = v
        hits = call.call(1)
        assert rig.q.tolist() == ref.q.tolist() and rig.qd.tolist() == ref.qd.tolist(), k
        assert rig.volts.tolist() == ref.volts.tolist(), k
        assert call.counts.tolist() == want, k
        assert hits == int(ref.stop_hits), k
        saturated += bool(np.abs(ref.volts).max() > 9.99)
    assert int(ref.stop_hits) > 0 and saturated > 0  # the run met a stop and the DAC's limit
    call.store()
    assert rig.stuck.tolist() == ref.stuck.tolist() and rig.t == pytest.approx(ref.t)


def test_several_samples_in_one_call_are_the_same_as_one_at_a_time():
    robot = Robot.default(backend="c")
    one, many = Rig(robot), Rig(robot)
    a, b = BoardSample(one, one._engine), BoardSample(many, many._engine)
    a.ao[:] = b.ao[:] = (3.0, -1.5)
    for _ in range(25):
        a.call(1)
    b.call(25)
    assert one.q.tolist() == many.q.tolist() and a.counts.tolist() == b.counts.tolist()


def test_a_rig_without_the_c_loop_takes_the_rigs_own_path():
    rig = Rig(Robot.default(backend="c"), engine="numpy")
    assert board_sample_for(rig) is None
    with card(timing="lockstep", engine="numpy") as c:
        assert c.plant._fast is None
        task = c.task_create_encoder_reader(10, CH, 2)
        c.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, 50)
        counts = np.zeros(2, np.int32)
        while c.task_read_encoder(task, 1, counts) > 0:
            c.write_analog(CH, 2, np.array([2.0, 2.0]))
        assert counts.tolist() == c.rig.encoder_counts().tolist() != [0, 0]


def test_the_rig_handed_out_is_up_to_date_and_changes_to_it_are_seen():
    with card(timing="lockstep") as c:
        c.write_analog(CH, 2, np.array([3.3, -2.2]))
        lsb = c.rig.dac_lsb  # the DAC output of what was written, before any sample
        assert c.rig.volts.tolist() == [round(3.3 / lsb) * lsb, round(-2.2 / lsb) * lsb]
        task = c.task_create_encoder_reader(10, CH, 2)
        c.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, 400)
        counts = np.zeros(2, np.int32)
        for _ in range(50):
            c.task_read_encoder(task, 1, counts)
        rig = c.rig
        assert counts.tolist() == rig.encoder_counts().tolist()
        rig.q = np.array([math.radians(120.0), math.radians(60.0)])  # moved by hand, a new array
        c.write_analog(CH, 2, np.zeros(2))
        c.task_read_encoder(task, 1, counts)
        assert counts.tolist() == c.rig.encoder_counts().tolist()
        assert abs(counts[0]) > 100  # the counts follow the new pose
        c.rig.joint_limits = np.radians([[100.0, 125.0], [0.0, 180.0]])  # narrower, a new array
        c.write_analog(CH, 2, np.array([8.0, 0.0]))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", PlantStopWarning)
            for _ in range(300):
                c.task_read_encoder(task, 1, counts)
        assert c.rig.q[0] == pytest.approx(math.radians(125.0), abs=1e-12)  # held at the new range


def _loop(c, counts, volts, chans=CH, samples=600):
    task = c.task_create_encoder_reader(100, chans, 2)
    c.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, samples)
    log = []
    while c.task_read_encoder(task, 1, counts) > 0:
        flat = np.asarray(counts).ravel().view(np.int32)  # uint32 buffers: the same bits as int32
        log.append(flat.tolist())
        v = np.asarray(volts).reshape(-1)
        v[0] = 1e-2 * (-400 - int(flat[0]))
        v[1] = 1e-2 * (300 - int(flat[1]))
        c.write_analog(chans, 2, volts)
    c.task_delete(task)
    return log, c.rig.q.tolist()


@pytest.mark.filterwarnings("ignore::fivebar.runtime.quarc.PlantStopWarning")
def test_the_lean_paths_give_what_the_general_paths_give():
    with card(timing="lockstep") as c:
        lean = _loop(c, np.zeros(2, np.int32), np.zeros(2))
    with card(timing="lockstep") as c:  # 2-D buffers: not the lean path's, the general path reads them
        general = _loop(c, np.zeros((1, 2), np.int32), np.zeros((1, 2)), chans=np.array([[0, 1]], np.int32))
    with card(timing="lockstep") as c:  # unsigned counts through the lean path: the same 32 bits
        unsigned = _loop(c, np.zeros(2, np.uint32), np.zeros(2))
    assert lean == general == unsigned and lean[0][-1] != [0, 0] and min(min(r) for r in lean[0]) < 0


def test_the_lean_paths_see_what_a_client_changes_between_calls():
    with card(timing="lockstep") as c:
        ch, volts, counts = CH.copy(), np.array([1.0, -2.0]), np.zeros(2, np.int32)
        c.write_analog(ch, 2, volts)
        c.write_analog(ch, 2, volts)  # the lean path from here on
        ch[0], ch[1] = 1, 0  # the same buffer, other channels
        c.write_analog(ch, 2, volts)
        assert c.rig.volts.tolist() == pytest.approx([-2.0, 1.0], abs=0.01)
        volts[1] = math.nan
        raises_code(4, c.write_analog, ch, 2, volts)  # INVALID_ARGUMENT, not a NaN on the drive
        assert c.rig.volts.tolist() == pytest.approx([-2.0, 1.0], abs=0.01)
        c.write_analog(ch, 1, np.array([0.5]))  # another buffer and count
        assert c.rig.volts.tolist() == pytest.approx([-2.0, 0.5], abs=0.01)
        c.read_encoder(ch, 2, counts)
        c.read_encoder(ch, 2, counts)
        ch[1] = 9
        raises_code(124, c.read_encoder, ch, 2, counts)  # INVALID_ENCODER_INPUT_CHANNEL
        c.set_analog_output_ranges(CH, 2, np.array([-5.0, -5.0]), np.array([5.0, 5.0]))
        c.write_analog(CH, 2, np.array([8.0, -8.0]))
        c.write_analog(CH, 2, np.array([8.0, -8.0]))
        assert c.rig.volts.tolist() == pytest.approx([5.0, -5.0], abs=0.01)  # the new range, lean path too


def _composite(c, bufs, samples=300, two_d=False):
    ai, enc, di, oi = (np.array(x, np.uint32) for x in ([0, 1], [0, 1], [0, 1, 2], [14000, 14001]))
    c.set_digital_directions(None, 0, np.array([1], np.uint32), 1)
    c.write_digital(np.array([1], np.uint32), 1, np.array([1], np.int8))
    task = c.task_create_reader(100, ai, 2, enc, 2, di, 3, oi, 2)
    c.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, samples)
    log = []
    volts = np.zeros((1, 2)) if two_d else np.zeros(2)
    while c.task_read(task, 1, *bufs) > 0:
        a, e, d, o = (np.asarray(b).ravel() for b in bufs)
        log.append([a.tolist(), e.view(np.int32).tolist(), [bool(x) for x in d], o.tolist()])
        volts.reshape(-1)[:] = (1e-2 * (-300 - int(e.view(np.int32)[0])), 1e-2 * (200 - int(e.view(np.int32)[1])))
        c.write(CH, 2, None, 0, None, 0, None, 0, volts, None, None, None)
    return log


def test_the_lean_composite_read_and_write_give_what_the_general_paths_give():
    with card("q8_usb", timing="lockstep") as c:
        lean = _composite(c, (np.zeros(2), np.zeros(2, np.int32), np.zeros(3, np.bool_), np.zeros(2)))
    with card("q8_usb", timing="lockstep") as c:
        general = _composite(c, (np.zeros((1, 2)), np.zeros((1, 2), np.int32), np.zeros((1, 3), np.int8),
                                 np.zeros((1, 2))), two_d=True)
    with card("q8_usb", timing="lockstep") as c:  # array.array buffers, unsigned counts: the lean path too
        import array
        arrays = _composite(c, (array.array("d", [0.0] * 2), np.zeros(2, np.uint32), array.array("b", [0] * 3),
                                array.array("d", [0.0] * 2)))
    assert lean == general == arrays
    assert lean[-1][1] != [0, 0] and lean[-1][2] == [False, True, False] and any(r[3] != [0.0, 0.0] for r in lean)


def test_an_analog_write_through_write_is_checked_as_write_analog():
    with card(timing="lockstep") as c:
        volts = np.array([1.0, 2.0])
        for _ in range(2):
            c.write(CH, 2, None, 0, None, 0, None, 0, volts, None, None, None)
        assert c.rig.volts.tolist() == pytest.approx([1.0, 2.0], abs=0.01)
        volts[0] = math.inf
        raises_code(4, c.write, CH, 2, None, 0, None, 0, None, 0, volts, None, None, None)
        raises_code(164, c.write, CH, 2, None, 0, None, 0, None, 0, None, None, None, None)  # MISSING_ANALOG_OUTPUT_BUFFER
        assert c.rig.volts.tolist() == pytest.approx([1.0, 2.0], abs=0.01)


def _writer_client(c, volts, composite, samples=400):
    task = c.task_create_analog_writer(20, CH, 2)
    c.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, samples)
    counts, log, taken = np.zeros(2, np.int32), [], 0
    for k in range(samples + 5):  # five more than the task takes: those return 0
        c.read_encoder(CH, 2, counts)
        log.append(counts.tolist())
        volts.reshape(-1)[:] = (3.0 * math.sin(k / 50.0), -2.0)
        got = c.task_write(task, 1, volts, None, None, None) if composite else c.task_write_analog(task, 1, volts)
        taken += got
    return log, taken, c.rig.q.tolist()


def test_the_lean_task_write_gives_what_the_general_path_gives():
    runs = []
    for volts, composite in ((np.zeros(2), False), (np.zeros(2), True), (np.zeros((1, 2)), False)):
        with card(timing="lockstep") as c:
            runs.append(_writer_client(c, volts, composite))
    assert runs[0] == runs[1] == runs[2] and runs[0][1] == 400 and runs[0][0][-1] != [0, 0]
    with card(timing="lockstep") as c:
        task = c.task_create_analog_writer(20, CH, 2)
        c.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, 100)
        volts = np.array([1.0, 1.0])
        c.task_write_analog(task, 1, volts)
        c.task_write_analog(task, 1, volts)  # the lean path from here on
        raises_code(168, c.task_read_encoder, task, 1, volts)  # READING_FROM_WRITE_ONLY_TASK, as before
        volts[0] = math.nan
        raises_code(4, c.task_write_analog, task, 1, volts)
