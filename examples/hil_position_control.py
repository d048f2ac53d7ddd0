"""Joint position control of the Quanser 2-DOF robot, written against the HIL API only.

Runs on the real card by changing one line:

    from quanser.hardware import HIL, HILError, Clock        # the real Q4
    from fivebar.runtime.quarc import HIL, HILError, Clock   # the emulated rig (this file)

The shape of Quanser's own position-control example: open the card, write 0 V, zero the
encoders at the calibration pose (Table 14: 150 deg, 30 deg), read the encoders in a
1 kHz hardware-clocked task, compute the PID of eq 6.7 (Table 13's Kp, Kd; motor torque ->
volts with Table 9's 98.7745 V/(N m)), write the two analog outputs; finally stop the
task, write 0 V and close.

    python examples/hil_position_control.py [PSI11_DEG PSI21_DEG [SECONDS]]
"""
import math
import sys

try:
    import numpy as np

    from fivebar.runtime.quarc import HIL, HILError, Clock
except ModuleNotFoundError as exc:  # a Python without fivebar: say how to run it
    sys.exit(f"examples/hil_position_control.py: {exc}; run it with the project's venv, from the repository root: `make venv`, then `.venv/bin/python examples/hil_position_control.py` (or `. .venv/bin/activate` first)")

CALIBRATION_DEG = (150.0, 30.0)        # Table 14: the encoders read zero here
COUNTS_PER_REV = 4096                  # X4 quadrature on the joint shafts
FREQUENCY = 1000.0                     # Hz
# Table 13's Kp and Kd (motor side, per rad). Its Ki = 0.1 leaves the robot stuck ~0.5 deg
# short in the joints' friction band (Table 15); Ki = 5 lets the integral break free.
KP, KI, KD = (1.7, 2.3), (5.0, 5.0), (0.1, 0.1)
TORQUE_TO_VOLTAGE = 98.7745            # V/(N m), Table 9
V_LIMIT = 10.0


def run(target_deg=(120.0, 60.0), seconds=2.0, log=None):
    """Move to ``target_deg`` and hold; returns the final joint angles (deg)."""
    card = HIL("q4", "0")
    channels = np.array([0, 1], dtype=np.uint32)
    counts = np.zeros(2, dtype=np.int32)
    volts = np.zeros(2, dtype=np.float64)
    task = None
    try:
        card.write_analog(channels, 2, volts)
        card.set_encoder_counts(channels, 2, np.zeros(2, dtype=np.int32))
        task = card.task_create_encoder_reader(int(FREQUENCY / 10), channels, 2)
        card.task_start(task, Clock.HARDWARE_CLOCK_0, FREQUENCY, int(seconds * FREQUENCY))
        target = [math.radians(v) for v in target_deg]
        integral, previous = [0.0, 0.0], None
        dt = 1.0 / FREQUENCY
        angles = [math.radians(v) for v in CALIBRATION_DEG]
        while card.task_read_encoder(task, 1, counts) > 0:
            angles = [math.radians(CALIBRATION_DEG[j]) + counts[j] * 2 * math.pi / COUNTS_PER_REV for j in range(2)]
            error = [target[j] - angles[j] for j in range(2)]
            if previous is None:
                previous = error
            for j in range(2):
                integral[j] += error[j] * dt
                torque = KP[j] * error[j] + KI[j] * integral[j] + KD[j] * (error[j] - previous[j]) / dt
                volts[j] = max(-V_LIMIT, min(V_LIMIT, torque * TORQUE_TO_VOLTAGE))
            previous = error
            card.write_analog(channels, 2, volts)
            if log is not None:
                log.append([math.degrees(a) for a in angles])
        return [math.degrees(a) for a in angles]
    except HILError as exc:
        print(f"HIL error {exc.error_code}: {exc.get_error_message()}", file=sys.stderr)
        raise
    finally:
        if task is not None:
            card.task_stop(task)
            card.task_delete(task)
        card.write_analog(channels, 2, np.zeros(2, dtype=np.float64))
        card.close()


if __name__ == "__main__":
    args = [float(a) for a in sys.argv[1:]]
    target = tuple(args[:2]) if len(args) >= 2 else (120.0, 60.0)
    seconds = args[2] if len(args) >= 3 else 2.0
    final = run(target, seconds)
    print(f"final joint angles: psi11 = {final[0]:.3f} deg, psi21 = {final[1]:.3f} deg (target {target})")
