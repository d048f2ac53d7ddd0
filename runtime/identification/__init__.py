"""fivebar.runtime.identification: identify a five-bar from its own data.

- :mod:`.model`: the generated base regressor and base parameters (behind
  ``Robot.regressor``, ``Robot.base_parameters``, ``Robot.base_parameter_names``);

(Not to be confused with :mod:`fivebar.runtime.identify`, the friction fit to Table 15.)
"""
from .model import BaseParameterInfo, IdentificationModel, identification_model

__all__ = ["BaseParameterInfo", "IdentificationModel", "identification_model"]
