"""`Robot`: the public face of a generated five-bar model.

    from fivebar.runtime import Robot
    robot = Robot.default()                     # embedded Quanser 2-DOF description
    q = robot.inverse_kinematics([0.05, 0.17])  # tool point (m) -> active angles (rad)
    qdd = robot.forward_dynamics(q, [0, 0], [0.01, 0])

Everything is SI (m, rad, kg, N*m, s) with active angles ordered [psi11, psi21]. Every
method accepts a single state or any leading batch shape. A state outside the workspace,
at a parallel singularity or unreachable raises a typed error carrying the first
offending configuration; no NaN is ever returned.
"""
from __future__ import annotations

import math
import sys
import warnings
from pathlib import Path

import numpy as np

from fivebar.contract import DEFAULT_SINGULAR_TOL  # |sin(angle 13-23)| below it is refused as singular

from .backend import load_backend
from .description import PARAMETER_ORDER, Parameters, load_description
from . import validation
from .errors import STATUS_ERRORS, ClosureError, InputError, NonFiniteError, UnitWarning, UnreachableError
from .linear import linearize as linearize_about

__all__ = ["Robot", "DEFAULT_SINGULAR_TOL"]



#: A tool point returned by the inverse kinematics must map back onto itself this closely (m).
IK_ROUND_TRIP_TOL = 1e-9


#: Inputs that are angles (rad): a magnitude above ANGLE_HINT_LIMIT is probably degrees.
_ANGLE_INPUTS = frozenset({"q", "qt"})
#: |angle| (rad) beyond which an angle input draws a UnitWarning: two full turns, which no
#: joint between stops reaches (a simulation may wrap past one), while [90, 90] is almost
#: certainly degrees.
ANGLE_HINT_LIMIT = 4.0 * math.pi


def _states(value, size: int, name: str, what: str, finite: bool = True, hint: bool = True) -> np.ndarray:
    """``value`` as a float64 array of shape (..., size), or a typed error: ArgumentError (an
    InputError: not real numbers, masked, wrong shape), NonFiniteError (a NaN or an infinity:
    the first offending state and its batch index). Angles beyond two turns draw a UnitWarning
    (degrees given?). ``finite=False`` leaves the NaN/infinity check to the caller (the C
    kernels, which report it as status 4); ``hint=False`` leaves the degrees hint to the caller."""
    arr = validation.real_array(value, name, what, size, finite=False)
    if not finite:
        if hint and name in _ANGLE_INPUTS and _beyond_hint(arr):
            _angle_hint(arr, name)
        return arr
    finite = np.isfinite(arr)
    if not finite.all():
        bad = tuple(int(i) for i in np.argwhere(~finite)[0])
        raise NonFiniteError(arr[bad[:-1]], bad[:-1], int(np.count_nonzero(~finite.all(axis=-1))),
                             f"{name} must be finite ({what}); got {arr[bad]} at index {bad}")
    if name in _ANGLE_INPUTS and _beyond_hint(arr):
        _angle_hint(arr, name)
    return arr


def _beyond_hint(arr: np.ndarray) -> bool:
    """Any |angle| > ANGLE_HINT_LIMIT (NaN: no). Two reductions, no temporary: on a batch of
    10^5 states np.abs(arr).max() was 2.7 ns/state on the calling thread, a third of the
    threaded kernel's time (Amdahl)."""
    return bool(arr.size) and (arr.max() > ANGLE_HINT_LIMIT or arr.min() < -ANGLE_HINT_LIMIT)


def _angle_hint(arr: np.ndarray, name: str, stacklevel: int = 4) -> None:
    first = tuple(int(i) for i in np.argwhere(np.abs(arr) > ANGLE_HINT_LIMIT)[0])
    state = arr[first[:-1]]
    where = f" (batch index {first[:-1]})" if first[:-1] else ""
    warnings.warn(
        f"{name} = {np.array2string(state, precision=4)}{where}: fivebar takes angles in radians and used these as "
        f"radians, but |{name}| > 4 pi (two turns) looks like degrees; if you meant degrees pass np.radians({name}) = "
        f"{np.array2string(np.radians(state), precision=4)} rad", UnitWarning, stacklevel=stacklevel)


_PLAIN = (float, int, np.float64)
_FLOAT_MAX = sys.float_info.max


def _plain_vector(value, size: int, limit: float = _FLOAT_MAX):
    """value as a list of ``size`` floats within [-limit, limit] (finite) when it is a single
    plain state, else None (the general path then validates, warns or raises)."""
    kind = type(value)
    if kind is np.ndarray:
        if value.shape != (size,) or value.dtype != np.float64:
            return None
        value = value.tolist()
    elif kind is list or kind is tuple:
        if len(value) != size:
            return None
        for v in value:
            if type(v) not in _PLAIN:
                return None
        value = [float(v) for v in value]
    else:
        return None
    for v in value:
        if not -limit <= v <= limit:  # also false for NaN
            return None
    return value


#: The methods with a single-state C entry point (runtime/single_call.py), by model function.
_FASTCALL = ("forward_dynamics", "tool_position", "reduced_inertia")


class _PendingFastcall:
    """A robot's single-state C entry point before its first use: it loads (or builds, once)
    the extension, puts the function -- or None -- in its place on the robot, and calls it."""

    __slots__ = ("robot", "name")

    def __init__(self, robot, name):
        self.robot, self.name = robot, name

    def __call__(self, *args):
        from .single_call import fastcall
        fn = fastcall(self.robot._backend, self.name, ANGLE_HINT_LIMIT) if self.robot._backend.name == "c" else None
        setattr(self.robot, f"_fc_{self.name}", fn)
        return None if fn is None else fn(*args)


def _sign(value, name: str) -> int:
    return validation.sign(value, name)


class Robot:
    """A five-bar robot: its parameters, a model variant and a backend.

    Parameters
    ----------
    parameters : Parameters
        Validated description (see :func:`fivebar.runtime.description.load_description`).
    backend : {"auto", "c", "numpy"}
        "auto" compiles the generated C and falls back to NumPy (one warning) without a compiler.
    model : {"physical", "thesis"}
        Model variant: "physical" is rigid-body kinetic energy for every link, C~ in
        Christoffel form; "thesis" is Appendix A's M~ and C~ as printed (see docs/errata.md).
    assembly : {+1, -1}, optional
        Assembly mode (side of the closure point); default from the description.
    working_mode : (+1|-1, +1|-1), optional
        Working mode of each chain for the inverse kinematics; default from the description.
    singular_tol : float
        Refuse states with |sin(angle between links 13 and 23)| below this.
    """

    def __init__(self, parameters: Parameters, backend: str = "auto", model: str = "physical",
                 assembly: int | None = None, working_mode=None, singular_tol: float = DEFAULT_SINGULAR_TOL):
        if not isinstance(parameters, Parameters):
            raise TypeError(f"parameters must be a fivebar Parameters object, got {type(parameters).__name__}")
        validation.robot_arguments(backend, model, assembly, working_mode, singular_tol)
        self.parameters = parameters
        self.model = model
        self._backend = load_backend(backend, model)
        names = tuple(self._backend.module.PARAMETER_NAMES)
        if names != PARAMETER_ORDER:
            raise RuntimeError(f"generated parameter order {names} differs from the runtime's {PARAMETER_ORDER}")
        self._single_fns = {}
        self._p = np.array(self._backend.module.extended_parameters(parameters.vector(names)), dtype=np.float64)
        self.assembly = _sign(parameters.assembly if assembly is None else assembly, "assembly")
        wm = parameters.working if working_mode is None else tuple(working_mode)
        if len(wm) != 2:
            raise InputError(f"working_mode must be a pair of signs (+1 or -1), got {working_mode!r}")
        self.working_mode = (_sign(wm[0], "working_mode[0]"), _sign(wm[1], "working_mode[1]"))
        self.singular_tol = float(singular_tol)
        for name in _FASTCALL:  # None: the NumPy backend has no C entry point
            setattr(self, f"_fc_{name}", _PendingFastcall(self, name) if self._backend.name == "c" else None)

    # --- construction -----------------------------------------------------------------

    @classmethod
    def default(cls, backend: str = "auto", model: str = "physical", gravity=None, **kwargs) -> "Robot":
        """The embedded Quanser 2-DOF description. ``gravity``: (gx, gy) m/s^2, base frame."""
        return cls.from_file(None, backend=backend, model=model, gravity=gravity, **kwargs)

    @classmethod
    def from_file(cls, path, backend: str = "auto", model: str = "physical", gravity=None, **kwargs) -> "Robot":
        """A robot from a TOML description file (see robots/quanser_2dof.toml)."""
        params = load_description(Path(path) if path is not None else None)
        if gravity is not None:
            params = params.with_gravity(gravity)
        return cls(params, backend=backend, model=model, **kwargs)

    @property
    def backend(self) -> str:
        """The backend in use: "c" or "numpy"."""
        return self._backend.name

    @property
    def gravity(self) -> tuple[float, float]:
        return (self.parameters.gx, self.parameters.gy)

    def __repr__(self) -> str:
        return (f"Robot({self.parameters.name!r}, model={self.model!r}, backend={self.backend!r}, "
                f"assembly={self.assembly:+d}, working_mode={self.working_mode}, gravity={self.gravity})")

    # --- plumbing -----------------------------------------------------------------------

    def _single(self, name: str, vectors, sizes, scalars):
        """One plain state through the scalar C function (cffi): the output list, or None
        when the lean path does not apply (batches, non-plain input, a failed state -- the
        general path then validates and raises the typed error)."""
        backend = self._backend
        if backend.name != "c":
            return None
        plain = []
        for k, (v, n) in enumerate(zip(vectors, sizes)):
            # (the first vector is always the active angles q: beyond two turns, the hint path)
            pv = _plain_vector(v, n, ANGLE_HINT_LIMIT if k == 0 else _FLOAT_MAX)
            if pv is None:
                return None
            plain += pv
        fn = self._single_fns.get(name)
        if fn is None:
            fn = backend.single(name, self._p)
            if fn is None:
                return None
            self._single_fns[name] = fn
        status, out = fn(plain, scalars)
        return None if status else out

    def _call(self, name: str, arrays, scalars, primary: np.ndarray, masked: bool = False):
        if len(arrays) > 1 and any(a.shape[:-1] != arrays[0].shape[:-1] for a in arrays):
            validation.agree_states(self._backend.module.ARRAY_INPUTS[name], arrays)
        out, status = self._backend.function(name)(*arrays, self._p, *scalars)
        return self._checked(out, status, primary, masked)

    def _checked(self, out, status, primary, masked=False):
        # (The generated functions report an overflowed result as status 4 themselves.)
        if masked:
            # Failed states are masked (never NaN): the mask spans each state's entries.
            failed = (status != 0).reshape(status.shape + (1,) * (out.ndim - status.ndim))
            return np.ma.masked_array(np.where(failed, 0.0, out), mask=np.broadcast_to(failed, out.shape))
        if np.any(status):
            bad = status != 0
            first = tuple(int(i) for i in np.argwhere(bad)[0]) if status.ndim else ()
            code = int(status[first]) if status.ndim else int(status)
            config = np.broadcast_to(primary, status.shape + primary.shape[-1:])[first]
            detail = ""
            if code == 2:
                detail = f"singular_tol = {self.singular_tol:g}"
            raise STATUS_ERRORS.get(code, ClosureError)(config, first, int(np.count_nonzero(bad)), detail)
        return out

    def fast(self, name: str):
        """A lean callable for hot loops (simulators): ``fn(*arrays) -> out``.

        Arrays must already be float64 of the right shapes (no validation); the modes and
        tolerance are the robot's; a failed state still raises its typed error.
        """
        fn = self._backend.function(name)
        scalars = self.module_scalars(name)
        p = self._p

        def call(*arrays):
            for a in arrays:
                if not np.isfinite(a).all():
                    bad = np.argwhere(~np.isfinite(a).reshape(-1, a.shape[-1]).all(axis=-1))[0]
                    raise NonFiniteError(a.reshape(-1, a.shape[-1])[bad[0]], tuple(np.unravel_index(bad[0], a.shape[:-1])))
            out, status = fn(*arrays, p, *scalars)
            if status.any():
                return self._checked(out, status, arrays[0])
            return out

        return call

    def module_scalars(self, name: str) -> tuple:
        """The scalar arguments (modes, tolerance) the robot passes to a generated function."""
        table = {"assembly": float(self.assembly), "singular_tol": self.singular_tol,
                 "working1": float(self.working_mode[0]), "working2": float(self.working_mode[1])}
        return tuple(table[s] for s in self._backend.module.SCALAR_INPUTS[name])

    def _reduced_scalars(self):
        return (float(self.assembly), self.singular_tol)

    # --- kinematics ---------------------------------------------------------------------

    def passive_angles(self, q) -> np.ndarray:
        """(..., 2) active angles [psi11, psi21] (rad) -> (..., 2) passive [psi12, psi22] (rad)."""
        q = _states(q, 2, "q", "active angles [psi11, psi21] in rad")
        return self._call("passive_angles", (q,), (float(self.assembly),), q)

    def full_coordinates(self, q) -> np.ndarray:
        """(..., 2) active -> (..., 4) full coordinates [psi11, psi21, psi12, psi22] (rad)."""
        q = _states(q, 2, "q", "active angles [psi11, psi21] in rad")
        return self._call("full_coordinates", (q,), (float(self.assembly),), q)

    def tool_position(self, q, masked: bool = False) -> np.ndarray:
        """(..., 2) active angles (rad) -> (..., 2) tool point [x, y] in the base frame (m).

        With ``masked``, states outside the workspace are masked instead of raising.
        """
        if not masked:
            fc = self._fc_tool_position
            if fc is not None:
                out = fc(q, self._p, self.assembly)
                if out is not None:
                    return out
            out = self._single("tool_position", (q,), (2,), (float(self.assembly),))
            if out is not None:
                return np.array(out)
        if masked:
            q, held = validation.split_mask(q, "q", "active angles [psi11, psi21] in rad", 2)
            return validation.remask(self._call("tool_position", (q,), (float(self.assembly),), q, masked=True), held)
        q = _states(q, 2, "q", "active angles [psi11, psi21] in rad")
        return self._call("tool_position", (q,), (float(self.assembly),), q)

    def inverse_kinematics(self, p, working_mode=None, full: bool = False, masked: bool = False) -> np.ndarray:
        """(..., 2) tool point [x, y] (m) -> (..., 2) active angles (rad), or (..., 4) with ``full``.

        ``working_mode`` (+1|-1, +1|-1) overrides the robot's. Only solutions in the robot's
        assembly mode are returned, and each is checked to map back onto its tool point
        (within IK_ROUND_TRIP_TOL): a point whose solution of that working mode lies in the
        other assembly mode, or that no configuration reaches, raises UnreachableError;
        with ``masked`` such points are masked instead (for workspace maps).
        """
        x, held = validation.split_mask(p, "p", "tool point [x, y] in m", 2) if masked else (
            _states(p, 2, "p", "tool point [x, y] in m"), None)
        out, assembly = self.inverse_kinematics_with_assembly(x, working_mode, masked=True)
        failed = np.ma.getmaskarray(out)[..., 0] | (np.ma.getdata(assembly) != self.assembly)
        data = np.ma.getdata(out)
        ok = ~failed
        if ok.any():
            back = np.ma.getdata(self.tool_position(np.where(ok[..., None], data[..., :2], self.parameters.calibration_pose),
                                                    masked=True))
            off = np.abs(back - x).max(axis=-1) > IK_ROUND_TRIP_TOL * (1.0 + np.abs(x).max(axis=-1))
            failed |= ok & off
        if masked:
            failed = failed if held is None else failed | held
            mask = np.broadcast_to(failed[..., None], data.shape)
            res = np.ma.masked_array(np.where(mask, 0.0, data), mask=mask)
            return res if full else res[..., :2]
        if failed.any():
            first = tuple(int(i) for i in np.argwhere(failed)[0]) if failed.ndim else ()
            wm = self.working_mode if working_mode is None else tuple(working_mode)
            other = np.ma.getdata(assembly)[first] if not np.ma.getmaskarray(out)[first + (0,)] else 0
            detail = (f"working mode {tuple(int(w) for w in wm)}" +
                      (f": its solution is in assembly mode {int(other):+d}, the robot's is {self.assembly:+d}"
                       if other and other != self.assembly else ""))
            point = x[first] if x.ndim > 1 else x
            if np.abs(point).max() > 1.0:  # no five-bar on a desk reaches a metre: millimetres?
                detail += (f"; fivebar takes metres and this point is over 1 m away -- if you meant millimetres pass "
                           f"p / 1000 = {np.array2string(point / 1000.0, precision=6)} m")
            raise UnreachableError(x[first] if x.ndim > 1 else x, first, int(np.count_nonzero(failed)), detail)
        # A contiguous array: the next call (forward_dynamics, ...) need not copy it.
        return data if full else np.ascontiguousarray(data[..., :2])

    def inverse_kinematics_with_assembly(self, p, working_mode=None, masked: bool = False):
        """Full coordinates (..., 4) of the working mode's solution, whichever assembly mode it
        is in, plus that assembly mode (...,) -- for workspace studies over both modes."""
        x = _states(p, 2, "p", "tool point [x, y] in m")
        wm = self.working_mode if working_mode is None else validation.mode_pair(working_mode, "working_mode")
        out = self._call("inverse_kinematics", (x,), (float(wm[0]), float(wm[1])), x, masked=masked)
        return out[..., :4], out[..., 4].astype(int)

    def constraint_jacobian(self, qt) -> np.ndarray:
        """(..., 4) full coordinates -> (..., 2, 4) d lambda / d q~ (eq 5.55, rows 1-2)."""
        qt = _states(qt, 4, "qt", "full coordinates [psi11, psi21, psi12, psi22] in rad")
        return self._call("constraint_jacobian", (qt,), (), qt)

    def gamma(self, q) -> np.ndarray:
        """(..., 2) active angles -> (..., 4, 2) gamma with q~' = gamma q' (eq 5.61)."""
        q = _states(q, 2, "q", "active angles [psi11, psi21] in rad")
        return self._call("gamma", (q,), self._reduced_scalars(), q)

    def gamma_dot_qd(self, q, qd) -> np.ndarray:
        """(..., 2), (..., 2) -> (..., 4) gamma' q' (rad/s^2): q~'' = gamma q'' + gamma' q'."""
        q = _states(q, 2, "q", "active angles [psi11, psi21] in rad")
        qd = _states(qd, 2, "qd", "active rates in rad/s")
        return self._call("gamma_dot_qd", (q, qd), self._reduced_scalars(), q)

    # --- dynamics -----------------------------------------------------------------------

    def full_inertia(self, qt) -> np.ndarray:
        """(..., 4) full coordinates -> (..., 4, 4) M~ (kg m^2)."""
        qt = _states(qt, 4, "qt", "full coordinates [psi11, psi21, psi12, psi22] in rad")
        return self._call("full_inertia", (qt,), (), qt)

    def full_coriolis(self, qt, qtd) -> np.ndarray:
        """(..., 4), (..., 4) -> (..., 4, 4) C~ in Christoffel form (kg m^2/s)."""
        qt = _states(qt, 4, "qt", "full coordinates in rad")
        qtd = _states(qtd, 4, "qtd", "full rates in rad/s")
        return self._call("full_coriolis", (qt, qtd), (), qt)

    def full_gravity(self, qt) -> np.ndarray:
        """(..., 4) -> (..., 4) G~ = dV/dq~ (N m)."""
        qt = _states(qt, 4, "qt", "full coordinates in rad")
        return self._call("full_gravity", (qt,), (), qt)

    def reduced_inertia(self, q) -> np.ndarray:
        """(..., 2) active angles -> (..., 2, 2) reduced inertia M (kg m^2), eq 5.69."""
        fc = self._fc_reduced_inertia
        if fc is not None:
            out = fc(q, self._p, self.assembly, self.singular_tol)
            if out is not None:
                return out
        out = self._single("reduced_inertia", (q,), (2,), self._reduced_scalars())
        if out is not None:
            return np.array(out).reshape(2, 2)
        q = _states(q, 2, "q", "active angles [psi11, psi21] in rad")
        return self._call("reduced_inertia", (q,), self._reduced_scalars(), q)

    def reduced_coriolis(self, q, qd) -> np.ndarray:
        """(..., 2), (..., 2) -> (..., 2, 2) reduced Coriolis matrix C (kg m^2/s), eq 5.70."""
        q = _states(q, 2, "q", "active angles [psi11, psi21] in rad")
        qd = _states(qd, 2, "qd", "active rates [dpsi11, dpsi21] in rad/s")
        return self._call("reduced_coriolis", (q, qd), self._reduced_scalars(), q)

    def reduced_gravity(self, q) -> np.ndarray:
        """(..., 2) active angles -> (..., 2) reduced gravity torques G (N m)."""
        q = _states(q, 2, "q", "active angles [psi11, psi21] in rad")
        return self._call("reduced_gravity", (q,), self._reduced_scalars(), q)

    def reduced_terms(self, q, qd):
        """(..., 2), (..., 2) -> (M (..., 2, 2) kg m^2, bias C q' + G (..., 2) N m), one evaluation."""
        q = _states(q, 2, "q", "active angles [psi11, psi21] in rad")
        qd = _states(qd, 2, "qd", "active rates [dpsi11, dpsi21] in rad/s")
        out = self._call("reduced_terms", (q, qd), self._reduced_scalars(), q)
        return out[..., :4].reshape(out.shape[:-1] + (2, 2)), out[..., 4:]

    def forward_dynamics(self, q, qd, tau) -> np.ndarray:
        """(..., 2) q (rad), qd (rad/s), tau (N m) -> (..., 2) q'' (rad/s^2), eq 5.72 plus gravity."""
        # One plain state: the C entry point (None for anything else, then the validating path).
        fc = self._fc_forward_dynamics
        if fc is not None:
            out = fc(q, qd, tau, self._p, self.assembly, self.singular_tol)
            if out is not None:
                return out
        out = self._single("forward_dynamics", (q, qd, tau), (2, 2, 2), self._reduced_scalars())
        if out is not None:
            return np.array(out)
        specs = (("q", "active angles [psi11, psi21] in rad"), ("qd", "active rates [dpsi11, dpsi21] in rad/s"),
                 ("tau", "active joint torques [tau11, tau21] in N m"))
        if self._backend.name == "c":
            # The C kernels report a non-finite input or result as status 4 themselves: no
            # isfinite passes before the call; on a failure, the inputs are checked as the
            # NumPy path checks them, so the error is the same one.
            # The degrees hint too is made in the kernel's threads (beyond=): no O(n) pass here.
            values = (q, qd, tau)
            arrays = tuple(_states(v, 2, n, w, finite=False, hint=False) for v, (n, w) in zip(values, specs))
            if len(set(a.shape for a in arrays)) > 1:
                validation.agree_states(self._backend.module.ARRAY_INPUTS["forward_dynamics"], arrays)
            out, status, beyond, failed = self._backend.function("forward_dynamics")(
                *arrays, self._p, *self._reduced_scalars(), beyond=ANGLE_HINT_LIMIT)
            if beyond:
                _angle_hint(arrays[0], "q", stacklevel=3)
            if not failed:  # (the kernels' count: no pass over status)
                return out
            for a, (n, w) in zip(arrays, specs):
                _states(a, 2, n, w, hint=False)  # (hinted above)
            return self._checked(out, status, arrays[0])
        q, qd, tau = (_states(v, 2, n, w) for v, (n, w) in zip((q, qd, tau), specs))
        return self._call("forward_dynamics", (q, qd, tau), self._reduced_scalars(), q)

    def linearize(self, q, **options):
        """State-space model about the equilibrium pose q (rad), drive and gearbox included:
        see :func:`fivebar.runtime.linear.linearize` (``control.ss(*robot.linearize(q))``)."""
        return linearize_about(self, q, **options)

    def view(self, runs=(), title: str | None = None):
        """An interactive viewer page of this robot and ``runs`` (log paths or Trajectories):
        ``.save("view.html")``, or displayed inline in Jupyter. See :mod:`fivebar.runtime.viewer`."""
        from .viewer import view
        return view(self, runs, title)

    def kinetic_energy(self, q, qd) -> np.ndarray:
        """(..., 2), (..., 2) -> (...,) kinetic energy 1/2 q'^T M q' (J)."""
        qd = _states(qd, 2, "qd", "active rates in rad/s")
        M = self.reduced_inertia(q)
        validation.agree(q=np.shape(q), qd=qd.shape)
        with np.errstate(over="ignore", invalid="ignore"):
            energy = 0.5 * np.einsum("...i,...ij,...j->...", qd, M, qd)
        validation.finite_result(energy, qd, "the kinetic energy 1/2 q'^T M q' overflows: the rates are too large")
        return energy

    # --- identification (generated/<variant>_regressor.*, fivebar.runtime.identification) ---

    def _identification(self):
        from .identification.model import identification_model
        model = identification_model(self.model, self.backend)
        if getattr(self, "_id_pk", None) is None:
            self._id_pk = model.extended(self.parameters.vector(PARAMETER_ORDER))
        return model

    @property
    def base_parameter_names(self) -> tuple[str, ...]:
        """Names of the base parameters this robot's motion depends on (fewer without gravity)."""
        model = self._identification()
        return tuple(b.name for b in model.base[model.columns(self.gravity)])

    def base_parameter_info(self):
        """Per base parameter: name, unit and its expression in standard parameters and in the
        description's quantities (a BaseParameterInfo each, in the order of base_parameter_names)."""
        model = self._identification()
        return tuple(model.base[model.columns(self.gravity)])

    def base_parameters(self) -> np.ndarray:
        """(nb,) the base parameters of this robot's description (SI, see base_parameter_info)."""
        model = self._identification()
        return model.base_values(self._id_pk)[model.columns(self.gravity)]

    def regressor(self, q, qd, qdd) -> np.ndarray:
        """(..., 2) q (rad), qd (rad/s), qdd (rad/s^2) -> (..., 2, nb) base regressor Y with
        Y @ base_parameters() = M q'' + C q' + G (N m), eq 5.72."""
        q = _states(q, 2, "q", "active angles [psi11, psi21] in rad")
        qd = _states(qd, 2, "qd", "active rates [dpsi11, dpsi21] in rad/s")
        qdd = _states(qdd, 2, "qdd", "active accelerations [ddpsi11, ddpsi21] in rad/s^2")
        model = self._identification()
        out, status = model.regressor(q, qd, qdd, self._id_pk, float(self.assembly), self.singular_tol)
        out = self._checked(out, status, q)
        return out[..., model.columns(self.gravity)]
