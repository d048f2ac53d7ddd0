"""The emulated rig without its stops (runtime/crossing/rig.py) and the planned crossing tracked
on it (runtime/crossing/track.py), issue 18: the generated loop's rig mode against the NumPy
reference, against the reduced rig (runtime.rig.Rig) away from the singularity, its energy
accounting, the planned crossing through the DAC and encoders with bounded volts, and the
refusal of a plan that violates the degeneracy condition."""
import numpy as np
import pytest

from fivebar.runtime import Robot
from fivebar.runtime.crossing import UnboundedTorqueError, plan_crossing, quintic
from fivebar.runtime.crossing.rig import FullRig
from fivebar.runtime.crossing.track import track_crossing
from fivebar.runtime.rig import Rig

GRAVITY = (0.0, -9.81)
# The Type-2 configuration the free motion reaches at t = 0.1519 s (full coordinates,
# rad; runtime.crossing.record.issue_singular_configuration, rounded: the planner re-derives it).
SINGULAR = np.array([2.742958139857, 0.185317982517, -2.843440904551, 2.855791906379])


def _volts(n, seed, scale=2.0):
    return np.random.default_rng(seed).uniform(-scale, scale, (n, 2))


@pytest.mark.parametrize("drive", ["thesis", "voltpaq"])
def test_c_rig_is_the_numpy_reference(drive):
    robot = Robot.default(backend="c", gravity=GRAVITY)
    rigs = [FullRig(robot, np.radians([120.0, 60.0]), [0.5, -0.2], drive=drive, substeps=4, engine=e)
            for e in ("c", "numpy")]
    assert [r.engine for r in rigs] == ["c", "numpy"]
    for v in _volts(25, 3, 5.0):
        for r in rigs:
            r.write_volts(v)
            r.step(1)
    c, n = (r.log.arrays() for r in rigs)
    assert np.max(np.abs(c["qt"][-1] - c["qt"][0])) > 1e-3 and np.max(np.abs(c["tau"])) > 1.0  # it moved, driven
    np.testing.assert_allclose(c["qt"], n["qt"], atol=1e-11)
    np.testing.assert_allclose(c["qtd"], n["qtd"], atol=1e-8)
    np.testing.assert_allclose(c["tau"], n["tau"], atol=1e-9)
    np.testing.assert_allclose(c["energy_balance"], n["energy_balance"], atol=1e-9)
    np.testing.assert_array_equal(rigs[0].encoder_counts(), rigs[1].encoder_counts())


def test_away_from_the_singularity_it_is_the_reduced_rig():
    # No Coulomb friction and no sticking (the two rigs differ there by design); the same
    # drive, gearbox, rotor inertia and viscous friction; the same volts, 0.1 ms steps.
    robot = Robot.default(backend="c", gravity=GRAVITY)
    q0 = np.radians([120.0, 60.0])
    full = FullRig(robot, q0, coulomb=0.0, substeps=10)
    reduced = Rig(robot, q0=q0, coulomb=0.0, stiction=0.0, substeps=10, engine="c")
    rows = []
    for v in _volts(150, 5, 1.0):
        full.write_volts(v)
        reduced.write_volts(v)
        full.step(1)
        reduced.step(1)
        rows.append((full.qt[:2].copy(), np.array(reduced.q)))
    a, b = (np.array(x) for x in zip(*rows))
    assert np.max(np.abs(a - q0)) > 0.05
    assert reduced.stop_hits == 0
    np.testing.assert_allclose(a, b, atol=1e-9, rtol=0)
    np.testing.assert_array_equal(full.encoder_counts(), reduced.encoder_counts())


def test_the_energy_balance_counts_rotors_drive_and_friction():
    robot = Robot.default(backend="c", gravity=GRAVITY)
    rig = FullRig(robot, np.radians([120.0, 60.0]), [1.0, -0.5], coulomb=0.0)
    for v in _volts(100, 7, 3.0):
        rig.write_volts(v)
        rig.step(1)
    log = rig.log.arrays()
    assert np.max(np.abs(log["tau"])) > 0.1  # the drive did work
    assert rig.certificates["energy_drift_max_J"][0] < 1e-9
    assert rig.certificates["closure_position_max_m"][0] <= 1e-12


@pytest.fixture(scope="module")
def vertical():
    return Robot.default(backend="c", gravity=GRAVITY)


@pytest.fixture(scope="module")
def vertical_plan(vertical):
    return plan_crossing(vertical, SINGULAR, half_length=0.01)  # the planner's search: a few seconds, once


@pytest.mark.parametrize("mounting", ["vertical", "horizontal"])
def test_the_planned_crossing_happens_on_the_rig_with_bounded_volts(mounting, vertical, vertical_plan):
    robot = vertical if mounting == "vertical" else Robot.default(backend="c")
    plan = vertical_plan if mounting == "vertical" else plan_crossing(robot, SINGULAR, half_length=0.01, duration=0.2)
    result = track_crossing(robot, plan)
    assert result.engine == "c"
    (change,) = result.mode_changes  # one change of assembly mode, at the planned instant
    assert abs(change - plan.t_singular) < 1e-3
    measure = result.log["assembly_measure"]
    assert measure[0] * measure[-1] < 0  # it stays crossed
    assert result.saturated == 0 and result.max_volts < result.dac_range
    assert result.max_error_rad < 3e-3  # by the true angles; the encoders resolve 1.5 mrad
    assert result.certificates["closure_position_max_m"] <= 1e-12


def test_a_plan_violating_the_degeneracy_condition_is_refused_before_the_rig_runs(vertical, vertical_plan, monkeypatch):
    plan = vertical_plan
    import fivebar.runtime.crossing.track as track

    def no_rig(*args, **kwargs):
        raise AssertionError("the rig was built for a refused plan")

    monkeypatch.setattr(track, "FullRig", no_rig)
    with pytest.raises(UnboundedTorqueError) as info:
        track_crossing(vertical, plan.path, quintic(plan.duration))
    assert info.value.relative > 1e-3


@pytest.mark.parametrize("kwargs, needle", [
    (dict(drive="servo"), "drive must be 'thesis' or 'voltpaq'"),
    (dict(substeps=0), "substeps must be a whole number"),
    (dict(viscous=[-1.0, 0.0]), "viscous must be finite and >= 0"),
    (dict(coulomb=np.zeros(3)), "coulomb (shape (3,)) must broadcast"),
    (dict(engine="gpu"), "engine must be"),
])
def test_bad_rig_inputs_are_typed_errors(kwargs, needle):
    from fivebar.runtime import FivebarError
    robot = Robot.default(backend="c")
    with pytest.raises(FivebarError) as info:
        FullRig(robot, **kwargs)
    assert needle in str(info.value)


def test_the_dac_refuses_non_finite_volts_and_quantises():
    from fivebar.runtime import NonFiniteError
    rig = FullRig(Robot.default(backend="c"))
    with pytest.raises(NonFiniteError):
        rig.write_volts([np.nan, 0.0])
    out = rig.write_volts([0.0012, 50.0])
    lsb = 2 * rig.dac_range / 2 ** rig.dac_bits
    assert out[0] == pytest.approx(lsb * round(0.0012 / lsb)) and out[1] == pytest.approx(rig.dac_codes[1] * lsb)
