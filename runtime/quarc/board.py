"""One open emulated card: its channels' state, its tasks, its watchdog and the plant clock.

A :class:`BoardState` holds everything of an open card and never refers back to the
``HIL`` object, so a ``HIL`` dropped without ``close()`` is collected and its finalizer
frees the board.

Timing (``timing``), one plant clock ``plant.t``:

- ``"lockstep"``: plant time moves only when a task needs it -- a read waiting for a sample
  advances the plant to that sample's time, a write into a full task buffer advances it to
  the next sample the task consumes. Deterministic and as fast as the machine allows;
  immediate I/O alone never moves the robot.
- ``"realtime"``: plant time follows the wall clock (``time.monotonic``). A thread of its
  own (:class:`PlantClock`) advances the plant in whole rig samples as the wall clock
  passes them, latches reader samples, consumes writer samples and expires the watchdog
  when they fall due -- whatever the client does. Every call first brings the plant up
  to now (at most a sample or two of integration, since the clock keeps it current) and
  answers at once; a blocking read sleeps until its sample exists; a reader not read in
  time overflows, a writer not refilled in time underflows, as on the card.
- ``"auto"`` (default): lockstep while a task is running, the wall clock otherwise -- a
  task-paced controller runs as fast as lockstep, a controller paced by ``time.sleep``
  sees the robot move as on the bench, and the watchdog expires by the wall clock.

In the wall-clock timings a task's clock ticks on the plant's sample grid (its first
sample one period after the first grid point at or after ``task_start``) and an event
that falls between two rig samples takes effect at the next one (within 1/sample_rate);
lockstep processes every event at its exact time.

Threads: every HIL call and the plant clock hold :data:`LOCK` while they touch a board;
a blocking call waits on :data:`WAKE` (which releases it), so a second client thread and
the plant clock run meanwhile.
"""
from __future__ import annotations

import math
import threading
import time
from collections import deque

from .enumerations import BufferOverflowMode, DigitalState
from .errors import ErrorCode, HILError

__all__ = ["BoardState", "Task", "INFINITE", "TIMINGS", "LOCK", "WAKE", "PlantClock"]

INFINITE = 0x7FFFFFFF
TIMINGS = ("auto", "lockstep", "realtime")
_WRAP = 1 << 24
_HALF = 1 << 23
_JOINTS = [0, 1]  # the encoder channels of joints 11 and 21
#: No buffer checked yet (the lean path's caches: never a client's buffer, not even None).
NO_BUFFER = object()
#: One lock for every emulated board of the process (HIL calls and plant clocks).
LOCK = threading.RLock()
#: Signalled when a task's samples or state change (a blocking call waits on it).
WAKE = threading.Condition(LOCK)
_monotonic = time.monotonic
_thread_time = time.thread_time


class Task:
    """A reader or writer task of one board (the handle the task functions take)."""

    __slots__ = ("board", "writer", "size", "chans", "width", "running", "deleted", "clock", "period", "t0",
                 "k", "total", "accepted", "buffer", "mode", "overflows", "overflowed", "encoders_only",
                 "lean_buffer", "lean_unsigned", "lean_plan", "analog_only", "__weakref__")

    def __init__(self, board, writer, size, chans):
        self.board, self.writer, self.size, self.chans = board, writer, size, chans
        self.width = tuple(len(c) for c in chans)  # (analog, encoder|pwm, digital, other)
        # a reader of encoders alone: their number (the lean one-sample read), else 0
        self.encoders_only = self.width[1] if not writer and not (self.width[0] or self.width[2] or self.width[3]) else 0
        # a writer of analog outputs alone: their number (the lean one-sample write), else 0
        self.analog_only = self.width[0] if writer and not (self.width[1] or self.width[2] or self.width[3]) else 0
        self.running = False
        self.deleted = False
        self.clock = None
        self.period = 0.0
        self.t0 = 0.0
        self.k = 0            # samples processed by the clock
        self.total = 0        # samples to process (INFINITE: until stopped)
        self.accepted = 0     # writer: samples accepted from the client
        self.buffer = deque()
        self.mode = BufferOverflowMode.ERROR_ON_OVERFLOW
        self.overflows = 0
        self.overflowed = False
        # the client's buffer last checked by the lean one-sample read (hil._one_encoder_sample)
        self.lean_buffer = NO_BUFFER
        self.lean_unsigned = False
        self.lean_plan = None  # hil._one_sample: the four buffers last read into and how

    def due(self) -> float:
        """Plant time of the next sample the clock processes."""
        return self.t0 + (self.k + 1) * self.period

    def finished(self) -> bool:
        return self.total != INFINITE and self.k >= self.total

    def __repr__(self):
        kind = "writer" if self.writer else "reader"
        return f"<emulated HIL {kind} task, {self.size} samples, {'running' if self.running else 'stopped'}>"


class PlantClock(threading.Thread):
    """Advances one board's plant on the wall clock, sample by sample, until the board closes.

    Each wake-up integrates the samples the wall clock has passed (one call of the rig's
    C loop, which runs without the GIL) and goes back to sleep until the next sample is
    due, so the client's thread is never held for more than one short slice.
    """

    def __init__(self, board):
        super().__init__(name=f"emulated {board.spec.product} plant clock", daemon=True)
        self.board = board
        self.halt = False
        self.plant_clock = True  # warnings raised here wait for the client's next call (see Plant)

    def run(self):
        board = self.board
        period = 1.0 / board.plant.fs
        with LOCK:
            while not self.halt and board.open:
                if board.lockstep_now():
                    board.anchored = False
                    WAKE.wait(0.01)  # auto with a running task: the client drives the plant
                    continue
                before = board.events
                board.sync()
                if board.events != before:
                    WAKE.notify_all()
                delay = board.plant.t + period - board.wall_plant_time() if board.anchored else period
                WAKE.wait(min(max(delay, 1e-4), period))


class BoardState:
    """State of one open card (see module doc)."""

    def __init__(self, spec, identifier, plant, timing, amplifier_enable=None, counters=None):
        self.spec, self.identifier, self.plant, self.timing = spec, identifier, plant, timing
        self.key = (spec.type, identifier)
        self.open = True
        self.amplifier_enable = amplifier_enable
        self.ao = [0.0] * spec.analog_outputs
        self.ao_range = [spec.ao_ranges[0]] * spec.analog_outputs
        self.ai_range = [spec.ai_ranges[0]] * spec.analog_inputs
        # The encoder counters (offset to the rig's counts, quadrature mode) live on the
        # card: ``counters`` carries them over from the last time this card was open.
        self.enc_offset, self.enc_mode = counters if counters is not None else ([0] * spec.encoders,
                                                                                [4] * spec.encoders)
        self.enc_filter = [0.0] * spec.encoders
        self.dig_output = [False] * spec.digital   # direction: True = output
        self.dig_state = [False] * spec.digital
        self.dig_config = [1] * spec.digital
        self.pwm = [0.0] * spec.pwm_outputs
        self.pwm_mode = [0] * spec.pwm_outputs
        self.other_out = {c: 0.0 for c in spec.other_outputs}
        self.fast_rate = False
        self.options = ""
        self.tasks = []
        self.int_props = {}
        # the lean path's last checked buffers (hil._seen_channels, _floats, read_encoder)
        self.lean_channels = {}
        self.lean_floats = NO_BUFFER
        self.lean_counts = (NO_BUFFER, False)
        # write_analog's last checked call: (channels, buffer, num_channels, channel bytes, channels read)
        self.lean_ao = (NO_BUFFER, NO_BUFFER, -1, b"", [])
        self.events = 0  # task samples latched or consumed, watchdog expiries (the clock's wake-up count)
        # watchdog
        self.wd_timeout = None
        self.wd_deadline = math.inf
        self.wd_expired = False
        self.exp_analog = {}
        self.exp_pwm = {}
        self.exp_digital = {}
        self.exp_other = {}
        # wall-clock anchor (realtime and auto)
        self.anchored = False
        self.anchor_wall = 0.0
        self.anchor_plant = 0.0
        self.lag = 0.0  # s of wall time the plant could not keep up with (slower than real time)
        self.sync()
        self.clock = None
        if timing != "lockstep":
            self.clock = PlantClock(self)
            self.clock.start()

    # --- time ------------------------------------------------------------------------

    def lockstep_now(self) -> bool:
        if self.timing == "lockstep":
            return True
        if self.timing == "realtime":
            return False
        for task in self.tasks:
            if task.running and not task.finished():
                return True
        return False

    def sync(self) -> None:
        """Bring the plant up to the wall clock (realtime, and auto while no task runs).

        The plant advances in whole rig samples here (it lags the wall clock by less than
        one). Where the machine integrates a span slower than real time (judged by the CPU
        time of this thread: a process merely held up by others catches up afterwards), the
        wall time spent integrating it is not counted: plant time then runs slower than the
        wall clock (``lag`` sums what was not counted) instead of falling ever further behind.
        """
        if self.plant.pending and not getattr(threading.current_thread(), "plant_clock", False):
            self.plant.issue_pending()
        if self.lockstep_now():
            self.anchored = False
            return
        now = _monotonic()
        if not self.anchored:
            self.anchored, self.anchor_wall, self.anchor_plant = True, now, self.plant.t
            return
        plant = self.plant
        steps = math.floor((self.anchor_plant + (now - self.anchor_wall) - plant.t) * plant.fs + 1e-9)
        if steps >= 1:
            span = steps / plant.fs
            cpu = _thread_time()
            self.advance_to(plant.t + span, exact=False)
            if _thread_time() - cpu > span:
                # Slower than real time: the plant's clock stops while it is integrated (all the
                # wall time it took, so that the backlog cannot grow on a machine that also
                # shares the processor with others).
                spent = _monotonic() - now
                self.anchor_wall += spent
                self.lag += spent

    def wall_plant_time(self) -> float:
        return self.anchor_plant + (_monotonic() - self.anchor_wall)

    def grid_after(self, t_plant: float) -> float:
        """The first plant sample at or after ``t_plant`` (the wall-clock timings' event grid)."""
        plant = self.plant
        n = math.ceil((t_plant - plant.t) * plant.fs - 1e-6)
        return plant.t + max(n, 0) / plant.fs

    def task_origin(self) -> float:
        """Plant time a task started now counts its samples from."""
        if self.lockstep_now():
            self.anchored = False  # the wall clock counts again from the moment the task ends
            return self.plant.t
        self.sync()
        return self.grid_after(self.wall_plant_time())

    def wait_until(self, t_plant: float) -> None:
        """Block until the plant has reached ``t_plant`` (lockstep: integrate; otherwise wait for
        the wall clock, the lock released meanwhile, then sync)."""
        if self.lockstep_now():
            self.advance_to(t_plant)
            return
        if not self.anchored:
            self.sync()
        target = self.grid_after(t_plant)
        delay = target - self.wall_plant_time()
        if delay > 0:
            WAKE.wait(delay)
        self.sync()
        if not self.lockstep_now() and self.plant.t < target - 1e-9 and target <= self.wall_plant_time():
            self.advance_to(target, exact=False)  # the wait ended a hair early

    def advance_to(self, target: float, exact: bool = True) -> None:
        """Integrate the plant to ``target``, processing task samples and watchdog expiry on the way.

        ``exact``: each event at its own time (partial rig steps where needed); otherwise
        in whole rig samples, each event at the first sample at or after its time.
        """
        plant = self.plant
        while True:
            when, who = target, None
            for task in self.tasks:
                if task.running and not task.finished():
                    due = task.t0 + (task.k + 1) * task.period
                    if due <= when:
                        when, who = due, task
            if self.wd_deadline <= when:
                when, who = self.wd_deadline, self
            if when > plant.t:
                if exact:
                    plant.advance(when - plant.t)
                    plant.t = when
                else:
                    n = math.ceil((when - plant.t) * plant.fs - 1e-6)
                    if n >= 1:
                        plant.advance(n / plant.fs)
            if who is None:
                return
            self.events += 1
            if who is self:
                self._expire()
            elif who.writer:
                self._consume(who)
            else:
                self._latch(who)

    def next_sample(self, task: Task) -> None:
        """Lockstep: integrate to ``task``'s next sample and process it (advance_to, shortened for
        the case of one task and no watchdog due before it)."""
        due = task.t0 + (task.k + 1) * task.period
        self.anchored = False
        if len(self.tasks) != 1 or self.wd_deadline <= due:
            self.advance_to(due)
            return
        plant = self.plant
        if due > plant.t:
            plant.advance(due - plant.t)
            plant.t = due
        self.events += 1
        if task.writer:
            self._consume(task)
        else:
            self._latch(task)

    def next_encoders(self, task: Task):
        """Lockstep, an encoder reader whose buffer is empty: integrate to its next sample and
        return that sample's counts -- what latching it and reading it back would give, without
        the round trip through the buffer (None: nothing was latched)."""
        due = task.t0 + (task.k + 1) * task.period
        self.anchored = False
        if len(self.tasks) != 1 or self.wd_deadline <= due:
            self.advance_to(due)
            return task.buffer.popleft()[1] if task.buffer else None
        c0, c1 = self.plant.sample_to(due)
        self.events += 1
        task.k += 1
        channels = task.chans[1]
        if channels == _JOINTS and self.enc_mode[0] == 4 and self.enc_mode[1] == 4:
            off = self.enc_offset
            return [((c0 + off[0] + _HALF) % _WRAP) - _HALF, ((c1 + off[1] + _HALF) % _WRAP) - _HALF]
        return self.read_encoders(channels)

    # --- tasks -----------------------------------------------------------------------

    def _latch(self, task: Task) -> None:
        ai, enc, di, oi = task.chans
        if task.encoders_only:
            sample = ((), self.read_encoders(enc), (), ())
        else:
            sample = ([0.0] * len(ai), self.read_encoders(enc) if enc else (), self.read_digital(di) if di else (),
                      self.read_other(oi) if oi else ())
        task.k += 1
        buf = task.buffer
        if len(buf) >= task.size:
            mode = task.mode
            if mode == BufferOverflowMode.OVERWRITE_ON_OVERFLOW:
                buf.popleft()
                task.overflows += 1
            elif mode == BufferOverflowMode.DISCARD_ON_OVERFLOW:
                task.overflows += 1
                return
            elif mode in (BufferOverflowMode.WAIT_ON_OVERFLOW, BufferOverflowMode.SYNCHRONIZED):
                return  # assumed: the sample is not taken while the buffer is full
            else:
                task.overflows += 1
                task.overflowed = True
                task.running = False
                return
        buf.append(sample)

    def _consume(self, task: Task) -> None:
        if not task.accepted and not self.lockstep_now():
            # Wall clock, nothing written yet: the writer's clock starts with its first sample
            # (assumed; the client's first write after task_start may come a scheduling delay
            # late on a shared machine -- in lockstep it never is, and an empty writer runs dry).
            task.t0 += task.period
            return
        task.k += 1
        if not task.buffer:
            if task.mode == BufferOverflowMode.ERROR_ON_OVERFLOW:
                task.overflows += 1
                task.overflowed = True
                task.running = False
            return
        ao, pwm, do, oo = task.chans
        av, pv, dv, ov = task.buffer.popleft()
        if self.wd_expired:
            return
        if ao:
            self.write_analog(ao, av)
        if pwm:
            for c, v in zip(pwm, pv):
                self.pwm[c] = v
        if do:
            self.write_digital(do, dv)
        for c, v in zip(oo, ov):
            self.other_out[c] = v

    def stop_task(self, task: Task) -> None:
        task.running = False
        WAKE.notify_all()

    def delete_task(self, task: Task) -> None:
        task.running, task.deleted = False, True
        task.buffer.clear()
        if task in self.tasks:
            self.tasks.remove(task)

    # --- channels --------------------------------------------------------------------

    def read_encoders(self, channels) -> list:
        counts = self.plant.counts()  # joints 11 and 21 on channels 0 and 1; nothing on the others
        out = []
        modes, offsets = self.enc_mode, self.enc_offset
        for c in channels:
            raw = counts[c] if c < 2 else 0
            mode = modes[c]
            if mode != 4:
                raw = raw // (2 if mode == 2 else 4)
            out.append(((raw + offsets[c] + _HALF) % _WRAP) - _HALF)
        return out

    def set_encoder_counts(self, channels, counts) -> None:
        now = self.read_encoders(channels)
        for c, want, have in zip(channels, counts, now):
            self.enc_offset[c] += want - have

    def set_quadrature(self, channels, modes) -> None:
        before = self.read_encoders(channels)
        for c, m in zip(channels, modes):
            self.enc_mode[c] = m
        self.set_encoder_counts(channels, before)

    def read_other(self, channels) -> list:
        r0, r1 = self.plant.rates()
        out = []
        for c in channels:
            e = c - 14000
            rate = r0 if e == 0 else r1 if e == 1 else 0.0
            if 0 <= e < self.spec.encoders and self.enc_mode[e] != 4:
                rate /= 2 if self.enc_mode[e] == 2 else 4
            out.append(rate)
        return out

    def read_digital(self, channels) -> list:
        return [self.dig_state[c] if self.dig_output[c] else False for c in channels]

    def write_digital(self, channels, values) -> None:
        gate = self.amplifier_enable
        changed = False
        for c, v in zip(channels, values):
            if self.dig_output[c]:  # a line not set as an output is not driven (assumed)
                self.dig_state[c] = bool(v)
                changed = changed or c == gate
        if changed:
            self.apply_outputs()

    def write_analog(self, channels, volts) -> None:
        rng = self.ao_range
        ao = self.ao
        if channels == _JOINTS:  # the two drives (every board has analog outputs 0 and 1)
            v0, v1 = volts
            lo, hi = rng[0]
            ao[0] = v0 = v0 if lo <= v0 <= hi else lo if v0 < lo else hi  # the DAC saturates at its range
            lo, hi = rng[1]
            ao[1] = v1 = v1 if lo <= v1 <= hi else lo if v1 < lo else hi
        else:
            for c, v in zip(channels, volts):
                lo, hi = rng[c]
                ao[c] = v if lo <= v <= hi else lo if v < lo else hi
            v0, v1 = ao[0], ao[1]
        if self.amplifier_enable is None:
            self.plant.write_volts(v0, v1)
        else:
            self.apply_outputs()

    def apply_outputs(self) -> None:
        ao = self.ao
        v0 = ao[0] if len(ao) > 0 else 0.0
        v1 = ao[1] if len(ao) > 1 else 0.0
        gate = self.amplifier_enable
        if gate is not None and not (self.dig_output[gate] and self.dig_state[gate]):
            v0 = v1 = 0.0
        self.plant.write_volts(v0, v1)

    # --- watchdog --------------------------------------------------------------------

    def _expire(self) -> None:
        self.wd_deadline = math.inf
        self.wd_expired = True
        for c in range(len(self.ao)):
            self.ao[c] = self.exp_analog.get(c, 0.0)  # assumed 0 V where no state was set
        for c, v in self.exp_pwm.items():
            self.pwm[c] = v
        for c, s in self.exp_digital.items():
            if s == DigitalState.TRISTATE:
                self.dig_output[c] = False
            elif s in (DigitalState.LOW, DigitalState.HIGH):
                self.dig_output[c], self.dig_state[c] = True, bool(s)
        for c, v in self.exp_other.items():
            self.other_out[c] = v
        self.apply_outputs()

    def now(self) -> float:
        """Plant time of this moment: the plant's own in lockstep, the wall clock's otherwise."""
        if self.anchored and not self.lockstep_now():
            return self.wall_plant_time()
        return self.plant.t

    def watchdog_start(self, timeout: float) -> None:
        self.wd_timeout = timeout
        self.wd_expired = False
        self.wd_deadline = self.now() + timeout

    def watchdog_reload(self) -> bool:
        if self.wd_timeout is None or self.wd_expired:
            return False
        self.wd_deadline = self.now() + self.wd_timeout
        return True

    def watchdog_stop(self) -> None:
        self.wd_timeout = None
        self.wd_deadline = math.inf

    def watchdog_clear(self) -> None:
        # assumed: clearing re-enables the outputs and leaves the watchdog stopped
        self.wd_expired = False
        self.watchdog_stop()

    # --- life ------------------------------------------------------------------------

    def close(self) -> None:
        if not self.open:
            return
        if self.clock is not None:
            self.clock.halt = True
            WAKE.notify_all()
        for task in list(self.tasks):
            self.delete_task(task)
        self.watchdog_stop()
        self.wd_expired = False
        self.ao = [0.0] * len(self.ao)
        self.amplifier_enable = None
        try:
            self.plant.write_volts(0.0, 0.0)
        except Exception:  # noqa: BLE001 - closing must not fail
            pass
        self.open = False
        WAKE.notify_all()  # a call blocked on this card's tasks returns


def check_open(board) -> BoardState:
    if board is None or not board.open:
        raise HILError(-ErrorCode.INVALID_CARD_HANDLE)
    return board
