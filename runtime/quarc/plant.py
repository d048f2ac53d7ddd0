"""The robot behind the card: the emulated rig, advanced in plant time.

The plant has one clock, ``t`` (s since the robot was set up; it keeps running across a
close and reopen of the card within a process). The board advances it (see :mod:`.board`
for when); here it is integrated: whole rig samples in one call of the rig's loop, and a
remainder shorter than one rig sample as one shorter step.

Stops are the rig's own (:class:`fivebar.runtime.rig.Rig`): the stop short of the parallel
singularity and the joint ranges the card hands it (``joint_limits``). A runaway controller
ends with the robot held against a stop (or sliding along the one before the singularity,
where the drive pushes along it) and the encoders still reading. The plant only counts the
rig's stop events (``stops``: substeps spent at a stop); the first one issues a
:class:`PlantStopWarning`.
"""
from __future__ import annotations

import math
import os
import sys
import threading
import warnings

import numpy as np

from .boardsample import board_sample_for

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
    """The emulated rig in plant time ``t`` (s); ``stops`` counts the rig's stop events.

    With the C loop one foreign call per advance does the DAC, the rig's samples and the
    encoder counts (:mod:`.boardsample`); the rig's own view of its state (``stuck``, the
    DAC output) is brought up to date whenever it is looked at (:attr:`rig`), and bound
    again when it was changed from outside. Without it (``engine="numpy"``, a stand-in rig)
    the rig's own methods are called.
    """

    def __init__(self, rig):
        self.fs = float(rig.sample_rate)
        self.t = 0.0
        self.stops = 0
        self.held = False     # the last advance met a stop
        self._warned = False
        self.pending = None   # a warning raised on the plant clock's thread, for the client's next call
        self._volts_buffer = np.zeros(2)
        self._last_volts = (None, None)
        self._rig_volts = None
        self._stepper = None
        self._bound = None  # what the stepper was bound to: (q, qd, volts, stop_hits, sample_rate)
        self.rig = rig

    @property
    def rig(self):
        """The rig (its state brought up to date; the binding is checked at the next advance)."""
        fast = self._fast
        if fast is not None:
            self._seen_counts = False
            self._verify = True
            if fast.bound_to(self._rig):
                fast.call(0)   # the DAC output of the last written volts, the counts
                fast.store()   # the loop's stuck flags
        return self._rig

    @rig.setter
    def rig(self, rig) -> None:
        self._rig = rig
        self.scale = _TWO_PI / rig.counts_per_rev
        self._seen = _hits(rig)
        self._fast = board_sample_for(rig)
        self._verify = False
        self._seen_counts = self._fast is not None  # the binding's counts are the rig's

    # --- time ------------------------------------------------------------------------

    def advance(self, dt: float) -> None:
        """Integrate ``dt`` seconds under the voltages last written."""
        if dt <= 1e-12:
            return
        self.t += dt
        n = dt * self.fs
        if -1e-9 < n - 1.0 < 1e-9:  # one rig sample (a 1 kHz task on the 1 kHz rig): the common case
            fast = self._fast
            if fast is not None and not self._verify:
                hits = fast.fn(*fast.head, 1)
                fast.rig.t += fast.dt
                if hits == self._seen:
                    self.held = False
                else:
                    self._count(hits)
                return
            self._count(self._step(1))
            return
        whole = int(n + 1e-6)
        hits = self._step(whole) if whole else None
        rest = dt - whole / self.fs
        if rest > 1e-9:
            hits = self._short_step(rest)
        self._count(hits)

    def sample_to(self, t: float) -> list:
        """Advance to plant time ``t`` (lockstep: a task's next sample) and return the encoder counts
        there -- :meth:`advance` and :meth:`counts` in one, the C call alone when ``t`` is one rig
        sample ahead (a 1 kHz task on the 1 kHz rig, the common case)."""
        now = self.t
        if t > now:
            fast = self._fast
            if fast is not None and not self._verify and -1e-9 < (t - now) * self.fs - 1.0 < 1e-9:
                hits = fast.fn(*fast.head, 1)
                fast.rig.t += fast.dt
                self.t = t
                self._seen_counts = True
                if hits == self._seen:
                    self.held = False
                else:
                    self._count(hits)
                return fast.counts.tolist()
            self.advance(t - now)
            self.t = t
        return self.counts()

    def _check(self) -> None:
        """After the rig was looked at from outside: bind again if its arrays or settings changed,
        else take its ``stuck`` flags."""
        self._verify = False
        fast = self._fast
        if fast.bound_to(self._rig):
            fast.load()
        else:
            volts = fast.ao[:2].tolist()  # the outputs last written
            self._fast = fast = board_sample_for(self._rig)
            if fast is not None:
                fast.ao[0], fast.ao[1] = volts
            else:  # the rig's own path from now on (its DAC takes the outputs at once)
                self._rig.write_volts(np.array(volts))
        self._seen_counts = False

    def _step(self, n: int):
        """``n`` rig samples; returns the rig's stop events (None: read them from the rig)."""
        if self._verify:
            self._check()
        fast = self._fast
        if fast is not None:
            self._seen_counts = True
            return fast.call(n)
        rig = self._rig
        b = self._bound
        if (b is None or b[0] is not rig.q or b[1] is not rig.qd or b[2] is not rig.volts
                or b[3] is not rig.stop_hits or b[4] != rig.sample_rate):
            make = getattr(rig, "stepper", None)
            self._stepper = rig.step if make is None else make()
            self._bound = (rig.q, rig.qd, rig.volts, rig.stop_hits, rig.sample_rate)
        self._stepper(n)
        return None

    def _short_step(self, dt: float):
        """One rig step of ``dt`` < 1/fs seconds (a task rate the rig's rate does not divide)."""
        rig = self.rig  # brought up to date (the DAC output, stuck) for the rig's own step
        saved = rig.sample_rate
        rig.sample_rate = 1.0 / dt
        try:
            rig.step(1)
        finally:
            rig.sample_rate = saved
        return None

    def _count(self, hits) -> None:
        if hits is None:
            h = self._rig.stop_hits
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
                            f"singularity) at t = {self.t:.3f} s; it is held against it (or slides along it where the drive "
                            f"pushes along it) and the encoders keep reading")
            if not getattr(threading.current_thread(), "plant_clock", False):
                self.issue_pending()

    def issue_pending(self) -> None:
        """Issue the stop warning in the client's thread, pointing at the client's call."""
        message, self.pending = self.pending, None
        warnings.warn(message, PlantStopWarning, stacklevel=_user_stacklevel())

    # --- I/O -------------------------------------------------------------------------

    def write_volts(self, v0: float, v1: float) -> None:
        """The analog outputs of joints 11 and 21 (V); the rig's DAC takes them at the next sample
        (or when the rig is looked at)."""
        fast = self._fast
        if fast is not None:
            ao = fast.ao
            ao[0] = v0
            ao[1] = v1
            return
        if v0 == self._last_volts[0] and v1 == self._last_volts[1] and self._rig.volts is self._rig_volts:
            return
        buf = self._volts_buffer
        buf[0] = v0
        buf[1] = v1
        self._rig_volts = self._rig.write_volts(buf)
        self._last_volts = (v0, v1)

    def counts(self) -> list:
        """Encoder counts [joint 11, joint 21] since the start pose (X4, the rig's counts)."""
        fast = self._fast
        if fast is not None:
            if self._verify:
                self._check()
            if not self._seen_counts:
                fast.call(0)
                self._seen_counts = True
            return fast.counts.tolist()
        return self._rig.encoder_counts().tolist()

    def rates(self) -> tuple:
        """Joint rates in X4 counts per second (what a card's velocity channels report)."""
        qd = self._rig.qd
        return float(qd[0]) / self.scale, float(qd[1]) / self.scale
