"""Simulator, emulated rig, controllers and tuning."""
import json
from pathlib import Path

import numpy as np
import pytest

from fivebar.runtime import Robot
from fivebar.runtime.control import PID, ModelBased
from fivebar.runtime.experiment import ideal_pid, run_on_rig, step_metrics
from fivebar.runtime.rig import Rig
from fivebar.runtime.simulate import SimulationError
from fivebar.runtime.tuning import (TABLE13_GAINS, classify, linearised_ultimate_gain, relay_test, ultimate_gain,
                                    zn_gains)

CAL = np.radians([150.0, 30.0])
T10 = np.radians([133.4, 41.7])


def test_rk4_and_solve_ivp_agree_on_the_table13_step(robot):
    a = ideal_pid(robot, CAL, T10, TABLE13_GAINS, duration=1.0)
    b = ideal_pid(robot, CAL, T10, TABLE13_GAINS, duration=1.0, method="solve_ivp")
    assert np.array_equal(a.t, b.t)
    assert np.abs(a.q - b.q).max() < 1e-4
    assert np.abs(a.q[-1] - T10).max() < np.radians(0.1)  # it gets there


def test_simulation_error_keeps_the_log(robot):
    # A set-point outside the workspace: the run stops at the boundary, log kept.
    with pytest.raises(SimulationError) as info:
        ideal_pid(robot, CAL, np.radians([150.0, -170.0]), TABLE13_GAINS, duration=1.0)
    log = info.value.log
    assert len(log.t) > 10 and np.all(np.isfinite(log.q))
    assert log.t[-1] < 1.0


def test_logs_save_with_named_columns(robot, tmp_path):
    tr = ideal_pid(robot, CAL, T10, TABLE13_GAINS, duration=0.05)
    tr.save(tmp_path / "log.csv")
    tr.save(tmp_path / "log.npz")
    header = (tmp_path / "log.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["t_s", "psi11_rad", "dpsi11_rad_s"] and "u0" in header
    data = np.load(tmp_path / "log.npz")
    assert np.allclose(data["psi21_rad"], tr.q[:, 1])
    with pytest.raises(ValueError, match=".csv or .npz"):
        tr.save(tmp_path / "log.txt")


def test_dac_clamps_and_quantises(robot):
    rig = Rig(robot)
    out = rig.write_volts([12.0, 1.23456])
    lsb = 20.0 / 4096
    assert out[0] == pytest.approx(10.0 - lsb) and abs(out[1] - 1.23456) <= lsb / 2
    assert rig.write_volts([0.0, -0.0])[0] == 0.0


def test_encoders_count_4096_per_rev_from_the_start_pose(robot):
    rig = Rig(robot, viscous=0.0, coulomb=0.0, stiction=0.0)
    assert list(rig.encoder_counts()) == [0, 0]
    rig.write_volts([2.0, 0.0])
    rig.step(100)
    counts = rig.encoder_counts()
    assert counts[0] > 0  # positive volts -> positive torque -> psi11 grows -> counts grow
    assert counts[0] == round((rig.q[0] - CAL[0]) * 4096 / (2 * np.pi))
    assert np.allclose(rig.counts_to_angles(counts), rig.q, atol=2 * np.pi / 4096)


def test_drive_gearbox_and_rotor_inertia(robot):
    """From rest, q'' = (M + N^2 Jm)^-1 N V / K_tt (the thesis's drive relation)."""
    rig = Rig(robot, viscous=0.0, coulomb=0.0, stiction=0.0)
    v = rig.write_volts([3.0, -2.0])
    acc = rig._accel(rig.q, np.zeros(2), np.zeros(2, bool))[0]
    M = robot.reduced_inertia(rig.q) + np.diag(50**2 * np.full(2, robot.parameters.rotor_inertia))
    assert np.allclose(acc, np.linalg.solve(M, 50 * v / 98.7745), rtol=1e-12)


def test_voltpaq_stalls_like_the_thesis_and_back_emf_brakes(robot):
    thesis = Rig(robot, drive="thesis")
    amp = Rig(robot, drive="voltpaq")
    for r in (thesis, amp):
        r.write_volts([2.0, 2.0])
    stall_t = thesis._motor_torque_joint_side(np.zeros(2))
    stall_a = amp._motor_torque_joint_side(np.zeros(2))
    assert np.allclose(stall_a, stall_t, rtol=1e-3)
    assert np.all(np.abs(amp._motor_torque_joint_side(np.array([5.0, 5.0]))) < np.abs(stall_a))


def test_free_rig_conserves_energy(robot):
    rig = Rig(robot, viscous=0.0, coulomb=0.0, stiction=0.0, q0=T10, substeps=4)
    rig.qd = np.array([0.8, -0.6])

    def energy():
        M = robot.reduced_inertia(rig.q) + np.diag(np.full(2, 2500 * robot.parameters.rotor_inertia))
        return 0.5 * rig.qd @ M @ rig.qd

    e0 = energy()
    rig.step(300)
    assert abs(energy() - e0) / e0 < 1e-7


def test_sticking_holds_below_breakaway_and_slides_above(robot):
    rig = Rig(robot, batch=(2,), viscous=0.0, coulomb=1.0, stiction=1.5, q0=T10)
    # joint torque = 50 V / 98.77: 2.5 V -> 1.27 N m (< 1.5, held); 3.5 V -> 1.77 N m (moves)
    rig.write_volts(np.array([[2.5, 0.0], [3.5, 0.0]]))
    rig.step(50)
    assert np.allclose(rig.q[0], T10) and rig.q[1, 0] > T10[0] + 1e-4


def test_pid_anti_windup_and_saturation():
    pid = PID([1.0, 1.0], [10.0, 10.0], [0.0, 0.0], dt=1e-3)
    for _ in range(1000):
        v = pid.volts([1.0, 0.001], [0.0, 0.0])  # joint 11 saturated, joint 21 not
    assert v[0] == 10.0 and abs(v[1]) < 10.0
    assert pid.integral[0] == 0.0  # saturated from the first sample: never wound up
    assert pid.integral[1] == pytest.approx(1000 * 1e-3 * 0.001, rel=1e-9)  # unsaturated: integrates
    with pytest.raises(ValueError, match="kp must be finite and >= 0"):
        PID([-1.0, 1.0], [0, 0], [0, 0], dt=1e-3)


def test_gravity_compensation_removes_the_sag(robot):
    vertical = Robot(robot.parameters.with_gravity((0.0, -9.81)), backend="c")
    horizontal = Robot(robot.parameters, backend="c")  # the same PD, its model without gravity
    final = {}
    for name, model in (("pd+g", vertical), ("pd", horizontal)):
        ctrl = ModelBased(model, kp=[20.0, 20.0], kd=[1.0, 1.0], mode="pd+g")
        rig = Rig(vertical, q0=T10, viscous=0.0, coulomb=0.0, stiction=0.0, counts_per_rev=2**24)
        final[name] = run_on_rig(rig, ctrl, T10, 1.0).q[-1]
    assert np.abs(final["pd+g"] - T10).max() < np.radians(0.01)
    assert np.abs(final["pd"] - T10).max() > np.radians(0.5)


def test_step_metrics_on_a_known_response():
    from fivebar.runtime.simulate import Trajectory
    t = np.linspace(0, 1, 1001)
    q = (1 - np.exp(-t / 0.1))[:, None] * np.array([1.0, -2.0])
    m = step_metrics(Trajectory(t, q, np.gradient(q, t, axis=0)), [0.0, 0.0], [1.0, -2.0], min_band=0.0)
    # 2 % band of a first-order step: t = 0.1 ln 50 = 0.391 s
    assert np.allclose(m["settling_time"], 0.1 * np.log(50), atol=2e-3)
    assert np.allclose(m["overshoot"], 0.0)
    assert np.allclose(m["error_percent"], np.exp(-0.95 / 0.1) * 100, rtol=0.5)


def test_classifier():
    t = np.linspace(0, 2, 4001)
    w = 2 * np.pi * 5
    assert classify(t, np.exp(0.5 * t) * np.sin(w * t))[0] == "growing"
    assert classify(t, np.exp(-0.5 * t) * np.sin(w * t))[0] == "decaying"
    kind, ratio, period = classify(t, np.sin(w * t))
    assert kind == "sustained" and period == pytest.approx(0.2, rel=1e-2)


def test_table12_follows_from_tables_4_and_11():
    kp, ki, kd = zn_gains([1.0, 2.15], [0.04, 0.04])
    assert np.allclose(kp, [0.6, 1.29]) and np.allclose(ki, [30.0, 64.5]) and np.allclose(kd, [0.003, 0.00645])


def test_ultimate_gain_three_ways(robot):
    P = robot.parameters
    J = robot.reduced_inertia(T10)[0, 0] + 2500 * P.rotor_inertia
    for b in (0.02, 0.05):
        bis = ultimate_gain(robot, 0, T10, viscous=b, rounds=3)
        lin = linearised_ultimate_gain(J, b, 1e-3)
        rel = relay_test(robot, 0, T10, viscous=b)
        assert bis["kcr"] == pytest.approx(lin[0], rel=0.3)
        assert bis["tcr"] == pytest.approx(lin[1], rel=0.15)
        assert rel["ku"] == pytest.approx(bis["kcr"], rel=0.45)
    # More viscous damping -> a higher ultimate gain (the sampled loop's delay eats less margin).
    assert ultimate_gain(robot, 0, T10, viscous=0.05, rounds=2)["kcr"] > ultimate_gain(robot, 0, T10, viscous=0.02, rounds=2)["kcr"]


def test_friction_fit_report_is_reproduced(robot):
    from fivebar.runtime.identify import TABLE15, holdout, steady_state_errors
    report = json.loads((Path(__file__).resolve().parents[1] / "docs" / "rig_fit.json").read_text())
    fit = report["fit"]
    P = robot.parameters
    assert np.allclose(P.coulomb, fit["coulomb"], rtol=0, atol=0)
    assert np.allclose(P.stiction, fit["stiction"], rtol=0, atol=0)
    assert np.allclose(P.viscous, fit["viscous"], rtol=0, atol=0)
    got = steady_state_errors(robot, list(TABLE15), [P.coulomb], [P.viscous], [P.stiction])[0]
    assert np.allclose(got, fit["simulated_deg"], atol=1e-9)
    assert np.sqrt(np.mean((got - np.array(fit["printed_deg"])) ** 2)) < 0.35
    # bounded by the drive: no friction torque above motor_nominal_torque x gear_ratio
    assert max(fit["stiction"]) <= P.motor_nominal_torque * P.gear_ratio + 1e-12
    hold = holdout(robot, P.coulomb, P.viscous, P.stiction)
    assert np.allclose(hold["simulated_deg"], report["holdout_table16"]["simulated_deg"], atol=1e-9)


def test_motor_side_encoders_count_n_times_more(robot):
    joint = Rig(robot, q0=T10, coulomb=0.0, stiction=0.0)
    motor = Rig(robot, q0=T10, coulomb=0.0, stiction=0.0, encoder_side="motor")
    for r in (joint, motor):
        r.write_volts([5.0, 0.0])
        r.step(50)
    assert motor.counts_per_rev == 50 * joint.counts_per_rev
    assert abs(motor.encoder_counts()[0] - 50 * joint.encoder_counts()[0]) <= 50


def test_cartesian_setpoint_through_inverse_kinematics(robot):
    """Fig. 34: a tool set-point becomes joint set-points; the rig brings the tool there."""
    from fivebar.runtime.control import joint_setpoint
    target = np.array([0.050, 0.170])
    sp = joint_setpoint(robot, target)
    rig = Rig(robot, coulomb=0.0, stiction=0.0)
    pid = PID([1.7, 2.3], [5.0, 5.0], [0.1, 0.1], dt=1e-3)
    traj = run_on_rig(rig, pid, sp, 1.5)
    # within the encoders' resolution: 2 pi / 4096 rad on ~0.25 m of lever is ~0.4 mm
    assert np.linalg.norm(robot.tool_position(traj.q[-1]) - target) < 5e-4


def test_pid_law_hand_check_of_eq_6_7():
    """control.PID (the generated law) against eq 6.7 worked by hand on two samples: the filter
    coefficient from the cut-off and the rate, the integral held per joint while that joint saturates."""
    dt, fc = 1e-3, 200.0
    alpha = 1.0 - np.exp(-2 * np.pi * fc * dt)
    pid = PID([1.0, 1.0], [10.0, 10.0], [0.1, 0.1], dt=dt, torque_to_voltage=1.0, v_limit=1.0, derivative_cutoff=fc)
    assert pid.alpha == pytest.approx(alpha, rel=1e-15)
    # Sample 1: no derivative kick, joint 0 saturates (u = 2 + 10 * 2e-3 > 1), joint 1 does not.
    u1 = pid.motor_torque([2.0, 0.5], [0.0, 0.0])
    assert u1 == pytest.approx([2.0, 0.5 + 10 * 0.5 * dt], rel=1e-14)
    assert pid.integral == pytest.approx([0.0, 0.5 * dt], rel=1e-14)
    # Sample 2: the errors move; the filtered derivative (-71.5 rad/s) turns joint 0's output
    # negative, saturated against its error's sign: that joint integrates again.
    u2 = pid.motor_torque([2.0, 0.5], [0.1, 0.1])
    d = alpha * (np.array([-0.1, -0.1]) / dt)
    assert pid.d_filtered == pytest.approx(d, rel=1e-14)
    assert pid.integral == pytest.approx([1.9 * dt, 0.5 * dt + 0.4 * dt], rel=1e-14)
    assert u2 == pytest.approx([1.9 + 10 * 1.9 * dt + 0.1 * d[0], 0.4 + 10 * 0.9 * dt + 0.1 * d[1]], rel=1e-13)
    # Saturating against the error's sign does integrate (it unwinds).
    pid.reset()
    pid.integral, pid.prev_error, pid.d_filtered = np.array([-1.0, 0.0]), np.array([0.5, 0.0]), np.zeros(2)
    pid.motor_torque([0.5, 0.0], [0.0, 0.0])
    assert pid.integral[0] == pytest.approx(-1.0 + 0.5 * dt)


def test_pid_law_is_written_once():
    """The PID's arithmetic lives in derive/laws.py: the runtime PID, the drawing client, the C
    loop (scalar and lanes) and MATLAB's pid_step call the generated law and none carries its own
    (the drawing client runs the generated law's own code on floats: drawing/scalar.py)."""
    from importlib import resources
    runtime = Path(str(resources.files("fivebar.runtime")))
    generated = Path(str(resources.files("fivebar.generated")))
    # control.PID calls pid_step; the drawing client runs the registry's "pid+ff" (eq 6.7 on both
    # joints plus a per-sample feed-forward, generated from derive/controllers.py).
    for path, call in ((runtime / "control.py", "laws.pid_step("),
                       (runtime / "drawing" / "client.py", 'scalar_law(_PID_FF["law"])')):
        text = path.read_text()
        assert call in text and "winding" not in text and "0.7 *" not in text and "trial" not in text, path
    assert 'registry.CONTROLLERS["pid+ff"]' in (runtime / "drawing" / "client.py").read_text()
    loop = (generated / "physical_loop.c").read_text()
    # The loop runs the registered controller "pid" (derive/controllers.py): eq 6.7's law
    # inlined on both joints, printed once, called by the scalar loop and the lanes.
    body = loop.split("static inline __attribute__((always_inline)) void fivebar_physical_law_ctrl_pid(")[1]
    assert loop.count("fivebar_physical_law_ctrl_pid(") == 3  # the law, the scalar loop, the lanes
    assert "winding" not in loop and body.count("trial") >= 2
    matlab = (generated / "matlab" / "physical_pid_step.m").read_text()
    assert "integral_new = " in matlab
    assert (generated / "laws.py").is_file()


def test_filter_cutoffs_come_from_the_description(robot):
    """[control] derivative_cutoff and velocity_cutoff of a description reach the PID bound to a rig
    and run_on_rig's rate estimate; without [control] the defaults are 200 Hz and 50 Hz."""
    import dataclasses
    from fivebar.description import DEFAULT_DERIVATIVE_CUTOFF, DEFAULT_VELOCITY_CUTOFF
    P = robot.parameters
    assert (P.derivative_cutoff, P.velocity_cutoff) == (DEFAULT_DERIVATIVE_CUTOFF, DEFAULT_VELOCITY_CUTOFF) == (200.0, 50.0)
    pid = PID(*TABLE13_GAINS, dt=1e-3)
    assert pid.alpha == pytest.approx(1 - np.exp(-2 * np.pi * 200.0 * 1e-3))
    slow = Robot(dataclasses.replace(P, derivative_cutoff=20.0), backend="c")
    pid.bind(slow.parameters)
    assert pid.alpha == pytest.approx(1 - np.exp(-2 * np.pi * 20.0 * 1e-3))
    fixed = PID(*TABLE13_GAINS, dt=1e-3, derivative_cutoff=None)
    fixed.bind(slow.parameters)
    assert fixed.alpha == 1.0  # given explicitly: kept
    # The rate estimate of a model-based run: a lower cut-off lags more, so the runs differ.
    ctl = dict(kp=[85.0, 115.0], kd=[2.0, 2.0])
    runs = [run_on_rig(Rig(Robot(dataclasses.replace(P, velocity_cutoff=fc), backend="c")),
                       ModelBased(robot, **ctl), T10, 0.2) for fc in (50.0, 5.0)]
    explicit = run_on_rig(Rig(robot), ModelBased(robot, **ctl), T10, 0.2, velocity_cutoff=5.0)
    assert np.abs(runs[0].q - runs[1].q).max() > 1e-6
    assert np.array_equal(runs[1].q, explicit.q)
    with pytest.raises(ValueError, match="derivative_cutoff"):
        PID(*TABLE13_GAINS, dt=1e-3, derivative_cutoff=-1.0)


def test_drive_and_friction_laws_by_hand(robot):
    """The generated drive and friction laws against the datasheet relations worked by hand."""
    from fivebar.generated import laws
    P = robot.parameters
    N, ktt, g, lim, kt, R = P.gear_ratio, P.torque_to_voltage, P.amplifier_gain, P.amplifier_limit, \
        P.motor_torque_constant, P.motor_resistance
    args = (N, ktt, g, lim, kt, R)
    assert laws.drive_torque(2.0, 5.0, 1.0, *args) == pytest.approx(N * 2.0 / ktt)  # Table 9's relation, no back EMF
    assert laws.drive_torque(2.0, 0.0, 0.0, *args) == pytest.approx(N * kt * g * 2.0 / R)  # stall: i = g v / R
    # Saturated amplifier (3 x 10 V > 24 V) and the back EMF k_t N q' of the motor.
    assert laws.drive_torque(10.0, 1.5, 0.0, *args) == pytest.approx(N * kt * (lim - kt * N * 1.5) / R)
    volts = np.array([[1.0, -10.0], [0.0, 3.0]])
    assert laws.drive_torque(volts, np.zeros(2), 0.0, *args).shape == (2, 2)
    tau = laws.friction_torque(np.array([-0.2, 0.0, 0.3]), 0.5, 1.3)
    assert tau == pytest.approx([0.1 + 1.3, 0.0, -0.15 - 1.3])
