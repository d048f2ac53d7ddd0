"""The one place where fivebar converts units.

SI inside (m, rad, kg, N*m, s, V); degrees and millimetres only at the edges (CLI,
reports, tables). Every conversion goes through these functions.
"""
from __future__ import annotations

import numpy as np

__all__ = ["deg_to_rad", "rad_to_deg", "mm_to_m", "m_to_mm"]

_DEG = np.pi / 180.0


def deg_to_rad(value):
    """Degrees -> radians (array-like in, float or ndarray out)."""
    return np.asarray(value, dtype=float) * _DEG


def rad_to_deg(value):
    """Radians -> degrees."""
    return np.asarray(value, dtype=float) / _DEG


def mm_to_m(value):
    """Millimetres -> metres."""
    return np.asarray(value, dtype=float) * 1e-3


def m_to_mm(value):
    """Metres -> millimetres."""
    return np.asarray(value, dtype=float) * 1e3
