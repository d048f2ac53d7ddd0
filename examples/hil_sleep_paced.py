"""Joint position control paced by time.sleep, with the card's watchdog -- written for Quanser's API.

Runs unchanged on the real card (with Quanser's Python API installed) and on the
emulated one:

    python examples/hil_sleep_paced.py                  # the real Q4
    fivebar hil run examples/hil_sleep_paced.py         # the emulated Q4 and robot

Immediate I/O only: read the encoders, compute a PI+D law (Table 13's Kp and Kd, a larger
Ki as in examples/hil_position_control.py; motor torque -> volts with Table 9's 98.7745
V/(N m)), write the analog outputs, reload the watchdog, sleep. If the loop stalls for
longer than the watchdog timeout (0.1 s), the card drops both outputs to 0 V by itself.

    python examples/hil_sleep_paced.py [PSI11_DEG PSI21_DEG [SECONDS]]
"""
import array
import math
import sys
import time

try:
    from quanser.hardware import HIL, HILError
except ModuleNotFoundError as exc:  # neither Quanser's API nor `fivebar hil run`: say how to run it
    sys.exit(f"examples/hil_sleep_paced.py: {exc} (Quanser's API for the real card); on the emulated Q4 run it as "
             "`.venv/bin/fivebar hil run examples/hil_sleep_paced.py` (after `make venv`), which serves quanser.hardware")

CALIBRATION_DEG = (150.0, 30.0)  # Table 14: the encoders are zeroed here
COUNTS_PER_REV = 4096
KP, KI, KD = (1.7, 2.3), (5.0, 5.0), (0.1, 0.1)
TORQUE_TO_VOLTAGE = 98.7745
PERIOD = 0.002  # s, the sleep between samples
WATCHDOG = 0.1  # s


def run(target_deg=(140.0, 40.0), seconds=1.5):
    card = HIL("q4", "0")
    channels = array.array("I", [0, 1])
    counts = array.array("i", [0, 0])
    volts = array.array("d", [0.0, 0.0])
    try:
        card.write_analog(channels, 2, volts)
        card.set_encoder_counts(channels, 2, counts)
        card.watchdog_set_analog_expiration_state(channels, 2, array.array("d", [0.0, 0.0]))
        card.watchdog_start(WATCHDOG)
        target = [math.radians(v) for v in target_deg]
        integral, previous, angles = [0.0, 0.0], None, list(map(math.radians, CALIBRATION_DEG))
        start = last = time.monotonic()
        while time.monotonic() - start < seconds:
            card.read_encoder(channels, 2, counts)
            now = time.monotonic()
            dt = max(now - last, 1e-4)
            last = now
            angles = [math.radians(CALIBRATION_DEG[j]) + counts[j] * 2 * math.pi / COUNTS_PER_REV for j in range(2)]
            error = [target[j] - angles[j] for j in range(2)]
            previous = previous or error
            for j in range(2):
                integral[j] += error[j] * dt
                torque = KP[j] * error[j] + KI[j] * integral[j] + KD[j] * (error[j] - previous[j]) / dt
                volts[j] = max(-10.0, min(10.0, torque * TORQUE_TO_VOLTAGE))
            previous = error
            card.write_analog(channels, 2, volts)
            if not card.watchdog_reload():
                print("watchdog expired: the outputs were dropped to 0 V", file=sys.stderr)
                break
            time.sleep(PERIOD)
        return [math.degrees(a) for a in angles]
    except HILError as exc:
        print(f"HIL error {exc.error_code}: {exc.get_error_message()}", file=sys.stderr)
        raise
    finally:
        card.watchdog_stop()
        card.write_analog(channels, 2, array.array("d", [0.0, 0.0]))
        card.close()


if __name__ == "__main__":
    args = [float(a) for a in sys.argv[1:]]
    target = tuple(args[:2]) if len(args) >= 2 else (140.0, 40.0)
    seconds = args[2] if len(args) >= 3 else 1.5
    final = run(target, seconds)
    print(f"final joint angles: psi11 = {final[0]:.2f} deg, psi21 = {final[1]:.2f} deg (target {target})")
