"""fivebar.runtime: load the generated model, simulate and control; no SymPy here.

The public entry point is :class:`Robot`; errors are in :mod:`fivebar.runtime.errors`.
"""
import sys

from fivebar import description

# The description loader lives in fivebar.description (light: derive/ reads it too); it is
# the same module under its historical name fivebar.runtime.description.
sys.modules[__name__ + ".description"] = description

from .description import Parameters, load_description  # noqa: E402
from .errors import (ClosureError, ConfigurationError, DescriptionError, FivebarError, NonFiniteError,
                     SingularityError, StaleGeneratedCodeError, UnreachableError)
from .robot import Robot

__all__ = [
    "Robot", "Parameters", "load_description", "FivebarError", "DescriptionError",
    "ConfigurationError", "ClosureError", "SingularityError", "UnreachableError", "NonFiniteError",
    "StaleGeneratedCodeError",
]
