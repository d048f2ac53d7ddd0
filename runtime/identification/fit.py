"""Identification from a raw log: filtering, the weighted and bounded least squares, uncertainty.

The identification model per joint i (eq 5.72 plus the drive and the joint friction):

    N V_i / K_tt = Y_i(q, q', q'') beta + N^2 J_m q''_i + b_i q'_i + tau_c,i sign(q'_i)

with N and K_tt from the description (the drive's torque constant), beta the base
parameters (derive/regressor.py). The reflected rotor inertia N^2 J_m has the same column
as zz_i2R (both multiply q''_i only): what the data determine is their sum per joint,
``zz12R+rotor`` and ``zz22R+rotor``; J_m alone needs the link's share from elsewhere
(:func:`to_description` takes it from the description closest to the nominal one), or the
rotors measured with the links detached (:func:`separate_rotor`).

Steps:

1. q from the counts (sidecar: calibration pose, counts per revolution); the drive torque
   from the volts. The volts of sample k act over [t_k, t_k+1); the central differences
   at t_k see the hat-weighted mean of the motion, so the torque there is (u_k-1 + u_k)/2.
2. q filtered zero-phase (Butterworth, ``cutoff`` Hz, forward and backward), q' and q''
   by central differences of the filtered q (with fine encoders q'' from the raw q).
   ``method="sampled"`` instead: no filter on q, the sample-exact pairing of
   :func:`sampled_regressor` (fine encoders only).
3. The regressor W and the torque filtered by the same zero-phase filter (parallel
   filtering keeps W beta = tau where it held before), then decimated.
4. Equations kept: joint i's where joint i moves (|q'_i| above ``min_rate`` over the
   filter's reach -- its Coulomb sign is known and it does not stick; a stuck joint has
   q'' = 0, as the other joint's equation has it), away from the ends; the last
   ``holdout`` of the log is not used in the fit but predicted (hold-out RMS).
5. Ordinary least squares gives the residual per joint; rows weighted by its inverse;
   the bounded least squares (scipy lsq_linear) keeps the physical ones physical:
   zz12R+rotor, zz13R, zz22R+rotor, mx13R, mx12R, mx22R, ir13, ir23 >= 0 (each is a sum of
   masses times squares or of first moments of links whose centre of mass lies on them)
   and friction >= 0; zz23R = I23 + m23 c23 (c23 - a23) and the cross moments may have
   either sign.
6. Standard deviations from sigma^2 (A^T A)^-1 of the weighted problem, sigma^2 from the
   residual, inflated by the residuals' correlation time (effective number of samples),
   or from a block jackknife over ten time blocks where that is larger; :func:`identify`
   adds in quadrature the processing's systematic term (the fit at cut-offs a factor
   sqrt 2 apart).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import FivebarError
from .excitation import identification_columns, links_detached
from .experiment import ExperimentLog, LogError

__all__ = ["Identified", "identify", "identify_once", "separate_rotor", "IdentificationError", "NONNEGATIVE", "parameter_names", "sample_derivatives",
           "sampled_regressor"]

#: The zero-phase filter's default cut-off (Hz). Measured on the targets' seven runs
#: (docs/identification_targets.json's scenarios, 4096 counts/rev at 1 kHz): 14 Hz leaves
#: the well-excited base parameters within 0.53 %, 10 Hz within 0.98 %, 20 Hz 0.96 %; 7 Hz
#: fails in the vertical mounting (13 %: the filter's reach leaves too few rows).
DEFAULT_CUTOFF = 14.0
#: The systematic term of the standard deviations: the fit repeated at cut-offs this factor
#: below and above the chosen one (:func:`identify`).
CUTOFF_SPREAD = 2**0.5
#: Time blocks of the jackknife that widens the standard deviations (step 6).
JACKKNIFE_BLOCKS = 10
#: Parameters bounded below by zero in the fit (see step 5).
NONNEGATIVE = ("rotor_1", "rotor_2", "zz12R+rotor", "zz13R", "zz22R+rotor", "mx13R", "mx12R", "mx22R", "ir13", "ir23",
               "viscous_1", "viscous_2", "coulomb_1", "coulomb_2")


class IdentificationError(FivebarError, ValueError):
    """The data do not determine the parameters (too few usable rows, rank deficient, ...)."""


@dataclass
class Identified:
    """The result of :func:`identify` (SI units; see ``units``)."""

    names: tuple
    values: np.ndarray
    std: np.ndarray
    units: tuple
    condition_number: float
    residual_rms: np.ndarray         # (2,) N m per joint, fit rows
    holdout_rms: np.ndarray          # (2,) N m per joint, hold-out rows
    torque_rms: np.ndarray           # (2,) N m per joint, measured torque on the fit rows
    rows: int
    holdout_rows: int
    settings: dict = field(default_factory=dict)
    series: dict = field(default_factory=dict)   # t, measured and predicted torque, fit mask (for the report)

    def value(self, name: str) -> float:
        return float(self.values[self.names.index(name)])

    def sigma(self, name: str) -> float:
        return float(self.std[self.names.index(name)])


def parameter_names(robot) -> tuple:
    if links_detached(robot.parameters):
        return ("rotor_1", "rotor_2", "viscous_1", "viscous_2", "coulomb_1", "coulomb_2")
    base = list(robot.base_parameter_names)
    for j, name in ((1, "zz12R"), (2, "zz22R")):
        base[base.index(name)] = f"{name}+rotor"
    return tuple(base) + ("viscous_1", "viscous_2", "coulomb_1", "coulomb_2")


def _units(robot) -> tuple:
    if links_detached(robot.parameters):
        return ("kg*m^2",) * 2 + ("N*m*s/rad",) * 2 + ("N*m",) * 2
    return tuple(b.unit for b in robot.base_parameter_info()) + ("N*m*s/rad",) * 2 + ("N*m",) * 2


def _check_compatible(log: ExperimentLog, robot) -> None:
    P = robot.parameters
    meta = log.meta
    cpr = meta["counts_per_rev"]
    if isinstance(cpr, bool) or not isinstance(cpr, (int, float)) or int(cpr) != cpr or cpr < 1:
        raise LogError(f"the log's counts_per_rev must be a positive whole number, got {cpr!r}")
    if int(cpr) != int(P.counts_per_rev):
        raise LogError(f"the log was recorded at {int(cpr)} counts per revolution ({meta.get('board')} board), the "
                       f"description {P.source_path or P.name} says {P.counts_per_rev}: identify with the description "
                       "of the robot the log comes from (--robot)")
    pose = meta["calibration_pose_rad"]
    if not (isinstance(pose, list) and len(pose) == 2 and all(isinstance(v, (int, float)) and math.isfinite(v)
                                                               for v in pose)):
        raise LogError(f"the log's calibration_pose_rad must be two finite angles in rad, got {pose!r}")


def _effective_fraction(r: np.ndarray) -> float:
    """n_eff / n of a residual series from its autocorrelation (summed while above 0.05)."""
    r = r - r.mean()
    var = float(r @ r)
    if var == 0:
        return 1.0
    total = 1.0
    for lag in range(1, min(200, len(r) // 4)):
        rho = float(r[:-lag] @ r[lag:]) / var
        if rho < 0.05:
            break
        total += 2 * rho
    return 1.0 / total


#: First and second derivative, central, eighth order (weights of q_k-4 .. q_k+4).
D1_STENCIL = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0.0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])
D2_STENCIL = np.array([-1 / 560, 8 / 315, -1 / 5, 8 / 5, -205 / 72, 8 / 5, -1 / 5, 8 / 315, -1 / 560])
#: Samples kept clear of a joint's reversal or sticking transition on either side, in the
#: sampled formulation: the stencil and Numerov reach 5; the rate that marks the transition
#: (|q'| < min_rate) is itself a stencil estimate. Measured on the ideal-sensor log: 5 leaves
#: 1.6e-6 in zz23R, 8 and 12 below 5e-7 in every parameter.
STENCIL_REACH = 12


def sample_derivatives(q: np.ndarray, h: float):
    """(n, 2) sampled angles -> (q', q'') of the smooth curve through the samples (eighth
    order central stencils; the first and last four samples are extrapolated, not used)."""
    from scipy.ndimage import correlate1d
    return (correlate1d(q, D1_STENCIL, axis=0, mode="nearest") / h,
            correlate1d(q, D2_STENCIL, axis=0, mode="nearest") / h**2)


def sampled_regressor(W: np.ndarray) -> np.ndarray:
    """The regressor that the held voltages' torque (u_k-1 + u_k) / 2 matches exactly (to
    O(h^4)), from the regressor W_k (n, 2, p) of the smooth curve through the samples.

    Why: the second difference of the samples is exactly the hat-weighted mean of q'' over
    [t_k-1, t_k+1] (q is C^1, whatever q'' does at the sample edges), and the same hat mean of
    the drive torque of voltages held over [t_k-1, t_k) and [t_k, t_k+1) is (u_k-1 + u_k) / 2.
    The equation of motion, hat-averaged, is W-bar beta = (u_k-1 + u_k) / 2 with W-bar the hat
    mean of W(t). The samples lie on a smooth curve q~ (the held voltages' sawtooth averages
    out of the hat mean at this order), whose regressor W~(t) is smooth, so W-bar = W~_k +
    h^2/12 W~''_k + O(h^4) = (W_k-1 + 10 W_k + W_k+1) / 12 + O(h^4) -- Numerov's weights.
    Evaluating W at the samples instead (W_k beta = torque) leaves an O(h^2) error: 1e-5 of
    the torque on the emulated rig, 2.5e-5 in the parameters (docs/identification.md).
    """
    out = W.copy()
    out[1:-1] = (W[:-2] + 10.0 * W[1:-1] + W[2:]) / 12.0
    return out


def _outside_domain(robot, log, q, qd, qdd) -> np.ndarray:
    """(n,) states the model cannot evaluate (a stop at the workspace's edge, a wrong
    calibration pose); IdentificationError when they are most of the log."""
    model = robot._identification()
    _, status = model.regressor(q, qd, qdd, robot._id_pk, float(robot.assembly), robot.singular_tol)
    outside = status != 0
    if outside.mean() > 0.5:
        first = int(np.argmax(outside))
        raise IdentificationError(f"{100 * outside.mean():.0f} % of the log lies outside the model's domain (first at "
                                  f"t = {log.t[first]:.3f} s, angles {np.round(q[first], 4).tolist()} rad): is the log "
                                  "from this robot (--robot) and is its calibration pose right?")
    return outside


def _clear_rows(q_raw, qd, outside, min_rate, reach) -> np.ndarray:
    """(n, 2): joint i's equation usable at sample k -- joint i moves faster than
    ``min_rate`` over k +- reach (its Coulomb sign is known and it does not stick), and the
    other joint either does too or stands still over k +- reach (its angle unchanged: stuck,
    q'' = 0). A joint reversing or starting to stick puts a jump into its q'' that the
    stencils (and the filter) would spread into the other joint's equation (through M_12)."""
    from scipy.ndimage import maximum_filter1d, minimum_filter1d
    size = 2 * reach + 1
    moving = (np.abs(qd) > min_rate) & ~outside[:, None]
    moving = minimum_filter1d(moving.astype(np.uint8), size=size, axis=0).astype(bool)
    changed = np.zeros(q_raw.shape, dtype=np.uint8)
    changed[1:] = q_raw[1:] != q_raw[:-1]
    still = ~maximum_filter1d(changed, size=size, axis=0).astype(bool) & ~outside[:, None]
    clear = moving & (moving | still)[:, ::-1]
    clear[:reach] = clear[-reach:] = False
    return clear



def separate_rotor(assembled: Identified, detached: Identified, robot) -> Identified:
    """The assembled fit with the rotors taken out: zz12R = (zz12R+rotor) - N^2 J_m,1 and
    zz22R likewise, N^2 J_m,i from ``detached`` (a fit of the same drives with the links
    taken off: :func:`identify` on a description without links), their variances added.

    The lab's protocol for what the assembled robot cannot tell apart (the rotor's column is
    the proximal link's). The description's one rotor_inertia is the inverse-variance mean
    of the two joints' (settings["rotor_inertia_fixed_kg_m2"], motor side)."""
    if tuple(detached.names[:2]) != ("rotor_1", "rotor_2"):
        raise IdentificationError("separate_rotor needs a fit of the drives with the links detached (rotor_1, "
                                  f"rotor_2, ...), got {', '.join(detached.names)}")
    names, values, std = list(assembled.names), assembled.values.copy(), assembled.std.copy()
    for j, name in ((0, "zz12R"), (1, "zz22R")):
        k = names.index(f"{name}+rotor")
        values[k] -= detached.values[j]
        std[k] = math.hypot(std[k], detached.std[j])
        names[k] = name
    w = 1.0 / np.maximum(detached.std[:2], 1e-300) ** 2
    n2j = float(np.sum(w * detached.values[:2]) / np.sum(w))
    settings = dict(assembled.settings, rotor_inertia_fixed_kg_m2=n2j / robot.parameters.gear_ratio**2,
                    rotor_from="a fit of the drives with the links detached: N^2 J_m per joint "
                               f"{detached.values[0]:.6g} +- {detached.std[0]:.2g}, {detached.values[1]:.6g} +- "
                               f"{detached.std[1]:.2g} kg m^2")
    return dataclasses.replace(assembled, names=tuple(names), values=values, std=std, settings=settings)


def identify(log: ExperimentLog, robot, cutoff: float = DEFAULT_CUTOFF, min_rate: float = 0.05,
             holdout: float = 0.2,
             decimate: int | None = None, bounded: bool = True, reach_periods: float = 1.0,
             filter: str = "butterworth", raw_acceleration: bool = False, per_joint: bool = True,
             method: str = "filtered", systematic: bool = True) -> Identified:
    """Identify the base parameters, the grouped rotor inertias and the friction from ``log``
    (see :func:`identify_once` for the options), with standard deviations that include the
    processing's systematic error.

    ``systematic`` (with a filter): the fit is repeated with the cut-off a factor
    CUTOFF_SPREAD below and above; the RMS of the two fits' departures from the main one is
    added in quadrature to the statistical standard deviation. Why: with a coarse encoder the
    errors are mostly systematic -- the filter acting through the regressor's nonlinearity,
    reversals leaking through its reach, the controller feeding the quantisation back into
    the volts -- and they change with the cut-off, a choice the data do not fix. The
    residual-based sigma (even corrected for the residuals' autocorrelation, or from a
    block jackknife) does not see them: over six runs of the targets scenario it covered the
    truth at 3 sigma in 65 of 66 cases and 2 sigma in 61 (zz13R at 3.6 sigma); with this term,
    see docs/identification.md.
    """
    kw = dict(min_rate=min_rate, holdout=holdout, decimate=decimate, bounded=bounded, reach_periods=reach_periods,
              filter=filter, raw_acceleration=raw_acceleration, per_joint=per_joint, method=method)
    main = identify_once(log, robot, cutoff, **kw)
    if not systematic or cutoff is None:
        return main
    fs = float(log.meta["sample_rate_hz"])
    alternates = []
    for factor in (1.0 / CUTOFF_SPREAD, CUTOFF_SPREAD):
        c = cutoff * factor
        if c >= fs / 4:
            continue
        try:
            alternates.append(identify_once(log, robot, c, **kw).values)
        except IdentificationError:
            continue
    if not alternates:
        return main
    processing = np.sqrt(np.mean((np.array(alternates) - main.values) ** 2, axis=0))
    main.settings.update(statistical_std=main.std.tolist(), processing_std=processing.tolist(),
                         processing_cutoffs_hz=[cutoff / CUTOFF_SPREAD, cutoff * CUTOFF_SPREAD])
    main.std = np.sqrt(main.std**2 + processing**2)
    return main


def identify_once(log: ExperimentLog, robot, cutoff: float = DEFAULT_CUTOFF, min_rate: float = 0.05,
                  holdout: float = 0.2,
                  decimate: int | None = None, bounded: bool = True, reach_periods: float = 1.0,
                  filter: str = "butterworth", raw_acceleration: bool = False, per_joint: bool = True,
                  method: str = "filtered") -> Identified:
    """Identify the base parameters, the grouped rotor inertias and the friction from ``log``.

    ``robot``: the description of the robot the log comes from (geometry, drive, encoder
    resolution; its inertial parameters are not used). ``cutoff`` Hz of the zero-phase
    filters; ``min_rate`` rad/s below which a joint counts as not moving; ``holdout`` the
    fraction of the log (at its end) kept out of the fit. ``filter``: "butterworth" (order 4,
    forward and backward; rows within ``reach_periods`` filter periods of a slow joint are
    left out) or "fir" (a symmetric Kaiser-windowed FIR, zero-phase by construction, with a
    finite reach: rows whose two passes touch a slow joint are left out exactly -- for
    fine sensors, where the joints' reversals and sticking must not leak into the rows).
    ``raw_acceleration``: q'' as the second difference of the raw angles (filtered once, with
    the regressor) instead of from the filtered angles -- for fine encoders, where it keeps
    the accelerations' jumps at a reversal from being filtered twice. ``per_joint``: keep a
    joint's equation wherever that joint moves (default), or only where both do.

    ``method``: "filtered" (default; the steps of the module docstring, for encoders whose
    quantisation needs the filter before the angles are differentiated) or "sampled" (fine
    encoders: the sample-exact formulation of :func:`sampled_regressor`, no filter on the
    angles; ``cutoff`` None or a zero-phase filter applied to the regressor and the torque
    only; a joint's equation is kept where both joints are clear of a reversal or sticking
    transition over the stencil's and the filter's reach, or the other joint stands still).
    """
    from scipy.ndimage import minimum_filter1d
    from scipy.optimize import lsq_linear
    from scipy.signal import butter, sosfiltfilt

    _check_compatible(log, robot)
    if not (0.0 <= holdout < 0.9):
        raise ValueError(f"holdout must be in [0, 0.9), got {holdout!r}")
    P = robot.parameters
    fs = float(log.meta["sample_rate_hz"])
    if cutoff is not None and not (0 < cutoff < fs / 4):
        raise ValueError(f"cutoff must be in (0, {fs / 4:g}) Hz (a quarter of the sample rate) or None (no "
                         f"filtering: ideal sensors), got {cutoff!r}")
    cpr = int(log.meta["counts_per_rev"])
    q_cal = np.asarray(log.meta["calibration_pose_rad"], float)
    q_raw = q_cal + log.counts * (2 * np.pi / cpr)
    u = P.gear_ratio * log.volts / P.torque_to_voltage  # joint-side drive torque over [t_k, t_k+1)
    tau = u.copy()
    tau[1:] = 0.5 * (u[1:] + u[:-1])
    if method not in ("filtered", "sampled"):
        raise ValueError(f"method must be 'filtered' or 'sampled', got {method!r}")
    if filter not in ("butterworth", "fir"):
        raise ValueError(f"filter must be 'butterworth' or 'fir', got {filter!r}")
    half = 0
    if cutoff is None:  # ideal sensors: no filter at all
        def sosfiltfilt(sos, x, axis=0):
            return x
        sos = None
    elif filter == "fir":
        from scipy.ndimage import convolve1d
        from scipy.signal import firwin, kaiserord
        numtaps, beta = kaiserord(80.0, cutoff / (0.5 * fs))  # 80 dB, transition = cutoff
        half = numtaps // 2 + 1
        taps = firwin(2 * half + 1, 1.5 * cutoff, window=("kaiser", beta), fs=fs)

        def sosfiltfilt(sos, x, axis=0):
            return convolve1d(x, taps, axis=0, mode="nearest")
        sos = None
    else:
        sos = butter(4, cutoff, fs=fs, output="sos")
    h = 1.0 / fs
    if method == "sampled":
        q, qd, qdd = q_raw, *sample_derivatives(q_raw, h)
        outside = _outside_domain(robot, log, q, qd, qdd)
        if outside.any():  # rows there are left out below; a state the model can evaluate stands in
            q, qd, qdd = (np.where(outside[:, None], x[np.argmin(outside)], x) for x in (q, qd, qdd))
        W = sampled_regressor(identification_columns(robot, q, qd, qdd))
        # Rows: the stencils' and Numerov's reach (STENCIL_REACH) plus the filter's.
        reach = STENCIL_REACH + (0 if cutoff is None else 2 * half + 3 if half
                                 else int(math.ceil(reach_periods * fs / cutoff)))
        moving = _clear_rows(q_raw, qd, outside, min_rate, reach)
    else:
        q = sosfiltfilt(sos, q_raw, axis=0)
        qd = np.gradient(q, h, axis=0)
        # q'' from the raw angles (the second difference over the hat [t_k-1, t_k+1], which the
        # torque (u_k-1 + u_k) / 2 matches), filtered once with the regressor below: W is linear
        # in q'', so its noise is filtered as if q had been, and the accelerations' jumps at a
        # joint's reversal or sticking are not filtered twice.
        if raw_acceleration:
            qdd = np.empty_like(q_raw)
            qdd[1:-1] = (q_raw[2:] - 2 * q_raw[1:-1] + q_raw[:-2]) / h**2
            qdd[0], qdd[-1] = qdd[1], qdd[-2]
        else:
            qdd = np.gradient(qd, h, axis=0)
        outside = _outside_domain(robot, log, q, qd, qdd)
        if outside.any():
            q, qd, qdd = (np.where(outside[:, None], x[np.argmin(outside)], x) for x in (q, qd, qdd))
        W = identification_columns(robot, q, qd, qdd)
        # Rows: both joints moving over the filter's reach, clear of the ends.
        reach = 2 * half + 3 if half else (int(math.ceil(reach_periods * fs / cutoff)) if cutoff is not None else 3)
        # Per joint: its equation is kept where that joint moves (its Coulomb sign is known, it
        # does not stick) over the filter's reach; a stuck joint leaves the other's equation
        # valid (its q'' is then zero, as the regressor has it).
        moving = (np.abs(qd) > min_rate) & ~outside[:, None]
        if not per_joint:
            moving = np.repeat(np.all(moving, axis=1, keepdims=True), 2, axis=1)
        moving = minimum_filter1d(moving.astype(np.uint8), size=2 * reach + 1, axis=0).astype(bool)
        moving[:reach] = moving[-reach:] = False
    Wf = sosfiltfilt(sos, W, axis=0)
    tf = sosfiltfilt(sos, tau, axis=0)
    D = decimate or (max(1, int(fs / (4 * cutoff))) if cutoff is not None else 1)
    idx = np.arange(0, len(q), D)
    n_fit_end = int(round(len(q) * (1 - holdout)))
    fit = moving[idx] & (idx < n_fit_end - reach)[:, None]        # (m, 2)
    hold = moving[idx] & (idx >= n_fit_end)[:, None]
    names = parameter_names(robot)
    npar = len(names)
    if fit.sum() < 10 * npar:
        raise IdentificationError(f"only {int(fit.sum())} usable equations in the fit segment (a joint moving faster "
                                  f"than {min_rate:g} rad/s); at least {10 * npar} are needed for {npar} parameters -- "
                                  "excite longer or faster (fivebar excite)")
    rows = [idx[fit[:, j]] for j in range(2)]
    A = [Wf[rows[j], j, :] for j in range(2)]
    b = [tf[rows[j], j] for j in range(2)]
    for j in range(2):
        if len(rows[j]) < npar:
            raise IdentificationError(f"joint {j + 1} moves in only {len(rows[j])} usable samples of the fit segment")
    # Step 5: OLS residuals per joint -> weights.
    A2, b2 = np.concatenate(A), np.concatenate(b)
    norms = np.linalg.norm(A2, axis=0)
    if np.any(norms == 0):
        raise IdentificationError(f"the data do not excite {', '.join(n for n, v in zip(names, norms) if v == 0)}")
    x_ols, *_ = np.linalg.lstsq(A2 / norms, b2, rcond=None)
    x_ols /= norms
    sig = np.array([np.sqrt(np.mean((b[j] - A[j] @ x_ols) ** 2)) for j in range(2)])
    sig = np.where(sig > 0, sig, max(float(sig.max()), 1e-12))
    Aw = np.concatenate([A[j] / sig[j] for j in range(2)])
    bw = np.concatenate([b[j] / sig[j] for j in range(2)])
    normw = np.linalg.norm(Aw, axis=0)
    s = np.linalg.svd(Aw / normw, compute_uv=False)
    cond = float(s[0] / s[-1]) if s[-1] > 0 else math.inf
    if not math.isfinite(cond) or cond > 1e8:
        raise IdentificationError(f"the regressor is rank deficient on these data (condition number {cond:.3g}): "
                                  "the excitation does not separate the parameters")
    lo = np.array([0.0 if (bounded and n in NONNEGATIVE) else -np.inf for n in names])
    res = lsq_linear(Aw / normw, bw, bounds=(lo * normw, np.full(npar, np.inf)), method="bvls", lsmr_tol="auto")
    x = res.x / normw
    rw = bw - Aw @ x
    dof = max(len(bw) - npar, 1)
    sigma2 = float(rw @ rw) / dof
    n0 = len(rows[0])
    frac = min(_effective_fraction(rw[:n0]), _effective_fraction(rw[n0:]))
    cov = sigma2 / frac * np.linalg.inv((Aw / normw).T @ (Aw / normw)) / np.outer(normw, normw)
    std = np.sqrt(np.diag(cov))
    # Block jackknife over time (JACKKNIFE_BLOCKS blocks): errors that are correlated over
    # longer than the residuals show (a reversal, a sticking episode leaking through the
    # filter) widen the intervals; the larger of the two estimates is reported.
    t_eq = np.concatenate([rows[0], rows[1]])
    edges = np.quantile(t_eq, np.linspace(0, 1, JACKKNIFE_BLOCKS + 1))
    block = np.clip(np.searchsorted(edges, t_eq, side="right") - 1, 0, JACKKNIFE_BLOCKS - 1)
    Aj = Aw / normw
    xs = []
    for k in range(JACKKNIFE_BLOCKS):
        keep_k = block != k
        if keep_k.sum() > 2 * npar:
            xs.append(np.linalg.lstsq(Aj[keep_k], bw[keep_k], rcond=None)[0] / normw)
    if len(xs) >= 3:
        xs = np.array(xs)
        jack = np.sqrt((len(xs) - 1) / len(xs) * np.sum((xs - xs.mean(axis=0)) ** 2, axis=0))
        std = np.maximum(std, jack)
    if not np.all(np.isfinite(x)) or not np.all(np.isfinite(std)):
        raise IdentificationError("the least squares gave a non-finite result (the data are degenerate)")
    pred = np.einsum("njp,p->nj", Wf, x)
    hold_rows = [idx[hold[:, j]] for j in range(2)]
    rms = lambda rr, j: float(np.sqrt(np.mean((tf[rr, j] - pred[rr, j]) ** 2))) if len(rr) else math.nan  # noqa: E731
    settings = {"cutoff_hz": cutoff, "filter": ("none" if cutoff is None else
                                                "Kaiser-windowed FIR, symmetric" if filter == "fir" else
                                                "Butterworth order 4, zero-phase (sosfiltfilt)"),
                "differentiation": ("eighth-order central stencils of the raw encoder angles, regressor "
                                    "Numerov-weighted (sampled formulation)" if method == "sampled" else
                                    "central differences of the filtered encoder angles"), "method": method,
                "decimation": D, "min_rate_rad_s": min_rate, "holdout_fraction": holdout,
                "excluded_around_slow_joints_samples": reach,
                "weights_per_joint_nm": sig.tolist(), "bounded": bounded,
                "effective_sample_fraction": frac, "drive": "tau = gear_ratio * volts / torque_to_voltage"}
    series = {"t": log.t, "measured": np.where(moving, tf, np.nan), "predicted": np.where(moving, pred, np.nan),
              "holdout_start": n_fit_end}
    fit_rows = rows
    return Identified(names, x, std, _units(robot), cond, np.array([rms(fit_rows[j], j) for j in range(2)]),
                      np.array([rms(hold_rows[j], j) for j in range(2)]),
                      np.array([float(np.sqrt(np.mean(tf[fit_rows[j], j] ** 2))) for j in range(2)]),
                      int(sum(len(r) for r in fit_rows)), int(sum(len(r) for r in hold_rows)), settings, series)
