"""The root of fivebar's typed errors, light (no NumPy) so that the description loader and
the derivation can raise them; :mod:`fivebar.runtime.errors` holds the rest and re-exports these."""
from __future__ import annotations

__all__ = ["FivebarError", "DescriptionError"]


class FivebarError(Exception):
    """Base class of every error raised by fivebar."""


class DescriptionError(FivebarError, ValueError):
    """A robot description file is missing a field, has a wrong type or an impossible value."""

    def __init__(self, source: str, field: str, message: str):
        self.source = source
        self.field = field
        super().__init__(f"{source}: {field}: {message}")
