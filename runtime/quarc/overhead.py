"""How much the HIL path costs per sample, apart from the rig: ``python -m fivebar.runtime.quarc.overhead``.

Runs the thesis's loop shape (one encoder sample from a 1 kHz task, two analog outputs
written) through the emulated Q4 in lockstep, once against a stand-in rig that does no
physics (the emulator's own overhead) and once against the real rig; prints us/sample
and the real-time factor. A measurement, not a test.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from . import HIL, Clock, configure


class _NullRig:
    """The Rig interface with no physics (holds q, counts with the same formula)."""

    def __init__(self, rig):
        self.robot, self.sample_rate, self.counts_per_rev = rig.robot, rig.sample_rate, rig.counts_per_rev
        self.q, self.qd, self.t, self.zero = rig.q.copy(), rig.qd.copy(), 0.0, rig.zero.copy()
        self.volts = np.zeros(2)
        self.stop_hits = np.zeros((), dtype=np.int64)

    def step(self, n=1):
        self.t += n / self.sample_rate

    def write_volts(self, v):
        self.volts = np.asarray(v, float).copy()
        return self.volts

    def encoder_counts(self):
        return np.floor((self.q - self.zero) * self.counts_per_rev / (2 * np.pi) + 0.5).astype(np.int64)

    def counts_to_angles(self, c):
        return self.zero + np.asarray(c, float) * (2 * np.pi / self.counts_per_rev)


def loop(samples: int, null_rig: bool) -> float:
    """Seconds per sample of the thesis loop through the emulated card."""
    configure(timing="lockstep")
    card = HIL("q4", "0")
    try:
        if null_rig:
            card.plant.rig = _NullRig(card.rig)
        channels = np.array([0, 1], dtype=np.uint32)
        counts = np.zeros(2, dtype=np.int32)
        volts = np.zeros(2)
        task = card.task_create_encoder_reader(100, channels, 2)
        card.task_start(task, Clock.HARDWARE_CLOCK_0, 1000.0, samples)
        t0 = time.perf_counter()
        while card.task_read_encoder(task, 1, counts) > 0:
            volts[0] = 1e-3 * (100 - counts[0])
            volts[1] = 1e-3 * (100 - counts[1])
            card.write_analog(channels, 2, volts)
        return (time.perf_counter() - t0) / samples
    finally:
        card.close()
        configure()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=2000)
    args = parser.parse_args(argv)
    hil = min(loop(args.samples, True) for _ in range(5))  # best of 5: the machine may be shared
    full = min(loop(max(args.samples // 4, 100), False) for _ in range(2))
    print(f"HIL path alone: {hil * 1e6:.1f} us/sample ({1e-3 / hil:.0f}x real time at 1 kHz)")
    print(f"with the rig:   {full * 1e6:.1f} us/sample ({1e-3 / full:.2f}x real time at 1 kHz)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
