"""The generated NumPy model, evaluated for the errata report without the runtime.

The report checks the thesis's printed tables and equations against what `make regenerate`
wrote. It calls the generated module (generated/<variant>_model.py) directly, the same code
the runtime's NumPy backend runs, so derive/ never depends on the runtime package. A state the
model cannot evaluate raises :class:`NotEvaluated` (status code and first failing index);
with ``masked`` such states are masked instead.
"""
from __future__ import annotations

import importlib

import numpy as np

from fivebar.contract import DEFAULT_SINGULAR_TOL, PARAMETER_ORDER
from fivebar.errors import FivebarError

__all__ = ["GeneratedModel", "NotEvaluated"]

#: An inverse-kinematics solution must map back onto its tool point within this (relative, m),
#: as the runtime's Robot requires.
IK_ROUND_TRIP_TOL = 1e-9


class NotEvaluated(FivebarError):
    """The generated model returned a non-zero status for a state."""

    def __init__(self, name: str, code: int, index):
        self.code = int(code)
        self.index = index
        super().__init__(f"{name}: status {code} at batch index {index}")


class GeneratedModel:
    """One robot (a :class:`~fivebar.description.Parameters`) over one generated model variant."""

    def __init__(self, parameters, variant: str = "physical", singular_tol: float = DEFAULT_SINGULAR_TOL):
        self.parameters = parameters
        self.module = importlib.import_module(f"fivebar.generated.{variant}_model")
        if tuple(self.module.PARAMETER_NAMES) != PARAMETER_ORDER:
            raise NotEvaluated("parameter order", -1, ())
        self._p = self.module.extended_parameters(np.array(parameters.vector(PARAMETER_ORDER), dtype=float))
        self.assembly = float(parameters.assembly)
        self.working = tuple(float(w) for w in parameters.working)
        self.singular_tol = float(singular_tol)

    def _call(self, name, arrays, scalars, masked=False):
        out, status = getattr(self.module, name)(*(np.asarray(a, dtype=float) for a in arrays), self._p, *scalars)
        if masked:
            failed = (status != 0).reshape(status.shape + (1,) * (out.ndim - status.ndim))
            return np.ma.masked_array(np.where(failed, 0.0, out), mask=np.broadcast_to(failed, out.shape))
        if np.any(status):
            first = tuple(int(i) for i in np.argwhere(status != 0)[0]) if status.ndim else ()
            raise NotEvaluated(name, int(status[first]), first)
        return out

    def full_coordinates(self, q):
        """(..., 2) active angles (rad) -> (..., 4) [psi11, psi21, psi12, psi22] (rad)."""
        return self._call("full_coordinates", (q,), (self.assembly,))

    def tool_position(self, q, masked: bool = False):
        """(..., 2) active angles (rad) -> (..., 2) tool point (m)."""
        return self._call("tool_position", (q,), (self.assembly,), masked=masked)

    def gamma(self, q):
        """(..., 2) -> (..., 4, 2), eq 5.61."""
        return self._call("gamma", (q,), (self.assembly, self.singular_tol))

    def reduced_inertia(self, q):
        """(..., 2) -> (..., 2, 2), eq 5.69."""
        return self._call("reduced_inertia", (q,), (self.assembly, self.singular_tol))

    def reduced_coriolis(self, q, qd):
        """(..., 2), (..., 2) -> (..., 2, 2), eq 5.70."""
        return self._call("reduced_coriolis", (q, qd), (self.assembly, self.singular_tol))

    def inverse_kinematics(self, x, working_mode=None, full: bool = False):
        """(..., 2) tool point (m) -> active angles (..., 2), or (..., 4) with ``full``.

        Only a solution in this robot's assembly mode that maps back onto its point counts
        (as the runtime's Robot.inverse_kinematics); otherwise :class:`NotEvaluated`.
        """
        x = np.asarray(x, dtype=float)
        w = self.working if working_mode is None else tuple(float(v) for v in working_mode)
        out = self._call("inverse_kinematics", (x,), w)
        qt, assembly = out[..., :4], out[..., 4]
        if np.any(assembly != self.assembly):
            raise NotEvaluated("inverse_kinematics (other assembly mode)", 3, ())
        back = self.tool_position(qt[..., :2])
        if np.any(np.abs(back - x).max(axis=-1) > IK_ROUND_TRIP_TOL * (1.0 + np.abs(x).max(axis=-1))):
            raise NotEvaluated("inverse_kinematics (round trip)", 3, ())
        return qt if full else qt[..., :2]
