"""fivebar.runtime: load the generated model, simulate and control; no SymPy here.

The public entry point is :class:`Robot`; every error a user can cause is a
:class:`FivebarError` (defined in :mod:`fivebar.runtime.errors`, the simulation's in
:mod:`fivebar.runtime.simulate`), all importable from here.
"""
from .description import Parameters, load_description
from .errors import (BackendError, ClosureError, CompilerNotFoundError, ConfigurationError, DescriptionError,
                     FivebarError, InputError, ModelNotAvailableError, NonFiniteError, SingularityError,
                     StaleGeneratedCodeError, UnitWarning, UnreachableError)
from .robot import Robot
from .simulate import SimulationError, StepRejectedError

__all__ = [
    "Robot", "Parameters", "load_description", "FivebarError", "InputError", "DescriptionError",
    "ConfigurationError", "ClosureError", "SingularityError", "UnreachableError", "NonFiniteError",
    "StaleGeneratedCodeError", "BackendError", "CompilerNotFoundError", "ModelNotAvailableError",
    "SimulationError", "StepRejectedError", "UnitWarning",
]
