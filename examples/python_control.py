"""The five-bar in python-control: linearise, ultimate gains, Ziegler-Nichols, step metrics.

    .venv/bin/pip install control
    .venv/bin/python examples/python_control.py

Linearises the reduced model with drive and gearbox at Table 10's pose, finds each joint's
ultimate gain on the sampled (1 kHz, zero-order hold) loop with the other joint held by
its Table 13 PID -- the experiment `fivebar.runtime.tuning.ultimate_gain` runs on the
emulated rig -- applies Table 4's PID rule and reports the step metrics of the result.
"""
from __future__ import annotations

import sys
import warnings

try:
    import control
    import numpy as np

    from fivebar.runtime import Robot
    from fivebar.runtime.linear import held_joint_loop, linearize, pid_closed_loop
    from fivebar.runtime.tuning import TABLE13_GAINS, linearised_ultimate_gain, zn_gains
except ModuleNotFoundError as exc:  # a Python without fivebar or python-control: say how to run it
    sys.exit(f"examples/python_control.py: {exc}; run it with the project's venv, from the repository root: `make venv`, then `.venv/bin/python examples/python_control.py` (or `. .venv/bin/activate` first) (make venv installs python-control too)")

TABLE10_POSE = np.radians([133.4, 41.7])  # rad


def main(verbose: bool = True) -> dict:
    robot = Robot.default(backend="numpy")
    P = robot.parameters
    T = 1.0 / P.sample_rate  # s
    lin = linearize(robot, TABLE10_POSE, viscous=P.viscous, input="motor_torque")
    plant = lin.to_control()  # continuous, states [psi11, psi21, dpsi11, dpsi21]
    kcr, tcr, single = [], [], []
    for joint in (0, 1):
        loop = held_joint_loop(lin, joint, T, TABLE13_GAINS)  # discrete, the other joint PID-held
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # margin notes that it falls back to frequency data
            gm, pm, wpc, wgc = control.margin(loop)
        kcr.append(gm)
        tcr.append(2 * np.pi / wpc)
        # The project's one-joint formula: J = Mt_jj, viscous b, half-sample delay.
        single.append(linearised_ultimate_gain(lin.inertia[joint, joint], P.viscous[joint], T, P.gear_ratio))
    kp, ki, kd = zn_gains(np.array(kcr), np.array(tcr))
    closed = pid_closed_loop(lin, (kp, ki, kd), T)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the cross-coupling entries have a zero final value
        info = control.step_info(closed, SettlingTimeThreshold=0.02)
    result = {
        "plant_poles": plant.poles(),
        "kcr": np.array(kcr), "tcr": np.array(tcr),
        "kcr_single_joint": np.array([s[0] for s in single]), "tcr_single_joint": np.array([s[1] for s in single]),
        "zn_gains": (kp, ki, kd),
        "closed_loop_poles": closed.poles(),
        "overshoot": np.array([info[i][i]["Overshoot"] for i in range(2)]),
        "settling_time": np.array([info[i][i]["SettlingTime"] for i in range(2)]),
    }
    if verbose:
        for j, name in enumerate(("11", "21")):
            print(f"joint {name}: Kcr {kcr[j]:.3f} N m/rad, Tcr {tcr[j]:.4f} s "
                  f"(one joint, half-sample delay: {single[j][0]:.3f}, {single[j][1]:.4f} s)")
        print(f"Table 4 PID rule: Kp {np.round(kp, 3)}, Ki {np.round(ki, 2)}, Kd {np.round(kd, 5)}")
        print(f"closed loop: max |pole| {np.max(np.abs(result['closed_loop_poles'])):.4f}; "
              f"overshoot {np.round(result['overshoot'], 1)} %, settling (2 %) {np.round(result['settling_time'], 3)} s")
    return result


if __name__ == "__main__":
    main()
