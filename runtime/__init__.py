"""fivebar.runtime: load the generated model, simulate and control; no SymPy here.

The public entry point is :class:`Robot`; every error a user can cause is a
:class:`FivebarError` (defined in :mod:`fivebar.runtime.errors`, the simulation's in
:mod:`fivebar.runtime.simulate`), all importable from here. The fast controllers are
picked by name: :data:`REGISTERED` (their names, tuple of str) and
:class:`Registered` ``(name, dt, robot=None, feedforward=None, **gains)`` (gains (..., 2)
per joint; the law of derive/controllers.py, generated into NumPy and the C loop), both
from :mod:`fivebar.runtime.control`.
"""
import sys

from fivebar import description

# The description loader lives in fivebar.description (light: derive/ reads it too); it is
# the same module under its historical name fivebar.runtime.description.
sys.modules[__name__ + ".description"] = description

from .description import Parameters, load_description  # noqa: E402
from .errors import (ArgumentError, BackendError, ClosureError, CompilerNotFoundError, ConfigurationError, DescriptionError,  # noqa: E402
                     FivebarError, InputError, ModelNotAvailableError, NonFiniteError, SingularityError,
                     RunTooLargeError, ShapeError, StaleGeneratedCodeError, UnitWarning, UnreachableError)
from .crossing.planner import CrossingPlanError, UnboundedTorqueError  # noqa: E402  (numpy only)
from .robot import Robot
from .simulate import SimulationError, StepRejectedError
from .control import REGISTERED, Registered  # noqa: E402  (the fast controllers, by name)

__all__ = [
    "Robot", "Parameters", "load_description", "FivebarError", "InputError", "DescriptionError",
    "ConfigurationError", "ClosureError", "SingularityError", "UnreachableError", "NonFiniteError",
    "StaleGeneratedCodeError", "BackendError", "CompilerNotFoundError", "ModelNotAvailableError",
    "SimulationError", "StepRejectedError", "UnitWarning", "ArgumentError", "ShapeError", "RunTooLargeError",
    "UnboundedTorqueError", "CrossingPlanError", "Registered", "REGISTERED",
]
