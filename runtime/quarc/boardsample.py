"""The card's plant in one C call per sample: DAC -> rig step -> encoder counts.

``<variant>_loop.c`` carries ``board_sample`` (templates/board_step.c.j2): it quantises
the analog outputs the card drives into the rig's DAC output, advances the rig ``n``
samples through the loop's own ``rig_step`` and writes the encoder counts, returning the
rig's stop events. :class:`BoardSample` binds it once to a rig's arrays (the loop's
``rig_config`` / ``rig_io`` structs and the ``board_io`` struct, all from the one field list
of generated/loop_abi.py), so a sample costs one foreign call and no allocation -- instead
of a DAC in Python, a step and a NumPy count (three calls, three temporaries).

The binding works on the rig's arrays in place (q, qd, q_safe, volts, the friction arrays,
zero, stop_hits), except ``stuck``: the loop takes it as ints, the rig keeps booleans, so the
binding keeps the int copy and hands it back (:meth:`store`) whenever the rig is looked at
from outside. :meth:`bound_to` says whether the rig still has the arrays and settings it was
bound to (anything else: bind again).
"""
from __future__ import annotations

import ctypes

import numpy as np

from fivebar.generated import loop_abi as ABI

__all__ = ["BoardSample", "board_sample_for"]

_C_LONG = np.dtype(ctypes.c_long)
_LIBS: dict = {}  # library path -> cffi library (dlopen once per library)


def _settings(rig) -> tuple:
    """The rig's settings the call depends on (the loop's rig settings, the DAC, the encoders)."""
    return (rig.sample_rate, rig.substeps, rig.drive, rig.stop_margin, rig.N, rig.ktt, rig.amp_gain, rig.amp_limit,
            rig.kt, rig.R, rig.rest_rate, id(rig.joint_limits), id(rig.robot._p), rig.robot.assembly,
            rig.dac_lsb, rig.dac_codes, rig.counts_per_rev, rig.batch)


class BoardSample:
    """``board_sample`` bound to one rig (see module doc). ``call(n)`` -> the rig's stop events;
    after it ``counts`` holds the encoder counts and ``rig.volts`` the DAC output of ``ao``."""

    _ARRAYS = ("q", "qd", "q_safe", "volts", "viscous", "coulomb", "stiction", "reflected", "zero")

    def __init__(self, rig, engine):
        engine.step(0)  # the rig's arrays made contiguous float64 (and stop_hits int64) in place
        self.rig = rig
        B = int(np.prod(rig.batch, dtype=np.int64)) if rig.batch else 1
        arrays = []
        for name in self._ARRAYS:
            a = getattr(rig, name)
            if type(a) is not np.ndarray or a.dtype != np.float64 or not a.flags.c_contiguous or not a.flags.writeable:
                a = np.ascontiguousarray(a, dtype=np.float64).copy()
                setattr(rig, name, a)
            arrays.append(a)
        self.arrays = tuple(arrays)
        self.hits = rig.stop_hits
        self.key = _settings(rig)
        self.stuck = np.ascontiguousarray(rig.stuck, dtype=np.intc).reshape(B, 2).copy()
        #: the analog outputs the card drives (V, before the DAC; run-major, 2 B); the next call quantises them
        self.ao = np.array(rig.volts, dtype=np.float64).reshape(2 * B)
        #: the encoder counts after the last call (run-major, 2 B)
        self.counts = np.zeros(2 * B, dtype=_C_LONG)
        self.cfg = engine._config()
        self.io = ABI.RigIo(*(a.ctypes.data for a in arrays[:8]), arrays[8].ctypes.data, self.stuck.ctypes.data,
                            self.hits.ctypes.data)
        self.board = ABI.BoardIo(self.ao.ctypes.data, self.counts.ctypes.data)
        loop = engine.loop
        prefix = f"fivebar_{rig.robot.model}"
        ffi = getattr(loop, "_ffi", None)
        if ffi is not None:  # cffi: cheaper per call than ctypes (it also releases the GIL)
            path = str(rig.robot._backend.library_path)
            lib = _LIBS.get(path)
            if lib is None:
                lib = _LIBS[path] = ffi.dlopen(path)
            fn = getattr(lib, f"{prefix}_board_sample")
            cast = ffi.cast
            head = (B, cast("void *", ctypes.addressof(self.cfg)), cast("void *", ctypes.addressof(self.io)),
                    cast("void *", ctypes.addressof(self.board)))
        else:
            fn = getattr(rig.robot._backend._lib, f"{prefix}_board_sample")
            fn.restype, fn.argtypes = ABI.ENTRY_POINTS["board_sample"]
            head = (B, ctypes.byref(self.cfg), ctypes.byref(self.io), ctypes.byref(self.board))
        self.fn, self.head = fn, head
        self.dt = 1.0 / rig.sample_rate
        self.call(0)

    def call(self, n: int) -> int:
        """DAC of ``ao``, ``n`` rig samples, the counts; returns the rig's stop events so far."""
        hits = self.fn(*self.head, n)
        if n:
            self.rig.t += n / self.rig.sample_rate if n != 1 else self.dt
        return hits

    def bound_to(self, rig) -> bool:
        """True while ``rig`` has the arrays and settings this call was bound to."""
        if rig is not self.rig or rig.stop_hits is not self.hits:
            return False
        for name, a in zip(self._ARRAYS, self.arrays):
            if getattr(rig, name) is not a:
                return False
        return _settings(rig) == self.key

    def load(self) -> None:
        """Take the rig's ``stuck`` (it may have been changed from outside)."""
        self.stuck[...] = np.asarray(self.rig.stuck).reshape(self.stuck.shape)

    def store(self) -> None:
        """Hand the loop's ``stuck`` back to the rig (booleans, the rig's shape)."""
        self.rig.stuck = (self.stuck != 0).reshape(self.rig.batch + (2,))


def board_sample_for(rig):
    """A :class:`BoardSample` for ``rig`` when it steps in the generated C loop, else None."""
    engine = getattr(rig, "_engine", None)
    if engine is None or not hasattr(engine, "loop") or not hasattr(engine, "_config"):
        return None
    try:
        return BoardSample(rig, engine)
    except AttributeError:  # a library without board_sample (older generated code): the Python path
        return None
