"""An emulated Quanser Q4 board behind the shape of Quanser's Python HIL API.

    from fivebar.runtime.quarc import HIL, HILError, Clock     # instead of quanser.hardware

A controller written for the real card runs unchanged against the emulated rig: open
the card, zero the encoders, create an encoder-reader task, start it on a clock, loop on
``task_read_encoder`` and ``write_analog``. Written from the public description of the
API (``shared/QUANSER-HIL.md``); no code or message text of Quanser's is used.

Timing: by default *lockstep* -- every sample a task delivers advances the rig by
1/frequency under the voltages last written: deterministic, as fast as the machine
allows. ``configure(realtime=True)`` paces samples by the wall clock instead (a task
buffer that is not read in time then overflows, error 111, as on the card).

Wiring: encoder channel 0 <-> joint 11, 1 <-> joint 21; analog output 0 -> drive of
joint 11, 1 -> joint 21; channels 2, 3 are unconnected. Every misuse raises
:class:`HILError` with Quanser's (negative) error code.

``install_as_quanser()`` offers this module as ``quanser.hardware`` for scripts that
import it by that name -- only where no real ``quanser`` package is installed.
"""
from __future__ import annotations

import importlib.util
import sys
import time
import types
from enum import IntEnum

import numpy as np

__all__ = ["HIL", "HILError", "Clock", "EncoderQuadratureMode", "ErrorCode", "configure", "install_as_quanser"]


class ErrorCode(IntEnum):
    """Quanser HIL error numbers (raised negated)."""

    INVALID_ARGUMENT = 4
    INVALID_BUFFER_SIZE = 29
    INVALID_CARD_HANDLE = 88
    INVALID_TASK_HANDLE = 105
    BOARD_NOT_FOUND = 108
    BOARD_IN_USE = 109
    BUFFER_OVERFLOW = 111
    TOO_MANY_ENCODER_INPUT_CHANNELS = 123
    INVALID_ENCODER_INPUT_CHANNEL = 124
    TOO_MANY_ANALOG_OUTPUT_CHANNELS = 132
    INVALID_ANALOG_OUTPUT_CHANNEL = 133
    CLOCK_NOT_SUPPORTED = 144
    HARDWARE_CLOCK_IN_USE = 145
    CLOCK_FREQUENCY_NOT_POSITIVE = 149
    CLOCK_FREQUENCY_TOO_HIGH = 150
    TOO_MANY_SAMPLES_FOR_BUFFER = 159
    UNRECOGNIZED_BOARD_TYPE = 179
    INVALID_NUMBER_OF_SAMPLES_IN_BUFFER = 320
    INVALID_NUMBER_OF_SAMPLES = 321
    INVALID_ANALOG_OUTPUT_RANGE = 398
    BUFFER_IS_NULL = 429
    INVALID_ENCODER_QUADRATURE_MODE = 436
    BOARD_ALREADY_OPEN = 1073


_MESSAGES = {
    ErrorCode.INVALID_ARGUMENT: "an argument is not valid",
    ErrorCode.INVALID_BUFFER_SIZE: "a buffer is too small or of the wrong element type",
    ErrorCode.INVALID_CARD_HANDLE: "the card is not open",
    ErrorCode.INVALID_TASK_HANDLE: "the task does not exist (deleted, or of another card)",
    ErrorCode.BOARD_NOT_FOUND: "no emulated board has that identifier (only \"0\")",
    ErrorCode.BOARD_IN_USE: "the board is open in another HIL object",
    ErrorCode.BUFFER_OVERFLOW: "the task buffer overflowed: samples were not read in time",
    ErrorCode.TOO_MANY_ENCODER_INPUT_CHANNELS: "more encoder channels than the Q4 has (4)",
    ErrorCode.INVALID_ENCODER_INPUT_CHANNEL: "encoder channel outside 0-3",
    ErrorCode.TOO_MANY_ANALOG_OUTPUT_CHANNELS: "more analog outputs than the Q4 has (4)",
    ErrorCode.INVALID_ANALOG_OUTPUT_CHANNEL: "analog output channel outside 0-3",
    ErrorCode.CLOCK_NOT_SUPPORTED: "clock not supported (hardware clocks 0-1, system clocks -1 to -4)",
    ErrorCode.HARDWARE_CLOCK_IN_USE: "that hardware clock already runs another task",
    ErrorCode.CLOCK_FREQUENCY_NOT_POSITIVE: "the clock frequency must be positive",
    ErrorCode.CLOCK_FREQUENCY_TOO_HIGH: "the clock frequency is above what the emulation allows",
    ErrorCode.TOO_MANY_SAMPLES_FOR_BUFFER: "more samples asked for than the task buffer holds",
    ErrorCode.UNRECOGNIZED_BOARD_TYPE: "unrecognised board type (the emulator is a \"q4\")",
    ErrorCode.INVALID_NUMBER_OF_SAMPLES_IN_BUFFER: "the task buffer must hold at least one sample",
    ErrorCode.INVALID_NUMBER_OF_SAMPLES: "the number of samples must be positive",
    ErrorCode.INVALID_ANALOG_OUTPUT_RANGE: "the Q4's analog outputs are fixed at -10 to +10 V",
    ErrorCode.BUFFER_IS_NULL: "a buffer is None",
    ErrorCode.INVALID_ENCODER_QUADRATURE_MODE: "quadrature mode must be 0 (none), 1, 2 or 4",
    ErrorCode.BOARD_ALREADY_OPEN: "this HIL object already has a board open",
}


class HILError(Exception):
    """An error of the (emulated) card; ``error_code`` is negative, str() is the number."""

    def __init__(self, code: ErrorCode):
        self.error_code = -int(code)
        super().__init__(self.error_code)

    def __str__(self):
        return str(self.error_code)

    def get_error_message(self) -> str:
        return _MESSAGES.get(ErrorCode(-self.error_code), "unknown error")


class Clock(IntEnum):
    SYSTEM_CLOCK_4 = -4
    SYSTEM_CLOCK_3 = -3
    SYSTEM_CLOCK_2 = -2
    SYSTEM_CLOCK_1 = -1
    HARDWARE_CLOCK_0 = 0
    HARDWARE_CLOCK_1 = 1


class EncoderQuadratureMode(IntEnum):
    NONE = 0
    X1 = 1
    X2 = 2
    X4 = 4


_N_ENC = _N_AO = _N_AI = 4
_MAX_FREQUENCY = 100_000.0
_CONFIG = {"robot": None, "rig": {}, "realtime": False}
_OPEN_BOARDS: dict = {}


def configure(robot=None, realtime: bool = False, **rig_options) -> None:
    """Set up the emulation for boards opened from now on.

    ``robot``: a :class:`fivebar.runtime.Robot` (default: the embedded Quanser robot);
    ``realtime``: pace task samples by the wall clock; ``rig_options``: passed to
    :class:`fivebar.runtime.rig.Rig` (e.g. ``q0``, ``coulomb``, ``drive="voltpaq"``).
    """
    _CONFIG.update(robot=robot, realtime=bool(realtime), rig=dict(rig_options))


def _array(buf, dtype, n, name):
    if buf is None:
        raise HILError(ErrorCode.BUFFER_IS_NULL)
    try:
        view = memoryview(buf)
    except TypeError:
        raise TypeError(f"{name} must support the buffer protocol (a numpy array or array.array), "
                        f"got {type(buf).__name__}") from None
    arr = np.asarray(view)
    if arr.dtype != np.dtype(dtype):
        # The real wrapper would reinterpret the bytes silently; the emulator refuses.
        raise HILError(ErrorCode.INVALID_BUFFER_SIZE)
    arr = arr.reshape(-1)
    if arr.size < n:
        raise HILError(ErrorCode.INVALID_BUFFER_SIZE)
    return arr


def _count(n, limit, too_many):
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise HILError(ErrorCode.INVALID_ARGUMENT)
    if n > limit:
        raise HILError(too_many)
    return int(n)


class _Task:
    def __init__(self, hil, samples_in_buffer, channels):
        self.hil, self.size, self.channels = hil, samples_in_buffer, channels
        self.running = False
        self.deleted = False
        self.clock = None
        self.period = None
        self.remaining = 0
        self.pending = []  # samples produced and not yet read (realtime mode)
        self.t0 = None
        self.produced = 0


class HIL:
    """An emulated Q4 card (see the module docstring)."""

    INFINITE = 0x7FFFFFFF

    def __init__(self, card_type=None, card_identifier="0"):
        self._open = False
        self._rig = None
        self._tasks = []
        self._enc_scale = np.ones(_N_ENC)
        self._enc_offset = np.zeros(_N_ENC, dtype=np.int64)
        self._ao = np.zeros(_N_AO)
        self._digital = {}
        self._watchdog = None
        if card_type is not None:
            self.open(card_type, card_identifier)

    # --- card ------------------------------------------------------------------------

    def open(self, card_type, card_identifier="0"):
        if self._open:
            raise HILError(ErrorCode.BOARD_ALREADY_OPEN)
        if str(card_type).lower() != "q4":
            raise HILError(ErrorCode.UNRECOGNIZED_BOARD_TYPE)
        if str(card_identifier) != "0":
            raise HILError(ErrorCode.BOARD_NOT_FOUND)
        if "0" in _OPEN_BOARDS:
            raise HILError(ErrorCode.BOARD_IN_USE)
        from .rig import Rig
        from .robot import Robot
        robot = _CONFIG["robot"] or Robot.default()
        self._rig = Rig(robot, **_CONFIG["rig"])
        self._realtime = _CONFIG["realtime"]
        self._open = True
        _OPEN_BOARDS["0"] = self

    def close(self):
        """Close the card (safe to repeat); outputs go to 0 V."""
        if self._open:
            self._rig.write_volts(np.zeros(2))
            for task in self._tasks:
                task.deleted = True
            self._tasks = []
            _OPEN_BOARDS.pop("0", None)
        self._open = False

    def is_valid(self) -> bool:
        return self._open

    @property
    def rig(self):
        """The emulated rig behind the card (an emulator extra: the real card has none)."""
        self._check_open()
        return self._rig

    def _check_open(self):
        if not self._open:
            raise HILError(ErrorCode.INVALID_CARD_HANDLE)

    def _channels(self, channels, n, limit, too_many, invalid):
        self._check_open()
        n = _count(n, limit, too_many)
        ch = _array(channels, np.uint32, n, "channels")[:n]
        if np.any(ch >= limit):
            raise HILError(invalid)
        return ch.astype(int), n

    # --- immediate I/O ----------------------------------------------------------------

    def _counts(self):
        raw = np.zeros(_N_ENC, dtype=np.int64)
        raw[:2] = self._rig.encoder_counts()
        counts = np.floor(raw / self._enc_scale).astype(np.int64) + self._enc_offset
        # 24-bit counters wrap like the Q4's.
        return ((counts + 2**23) % 2**24) - 2**23

    def read_encoder(self, channels, num_channels, buffer):
        ch, n = self._channels(channels, num_channels, _N_ENC, ErrorCode.TOO_MANY_ENCODER_INPUT_CHANNELS,
                               ErrorCode.INVALID_ENCODER_INPUT_CHANNEL)
        out = _array(buffer, np.int32, n, "buffer")
        out[:n] = self._counts()[ch]

    def set_encoder_counts(self, channels, num_channels, buffer):
        ch, n = self._channels(channels, num_channels, _N_ENC, ErrorCode.TOO_MANY_ENCODER_INPUT_CHANNELS,
                               ErrorCode.INVALID_ENCODER_INPUT_CHANNEL)
        want = _array(buffer, np.int32, n, "buffer")[:n].astype(np.int64)
        now = self._counts()
        self._enc_offset[ch] += want - now[ch]

    def set_encoder_quadrature_mode(self, channels, num_channels, modes):
        ch, n = self._channels(channels, num_channels, _N_ENC, ErrorCode.TOO_MANY_ENCODER_INPUT_CHANNELS,
                               ErrorCode.INVALID_ENCODER_INPUT_CHANNEL)
        m = _array(modes, np.uint32, n, "modes")[:n]
        if not np.all(np.isin(m, [0, 1, 2, 4])):
            raise HILError(ErrorCode.INVALID_ENCODER_QUADRATURE_MODE)
        before = self._counts()
        self._enc_scale[ch] = np.where(m == 0, 4.0, 4.0 / np.maximum(m, 1))
        self._enc_offset[ch] += before[ch] - self._counts()[ch]

    def write_analog(self, channels, num_channels, buffer):
        ch, n = self._channels(channels, num_channels, _N_AO, ErrorCode.TOO_MANY_ANALOG_OUTPUT_CHANNELS,
                               ErrorCode.INVALID_ANALOG_OUTPUT_CHANNEL)
        v = _array(buffer, np.float64, n, "buffer")[:n]
        if not np.all(np.isfinite(v)):
            raise HILError(ErrorCode.INVALID_ARGUMENT)
        if self._watchdog is not None and self._watchdog["expired"]:
            return  # an expired watchdog holds the outputs in their expiration state
        self._ao[ch] = np.clip(v, -10.0, 10.0)
        self._rig.write_volts(self._ao[:2])

    def read_analog(self, channels, num_channels, buffer):
        ch, n = self._channels(channels, num_channels, _N_AI, ErrorCode.INVALID_ARGUMENT, ErrorCode.INVALID_ARGUMENT)
        out = _array(buffer, np.float64, n, "buffer")
        out[:n] = 0.0  # nothing is wired to the analog inputs

    def set_analog_output_ranges(self, channels, num_channels, minima, maxima):
        ch, n = self._channels(channels, num_channels, _N_AO, ErrorCode.TOO_MANY_ANALOG_OUTPUT_CHANNELS,
                               ErrorCode.INVALID_ANALOG_OUTPUT_CHANNEL)
        lo = _array(minima, np.float64, n, "minima")[:n]
        hi = _array(maxima, np.float64, n, "maxima")[:n]
        if not (np.all(lo == -10.0) and np.all(hi == 10.0)):
            raise HILError(ErrorCode.INVALID_ANALOG_OUTPUT_RANGE)

    def read_digital(self, channels, num_channels, buffer):
        self._check_open()
        n = _count(num_channels, 32, ErrorCode.INVALID_ARGUMENT)
        ch = _array(channels, np.uint32, n, "channels")[:n]
        out = _array(buffer, np.int8, n, "buffer")
        out[:n] = [self._digital.get(int(c), 0) for c in ch]

    def write_digital(self, channels, num_channels, buffer):
        self._check_open()
        n = _count(num_channels, 32, ErrorCode.INVALID_ARGUMENT)
        ch = _array(channels, np.uint32, n, "channels")[:n]
        vals = _array(buffer, np.int8, n, "buffer")[:n]
        for c, v in zip(ch, vals):
            self._digital[int(c)] = int(v != 0)

    # --- tasks ------------------------------------------------------------------------

    def task_create_encoder_reader(self, samples_in_buffer, channels, num_channels):
        ch, n = self._channels(channels, num_channels, _N_ENC, ErrorCode.TOO_MANY_ENCODER_INPUT_CHANNELS,
                               ErrorCode.INVALID_ENCODER_INPUT_CHANNEL)
        if isinstance(samples_in_buffer, bool) or not isinstance(samples_in_buffer, (int, np.integer)) or samples_in_buffer < 1:
            raise HILError(ErrorCode.INVALID_NUMBER_OF_SAMPLES_IN_BUFFER)
        task = _Task(self, int(samples_in_buffer), ch.copy())
        self._tasks.append(task)
        return task

    def _task(self, task) -> _Task:
        self._check_open()
        if not isinstance(task, _Task) or task.hil is not self or task.deleted:
            raise HILError(ErrorCode.INVALID_TASK_HANDLE)
        return task

    def task_start(self, task, clock, frequency, num_samples):
        task = self._task(task)
        if clock not in (-4, -3, -2, -1, 0, 1):
            raise HILError(ErrorCode.CLOCK_NOT_SUPPORTED)
        if not frequency > 0:
            raise HILError(ErrorCode.CLOCK_FREQUENCY_NOT_POSITIVE)
        if frequency > _MAX_FREQUENCY:
            raise HILError(ErrorCode.CLOCK_FREQUENCY_TOO_HIGH)
        if isinstance(num_samples, bool) or not isinstance(num_samples, (int, np.integer)) or num_samples < 1:
            raise HILError(ErrorCode.INVALID_NUMBER_OF_SAMPLES)
        if clock >= 0 and any(t.running and t.clock == clock for t in self._tasks if t is not task):
            raise HILError(ErrorCode.HARDWARE_CLOCK_IN_USE)
        task.clock, task.period = int(clock), 1.0 / float(frequency)
        task.remaining = self.INFINITE if num_samples == self.INFINITE else int(num_samples)
        task.running, task.pending, task.t0, task.produced = True, [], time.monotonic(), 0

    def _produce(self, task: _Task):
        """One sample: the rig advances by one period, then the encoders are latched."""
        rig = self._rig
        steps = task.period * rig.sample_rate
        if abs(steps - round(steps)) < 1e-9 and round(steps) >= 1:
            rig.step(int(round(steps)))
        else:
            saved = rig.sample_rate
            rig.sample_rate = 1.0 / task.period
            try:
                rig.step(1)
            finally:
                rig.sample_rate = saved
        self._watchdog_tick(task.period)
        task.produced += 1
        if task.remaining != self.INFINITE:
            task.remaining -= 1
        return self._counts()[task.channels].astype(np.int32)

    def task_read_encoder(self, task, num_samples, buffer) -> int:
        """Read ``num_samples`` samples (blocking); fewer (down to 0) once the task is done."""
        task = self._task(task)
        if isinstance(num_samples, bool) or not isinstance(num_samples, (int, np.integer)) or num_samples < 1:
            raise HILError(ErrorCode.INVALID_NUMBER_OF_SAMPLES)
        if num_samples > task.size:
            raise HILError(ErrorCode.TOO_MANY_SAMPLES_FOR_BUFFER)
        out = _array(buffer, np.int32, num_samples * len(task.channels), "buffer")
        if self._realtime and task.running:
            due = int((time.monotonic() - task.t0) / task.period) - task.produced
            due = min(due, task.remaining) if task.remaining != self.INFINITE else due
            if len(task.pending) + due > task.size:
                task.running = False
                raise HILError(ErrorCode.BUFFER_OVERFLOW)
            for _ in range(max(due, 0)):
                task.pending.append(self._produce(task))
        got = 0
        width = len(task.channels)
        while got < num_samples:
            if task.pending:
                sample = task.pending.pop(0)
            elif task.running and task.remaining > 0:
                if self._realtime:
                    wake = task.t0 + (task.produced + 1) * task.period
                    time.sleep(max(0.0, wake - time.monotonic()))
                sample = self._produce(task)
            else:
                break
            out[got * width:(got + 1) * width] = sample
            got += 1
        return got

    def task_stop(self, task):
        self._task(task).running = False

    def task_flush(self, task):
        self._task(task).pending = []

    def task_delete(self, task):
        task = self._task(task)
        task.running, task.deleted = False, True
        self._tasks.remove(task)

    # --- watchdog -----------------------------------------------------------------------

    def watchdog_set_analog_expiration_state(self, channels, num_channels, buffer):
        ch, n = self._channels(channels, num_channels, _N_AO, ErrorCode.TOO_MANY_ANALOG_OUTPUT_CHANNELS,
                               ErrorCode.INVALID_ANALOG_OUTPUT_CHANNEL)
        v = _array(buffer, np.float64, n, "buffer")[:n]
        self._expiration = getattr(self, "_expiration", np.zeros(_N_AO))
        self._expiration[ch] = np.clip(v, -10, 10)

    def watchdog_start(self, timeout):
        self._check_open()
        if not timeout > 0:
            raise HILError(ErrorCode.INVALID_ARGUMENT)
        self._watchdog = {"timeout": float(timeout), "left": float(timeout), "expired": False}

    def _watchdog_tick(self, dt):
        wd = self._watchdog
        if wd is None or wd["expired"]:
            return
        wd["left"] -= dt
        if wd["left"] < 0:
            wd["expired"] = True
            self._ao[:] = getattr(self, "_expiration", np.zeros(_N_AO))
            self._rig.write_volts(self._ao[:2])

    def watchdog_reload(self) -> bool:
        self._check_open()
        wd = self._watchdog
        if wd is None or wd["expired"]:
            return False
        wd["left"] = wd["timeout"]
        return True

    def watchdog_is_expired(self) -> bool:
        self._check_open()
        return bool(self._watchdog and self._watchdog["expired"])

    def watchdog_clear(self):
        self._check_open()
        if self._watchdog is not None:
            self._watchdog.update(expired=False, left=self._watchdog["timeout"])

    def watchdog_stop(self):
        self._check_open()
        self._watchdog = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass


def install_as_quanser() -> bool:
    """Offer this emulator as ``quanser.hardware`` (opt-in, never over a real install).

    Returns True when installed, False when a real ``quanser`` package exists (then
    nothing is changed).
    """
    if "quanser.hardware" in sys.modules and sys.modules["quanser.hardware"] is not sys.modules[__name__]:
        return False
    if "quanser" not in sys.modules and importlib.util.find_spec("quanser") is not None:
        return False
    pkg = sys.modules.get("quanser") or types.ModuleType("quanser")
    pkg.__path__ = []  # a namespace for the emulated submodule only
    pkg.hardware = sys.modules[__name__]
    sys.modules["quanser"] = pkg
    sys.modules["quanser.hardware"] = sys.modules[__name__]
    return True
