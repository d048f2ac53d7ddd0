"""Unit conversions: they live in :mod:`fivebar.units` (shared with derive/); re-exported here."""
from fivebar.units import __all__, deg_to_rad, m_to_mm, mm_to_m, rad_to_deg  # noqa: F401
