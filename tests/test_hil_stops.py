"""The rig at its limits: stops, saturation, and nothing but HILError out of the HIL API."""
import math
import warnings

import numpy as np
import pytest

from conftest_hil import card, raises_code
from fivebar.runtime import Robot, quarc
from fivebar.runtime.rig import Rig
from fivebar.runtime.quarc import Clock, ErrorCode as E, PlantStopWarning

CH = np.array([0, 1], dtype=np.uint32)


def _run_open_loop(c, volts, samples, freq=1000.0):
    t = c.task_create_encoder_reader(100, CH, 2)
    c.task_start(t, Clock.HARDWARE_CLOCK_0, freq, samples)
    c.write_analog(CH, 2, np.asarray(volts, float))
    buf = np.zeros(2, np.int32)
    log = []
    while c.task_read_encoder(t, 1, buf) > 0:
        log.append(buf.tolist())
    c.task_delete(t)
    return np.array(log)


@pytest.mark.parametrize("volts", [(10.0, -10.0), (-10.0, 10.0), (10.0, 10.0), (4.0, 0.0)])
def test_a_runaway_ends_at_the_stops_with_the_encoders_reading(volts):
    with card(timing="lockstep") as c, warnings.catch_warnings():
        warnings.simplefilter("ignore", PlantStopWarning)
        log = _run_open_loop(c, volts, 600)
        assert len(log) == 600  # every sample delivered, no exception
        q = c.rig.counts_to_angles(log[-1])
        lo, hi = np.array(quarc.ASSUMED_JOINT_LIMITS).T
        count = 2 * math.pi / c.rig.counts_per_rev  # the encoders resolve one count
        assert np.all(q >= lo - count) and np.all(q <= hi + count)
        assert np.all(c.rig.q >= lo) and np.all(c.rig.q <= hi)
        M = c.rig.robot.reduced_inertia(c.rig.q)  # held clear of the singularity: the model evaluates there
        assert np.all(np.isfinite(M)) and np.linalg.cond(M) < 1e6
        assert c.plant.stops > 0
        assert np.all(np.isfinite(c.rig.q)) and np.all(log[-50:] == log[-1])  # at rest against the stop
        c.write_analog(CH, 2, -np.asarray(volts))  # and it can be driven off the stop again
        back = _run_open_loop(c, -np.asarray(volts), 100)
        assert np.any(back[-1] != log[-1])


def test_joint_limits_from_the_configuration_are_the_stops():
    lim = ((math.radians(140.0), math.radians(160.0)), (math.radians(20.0), math.radians(40.0)))
    with card(timing="lockstep", joint_limits=lim) as c, warnings.catch_warnings():
        warnings.simplefilter("ignore", PlantStopWarning)
        log = _run_open_loop(c, (10.0, -10.0), 300)
        q = np.degrees(c.rig.counts_to_angles(log[-1]))
        assert q[0] == pytest.approx(160.0, abs=0.1) and q[1] == pytest.approx(20.0, abs=0.1)


def test_one_stop_layer_the_board_runs_the_rig_and_counts_its_stop_events():
    """A runaway through the board ends exactly where the rig alone ends, given the board's ranges."""
    with card(timing="lockstep") as c, warnings.catch_warnings():
        warnings.simplefilter("ignore", PlantStopWarning)
        log = _run_open_loop(c, (6.0, -6.0), 400)
        got_q, got_hits, stops = c.rig.q.copy(), int(c.rig.stop_hits), c.plant.stops
    rig = Rig(Robot.default())  # independent: the bare rig with the board's assumed ranges as its joint limits
    rig.joint_limits = np.array(quarc.ASSUMED_JOINT_LIMITS)
    rig.write_volts(np.array([6.0, -6.0]))
    rig.step(400)
    assert got_q.tolist() == rig.q.tolist()
    assert log[-1].tolist() == rig.encoder_counts().tolist()
    assert stops == got_hits == int(rig.stop_hits) > 0


def test_the_board_hands_its_joint_ranges_to_the_rig():
    with card(timing="lockstep") as c:
        assert c.rig.joint_limits.tolist() == [list(p) for p in quarc.ASSUMED_JOINT_LIMITS]
    with card(timing="lockstep", joint_limits=None) as c:
        assert c.rig.joint_limits is None
    lim = ((0.5, 3.0), (0.2, 1.9))
    with card(timing="lockstep", joint_limits=lim) as c:
        assert c.rig.joint_limits.tolist() == [list(p) for p in lim]
    quarc.configure(joint_limits=((0.0, 2.0), (0.0, 1.0)))  # the calibration pose (150, 30 deg) lies outside
    try:
        e = raises_code(E.UNABLE_TO_OPEN_DRIVER, quarc.HIL, "q4", "0")
        assert "joint ranges" in e.get_error_message()
    finally:
        quarc.configure()


def test_the_drive_saturates_at_the_dac_range():
    with card("q4") as c:
        c.write_analog(CH, 2, np.array([25.0, -1e6]))
        assert c.rig.volts.tolist() == pytest.approx([10.0, -10.0], abs=0.01)
        c.set_analog_output_ranges(CH, 2, np.array([-5.0, 0.0]), np.array([5.0, 10.0]))  # +-5 V and 0-10 V
        assert c.rig.volts.tolist() == pytest.approx([5.0, 0.0], abs=0.01)  # re-saturated at once
        c.write_analog(CH, 2, np.array([7.0, 7.0]))
        assert c.rig.volts.tolist() == pytest.approx([5.0, 7.0], abs=0.01)
        c.write_analog(CH, 2, np.array([-7.0, -7.0]))
        assert c.rig.volts.tolist() == pytest.approx([-5.0, 0.0], abs=0.01)
    with card("q2_usb") as c:  # assumed fixed +-10 V on the Q2-USB
        raises_code(E.INVALID_ANALOG_OUTPUT_RANGE, c.set_analog_output_ranges, CH, 2, np.array([-5.0, -5.0]),
                    np.array([5.0, 5.0]))


def test_nothing_but_hil_error_leaves_for_bad_values():
    with card() as c:
        for bad in (np.nan, np.inf, -np.inf):
            raises_code(E.INVALID_ARGUMENT, c.write_analog, CH, 2, np.array([bad, 0.0]))
        assert c.rig.volts.tolist() == [0.0, 0.0]


def test_amplifier_enable_gates_the_drives():
    with card("q4", timing="lockstep", amplifier_enable=0) as c:
        c.write_analog(CH, 2, np.array([2.0, 2.0]))
        assert c.rig.volts.tolist() == [0.0, 0.0]  # the amplifier is off
        c.set_digital_directions(None, 0, np.array([0], np.uint32), 1)
        c.write_digital(np.array([0], np.uint32), 1, np.array([1], np.int8))
        assert c.rig.volts.tolist() == pytest.approx([2.0, 2.0], abs=0.01)
        c.write_digital(np.array([0], np.uint32), 1, np.array([0], np.int8))
        assert c.rig.volts.tolist() == [0.0, 0.0]


def test_a_rig_that_cannot_be_built_is_a_hil_error_at_open():
    quarc.configure(q0=(math.pi, 0.0))  # arms stretched apart: the loop cannot close
    try:
        e = raises_code(E.UNABLE_TO_OPEN_DRIVER, quarc.HIL, "q4", "0")
        assert "ClosureError" in e.get_error_message() and "configure" in e.get_error_message()
    finally:
        quarc.configure()
    quarc.HIL("q4", "0").close()
