"""fivebar.runtime.identification: identify a five-bar from its own data.

- :mod:`.model`: the generated base regressor and base parameters (behind
  ``Robot.regressor``, ``Robot.base_parameters``, ``Robot.base_parameter_names``);
- :mod:`.excitation`: the optimal excitation (finite Fourier series, condition number);
- :mod:`.experiment`: running it through a HIL board, the raw log and its sidecar;
- :mod:`.fit`: filtering (or the sample-exact formulation), weighted bounded least squares,
  uncertainty (statistical and the processing's systematic term), the rotors taken out;
- :mod:`.output`: identified.json, identified.toml (a description), the report;
- :mod:`.api`: :func:`excite` and :func:`identify_log`, what the CLI calls;
- :mod:`.targets`: the measured targets (docs/identification_targets.json), :mod:`.doc` the
  README's and docs' numbers rendered from them.

(Not to be confused with :mod:`fivebar.runtime.identify`, the friction fit to Table 15.)
"""
from .api import excite, identify_log
from .excitation import Excitation, ExcitationError, design_excitation
from .experiment import LOG_COLUMNS, ExperimentLog, LogError, read_log, run_excitation, write_log
from .fit import IdentificationError, Identified, identify, separate_rotor
from .model import BaseParameterInfo, IdentificationModel, identification_model
from .output import description_toml, to_description, write_outputs

__all__ = ["excite", "identify_log", "Excitation", "ExcitationError", "design_excitation", "LOG_COLUMNS",
           "ExperimentLog", "LogError", "read_log", "run_excitation", "write_log", "IdentificationError", "Identified",
           "identify", "BaseParameterInfo", "IdentificationModel", "identification_model", "description_toml",
           "to_description", "write_outputs", "separate_rotor"]
