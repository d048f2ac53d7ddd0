"""Typed errors of fivebar.

Every error a user can provoke is one of these; each carries what is needed to act on it
(the offending configuration, the field, the allowed range) so that no NaN and no
traceback from deep inside NumPy ever reaches the caller.
"""
from __future__ import annotations

import numpy as np

from fivebar.contract import MODEL_STATUS
from fivebar.errors import DescriptionError, FivebarError  # the light root, shared with the description loader

__all__ = [
    "FivebarError",
    "InputError",
    "ArgumentError",
    "ShapeError",
    "RunTooLargeError",
    "UnitWarning",
    "DescriptionError",
    "ConfigurationError",
    "ClosureError",
    "SingularityError",
    "UnreachableError",
    "NonFiniteError",
    "StaleGeneratedCodeError",
    "BackendError",
    "CompilerNotFoundError",
    "ModelNotAvailableError",
]


class InputError(FivebarError, ValueError):
    """An argument of the wrong shape, type or value (not a configuration the model refuses:
    those are :class:`ConfigurationError`). Still a ``ValueError``."""


class UnitWarning(UserWarning):
    """An input that is valid but implausible in the unit fivebar assumes (degrees given to
    a radian API, metres to a millimetre command): the warning names what was assumed and
    what was probably meant. The input is used as given."""


class ConfigurationError(FivebarError, ValueError):
    """A configuration (state) the model cannot evaluate.

    Attributes
    ----------
    configuration : ndarray
        The offending input (active angles in rad, or a tool point in m), the first one
        of the batch that failed.
    index : tuple
        Its index in the batch (``()`` for a single state).
    count : int
        How many states of the batch failed for this reason.
    """

    reason = "invalid configuration"

    def __init__(self, configuration, index=(), count=1, detail=""):
        self.configuration = np.asarray(configuration, dtype=float).copy()
        self.index = tuple(int(i) for i in index)
        self.count = int(count)
        where = f" at batch index {self.index}" if self.index else ""
        more = f" ({self.count} states of the batch)" if self.count > 1 else ""
        text = f"{self.reason}{where}{more}: {np.array2string(self.configuration, precision=6)}"
        if detail:
            text += f"; {detail}"
        super().__init__(text)


class ClosureError(ConfigurationError):
    """The two chains cannot meet: these active angles are outside the workspace."""

    reason = "the loop cannot close (active angles outside the workspace)"


class SingularityError(ConfigurationError):
    """The configuration is at or near a parallel (type II) singularity.

    There links 13 and 23 are aligned, the passive rates are not determined by the
    active ones and the reduced inertia diverges.
    """

    reason = "parallel singularity (links 13 and 23 aligned)"


class UnreachableError(ConfigurationError):
    """No configuration of the requested working mode puts the tool at this point."""

    reason = "tool point unreachable in this working mode"


class NonFiniteError(ConfigurationError):
    """An input or a result is NaN or infinite (or so large that the model overflows)."""

    reason = "non-finite input or result"


#: The typed error of each status code of the generated functions (0 is ok).
STATUS_ERRORS = {MODEL_STATUS["no_closure"]: ClosureError, MODEL_STATUS["singular"]: SingularityError,
                 MODEL_STATUS["unreachable"]: UnreachableError, MODEL_STATUS["nonfinite"]: NonFiniteError}


class StaleGeneratedCodeError(FivebarError, RuntimeError):
    """generated/ was made from other sources than the ones installed: run `make regenerate`."""


class BackendError(FivebarError, RuntimeError):
    """The requested backend cannot be used."""


class CompilerNotFoundError(BackendError):
    """backend="c" was asked for, but no C compiler is available."""


class ModelNotAvailableError(FivebarError, ValueError):
    """The requested model variant has not been generated."""


# --- Bad arguments (issue #22): a shape, a size or a value refused by name -------------------
# Subclasses of ValueError, like the checks that raised ValueError before them.

class ArgumentError(InputError):
    """An argument has a wrong type, shape or value; ``argument`` names it."""

    def __init__(self, argument: str, message: str):
        self.argument = argument
        super().__init__(message)


class ShapeError(ArgumentError):
    """Arguments whose batch shapes do not agree; ``shapes`` maps each name to its shape."""

    def __init__(self, shapes: dict, message: str):
        self.shapes = {k: tuple(v) for k, v in shapes.items()}
        super().__init__(", ".join(self.shapes), message)


class RunTooLargeError(ArgumentError):
    """A run whose log (or state) cannot fit in memory; ``needed`` and ``available`` in bytes."""

    def __init__(self, argument: str, needed: float, available: float, message: str):
        self.needed, self.available = float(needed), float(available)
        super().__init__(argument, message)
