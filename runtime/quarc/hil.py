"""``HIL``: every method of Quanser's Python ``HIL`` class, against an emulated card.

Signatures, return values and buffer types are those of Quanser's wrapper
(``quanser.hardware.hil``); the error codes are Quanser's. docs/hil.md lists each method
with the source of each code and marks what is assumed.
"""
from __future__ import annotations

import array
import functools
import math
import operator
import time
import warnings
import weakref

import numpy as np

from fivebar.contract import ASSUMED_JOINT_LIMITS  # the board's stops when the description has none

from ..errors import FivebarError
from . import buffers as B
from .board import INFINITE, LOCK, TIMINGS, WAKE, BoardState, Task, check_open
from .boards import BOARDS, VENDOR_ID, board_names
from .enumerations import BufferOverflowMode, DigitalState, IntegerProperty, StringProperty
from .errors import ErrorCode as E
from .errors import HILError
from .plant import _user_stacklevel
from .types import Version

__all__ = ["HIL", "HILTakeoverWarning", "configure", "current_configuration", "ASSUMED_JOINT_LIMITS"]

_CONFIG = {"robot": None, "rig": {}, "timing": "auto", "amplifier_enable": None, "board": None,
           "joint_limits": "description"}
_OPEN: dict = {}  # (type, identifier) -> BoardState
#: The robots behind the cards: (type, identifier) -> [plant, encoder counters, wall time of close].
#: A card closed and opened again finds its robot where it left it; ``configure`` sets up a new one.
_ROBOTS: dict = {}
#: Longest stretch of wall time integrated at a reopen (s): the robot, driven at 0 V since the
#: close, has come to rest long before (friction).
_REOPEN_SPAN = 10.0
_SYSTEM_CLOCK_MAX_HZ = 10_000.0  # assumed limit of the emulated system clocks
_WATCHDOG_RANGE = (1e-6, 1e4)    # s, assumed
_EMULATOR_VERSION = (2, 1, 0, 0)
#: Release date and time of this emulator version, as integers YYYYMMDD and HHMMSS (assumed format).
_EMULATOR_DATE, _EMULATOR_TIME = 20261216, 120000


def configure(robot=None, timing: str = "auto", realtime=None, amplifier_enable=None, board=None,
              joint_limits="description", **rig_options) -> None:
    """Set up the emulation for cards opened from now on.

    Parameters
    ----------
    robot : Robot, optional
        The model behind the card (default: the embedded Quanser robot).
    timing : {"auto", "lockstep", "realtime"}
        See :mod:`fivebar.runtime.quarc.board`. ``realtime=True`` is the older spelling
        of ``timing="realtime"`` (``realtime=False``: ``"lockstep"``).
    amplifier_enable : int, optional
        A digital output that must be driven high before the analog outputs reach the
        drives (an amplifier's enable line); None: always enabled.
    board : str, optional
        Serve every card type a client opens by this emulated board ("q4", "q8_usb",
        "q2_usb"), so that a script written for another card runs unchanged. None: a
        client gets the board it asks for.
    joint_limits : "description", None or ((lo, hi), (lo, hi))
        The mechanical stops of psi11 and psi21 (rad): the description's ``joint_limits``
        (falling back to :data:`ASSUMED_JOINT_LIMITS` when it has none), none at all, or
        these.
    rig_options
        Passed to :class:`fivebar.runtime.rig.Rig` (``q0``, ``coulomb``, ``drive``, ...).
    """
    if realtime is not None:
        timing = "realtime" if realtime else "lockstep"
    if timing not in TIMINGS:
        raise ValueError(f"timing must be one of {', '.join(TIMINGS)}; got {timing!r}")
    if amplifier_enable is not None and (isinstance(amplifier_enable, bool) or not isinstance(amplifier_enable, int)
                                         or amplifier_enable < 0):
        raise ValueError(f"amplifier_enable must be a digital channel number or None, got {amplifier_enable!r}")
    if board is not None and board not in BOARDS:
        raise ValueError(f"board must be one of {', '.join(BOARDS)} or None; got {board!r}")
    if not (joint_limits is None or joint_limits == "description"):
        try:
            lim = [[float(v) for v in pair] for pair in joint_limits]
        except (TypeError, ValueError):
            lim = None
        if lim is None or len(lim) != 2 or any(len(p) != 2 or not p[0] < p[1] for p in lim) \
                or not all(math.isfinite(v) for p in lim for v in p):
            raise ValueError(f"joint_limits must be ((lo, hi), (lo, hi)) in rad with lo < hi, 'description' or None; "
                             f"got {joint_limits!r}")
        joint_limits = tuple(tuple(p) for p in lim)
    with LOCK:
        _CONFIG.update(robot=robot, timing=timing, rig=dict(rig_options), amplifier_enable=amplifier_enable,
                       board=board, joint_limits=joint_limits)
        _ROBOTS.clear()  # a new set-up: the next card opened gets a robot built from it


def current_configuration() -> dict:
    return dict(_CONFIG)


class HILTakeoverWarning(RuntimeWarning):
    """A card was opened that another HIL object of this process still held."""


#: Totals over the cards closed so far in this process (read by ``fivebar hil run``).
STATS = {"cards": 0, "stops": 0, "lag_s": 0.0}


def _release(board: BoardState) -> None:
    """Finalizer of a HIL object: free its board (a card dropped without close())."""
    with LOCK:
        if board.open:
            STATS["cards"] += 1
            STATS["stops"] += board.plant.stops - board.stops_at_open
            STATS["lag_s"] += board.lag
        board.close()
        if _OPEN.get(board.key) is board:
            del _OPEN[board.key]
        kept = _ROBOTS.get(board.key)
        if kept is not None and kept[0] is board.plant:
            kept[2] = time.monotonic()


def _robot_for(key):
    """The plant and encoder counters of card ``key``: the ones it left at its last close, else new."""
    kept = _ROBOTS.get(key)
    if kept is None:
        kept = _ROBOTS[key] = [_make_plant(), None, None]
        return kept[0], None
    plant, counters, closed = kept
    if closed is not None and _CONFIG["timing"] != "lockstep":
        # The robot went on under 0 V while the card was closed (lockstep: no wall time counts).
        span = min(time.monotonic() - closed, _REOPEN_SPAN)
        plant.advance(math.floor(span * plant.fs) / plant.fs)
    kept[2] = None
    return plant, counters


def _locked(fn):
    """The method under the emulator's lock (one HIL call at a time; the plant clock waits)."""
    @functools.wraps(fn)
    def call(*args, **kwargs):
        with LOCK:
            return fn(*args, **kwargs)
    return call


# kind -> (number of channels of the spec, NOT_SUPPORTED, TOO_MANY, INVALID, MISSING channels, MISSING buffer)
_KINDS = {
    "analog input": ("analog_inputs", E.ANALOG_INPUT_CHANNELS_NOT_SUPPORTED, E.TOO_MANY_ANALOG_INPUT_CHANNELS,
                     E.INVALID_ANALOG_INPUT_CHANNEL, E.MISSING_ANALOG_INPUTS, E.MISSING_ANALOG_INPUT_BUFFER),
    "encoder": ("encoders", E.ENCODER_INPUT_CHANNELS_NOT_SUPPORTED, E.TOO_MANY_ENCODER_INPUT_CHANNELS,
                E.INVALID_ENCODER_INPUT_CHANNEL, E.MISSING_ENCODER_INPUTS, E.MISSING_ENCODER_INPUT_BUFFER),
    "digital input": ("digital", E.DIGITAL_INPUT_CHANNELS_NOT_SUPPORTED, E.TOO_MANY_DIGITAL_INPUT_CHANNELS,
                      E.INVALID_DIGITAL_INPUT_CHANNEL, E.MISSING_DIGITAL_INPUTS, E.MISSING_DIGITAL_INPUT_BUFFER),
    "other input": ("other_inputs", E.OTHER_INPUT_CHANNELS_NOT_SUPPORTED, E.TOO_MANY_OTHER_INPUT_CHANNELS,
                    E.INVALID_OTHER_INPUT_CHANNEL, E.MISSING_OTHER_INPUTS, E.MISSING_OTHER_INPUT_BUFFER),
    "analog output": ("analog_outputs", E.ANALOG_OUTPUT_CHANNELS_NOT_SUPPORTED, E.TOO_MANY_ANALOG_OUTPUT_CHANNELS,
                      E.INVALID_ANALOG_OUTPUT_CHANNEL, E.MISSING_ANALOG_OUTPUTS, E.MISSING_ANALOG_OUTPUT_BUFFER),
    "PWM output": ("pwm_outputs", E.PWM_OUTPUT_CHANNELS_NOT_SUPPORTED, E.TOO_MANY_PWM_OUTPUT_CHANNELS,
                   E.INVALID_PWM_OUTPUT_CHANNEL, E.MISSING_PWM_OUTPUTS, E.MISSING_PWM_OUTPUT_BUFFER),
    "digital output": ("digital", E.DIGITAL_OUTPUT_CHANNELS_NOT_SUPPORTED, E.TOO_MANY_DIGITAL_OUTPUT_CHANNELS,
                       E.INVALID_DIGITAL_OUTPUT_CHANNEL, E.MISSING_DIGITAL_OUTPUTS, E.MISSING_DIGITAL_OUTPUT_BUFFER),
    "other output": ("other_outputs", E.OTHER_OUTPUT_CHANNELS_NOT_SUPPORTED, E.TOO_MANY_OTHER_OUTPUT_CHANNELS,
                     E.INVALID_OTHER_OUTPUT_CHANNEL, E.MISSING_OTHER_OUTPUTS, E.MISSING_OTHER_OUTPUT_BUFFER),
}
_BUFFER_TYPE = {"analog input": B.T_DOUBLE, "encoder": B.T_INT32, "digital input": B.T_BOOLEAN,
                "other input": B.T_DOUBLE, "analog output": B.T_DOUBLE, "PWM output": B.T_DOUBLE,
                "digital output": B.T_BOOLEAN, "other output": B.T_DOUBLE}


def _integer(value, name) -> int:
    """An int argument as cffi converts it: any integer type (NumPy's too), not a float."""
    if isinstance(value, float):
        raise TypeError(f"{name} must be an integer, got float {value!r}")
    try:
        return operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}") from None


def _channel_set(spec, kind):
    attr = _KINDS[kind][0]
    value = getattr(spec, attr)
    if isinstance(value, tuple):
        return value
    return range(value)


def _describe(channels) -> str:
    if not channels:
        return "none"
    if isinstance(channels, range):
        return f"{channels.start}-{channels.stop - 1}"
    return f"{channels[0]}-{channels[-1]}" if len(channels) > 2 else ", ".join(map(str, channels))


# --- the lean path of the calls a task-paced controller makes per sample ------------------
# (task_read_encoder and task_read of one sample, task_write_analog and task_write of one
# sample into a writer of analog outputs alone, write_analog, write with analog outputs
# alone, read_encoder; in lockstep and auto -- realtime reads wait for the wall clock and
# take the general path): the same checks as the
# general path for the buffers such controllers pass (contiguous NumPy arrays and
# array.array), made once per buffer object (its item type cannot change; its contents are
# read at every call); anything else, and every error, goes the general way, which says
# what is wrong.

_CHANNELS_SEEN: dict = {}  # (card type, kind, n, format, channel bytes) -> validated channel list
_INT4 = frozenset("iIlL")
_isfinite = math.isfinite


def _raw(buf):
    """(format, bytes) of a contiguous NumPy array or array.array, else None."""
    t = type(buf)
    if t is np.ndarray:
        return (buf.dtype.str, buf.tobytes()) if buf.flags.c_contiguous and buf.ndim == 1 else None
    if t is array.array:
        return buf.typecode, buf.tobytes()
    return None


def _seen_channels(hil, board, channels, n, kind):
    """The validated channels of a buffer validated before (its format and bytes unchanged)."""
    last = board.lean_channels.get(kind)
    if last is not None and last[0] is channels and last[1] == n and channels.tobytes() == last[2]:
        return last[3]  # the same buffer object (an ndarray or array.array) with the same bytes
    raw = _raw(channels)
    if raw is None:
        return None
    key = (board.spec.type, kind, n) + raw
    chs = _CHANNELS_SEEN.get(key)
    if chs is None:
        chs = hil._chans(board, channels, n, kind, "channels")  # raises for a bad one
        if len(_CHANNELS_SEEN) > 256:
            _CHANNELS_SEEN.clear()
        _CHANNELS_SEEN[key] = chs
    board.lean_channels[kind] = (channels, n, raw[1], chs)
    return chs


def _float_buffer(buf, n) -> bool:
    """True for a contiguous native float64 NumPy array or array('d') of at least ``n`` items."""
    t = type(buf)
    if t is np.ndarray:
        return (buf.dtype.char == "d" and buf.dtype.isnative and buf.flags.c_contiguous and buf.ndim == 1
                and buf.shape[0] >= n)
    return t is array.array and buf.typecode == "d" and len(buf) >= n


def _floats(board, buf, n):
    """``n`` finite float64 values of a contiguous float64 buffer, else None."""
    if buf is not board.lean_floats:
        if not _float_buffer(buf, n):
            return None
        board.lean_floats = buf
    values = buf.tolist()
    if len(values) != n:
        if len(values) < n:
            return None
        values = values[:n]
    for v in values:
        if not _isfinite(v):
            return None
    return values


def _encoder_buffer(buffer, width):
    """Whether ``buffer`` holds unsigned items (True/False) when it is a contiguous, writable
    4-byte integer NumPy array or array.array of at least ``width`` items, else None."""
    t = type(buffer)
    if t is np.ndarray:
        if (buffer.dtype.char not in _INT4 or buffer.dtype.itemsize != 4 or not buffer.dtype.isnative
                or not buffer.flags.c_contiguous
                or not buffer.flags.writeable or buffer.ndim != 1 or buffer.shape[0] < width):
            return None
        return buffer.dtype.kind == "u"
    if t is array.array:
        if buffer.typecode not in _INT4 or buffer.itemsize != 4 or len(buffer) < width:
            return None
        return buffer.typecode in "IL"
    return None


def _one_encoder_sample(task, buffer):
    """One sample of a running lockstep encoder reader into ``buffer``; None: the general path decides."""
    board = task.board
    width = task.encoders_only
    if (not width or task.deleted or not task.running or task.overflowed or not board.open
            or board.plant.pending or not (board.timing == "lockstep" or board.lockstep_now())):
        return None
    if buffer is not task.lean_buffer:
        unsigned = _encoder_buffer(buffer, width)
        if unsigned is None:
            return None
        task.lean_buffer, task.lean_unsigned = buffer, unsigned
    buf = task.buffer
    if buf:
        counts = buf.popleft()[1]
    else:
        if task.finished():
            return None
        counts = board.next_encoders(task)
        if counts is None:
            return None
    if task.lean_unsigned:
        for i, v in enumerate(counts):
            buffer[i] = v & 0xFFFF_FFFF
    else:
        for i, v in enumerate(counts):
            buffer[i] = v
    return 1


def _lean_analog_write(hil, board, channels, num_channels, buffer) -> bool:
    """write_analog's lean path on an open board: True when it wrote (or held, under an expired
    watchdog) the values; False: the general path decides (first call with these buffers, another
    buffer kind, a non-finite value, an error)."""
    last = board.lean_ao
    if (channels is last[0] and buffer is last[1] and num_channels == last[2]
            and type(num_channels) is int and channels.tobytes() == last[3]):
        # the channel and value buffers of the last call (the same objects, the same channel
        # bytes): only the values are new
        values = buffer.tolist()
        if len(values) != num_channels:
            values = values[:num_channels]
        for v in values:
            if not _isfinite(v):
                return False
        chs = last[4]
    elif type(num_channels) is int and num_channels > 0:
        chs = _seen_channels(hil, board, channels, num_channels, "analog output")
        values = None if chs is None else _floats(board, buffer, num_channels)
        if values is None:
            return False
        board.lean_ao = (channels, buffer, num_channels, channels.tobytes(), chs)
    else:
        return False
    if board.timing != "lockstep" or board.plant.pending:
        board.sync()  # lockstep: the plant does not move here
    if not board.wd_expired:
        board.write_analog(chs, values)
    return True


def _sample_writers(task, buffers):
    """How the lean composite read stores a sample in each of the client's four buffers ("f" floats,
    "i" / "u" signed / unsigned 4-byte ints, "b" booleans as 0 / 1, None for a kind the task does
    not read), or None when a buffer is not one the lean path takes (the general path checks it)."""
    out = []
    for width, buf, kind in zip(task.width, buffers, "fibf"):
        if not width:
            out.append(None)
            continue
        t = type(buf)
        if kind == "i":
            unsigned = _encoder_buffer(buf, width)
            if unsigned is None:
                return None
            out.append("u" if unsigned else "i")
            continue
        if t is np.ndarray:
            ok = (buf.flags.writeable and buf.flags.c_contiguous and buf.ndim == 1 and buf.shape[0] >= width
                  and buf.dtype.isnative and (buf.dtype.char == "d" if kind == "f" else buf.dtype.char in "bB?"))
        elif t is array.array:
            ok = len(buf) >= width and (buf.typecode == "d" if kind == "f" else buf.typecode in "bB")
        else:
            ok = False
        if not ok:
            return None
        out.append(kind)
    return tuple(out)


def _one_sample(task, analog, encoder, digital, other):
    """One sample of a running lockstep reader task into the client's buffers (task_read);
    None: the general path decides."""
    board = task.board
    if (task.writer or task.deleted or not task.running or task.overflowed or not board.open
            or board.timing == "realtime" or board.plant.pending is not None):
        return None
    plan = task.lean_plan
    if plan is None or not (plan[0] is analog and plan[1] is encoder and plan[2] is digital and plan[3] is other):
        writers = _sample_writers(task, (analog, encoder, digital, other))
        if writers is None:
            return None
        task.lean_plan = plan = (analog, encoder, digital, other, writers)
    buf = task.buffer
    if not buf:
        if task.finished():
            return None
        board.next_sample(task)
        if not buf:
            return None
    sample = buf.popleft()
    for values, dest, how in zip(sample, plan[:4], plan[4]):
        if how is None:
            continue
        if how == "u":
            values = [v & 0xFFFF_FFFF for v in values]
        elif how == "b":
            values = [1 if v else 0 for v in values]
        for i, v in enumerate(values):
            dest[i] = v
    return 1


def _one_write(task, buffer):
    """One sample into a running lockstep writer of analog outputs alone (task_write_analog,
    task_write): what _enqueue does for one row, the buffer checked once per object; None: the
    general path decides."""
    board = task.board
    width = task.analog_only
    if (not width or task.deleted or not task.running or task.overflowed or not board.open
            or board.timing == "realtime" or board.plant.pending is not None):
        return None
    if buffer is not task.lean_buffer:
        if not _float_buffer(buffer, width):
            return None
        task.lean_buffer = buffer
    values = buffer.tolist()
    if len(values) != width:
        values = values[:width]
    for v in values:
        if not _isfinite(v):
            return None
    if task.total != INFINITE and task.accepted >= task.total:
        return 0
    buf = task.buffer
    while len(buf) >= task.size and task.running and not task.finished():
        board.next_sample(task)  # the task's clock takes a sample: room for this one
    if task.overflowed:
        return None
    if len(buf) >= task.size:
        return 0
    buf.append((values, (), (), ()))
    task.accepted += 1
    return 1


class HIL:
    """An emulated Quanser card behind the ``quanser.hardware.HIL`` interface.

    ``HIL(card_type=None, card_identifier=None)`` opens at once when either is given,
    like Quanser's class. Emulated card types: "q4" (the thesis's), "q8_usb", "q2_usb".
    """

    INFINITE = INFINITE

    def __init__(self, card_type=None, card_identifier=None):
        self._board = None
        self._finalizer = None
        if card_type is not None or card_identifier is not None:
            self.open(card_type, card_identifier)

    # === life cycle ====================================================================

    def open(self, card_type, card_identifier):
        """Open a card; an object with a card open closes it first (as Quanser's does)."""
        self.close()
        if not isinstance(card_type, str):
            raise TypeError(f"card_type must be a str such as \"q4\", got {type(card_type).__name__}")
        if not isinstance(card_identifier, str):
            raise TypeError(f"card_identifier must be a str such as \"0\", got {type(card_identifier).__name__}")
        spec = BOARDS.get(_CONFIG["board"] or card_type.lower())
        if spec is None:
            raise HILError(-E.UNRECOGNIZED_BOARD_TYPE,
                           f"card type {card_type!r} is not emulated; the emulated boards are {board_names()}")
        if card_identifier != "0":
            raise HILError(-E.BOARD_NOT_FOUND,
                           f"{spec.product} {card_identifier!r}: each emulated board type has one board, \"0\"")
        previous = _OPEN.get((spec.type, card_identifier))
        if previous is not None:
            # Assumed: opening a board this process holds in another HIL object takes it over
            # (a notebook cell re-run, a script that never closed its card); the other object
            # becomes invalid, as after close().
            warnings.warn(f"the emulated {spec.product} \"0\" was still open in another HIL object; "
                          f"that object is closed now", HILTakeoverWarning, stacklevel=_user_stacklevel())
            _release(previous)
        key = (spec.type, card_identifier)
        try:
            plant, counters = _robot_for(key)
        except (FivebarError, ValueError, TypeError) as exc:  # the emulator's configuration, not the client
            raise HILError(-E.UNABLE_TO_OPEN_DRIVER, f"{type(exc).__name__}: {exc} (see quarc.configure)") from None
        board = BoardState(spec, card_identifier, plant, _CONFIG["timing"], _CONFIG["amplifier_enable"], counters)
        board.stops_at_open = plant.stops
        _ROBOTS[key][1] = (board.enc_offset, board.enc_mode)
        if board.amplifier_enable is not None and board.amplifier_enable >= spec.digital:
            board.amplifier_enable = None
        _OPEN[board.key] = board
        self._board = board
        self._finalizer = weakref.finalize(self, _release, board)

    def close(self):
        """Close the card: tasks deleted, watchdog stopped, outputs 0 V. Safe to repeat."""
        board = self._board
        if board is None:
            return
        if self._finalizer is not None:
            self._finalizer.detach()
        _release(board)
        self._board = None

    @staticmethod
    def close_all():
        """Close every card this process opened."""
        for board in list(_OPEN.values()):
            _release(board)

    def is_valid(self) -> bool:
        return self._board is not None and self._board.open

    @staticmethod
    def get_version() -> Version:
        return Version(12, *_EMULATOR_VERSION)

    @property
    def rig(self):
        """The emulated rig behind the card (an emulator extra; the real card has none)."""
        return check_open(self._board).plant.rig

    @property
    def plant(self):
        """The emulated plant (rig, stops, plant time) -- an emulator extra."""
        return check_open(self._board).plant

    # === helpers =======================================================================

    def _card(self, sync: bool = True) -> BoardState:
        """The open board; ``sync``: bring the plant up to now first (calls that touch the robot)."""
        board = self._board
        if board is None or not board.open:
            raise HILError(-E.INVALID_CARD_HANDLE, "the card is not open")
        if sync:
            board.sync()
        return board

    def _chans(self, board, channels, n, kind, name, composite=False):
        n = B.count(n, f"num_{name}")
        if n == 0:
            return []
        _, not_supported, too_many, invalid, missing, _ = _KINDS[kind]
        if channels is None:
            raise HILError(-missing, f"{name} is None with {n} channels")
        valid = _channel_set(board.spec, kind)
        if not valid:
            raise HILError(-not_supported, f"the {board.spec.product} has no {kind} channels")
        if n > len(valid):
            raise HILError(-too_many, f"{n} {kind} channels asked for; the {board.spec.product} has {len(valid)}")
        chs = B.read_ints(channels, B.T_UINT32, n, name)
        for c in chs:
            if c not in valid:
                raise HILError(-invalid, f"{kind} channel {c}: the {board.spec.product} has {kind} channels "
                                         f"{_describe(valid)}")
        return chs

    def _buffer(self, buf, kind, n, name, composite, writable):
        if n == 0:
            return None
        if buf is None:
            code = _KINDS[kind][5] if composite else E.BUFFER_IS_NULL
            raise HILError(-code, f"{name} is None")
        return B.view(buf, _BUFFER_TYPE[kind], n, name, writable=writable)

    @staticmethod
    def _finite(values, name):
        for v in values:
            if not math.isfinite(v):
                raise HILError(-E.INVALID_ARGUMENT, f"{name} holds {v!r}; the card takes finite values")

    # --- immediate I/O internals (validated channels and values) ------------------------

    def _read_into(self, board, kind, chs, mv):
        if kind == "encoder":
            B.write_ints(mv, board.read_encoders(chs))
        elif kind == "analog input":
            for i in range(len(chs)):
                mv[i] = 0.0  # nothing is wired to the analog inputs
        elif kind == "digital input":
            B.write_bools(mv, board.read_digital(chs))
        else:
            for i, v in enumerate(board.read_other(chs)):
                mv[i] = v

    def _write_values(self, board, kind, chs, values):
        if board.wd_expired:
            return  # an expired watchdog holds the outputs in their expiration states
        if kind == "analog output":
            board.write_analog(chs, values)
        elif kind == "digital output":
            board.write_digital(chs, values)
        elif kind == "PWM output":
            for c, v in zip(chs, values):
                board.pwm[c] = v
        else:
            for c, v in zip(chs, values):
                board.other_out[c] = v

    def _get_values(self, kind, buf, n, name, composite):
        if n == 0:
            return []
        if buf is None:
            code = _KINDS[kind][5] if composite else E.BUFFER_IS_NULL
            raise HILError(-code, f"{name} is None")
        if kind == "digital output":
            return B.read_bools(buf, n, name)
        values = B.read_floats(buf, n, name)
        self._finite(values, name)
        return values

    def _immediate_read(self, kind, channels, num_channels, buffer, composite=False, board=None, prefix=""):
        board = board or self._card()
        chs = self._chans(board, channels, num_channels, kind, prefix + "channels", composite)
        mv = self._buffer(buffer, kind, len(chs), prefix + "buffer", composite, writable=True)
        return board, chs, mv

    # === configuration =================================================================

    def set_card_specific_options(self, options, size):
        board = self._card(sync=False)
        if not isinstance(options, str):
            raise TypeError(f"options must be a str, got {type(options).__name__}")
        B.count(size, "size")
        text = options[: int(size)] if size else ""
        for item in filter(None, (p.strip() for p in text.replace(",", ";").replace(" ", ";").split(";"))):
            key, _, value = item.partition("=")
            if key == "update_rate" and "update_rate" in board.spec.options:
                if value not in ("normal", "fast"):
                    raise HILError(-E.CARD_SPECIFIC_OPTION_VALUE_NOT_RECOGNIZED,
                                   f"update_rate={value!r}: the {board.spec.product} takes normal or fast")
                board.fast_rate = value == "fast"
        board.options = text

    def set_analog_input_configuration(self, channels, num_channels, configs):
        board = self._card(sync=False)
        chs = self._chans(board, channels, num_channels, "analog input", "channels")
        if chs:
            if configs is None:
                raise HILError(-E.BUFFER_IS_NULL, "configs is None")
            for v in B.read_ints(configs, B.T_ENUM, len(chs), "configs"):
                if v not in (0, 1, 2, 3):
                    raise HILError(-E.INVALID_ARGUMENT, f"analog input configuration {v}: 0 RSE, 1 NRSE, 2 DIFF, 3 PDIFF")

    def _ranges(self, board, kind, channels, num_channels, minima, maxima):
        chs = self._chans(board, channels, num_channels, kind, "channels")
        if not chs:
            return [], []
        if minima is None:
            raise HILError(-E.MISSING_ANALOG_MINIMUMS, "minima is None")
        if maxima is None:
            raise HILError(-E.MISSING_ANALOG_MAXIMUMS, "maxima is None")
        lo = B.read_floats(minima, len(chs), "minima")
        hi = B.read_floats(maxima, len(chs), "maxima")
        return chs, list(zip(lo, hi))

    def set_analog_input_ranges(self, channels, num_channels, minima, maxima):
        board = self._card(sync=False)
        chs, pairs = self._ranges(board, "analog input", channels, num_channels, minima, maxima)
        for c, pair in zip(chs, pairs):
            if pair not in board.spec.ai_ranges:
                raise HILError(-E.INVALID_ANALOG_INPUT_RANGE,
                               f"analog input {c}: {pair[0]:g} to {pair[1]:g} V; the {board.spec.product} takes "
                               + ", ".join(f"{a:g} to {b:g} V" for a, b in board.spec.ai_ranges))
        for c, pair in zip(chs, pairs):
            board.ai_range[c] = pair

    def set_analog_output_ranges(self, channels, num_channels, minima, maxima):
        board = self._card()
        chs, pairs = self._ranges(board, "analog output", channels, num_channels, minima, maxima)
        for c, pair in zip(chs, pairs):
            if pair not in board.spec.ao_ranges:
                raise HILError(-E.INVALID_ANALOG_OUTPUT_RANGE,
                               f"analog output {c}: {pair[0]:g} to {pair[1]:g} V; the {board.spec.product} takes "
                               + ", ".join(f"{a:g} to {b:g} V" for a, b in board.spec.ao_ranges))
        for c, pair in zip(chs, pairs):
            board.ao_range[c] = pair
        board.write_analog(chs, [board.ao[c] for c in chs])  # re-saturate what is being output

    def set_clock_mode(self, clocks, num_clocks, clock_modes):
        board = self._card(sync=False)
        n = B.count(num_clocks, "num_clocks")
        if n == 0:
            return
        if clocks is None:
            raise HILError(-E.MISSING_CLOCK_INPUTS, "clocks is None")
        if clock_modes is None:
            raise HILError(-E.MISSING_CLOCK_MODES, "clock_modes is None")
        if n > board.spec.hardware_clocks:
            raise HILError(-E.TOO_MANY_CLOCKS, f"{n} clocks; the {board.spec.product} has {board.spec.hardware_clocks}")
        for c in B.read_ints(clocks, B.T_ENUM, n, "clocks"):
            if not 0 <= c < board.spec.hardware_clocks:
                raise HILError(-E.CLOCK_NOT_SUPPORTED, f"clock {c}: the {board.spec.product} has hardware clocks "
                                                       f"0-{board.spec.hardware_clocks - 1}")
        for m in B.read_ints(clock_modes, B.T_ENUM, n, "clock_modes"):
            if m != 0:
                raise HILError(-E.CLOCK_MODE_NOT_SUPPORTED, f"clock mode {m}: the emulated clocks are timebases (0)")

    def set_digital_directions(self, input_channels, num_input_channels, output_channels, num_output_channels):
        board = self._card()
        ins = self._chans(board, input_channels, num_input_channels, "digital input", "input_channels")
        outs = self._chans(board, output_channels, num_output_channels, "digital output", "output_channels")
        both = set(ins) & set(outs)
        if both:
            raise HILError(-E.CONFLICTING_DIGITAL_DIRECTIONS,
                           f"digital channel {min(both)} is in both input_channels and output_channels")
        for c in ins:
            board.dig_output[c] = False
        for c in outs:
            board.dig_output[c] = True
        board.apply_outputs()

    def set_digital_output_configuration(self, channels, num_channels, configurations):
        board = self._card(sync=False)
        chs = self._chans(board, channels, num_channels, "digital output", "channels")
        if not chs:
            return
        if configurations is None:
            raise HILError(-E.MISSING_DIGITAL_CONFIGURATIONS, "configurations is None")
        values = B.read_ints(configurations, B.T_ENUM, len(chs), "configurations")
        for v in values:
            if v not in (0, 1):
                raise HILError(-E.INVALID_ARGUMENT, f"digital configuration {v}: 0 open collector, 1 totem pole")
        for c, v in zip(chs, values):
            board.dig_config[c] = v

    def set_encoder_counts(self, channels, num_channels, counts):
        board = self._card()
        chs = self._chans(board, channels, num_channels, "encoder", "channels")
        if not chs:
            return
        if counts is None:
            raise HILError(-E.MISSING_ENCODER_COUNTS, "counts is None")
        board.set_encoder_counts(chs, B.read_ints(counts, B.T_INT32, len(chs), "counts"))

    def set_encoder_filter_frequency(self, channels, num_channels, frequencies):
        board = self._card(sync=False)
        chs = self._chans(board, channels, num_channels, "encoder", "channels")
        if not chs:
            return
        if frequencies is None:
            raise HILError(-E.MISSING_ENCODER_FILTER_FREQUENCIES, "frequencies is None")
        values = B.read_floats(frequencies, len(chs), "frequencies")
        for v in values:
            if not (math.isfinite(v) and v > 0):
                raise HILError(-E.INVALID_ENCODER_FILTER_FREQUENCY, f"filter frequency {v!r} Hz")
        for c, v in zip(chs, values):
            board.enc_filter[c] = v

    def set_encoder_quadrature_mode(self, channels, num_channels, modes):
        board = self._card()
        chs = self._chans(board, channels, num_channels, "encoder", "channels")
        if not chs:
            return
        if modes is None:
            raise HILError(-E.MISSING_ENCODER_QUADRATURE_MODES, "modes is None")
        values = B.read_ints(modes, B.T_ENUM, len(chs), "modes")
        for v in values:
            if v not in (0, 1, 2, 4):
                raise HILError(-E.INVALID_ENCODER_QUADRATURE_MODE, f"quadrature mode {v}")
            if v not in board.spec.quadrature_modes:
                raise HILError(-E.ENCODER_QUADRATURE_MODE_NOT_SUPPORTED,
                               f"quadrature mode {v}: the {board.spec.product} takes "
                               + ", ".join(map(str, board.spec.quadrature_modes)))
        board.set_quadrature(chs, values)

    def _pwm_chans(self, board, channels, num_channels):
        return self._chans(board, channels, num_channels, "PWM output", "channels")

    def set_pwm_mode(self, channels, num_channels, modes):
        board = self._card(sync=False)
        chs = self._pwm_chans(board, channels, num_channels)
        if not chs:
            return
        if modes is None:
            raise HILError(-E.MISSING_PWM_MODES, "modes is None")
        values = B.read_ints(modes, B.T_ENUM, len(chs), "modes")
        for v in values:
            if not 0 <= v <= 6:
                raise HILError(-E.INVALID_ARGUMENT, f"PWM mode {v}: 0-6 (PWMMode)")
            if v > 2:
                raise HILError(-E.PWM_MODE_NOT_SUPPORTED, f"PWM mode {v}: the emulated outputs take 0-2")
        for c, v in zip(chs, values):
            board.pwm_mode[c] = v

    def set_pwm_configuration(self, channels, num_channels, configurations, alignments, polarities):
        board = self._card(sync=False)
        chs = self._pwm_chans(board, channels, num_channels)
        if not chs:
            return
        for buf, missing, invalid, top, name in ((configurations, E.MISSING_PWM_CONFIGURATIONS,
                                                  E.INVALID_PWM_CONFIGURATION, 3, "configurations"),
                                                 (alignments, E.MISSING_PWM_ALIGNMENTS, E.INVALID_PWM_ALIGNMENT,
                                                  2, "alignments"),
                                                 (polarities, E.MISSING_PWM_POLARITIES, E.INVALID_PWM_POLARITY,
                                                  1, "polarities")):
            if buf is None:
                raise HILError(-missing, f"{name} is None")
            for v in B.read_ints(buf, B.T_ENUM, len(chs), name):
                if not 0 <= v <= top:
                    raise HILError(-invalid, f"{name}: {v}")

    def set_pwm_deadband(self, channels, num_channels, leading_edge_deadband, trailing_edge_deadband):
        board = self._card(sync=False)
        chs = self._pwm_chans(board, channels, num_channels)
        if not chs:
            return
        for buf, name in ((leading_edge_deadband, "leading_edge_deadband"),
                          (trailing_edge_deadband, "trailing_edge_deadband")):
            if buf is None:
                raise HILError(-E.MISSING_PWM_DEADBANDS, f"{name} is None")
            for v in B.read_floats(buf, len(chs), name):
                if not (math.isfinite(v) and v >= 0):
                    raise HILError(-E.INVALID_PWM_DEADBAND, f"{name}: {v!r} s")

    def set_pwm_frequency(self, channels, num_channels, frequencies):
        board = self._card(sync=False)
        chs = self._pwm_chans(board, channels, num_channels)
        if not chs:
            return
        if frequencies is None:
            raise HILError(-E.MISSING_PWM_FREQUENCIES, "frequencies is None")
        for v in B.read_floats(frequencies, len(chs), "frequencies"):
            if not (math.isfinite(v) and v > 0):
                raise HILError(-E.CLOCK_FREQUENCY_NOT_POSITIVE, f"PWM frequency {v!r} Hz")

    def set_pwm_duty_cycle(self, channels, num_channels, duty_cycles):
        board = self._card(sync=False)
        chs = self._pwm_chans(board, channels, num_channels)
        if not chs:
            return
        if duty_cycles is None:
            raise HILError(-E.MISSING_PWM_DUTY_CYCLES, "duty_cycles is None")
        for v in B.read_floats(duty_cycles, len(chs), "duty_cycles"):
            if not math.isfinite(v) or v < 0:
                raise HILError(-E.DUTY_CYCLE_NOT_POSITIVE, f"duty cycle {v!r}")
            if v > 1:
                raise HILError(-E.DUTY_CYCLE_TOO_HIGH, f"duty cycle {v!r}")

    # === properties ====================================================================

    def _int_property(self, board, code):
        spec = board.spec
        table = {
            IntegerProperty.VENDOR_ID: VENDOR_ID, IntegerProperty.PRODUCT_ID: spec.product_id,
            IntegerProperty.SUBVENDOR_ID: 0, IntegerProperty.SUBPRODUCT_ID: 0,
            IntegerProperty.MAJOR_VERSION: _EMULATOR_VERSION[0], IntegerProperty.MINOR_VERSION: _EMULATOR_VERSION[1],
            IntegerProperty.BUILD: _EMULATOR_VERSION[3], IntegerProperty.REVISION: _EMULATOR_VERSION[2],
            IntegerProperty.DATE: _EMULATOR_DATE, IntegerProperty.TIME: _EMULATOR_TIME,
            # The emulated card's firmware is the emulator (assumed: same numbers as the driver's).
            IntegerProperty.FIRMWARE_MAJOR_VERSION: _EMULATOR_VERSION[0],
            IntegerProperty.FIRMWARE_MINOR_VERSION: _EMULATOR_VERSION[1],
            IntegerProperty.FIRMWARE_BUILD: _EMULATOR_VERSION[3], IntegerProperty.FIRMWARE_REVISION: _EMULATOR_VERSION[2],
            IntegerProperty.FIRMWARE_DATE: _EMULATOR_DATE, IntegerProperty.FIRMWARE_TIME: _EMULATOR_TIME,
            IntegerProperty.NUMBER_OF_ANALOG_INPUTS: spec.analog_inputs,
            IntegerProperty.NUMBER_OF_ENCODER_INPUTS: spec.encoders,
            IntegerProperty.NUMBER_OF_DIGITAL_INPUTS: spec.digital,
            IntegerProperty.NUMBER_OF_OTHER_INPUTS: len(spec.other_inputs),
            IntegerProperty.NUMBER_OF_ANALOG_OUTPUTS: spec.analog_outputs,
            IntegerProperty.NUMBER_OF_PWM_OUTPUTS: spec.pwm_outputs,
            IntegerProperty.NUMBER_OF_DIGITAL_OUTPUTS: spec.digital,
            IntegerProperty.NUMBER_OF_OTHER_OUTPUTS: len(spec.other_outputs),
            IntegerProperty.NUMBER_OF_CLOCKS: spec.hardware_clocks,
            IntegerProperty.NUMBER_OF_INTERRUPTS: 0,
        }
        if code not in table:
            raise HILError(-E.PROPERTY_NOT_RECOGNIZED, f"integer property {code} is not known to the {spec.product}")
        return table[code]

    def _props(self, properties, num_properties, buffer):
        n = B.count(num_properties, "num_properties")
        if n == 0:
            return []
        if properties is None:
            raise HILError(-E.MISSING_PROPERTIES, "properties is None")
        if buffer is None:
            raise HILError(-E.MISSING_PROPERTIES_BUFFER, "buffer is None")
        return B.read_ints(properties, B.T_ENUM, n, "properties")

    def get_integer_property(self, properties, num_properties, buffer):
        board = self._card(sync=False)
        codes = self._props(properties, num_properties, buffer)
        if codes:
            values = [self._int_property(board, c) for c in codes]
            B.write_ints(B.view(buffer, B.T_INT32, len(codes), "buffer", writable=True), values)

    def get_double_property(self, properties, num_properties, buffer):
        board = self._card(sync=False)
        codes = self._props(properties, num_properties, buffer)
        if codes:
            B.view(buffer, B.T_DOUBLE, len(codes), "buffer", writable=True)
            raise HILError(-E.PROPERTY_NOT_RECOGNIZED,
                           f"double property {codes[0]}: the {board.spec.product} has no double properties")

    def set_integer_property(self, properties, num_properties, buffer):
        board = self._card(sync=False)
        codes = self._props(properties, num_properties, buffer)
        if codes:
            B.read_ints(buffer, B.T_INT32, len(codes), "buffer")
            raise HILError(-E.PROPERTY_NOT_RECOGNIZED,
                           f"integer property {codes[0]}: none of the {board.spec.product}'s properties can be set")

    def set_double_property(self, properties, num_properties, buffer):
        board = self._card(sync=False)
        codes = self._props(properties, num_properties, buffer)
        if codes:
            B.read_floats(buffer, len(codes), "buffer")
            raise HILError(-E.PROPERTY_NOT_RECOGNIZED,
                           f"double property {codes[0]}: the {board.spec.product} has no double properties")

    def get_string_property(self, property_code, buffer_size, *more):
        """``get_string_property(code, size) -> str`` (Quanser's current wrapper, as their
        example calls it), or the older ``get_string_property(code, buffer, size)`` that fills
        a mutable sequence in place and returns None."""
        board = self._card(sync=False)
        if more:
            buffer, size = buffer_size, more[0]
        else:
            buffer, size = None, buffer_size
        size = B.count(size, "buffer_size")
        spec = board.spec
        table = {StringProperty.MANUFACTURER: "Quanser (emulated by fivebar)",
                 StringProperty.PRODUCT_NAME: f"{spec.product} (emulated)",
                 StringProperty.MODEL_NAME: spec.type,
                 StringProperty.SERIAL_NUMBER: f"EMU-{spec.type.upper()}-{board.identifier}",
                 StringProperty.FIRMWARE_VERSION: ".".join(map(str, _EMULATOR_VERSION[:3]))}
        if property_code not in table:
            raise HILError(-E.PROPERTY_NOT_RECOGNIZED, f"string property {property_code!r}")
        if size < 1:
            raise HILError(-E.INVALID_BUFFER_SIZE, "buffer_size must leave room for the terminating NUL")
        text = table[property_code][: size - 1]
        if buffer is None:
            return text
        buffer[:] = text
        return None

    def set_string_property(self, property_code, buffer, buffer_size):
        board = self._card(sync=False)
        if not isinstance(buffer, str):
            raise TypeError(f"buffer must be a str, got {type(buffer).__name__}")
        B.count(buffer_size, "buffer_size")
        raise HILError(-E.PROPERTY_NOT_RECOGNIZED,
                       f"string property {property_code!r}: none of the {board.spec.product}'s can be set")

    # === immediate reads ===============================================================

    def read_analog(self, channels, num_channels, buffer):
        board, chs, mv = self._immediate_read("analog input", channels, num_channels, buffer,
                                              board=self._card(sync=False))
        if chs:
            self._read_into(board, "analog input", chs, mv)

    def read_analog_codes(self, channels, num_channels, buffer):
        board = self._card(sync=False)
        chs = self._chans(board, channels, num_channels, "analog input", "channels")
        if chs:
            mv = self._buffer(buffer, "encoder", len(chs), "buffer", False, True)
            B.write_ints(mv, [0] * len(chs))  # 0 V, in codes of the card's ADC (assumed two's complement)

    def read_encoder(self, channels, num_channels, buffer):
        with LOCK:
            board = self._board
            if board is not None and board.open and type(num_channels) is int and num_channels > 0:
                chs = _seen_channels(self, board, channels, num_channels, "encoder")
                if chs is not None and buffer is not None and (buffer is board.lean_counts[0] or (
                        _encoder_buffer(buffer, num_channels) is not None)):
                    if buffer is not board.lean_counts[0]:
                        board.lean_counts = (buffer, _encoder_buffer(buffer, num_channels))
                    board.sync()
                    counts = board.read_encoders(chs)
                    if board.lean_counts[1]:
                        for i, v in enumerate(counts):
                            buffer[i] = v & 0xFFFF_FFFF
                    else:
                        for i, v in enumerate(counts):
                            buffer[i] = v
                    return
            board, chs, mv = self._immediate_read("encoder", channels, num_channels, buffer)
            if chs:
                B.write_ints(mv, board.read_encoders(chs))

    read_encoder.locked = True

    def read_digital(self, channels, num_channels, buffer):
        board, chs, mv = self._immediate_read("digital input", channels, num_channels, buffer,
                                              board=self._card(sync=False))
        if chs:
            B.write_bools(mv, board.read_digital(chs))

    def read_other(self, channels, num_channels, buffer):
        board, chs, mv = self._immediate_read("other input", channels, num_channels, buffer)
        if chs:
            self._read_into(board, "other input", chs, mv)

    _IN_KINDS = ("analog input", "encoder", "digital input", "other input")
    _OUT_KINDS = ("analog output", "PWM output", "digital output", "other output")

    def _validate_in(self, board, groups):
        """groups: [(kind, channels, n, buffer, prefix)] -> [(kind, chs, mv)] (all checked first)."""
        out = []
        for kind, channels, n, buf, prefix in groups:
            chs = self._chans(board, channels, n, kind, prefix + "channels", True)
            mv = self._buffer(buf, kind, len(chs), prefix + "buffer", True, True)
            out.append((kind, chs, mv))
        return out

    def _validate_out(self, board, groups):
        out = []
        for kind, channels, n, buf, prefix in groups:
            chs = self._chans(board, channels, n, kind, prefix + "channels", True)
            out.append((kind, chs, self._get_values(kind, buf, len(chs), prefix + "buffer", True)))
        return out

    def _do_reads(self, board, checked):
        for kind, chs, mv in checked:
            if chs:
                self._read_into(board, kind, chs, mv)

    def _do_writes(self, board, checked):
        for kind, chs, values in checked:
            if chs:
                self._write_values(board, kind, chs, values)

    def read(self, analog_channels, num_analog_channels, encoder_channels, num_encoder_channels,
             digital_channels, num_digital_channels, other_channels, num_other_channels,
             analog_buffer, encoder_buffer, digital_buffer, other_buffer):
        board = self._card()
        checked = self._validate_in(board, [
            ("analog input", analog_channels, num_analog_channels, analog_buffer, "analog_"),
            ("encoder", encoder_channels, num_encoder_channels, encoder_buffer, "encoder_"),
            ("digital input", digital_channels, num_digital_channels, digital_buffer, "digital_"),
            ("other input", other_channels, num_other_channels, other_buffer, "other_")])
        self._do_reads(board, checked)

    # === immediate writes ==============================================================

    def write_analog(self, channels, num_channels, buffer):
        with LOCK:
            board = self._board
            if board is not None and board.open and _lean_analog_write(self, board, channels, num_channels, buffer):
                return
            board = self._card()
            chs = self._chans(board, channels, num_channels, "analog output", "channels")
            if chs:
                values = self._get_values("analog output", buffer, len(chs), "buffer", False)
                if not board.wd_expired:
                    board.write_analog(chs, values)

    write_analog.locked = True

    def write_analog_codes(self, channels, num_channels, buffer):
        board = self._card()
        chs = self._chans(board, channels, num_channels, "analog output", "channels")
        if not chs:
            return
        if buffer is None:
            raise HILError(-E.BUFFER_IS_NULL, "buffer is None")
        codes = B.read_ints(buffer, B.T_INT32, len(chs), "buffer")
        bits = board.spec.ao_bits
        volts = []
        for c, code in zip(chs, codes):
            lo, hi = board.ao_range[c]
            # assumed straight binary from the range minimum: code 0 -> lo, 2^bits - 1 -> hi
            volts.append(lo + (hi - lo) * min(max(code, 0), 2**bits - 1) / (2**bits - 1))
        if not board.wd_expired:
            board.write_analog(chs, volts)

    def write_pwm(self, channels, num_channels, buffer):
        board = self._card()
        chs = self._pwm_chans(board, channels, num_channels)
        if chs:
            self._write_values(board, "PWM output", chs, self._get_values("PWM output", buffer, len(chs), "buffer",
                                                                          False))

    def write_digital(self, channels, num_channels, buffer):
        board = self._card()
        chs = self._chans(board, channels, num_channels, "digital output", "channels")
        if chs:
            self._write_values(board, "digital output", chs,
                               self._get_values("digital output", buffer, len(chs), "buffer", False))

    def write_other(self, channels, num_channels, buffer):
        board = self._card()
        chs = self._chans(board, channels, num_channels, "other output", "channels")
        if chs:
            self._write_values(board, "other output", chs,
                               self._get_values("other output", buffer, len(chs), "buffer", False))

    def write(self, analog_channels, num_analog_channels, pwm_channels, num_pwm_channels,
              digital_channels, num_digital_channels, other_channels, num_other_channels,
              analog_buffer, pwm_buffer, digital_buffer, other_buffer):
        with LOCK:
            board = self._board
            if (num_pwm_channels == 0 and num_digital_channels == 0 and num_other_channels == 0
                    and type(num_pwm_channels) is int and type(num_digital_channels) is int
                    and type(num_other_channels) is int and board is not None and board.open
                    and _lean_analog_write(self, board, analog_channels, num_analog_channels, analog_buffer)):
                return  # analog outputs alone (the other groups empty): the lean analog write
            board = self._card()
            checked = self._validate_out(board, [
                ("analog output", analog_channels, num_analog_channels, analog_buffer, "analog_"),
                ("PWM output", pwm_channels, num_pwm_channels, pwm_buffer, "pwm_"),
                ("digital output", digital_channels, num_digital_channels, digital_buffer, "digital_"),
                ("other output", other_channels, num_other_channels, other_buffer, "other_")])
            self._do_writes(board, checked)

    write.locked = True

    def _read_then_write(self, in_kind, out_kind, input_channels, num_input_channels, output_channels,
                         num_output_channels, input_buffer, output_buffer):
        board = self._card()
        ins = self._validate_in(board, [(in_kind, input_channels, num_input_channels, input_buffer, "input_")])
        outs = self._validate_out(board, [(out_kind, output_channels, num_output_channels, output_buffer, "output_")])
        self._do_reads(board, ins)
        self._do_writes(board, outs)

    def read_analog_write_analog(self, input_channels, num_input_channels, output_channels, num_output_channels,
                                 input_buffer, output_buffer):
        self._read_then_write("analog input", "analog output", input_channels, num_input_channels, output_channels,
                              num_output_channels, input_buffer, output_buffer)

    def read_encoder_write_pwm(self, input_channels, num_input_channels, output_channels, num_output_channels,
                               input_buffer, output_buffer):
        self._read_then_write("encoder", "PWM output", input_channels, num_input_channels, output_channels,
                              num_output_channels, input_buffer, output_buffer)

    def read_digital_write_digital(self, input_channels, num_input_channels, output_channels, num_output_channels,
                                   input_buffer, output_buffer):
        self._read_then_write("digital input", "digital output", input_channels, num_input_channels, output_channels,
                              num_output_channels, input_buffer, output_buffer)

    def read_other_write_other(self, input_channels, num_input_channels, output_channels, num_output_channels,
                               input_buffer, output_buffer):
        self._read_then_write("other input", "other output", input_channels, num_input_channels, output_channels,
                              num_output_channels, input_buffer, output_buffer)

    def read_write(self, analog_input_channels, num_analog_input_channels, encoder_input_channels,
                   num_encoder_input_channels, digital_input_channels, num_digital_input_channels,
                   other_input_channels, num_other_input_channels, analog_output_channels,
                   num_analog_output_channels, pwm_output_channels, num_pwm_output_channels,
                   digital_output_channels, num_digital_output_channels, other_output_channels,
                   num_other_output_channels, analog_input_buffer, encoder_input_buffer, digital_input_buffer,
                   other_input_buffer, analog_output_buffer, pwm_output_buffer, digital_output_buffer,
                   other_output_buffer):
        board = self._card()
        ins = self._validate_in(board, [
            ("analog input", analog_input_channels, num_analog_input_channels, analog_input_buffer, "analog_input_"),
            ("encoder", encoder_input_channels, num_encoder_input_channels, encoder_input_buffer, "encoder_input_"),
            ("digital input", digital_input_channels, num_digital_input_channels, digital_input_buffer,
             "digital_input_"),
            ("other input", other_input_channels, num_other_input_channels, other_input_buffer, "other_input_")])
        outs = self._validate_out(board, [
            ("analog output", analog_output_channels, num_analog_output_channels, analog_output_buffer,
             "analog_output_"),
            ("PWM output", pwm_output_channels, num_pwm_output_channels, pwm_output_buffer, "pwm_output_"),
            ("digital output", digital_output_channels, num_digital_output_channels, digital_output_buffer,
             "digital_output_"),
            ("other output", other_output_channels, num_other_output_channels, other_output_buffer,
             "other_output_")])
        self._do_reads(board, ins)
        self._do_writes(board, outs)

    # === tasks: creation ===============================================================

    def _create(self, writer, samples_in_buffer, groups):
        board = self._card()
        size = B.count(samples_in_buffer, "samples_in_buffer")
        chans = tuple(self._chans(board, ch, n, kind, prefix + "channels", True) for kind, ch, n, prefix in groups)
        if size < 1:
            raise HILError(-E.INVALID_NUMBER_OF_SAMPLES_IN_BUFFER, f"samples_in_buffer = {size}")
        if not any(chans):
            raise HILError(-E.HIL_AT_LEAST_ONE_CHANNEL_REQUIRED, "the task has no channels")
        task = Task(board, writer, size, chans)
        board.tasks.append(task)
        return task

    def task_create_analog_reader(self, samples_in_buffer, channels, num_channels):
        return self._create(False, samples_in_buffer, [("analog input", channels, num_channels, ""),
                                                       ("encoder", None, 0, ""), ("digital input", None, 0, ""),
                                                       ("other input", None, 0, "")])

    def task_create_encoder_reader(self, samples_in_buffer, channels, num_channels):
        return self._create(False, samples_in_buffer, [("analog input", None, 0, ""),
                                                       ("encoder", channels, num_channels, ""),
                                                       ("digital input", None, 0, ""), ("other input", None, 0, "")])

    def task_create_digital_reader(self, samples_in_buffer, channels, num_channels):
        return self._create(False, samples_in_buffer, [("analog input", None, 0, ""), ("encoder", None, 0, ""),
                                                       ("digital input", channels, num_channels, ""),
                                                       ("other input", None, 0, "")])

    def task_create_other_reader(self, samples_in_buffer, channels, num_channels):
        return self._create(False, samples_in_buffer, [("analog input", None, 0, ""), ("encoder", None, 0, ""),
                                                       ("digital input", None, 0, ""),
                                                       ("other input", channels, num_channels, "")])

    def task_create_reader(self, samples_in_buffer, analog_channels, num_analog_channels, encoder_channels,
                           num_encoder_channels, digital_channels, num_digital_channels, other_channels,
                           num_other_channels):
        return self._create(False, samples_in_buffer, [
            ("analog input", analog_channels, num_analog_channels, "analog_"),
            ("encoder", encoder_channels, num_encoder_channels, "encoder_"),
            ("digital input", digital_channels, num_digital_channels, "digital_"),
            ("other input", other_channels, num_other_channels, "other_")])

    def task_create_analog_writer(self, samples_in_buffer, channels, num_channels):
        return self._create(True, samples_in_buffer, [("analog output", channels, num_channels, ""),
                                                      ("PWM output", None, 0, ""), ("digital output", None, 0, ""),
                                                      ("other output", None, 0, "")])

    def task_create_pwm_writer(self, samples_in_buffer, channels, num_channels):
        return self._create(True, samples_in_buffer, [("analog output", None, 0, ""),
                                                      ("PWM output", channels, num_channels, ""),
                                                      ("digital output", None, 0, ""), ("other output", None, 0, "")])

    def task_create_digital_writer(self, samples_in_buffer, channels, num_channels):
        return self._create(True, samples_in_buffer, [("analog output", None, 0, ""), ("PWM output", None, 0, ""),
                                                      ("digital output", channels, num_channels, ""),
                                                      ("other output", None, 0, "")])

    def task_create_other_writer(self, samples_in_buffer, channels, num_channels):
        return self._create(True, samples_in_buffer, [("analog output", None, 0, ""), ("PWM output", None, 0, ""),
                                                      ("digital output", None, 0, ""),
                                                      ("other output", channels, num_channels, "")])

    def task_create_writer(self, samples_in_buffer, analog_channels, num_analog_channels, pwm_channels,
                           num_pwm_channels, digital_channels, num_digital_channels, other_channels,
                           num_other_channels):
        return self._create(True, samples_in_buffer, [
            ("analog output", analog_channels, num_analog_channels, "analog_"),
            ("PWM output", pwm_channels, num_pwm_channels, "pwm_"),
            ("digital output", digital_channels, num_digital_channels, "digital_"),
            ("other output", other_channels, num_other_channels, "other_")])

    # === tasks: control ================================================================

    def _task(self, task) -> Task:
        if task is None:
            raise HILError(-E.INVALID_TASK_HANDLE, "task is None")
        if not isinstance(task, Task):
            raise TypeError(f"task must be a handle returned by a task_create_* method, got {type(task).__name__}")
        board = task.board
        if task.deleted or not board.open:
            raise HILError(-E.INVALID_TASK_HANDLE, "the task was deleted (or its card closed)")
        board.sync()
        return task

    def task_set_buffer_overflow_mode(self, task, mode):
        task = self._task(task)
        mode = _integer(mode, "mode")
        if not 0 <= mode <= 4:
            raise HILError(-E.INVALID_BUFFER_MODE, f"mode {mode!r}: one of BufferOverflowMode (0-4)")
        task.mode = mode

    def task_get_buffer_overflows(self, task) -> int:
        return self._task(task).overflows

    def task_start(self, task, clock, frequency, num_samples):
        task = self._task(task)
        board = task.board
        spec = board.spec
        if task.running:
            raise HILError(-E.INVALID_STATE, "the task is already running; stop it before starting it again")
        clock = _integer(clock, "clock")
        if clock < 0:
            if clock < -4:
                raise HILError(-E.CLOCK_NOT_SUPPORTED, f"clock {clock}: system clocks are -1 to -4")
            limit = _SYSTEM_CLOCK_MAX_HZ
        else:
            if clock >= spec.hardware_clocks:
                raise HILError(-E.CLOCK_NOT_SUPPORTED, f"clock {clock}: the {spec.product} has hardware clocks "
                                                       f"0-{spec.hardware_clocks - 1} and system clocks -1 to -4")
            limit = spec.clock_max_hz[clock]
            if clock == 0 and board.fast_rate and spec.fast_rate_hz:
                limit = spec.fast_rate_hz
        frequency = float(frequency)
        if not frequency > 0 or math.isnan(frequency):
            raise HILError(-E.CLOCK_FREQUENCY_NOT_POSITIVE, f"frequency {frequency!r} Hz")
        if frequency > limit:
            raise HILError(-E.CLOCK_FREQUENCY_TOO_HIGH, f"{frequency:g} Hz on clock {clock}; at most {limit:g} Hz"
                           + (" (set_card_specific_options('update_rate=fast', ...) allows more)"
                              if clock == 0 and spec.fast_rate_hz and not board.fast_rate else ""))
        num_samples = _integer(num_samples, "num_samples")
        if num_samples != INFINITE and num_samples < 1:
            raise HILError(-E.INVALID_NUMBER_OF_SAMPLES, f"num_samples = {num_samples}")
        if clock >= 0:
            for other in board.tasks:
                if other is not task and other.running and other.clock == clock and not other.finished():
                    raise HILError(-E.HARDWARE_CLOCK_IN_USE, f"hardware clock {clock} already times another task")
        task.clock, task.period, task.total = clock, 1.0 / frequency, num_samples
        board.sync()
        task.k, task.accepted = 0, 0
        task.buffer.clear()
        task.overflowed = False
        task.running = True
        task.t0 = board.task_origin()

    def task_flush(self, task):
        task = self._task(task)
        if task.writer and task.running:
            # the client waits until every sample written has been processed
            while task.buffer and task.running and not task.finished():
                task.board.wait_until(task.due())

    def task_stop(self, task):
        task = self._task(task)
        task.board.stop_task(task)
        task.board.sync()  # auto: the wall clock counts again from now

    def task_stop_all(self):
        board = self._card()
        for task in board.tasks:
            board.stop_task(task)
        board.sync()

    def task_delete(self, task):
        task = self._task(task)
        task.board.delete_task(task)
        task.board.sync()

    def task_delete_all(self):
        board = self._card()
        for task in list(board.tasks):
            board.delete_task(task)
        board.sync()

    # === tasks: reading ================================================================

    def _reader(self, task, num_samples):
        task = self._task(task)
        if task.writer:
            raise HILError(-E.READING_FROM_WRITE_ONLY_TASK, "a writer task cannot be read")
        n = B.count(num_samples, "num_samples")
        if n < 1:
            raise HILError(-E.INVALID_NUMBER_OF_SAMPLES, f"num_samples = {n}")
        if n > task.size:
            raise HILError(-E.TOO_MANY_SAMPLES_FOR_BUFFER, f"{n} samples asked for; the task buffer holds {task.size}")
        return task, n

    @staticmethod
    def _collect(task, n) -> list:
        """Wait for ``n`` samples (fewer once the task is done) and take them from its buffer."""
        board, buf = task.board, task.buffer
        if board.timing == "lockstep":
            while len(buf) < n and task.running and not task.finished():
                board.advance_to(task.t0 + (task.k + 1) * task.period)
        while len(buf) < n and task.running and not task.finished():
            board.wait_until(task.due())
        if task.overflowed and not buf:
            raise HILError(-E.BUFFER_OVERFLOW, "samples were not read in time; the task stopped")
        got = min(n, len(buf))
        return [buf.popleft() for _ in range(got)]

    def _task_read_one(self, task, num_samples, buffer, index, kind, name="buffer"):
        task, n = self._reader(task, num_samples)
        width = task.width[index]
        mv = self._buffer(buffer, kind, n * width, name, True, True) if width else None
        if task.overflowed:
            raise HILError(-E.BUFFER_OVERFLOW, "samples were not read in time; the task stopped")
        samples = self._collect(task, n)
        if width:
            self._store(mv, kind, samples, index, width)
        return len(samples)

    @staticmethod
    def _store(mv, kind, samples, index, width):
        offset = 0
        if kind == "encoder":
            for s in samples:
                B.write_ints(mv, s[index], offset)
                offset += width
        elif kind == "digital input":
            for s in samples:
                B.write_bools(mv, s[index], offset)
                offset += width
        else:
            for s in samples:
                for v in s[index]:
                    mv[offset] = v
                    offset += 1

    def task_read_analog(self, task, num_samples, buffer) -> int:
        return self._task_read_one(task, num_samples, buffer, 0, "analog input")

    def task_read_encoder(self, task, num_samples, buffer) -> int:
        """Read ``num_samples`` samples, sample-major; blocks; fewer (down to 0) once the task is done."""
        with LOCK:
            if num_samples == 1 and type(task) is Task and type(num_samples) is int:
                board = task.board
                if (buffer is task.lean_buffer and task.encoders_only and task.running and not task.overflowed
                        and not task.deleted
                        and board.open and board.timing != "realtime" and board.plant.pending is None):
                    # The lean path, its checks made (see _one_encoder_sample): a running reader of
                    # encoders alone, read into the buffer it was read into before, the plant
                    # stepped by the read (lockstep, or auto with this task running).
                    buf = task.buffer
                    if buf:
                        counts = buf.popleft()[1]
                    elif task.total == INFINITE or task.k < task.total:
                        counts = board.next_encoders(task)
                    else:
                        counts = None
                    if counts is not None:
                        if task.lean_unsigned:
                            counts = [v & 0xFFFF_FFFF for v in counts]
                        if len(counts) == 2:
                            buffer[0], buffer[1] = counts
                        else:
                            for i, v in enumerate(counts):
                                buffer[i] = v
                        return 1
                got = _one_encoder_sample(task, buffer)
                if got is not None:
                    return got
            return self._task_read_one(task, num_samples, buffer, 1, "encoder")

    task_read_encoder.locked = True

    def task_read_digital(self, task, num_samples, buffer) -> int:
        return self._task_read_one(task, num_samples, buffer, 2, "digital input")

    def task_read_other(self, task, num_samples, buffer) -> int:
        return self._task_read_one(task, num_samples, buffer, 3, "other input")

    def task_read(self, task, num_samples, analog_buffer, encoder_buffer, digital_buffer, other_buffer) -> int:
        with LOCK:
            if num_samples == 1 and type(task) is Task and type(num_samples) is int:
                got = _one_sample(task, analog_buffer, encoder_buffer, digital_buffer, other_buffer)
                if got is not None:
                    return got
            task, n = self._reader(task, num_samples)
            kinds = self._IN_KINDS
            names = ("analog_buffer", "encoder_buffer", "digital_buffer", "other_buffer")
            views = [self._buffer(buf, kind, n * w, name, True, True) if w else None
                     for buf, kind, w, name in zip((analog_buffer, encoder_buffer, digital_buffer, other_buffer), kinds,
                                                   task.width, names)]
            if task.overflowed:
                raise HILError(-E.BUFFER_OVERFLOW, "samples were not read in time; the task stopped")
            samples = self._collect(task, n)
            for i, (mv, kind, w) in enumerate(zip(views, kinds, task.width)):
                if w:
                    self._store(mv, kind, samples, i, w)
            return len(samples)

    task_read.locked = True

    # === tasks: writing ================================================================

    def _writer(self, task, num_samples):
        task = self._task(task)
        if not task.writer:
            raise HILError(-E.WRITING_TO_READ_ONLY_TASK, "a reader task cannot be written")
        n = B.count(num_samples, "num_samples")
        if n < 1:
            raise HILError(-E.INVALID_NUMBER_OF_SAMPLES, f"num_samples = {n}")
        if n > task.size:
            raise HILError(-E.TOO_MANY_SAMPLES_FOR_BUFFER, f"{n} samples; the task buffer holds {task.size}")
        if task.overflowed:
            raise HILError(-E.BUFFER_OVERFLOW, "the task ran out of samples (not written in time); it stopped")
        return task, n

    @staticmethod
    def _enqueue(task, rows) -> int:
        """Put sample rows into a writer's buffer, waiting for room; returns how many were taken."""
        board = task.board
        taken = 0
        for row in rows:
            if task.total != INFINITE and task.accepted >= task.total:
                break
            while len(task.buffer) >= task.size and task.running and not task.finished():
                board.wait_until(task.due())
            if task.overflowed:
                raise HILError(-E.BUFFER_OVERFLOW, "the task ran out of samples (not written in time); it stopped")
            if len(task.buffer) >= task.size:
                break
            task.buffer.append(row)
            task.accepted += 1
            taken += 1
        return taken

    def _rows(self, task, n, buffers):
        kinds = self._OUT_KINDS
        names = ("analog_buffer", "pwm_buffer", "digital_buffer", "other_buffer")
        cols = []
        for buf, kind, w, name in zip(buffers, kinds, task.width, names):
            if not w:
                cols.append(None)
                continue
            values = self._get_values(kind, buf, n * w, name, True)
            cols.append([values[i * w:(i + 1) * w] for i in range(n)])
        return [tuple(c[i] if c is not None else () for c in cols) for i in range(n)]

    def _task_write_one(self, task, num_samples, buffer, index):
        task, n = self._writer(task, num_samples)
        buffers = [None, None, None, None]
        buffers[index] = buffer
        return self._enqueue(task, self._rows(task, n, buffers))

    def task_write_analog(self, task, num_samples, buffer) -> int:
        with LOCK:
            if num_samples == 1 and type(task) is Task and type(num_samples) is int:
                got = _one_write(task, buffer)
                if got is not None:
                    return got
            return self._task_write_one(task, num_samples, buffer, 0)

    task_write_analog.locked = True

    def task_write_pwm(self, task, num_samples, buffer) -> int:
        return self._task_write_one(task, num_samples, buffer, 1)

    def task_write_digital(self, task, num_samples, buffer) -> int:
        return self._task_write_one(task, num_samples, buffer, 2)

    def task_write_other(self, task, num_samples, buffer) -> int:
        return self._task_write_one(task, num_samples, buffer, 3)

    def task_write(self, task, num_samples, analog_buffer, pwm_buffer, digital_buffer, other_buffer) -> int:
        with LOCK:
            if num_samples == 1 and type(task) is Task and type(num_samples) is int:
                got = _one_write(task, analog_buffer)  # a writer of analog outputs alone reads no other buffer
                if got is not None:
                    return got
            task, n = self._writer(task, num_samples)
            return self._enqueue(task, self._rows(task, n, (analog_buffer, pwm_buffer, digital_buffer, other_buffer)))

    task_write.locked = True

    # === watchdog ======================================================================

    def watchdog_set_analog_expiration_state(self, channels, num_channels, voltages):
        board = self._card(sync=False)
        chs = self._chans(board, channels, num_channels, "analog output", "channels")
        if chs:
            values = self._get_values("analog output", voltages, len(chs), "voltages", False)
            for c, v in zip(chs, values):
                lo, hi = board.ao_range[c]
                board.exp_analog[c] = min(max(v, lo), hi)

    def watchdog_set_pwm_expiration_state(self, channels, num_channels, duty_cycles):
        board = self._card(sync=False)
        chs = self._pwm_chans(board, channels, num_channels)
        if chs:
            for c, v in zip(chs, self._get_values("PWM output", duty_cycles, len(chs), "duty_cycles", False)):
                board.exp_pwm[c] = v

    def watchdog_set_digital_expiration_state(self, channels, num_channels, states):
        board = self._card(sync=False)
        chs = self._chans(board, channels, num_channels, "digital output", "channels")
        if not chs:
            return
        if states is None:
            raise HILError(-E.BUFFER_IS_NULL, "states is None")
        values = B.read_ints(states, B.T_ENUM, len(chs), "states")
        for v in values:
            if v not in (DigitalState.LOW, DigitalState.HIGH, DigitalState.TRISTATE, DigitalState.NO_CHANGE):
                raise HILError(-E.HIL_INVALID_DIGITAL_STATE, f"digital state {v}")
        for c, v in zip(chs, values):
            board.exp_digital[c] = v

    def watchdog_set_other_expiration_state(self, channels, num_channels, states):
        board = self._card(sync=False)
        chs = self._chans(board, channels, num_channels, "other output", "channels")
        if chs:
            for c, v in zip(chs, self._get_values("other output", states, len(chs), "states", False)):
                board.exp_other[c] = v

    def watchdog_start(self, timeout):
        board = self._card()
        timeout = float(timeout)
        if not timeout >= _WATCHDOG_RANGE[0]:
            raise HILError(-E.CLOCK_PERIOD_TOO_LOW, f"timeout {timeout!r} s; at least {_WATCHDOG_RANGE[0]:g} s")
        if timeout > _WATCHDOG_RANGE[1]:
            raise HILError(-E.CLOCK_PERIOD_TOO_HIGH, f"timeout {timeout!r} s; at most {_WATCHDOG_RANGE[1]:g} s")
        board.watchdog_start(timeout)

    def watchdog_stop(self):
        self._card().watchdog_stop()

    def watchdog_reload(self) -> bool:
        """Restart the countdown; False once the watchdog has expired."""
        return self._card().watchdog_reload()

    def watchdog_is_expired(self) -> bool:
        return self._card().wd_expired

    def watchdog_clear(self):
        self._card().watchdog_clear()


def _make_plant():
    """A fresh emulated rig for a card being opened; the card's joint ranges are the rig's stops."""
    import numpy as np

    from ..rig import Rig
    from ..robot import Robot
    from .plant import Plant

    robot = _CONFIG["robot"] or Robot.default()
    rig = Rig(robot, **_CONFIG["rig"])
    limits = _CONFIG["joint_limits"]
    if limits == "description":
        limits = getattr(robot.parameters, "joint_limits", None) or ASSUMED_JOINT_LIMITS
    rig.joint_limits = None if limits is None else np.array(limits, dtype=float).reshape(2, 2)
    if limits is not None and np.any((rig.q < rig.joint_limits[:, 0]) | (rig.q > rig.joint_limits[:, 1])):
        raise ValueError(f"the rig's start pose {rig.q.tolist()} rad lies outside the joint ranges "
                         f"{rig.joint_limits.tolist()} rad")
    return Plant(rig)


# Named so that BufferOverflowMode is importable from here, as from Quanser's hil module.
_ = BufferOverflowMode

for _name, _fn in list(vars(HIL).items()):
    if (not _name.startswith("_") and callable(_fn) and not isinstance(_fn, (staticmethod, type))
            and not getattr(_fn, "locked", False)):  # the lean ones take the lock themselves
        setattr(HIL, _name, _locked(_fn))
HIL.close_all = staticmethod(_locked(HIL.close_all))
del _name, _fn
