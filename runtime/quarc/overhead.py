"""Where a task-paced client's time goes per sample: ``python -m fivebar.runtime.quarc.overhead``.

Runs the thesis loop through the emulated Q4 in lockstep (:func:`.timing.thesis_loop`: one
encoder sample from a 1 kHz task, Table 13's PD, two analog outputs written) and splits the
client thread's CPU time per sample into

- ``c_call_us``: the board's one C call per sample (``board_sample``: DAC, the rig's RK4
  substeps, the counts), timed around the foreign call itself;
- ``client_us``: the client's own arithmetic, the same loop body replayed on the counts the
  run read, without a card;
- ``board_python_us``: the rest -- the HIL calls' Python (checks, the task's clock, the
  buffers), the lock.

CPU time of the client's thread (``time.thread_time``), best of ``repeats``: on a shared
machine it moves far less with the load than the wall clock. A measurement, not a test.
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from . import HIL, configure
from .timing import THESIS_SUBSTEPS, thesis_loop

__all__ = ["breakdown"]


def _card():
    configure(timing="lockstep", substeps=THESIS_SUBSTEPS)
    return HIL("q4", "0")


def _timed_call(card, spent: list):
    """Wrap the plant's C call so that the CPU time inside it adds up in ``spent[0]``."""
    fast = card.plant._fast
    raw, clock = fast.fn, time.thread_time

    def call(*args):
        t = clock()
        hits = raw(*args)
        spent[0] += clock() - t
        return hits
    fast.fn = call


def _client_alone(log, rig) -> float:
    """CPU seconds of the thesis loop's client arithmetic on ``log``'s counts, no card."""
    counts = np.zeros(2, np.int32)
    volts = np.zeros(2)
    cpr, ktt, zero = rig.counts_per_rev, rig.ktt, [float(z) for z in rig.zero]
    target = [math.radians(120.0), math.radians(60.0)]
    kp, kd, dt = (1.7, 2.3), (0.1, 0.1), 1e-3
    previous = None
    out = []
    t = time.thread_time()
    for row in log:  # the body of timing.thesis_loop, the card's two calls replaced by a buffer copy
        counts[0], counts[1] = row
        out.append(counts.tolist())
        err = [target[j] - (zero[j] + counts[j] * (2 * math.pi / cpr)) for j in range(2)]
        previous = previous or err
        for j in range(2):
            u = kp[j] * err[j] + kd[j] * (err[j] - previous[j]) / dt
            volts[j] = max(-10.0, min(10.0, u * ktt))
        previous = err
    return time.thread_time() - t


def breakdown(samples: int = 3000, repeats: int = 5) -> dict:
    """CPU us per sample of the thesis loop through the board, and what it is made of (see module doc)."""
    total, c_part, client = [], [], []
    for _ in range(repeats):
        card = _card()
        try:
            t = time.thread_time()
            thesis_loop(card, samples)  # untimed calls: the total without the timer's own cost
            total.append(time.thread_time() - t)
        finally:
            card.close()
            configure()
        card = _card()
        try:
            spent = [0.0]
            _timed_call(card, spent)
            log = thesis_loop(card, samples)
            c_part.append(spent[0])
            client.append(_client_alone(log, card.rig))
        finally:
            card.close()
            configure()
    per = 1e6 / samples
    full, c_us, client_us = min(total) * per, min(c_part) * per, min(client) * per
    return {"samples": samples, "repeats": repeats, "substeps": THESIS_SUBSTEPS, "total_us": round(full, 2),
            "c_call_us": round(c_us, 2), "client_us": round(client_us, 2),
            "board_python_us": round(full - c_us - client_us, 2),
            "real_time_factor_cpu": round(1000.0 / full, 1)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=3000)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    b = breakdown(args.samples, args.repeats)
    print(f"thesis loop through the board (lockstep, RK4 at {1.0 / b['substeps']:g} ms), CPU time per 1 kHz sample:")
    print(f"  total          {b['total_us']:6.2f} us  ({b['real_time_factor_cpu']:g}x real time)")
    print(f"  board C call   {b['c_call_us']:6.2f} us  (DAC, rig, counts)")
    print(f"  client         {b['client_us']:6.2f} us  (its own arithmetic)")
    print(f"  board Python   {b['board_python_us']:6.2f} us  (the HIL calls, the task's clock, the lock)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
