"""The crossing planner (issue 18): the degeneracy condition met, bounded torques, the plan
followed through the singularity in the full-coordinate simulator, violations refused."""
import numpy as np
import pytest

from fivebar.runtime import FivebarError, Robot
from fivebar.runtime.crossing import (CrossingPlanError, UnboundedTorqueError, check_crossing, plan_crossing, quintic,
                                      singular_configuration)
from fivebar.runtime.crossing.record import issue_singular_configuration, open_loop_check
from fivebar.runtime.fullcoord import fullcoord_module, parameters_of


@pytest.fixture(scope="module")
def vertical():
    return Robot.default(backend="auto", gravity=(0.0, -9.81))


@pytest.fixture(scope="module")
def horizontal():
    return Robot.default(backend="auto")


@pytest.fixture(scope="module")
def qs(vertical):
    return issue_singular_configuration(vertical)


@pytest.fixture(scope="module")
def plan(horizontal, qs):
    return plan_crossing(horizontal, qs, half_length=0.01)


def test_the_singular_configuration_is_singular_and_closed(vertical, qs):
    out, status = fullcoord_module("physical").measures(qs, np.zeros(4), parameters_of(vertical))
    assert status == 0
    assert abs(out[4]) < 1e-12  # the assembly measure
    assert np.max(np.abs(out[5:7])) < 1e-12  # the loop closes


def test_the_plan_meets_the_condition_with_bounded_torques(horizontal, plan):
    assert plan.relative_residual < 1e-9
    limit = horizontal.parameters.dac_range / horizontal.parameters.torque_to_voltage
    assert 0 < plan.peak_torque() < limit
    # Continuous through the crossing: the torque at t_s +- d tends to the one at t_s.
    at = plan.torque(plan.t_singular)[0]
    for d in (1e-3, 1e-5, 1e-7):
        near = plan.torque(plan.t_singular + np.array([-d, d]))
        assert np.max(np.abs(near - at)) < 0.01 * np.max(np.abs(at)) + 10 * d


def test_the_plan_is_a_motion_of_the_mechanism(horizontal, plan):
    t = np.linspace(0, plan.duration, 97)
    q, qd, qdd = plan.state(t)
    out, status = fullcoord_module("physical").constraints(q, parameters_of(horizontal))
    assert not status.any()
    assert np.max(np.abs(out[:, :2])) < 1e-12
    A = out[:, 2:].reshape(-1, 2, 4)
    assert np.max(np.abs(np.einsum("kij,kj->ki", A, qd))) < 1e-12
    # Rates and accelerations are the derivatives of the positions (central differences).
    h = 1e-5
    qp, qdp, _ = plan.state(t[1:-1] + h)
    qm, qdm, _ = plan.state(t[1:-1] - h)
    np.testing.assert_allclose((qp - qm) / (2 * h), qd[1:-1], atol=1e-6)
    np.testing.assert_allclose((qdp - qdm) / (2 * h), qdd[1:-1], atol=1e-5)
    # Rest to rest, and across the singularity once.
    assert np.max(np.abs(qd[[0, -1]])) < 1e-12
    sing = np.sin(q[:, 1] + q[:, 3] - q[:, 0] - q[:, 2])
    assert np.count_nonzero(np.diff(np.sign(sing))) == 1


def test_the_planned_torque_produces_the_planned_acceleration(horizontal, plan):
    # The planner's inverse dynamics (M~, C~, G~ and the constraint Jacobian of the model
    # module) against the generated constrained forward dynamics of the fullcoord module.
    t = np.concatenate([np.linspace(0.01, plan.duration - 0.01, 25), plan.t_singular + np.array([-1e-4, 1e-4])])
    q, qd, qdd = plan.state(t)
    tau = plan.torque(t)
    out, status = fullcoord_module("physical").dynamics(q, qd, tau, parameters_of(horizontal), 0.0, 0.0)
    assert not status.any()
    np.testing.assert_allclose(out[:, :4], qdd, atol=1e-9 * (1 + np.max(np.abs(qdd))))


def test_open_loop_the_simulator_follows_the_plan_through_the_singularity(horizontal, plan):
    check = open_loop_check(horizontal, plan, dt=2e-4)
    assert check["max_deviation_rad"] < 1e-6
    assert len(check["mode_changes_s"]) == 1 and abs(check["mode_changes_s"][0] - plan.t_singular) < 1e-5
    assert check["certificates"]["closure_position_max_m"] <= 1e-12


def test_under_gravity_too(vertical, qs):
    plan = plan_crossing(vertical, qs, half_length=0.01)
    assert plan.relative_residual < 1e-9 and np.isfinite(plan.peak_torque())
    check = open_loop_check(vertical, plan, dt=1e-4)
    assert check["max_deviation_rad"] < 1e-4
    assert len(check["mode_changes_s"]) == 1 and abs(check["mode_changes_s"][0] - plan.t_singular) < 1e-4


def test_a_time_law_blind_to_the_condition_is_refused(horizontal, plan):
    with pytest.raises(UnboundedTorqueError) as info:
        check_crossing(horizontal, plan.path, quintic(plan.duration))
    err = info.value
    assert isinstance(err, FivebarError) and err.relative > 0.1
    assert "grows without bound" in str(err)
    # The torque it needs grows like 1 / |t - t_s|: towards tenfold per decade.
    peaks = np.array([tau for _, tau in err.growth])
    ratios = peaks[1:] / peaks[:-1]
    assert np.all(ratios > 5) and abs(ratios[-1] - 10.0) < 0.2


def test_bad_inputs(horizontal, qs):
    regular = horizontal.full_coordinates(np.radians([120.0, 60.0]))
    with pytest.raises(CrossingPlanError, match="not at a parallel singularity"):
        plan_crossing(horizontal, regular)
    with pytest.raises(CrossingPlanError, match="half_length must be in"):
        plan_crossing(horizontal, qs, half_length=1.0)
    with pytest.raises(CrossingPlanError, match="4 finite full coordinates"):
        plan_crossing(horizontal, [1.0, 2.0])
    with pytest.raises(CrossingPlanError, match="duration must be in"):
        plan_crossing(horizontal, qs, duration=-1.0)
    # From near the singular set back onto it.
    again = singular_configuration(horizontal, qs + np.array([0.0, 1e-3, 0.0, 0.0]))
    np.testing.assert_allclose(again, qs, atol=1e-9)


def test_after_its_duration_the_plan_rests_at_its_end(plan):
    q_end, qd_end, qdd_end = plan.state(plan.duration)
    q_late, qd_late, qdd_late = plan.state(plan.duration + 0.5)
    np.testing.assert_array_equal(q_late, q_end)
    assert np.max(np.abs(qd_late)) < 1e-12 and np.max(np.abs(qdd_late)) < 1e-9
    np.testing.assert_allclose(plan.torque(plan.duration + 0.5), plan.torque(plan.duration), atol=1e-12)
