"""The robot behind the card: the emulated rig, advanced in plant time.

The plant has one clock, ``t`` (s since the robot was set up; it keeps running across a
close and reopen of the card within a process). The board advances it (see :mod:`.board`
for when); here it is integrated: whole rig samples in one call of the rig's loop, and a
remainder shorter than one rig sample as one shorter step.

Stops are the rig's own (:class:`fivebar.runtime.rig.Rig`): the stop short of the parallel
singularity and the joint ranges the card hands it (``joint_limits``). A runaway controller
ends with the robot held against a stop and the encoders still reading. The plant only
counts the rig's stop events (``stops``); the first one issues a :class:`PlantStopWarning`.
"""
from __future__ import annotations

import math
import os
import sys
import threading
import warnings

import numpy as np

__all__ = ["Plant", "PlantStopWarning"]

_TWO_PI = 2.0 * math.pi


def _user_stacklevel() -> int:
    """The warnings stacklevel of the first caller outside this package (seen from _stopped)."""
    here = os.path.dirname(os.path.abspath(__file__))
    frame, level = sys._getframe(2), 2
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(here):
        frame, level = frame.f_back, level + 1
    return level


def _hits(rig) -> int:
    """How many stop events the rig has counted."""
    h = rig.stop_hits
    return int(h) if getattr(h, "ndim", 0) == 0 else int(h.sum())


class PlantStopWarning(RuntimeWarning):
    """The emulated robot reached a stop (a joint range or the stop before the singularity)."""


class Plant:
    """The emulated rig in plant time ``t`` (s); ``stops`` counts the rig's stop events."""

    def __init__(self, rig):
        self.rig = rig
        self.fs = float(rig.sample_rate)
        self.t = 0.0
        self.stops = 0
        self.held = False     # the last advance met a stop
        self._warned = False
        self.pending = None   # a warning raised on the plant clock's thread, for the client's next call
        self._seen = _hits(rig)
        self._volts_buffer = np.zeros(2)
        self._last_volts = (None, None)
        self._rig_volts = None
        self.scale = _TWO_PI / rig.counts_per_rev
        self._stepper = None
        self._bound = None  # what the stepper was bound to: (q, qd, volts, stop_hits, sample_rate)

    # --- time ------------------------------------------------------------------------

    def advance(self, dt: float) -> None:
        """Integrate ``dt`` seconds under the voltages last written."""
        if dt <= 1e-12:
            return
        self.t += dt
        n = dt * self.fs
        if -1e-9 < n - 1.0 < 1e-9:  # one rig sample (a 1 kHz task on the 1 kHz rig): the common case
            self._step(1)
            self._count()
            return
        whole = int(n + 1e-6)
        if whole:
            self._step(whole)
        rest = dt - whole / self.fs
        if rest > 1e-9:
            self._short_step(rest)
        self._count()

    def _step(self, n: int) -> None:
        """``n`` rig samples through the rig's lean stepper, bound again whenever the rig's
        arrays or sample rate are not the ones it was bound to."""
        rig = self.rig
        b = self._bound
        if (b is None or b[0] is not rig.q or b[1] is not rig.qd or b[2] is not rig.volts
                or b[3] is not rig.stop_hits or b[4] != rig.sample_rate):
            make = getattr(rig, "stepper", None)
            self._stepper = rig.step if make is None else make()
            self._bound = (rig.q, rig.qd, rig.volts, rig.stop_hits, rig.sample_rate)
        self._stepper(n)

    def _short_step(self, dt: float) -> None:
        """One rig step of ``dt`` < 1/fs seconds (a task rate the rig's rate does not divide)."""
        rig = self.rig
        saved = rig.sample_rate
        rig.sample_rate = 1.0 / dt
        try:
            rig.step(1)
        finally:
            rig.sample_rate = saved

    def _count(self) -> None:
        h = self.rig.stop_hits
        hits = int(h) if h.ndim == 0 else int(h.sum())
        if hits == self._seen:
            self.held = False
            return
        self.stops += hits - self._seen
        self._seen = hits
        self.held = True
        if not self._warned:
            self._warned = True
            self.pending = (f"the emulated robot hit a stop (a joint range or the stop short of the parallel "
                            f"singularity) at t = {self.t:.3f} s; it is held there and the encoders keep reading")
            if not getattr(threading.current_thread(), "plant_clock", False):
                self.issue_pending()

    def issue_pending(self) -> None:
        """Issue the stop warning in the client's thread, pointing at the client's call."""
        message, self.pending = self.pending, None
        warnings.warn(message, PlantStopWarning, stacklevel=_user_stacklevel())

    # --- I/O -------------------------------------------------------------------------

    def write_volts(self, v0: float, v1: float) -> None:
        """The DAC outputs of joints 11 and 21 (V); the rig's DAC is only touched on a change."""
        if v0 == self._last_volts[0] and v1 == self._last_volts[1] and self.rig.volts is self._rig_volts:
            return
        buf = self._volts_buffer
        buf[0] = v0
        buf[1] = v1
        self._rig_volts = self.rig.write_volts(buf)
        self._last_volts = (v0, v1)

    def counts(self) -> tuple:
        """Encoder counts of joints 11 and 21 since the start pose (X4, the rig's counts)."""
        c0, c1 = self.rig.encoder_counts().tolist()
        return c0, c1

    def rates(self) -> tuple:
        """Joint rates in X4 counts per second (what a card's velocity channels report)."""
        qd = self.rig.qd
        return float(qd[0]) / self.scale, float(qd[1]) / self.scale
