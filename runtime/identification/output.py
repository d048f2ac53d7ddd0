"""What `fivebar identify` writes: identified.json, identified.toml (a description) and a report.

The description: the identified quantities fix the base parameters, not every link's mass,
centre of mass and inertia (and not the rotor inertia apart from the proximal links').
:func:`to_description` picks, among the descriptions whose base parameters and grouped
rotor inertias equal the identified ones, the one closest to the nominal description
(least squares in relative changes, masses > 0, centres of mass on their links,
inertias > 0): any of them moves exactly alike. The cross moments my13, my23 (a centre of
mass off the link's line) cannot be written in a description and are reported only.
"""
from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np

from ..description import PARAMETER_ORDER, Parameters
from .fit import Identified, IdentificationError

__all__ = ["to_description", "description_toml", "write_outputs"]

_LINKS = ("12", "13", "22", "23")


def to_description(result: Identified, robot) -> tuple[Parameters, dict]:
    """(Parameters carrying the identified values, {field: source}) -- see the module docstring."""
    from scipy.optimize import minimize

    P = robot.parameters
    model = robot._identification()
    names = list(robot.base_parameter_names)
    N2 = P.gear_ratio**2
    x0 = np.array([getattr(P, f"m{k}") for k in _LINKS] + [getattr(P, f"a{k}g") for k in _LINKS]
                  + [getattr(P, f"I{k}") for k in _LINKS] + [max(P.rotor_inertia, 1e-9)])
    lengths = [getattr(P, f"a{k}") for k in _LINKS]

    def params(x):
        change = {}
        for j, k in enumerate(_LINKS):
            change[f"m{k}"], change[f"a{k}g"], change[f"I{k}"] = x[j], x[4 + j], x[8 + j]
        return dataclasses.replace(P, **change, rotor_inertia=float(x[12]))

    def beta(x):
        p = params(x)
        pk = model.extended(p.vector(PARAMETER_ORDER))
        return model.base_values(pk)[model.columns(robot.gravity)]

    fixed = result.settings.get("rotor_inertia_fixed_kg_m2")  # separate_rotor: the rotor is known
    grouped = fixed is None
    target = {}
    for n in names:
        if n in ("my13", "my23", "my12", "my22"):
            continue
        key = f"{n}+rotor" if grouped and n in ("zz12R", "zz22R") else n
        target[n] = result.value(key)
    keys = list(target)
    scale = np.array([abs(target[k]) + 1e-12 for k in keys])

    def residual(x):
        b = dict(zip(names, beta(x)))
        out = []
        for k in keys:
            v = b[k] + (N2 * x[12] if grouped and k in ("zz12R", "zz22R") else 0.0)
            out.append((v - target[k]))
        return np.array(out) / scale

    xs = np.abs(x0)
    bounds = [(1e-6 / xs[j], None) for j in range(4)] + [(0.0, a / xs[4 + j]) for j, a in enumerate(lengths)] \
        + [(1e-18 / xs[8 + j], None) for j in range(4)] + [(0.0, None)]
    if not grouped:  # the rotor measured apart: held at its value (y = x / xs = 1)
        xs[12] = max(float(fixed), 1e-12)
        bounds[12] = (1.0, 1.0)

    def objective(y):
        return float(np.sum((y - 1.0) ** 2))

    def constraint(y):
        return residual(y * xs)

    res = minimize(objective, np.ones_like(x0), method="SLSQP", bounds=bounds,
                   constraints=[{"type": "eq", "fun": constraint}], options={"maxiter": 2000, "ftol": 1e-15})
    res.x = res.x * xs
    if np.max(np.abs(residual(res.x))) > 1e-7:
        raise IdentificationError(f"no description with positive masses and inertias and centres of mass on the links "
                                  f"reproduces the identified base parameters ({res.message}); the identified.json "
                                  "values stand, but cannot be written as a description")
    p = params(res.x)
    fr = {f"viscous": (result.value("viscous_1"), result.value("viscous_2")),
          "coulomb": (result.value("coulomb_1"), result.value("coulomb_2"))}
    stiction = tuple(max(s, c) for s, c in zip(P.stiction, fr["coulomb"]))
    p = dataclasses.replace(p, viscous=fr["viscous"], coulomb=fr["coulomb"], stiction=stiction)
    how = "fivebar identify: the description closest to the nominal one with the identified base parameters"
    sources = {}
    for k in _LINKS:
        for field in ("mass", "com", "inertia"):
            sources[f"links.{k}.{field}"] = how
    sources["rig.rotor_inertia"] = (how + " (the rotor inertia is grouped with zz12R and zz22R: this split takes the "
                                    "links' share from the nominal description)") if grouped else \
        f"fivebar identify: {result.settings['rotor_from']}"
    sources["rig.viscous"] = sources["rig.coulomb"] = "fivebar identify: identified (weighted bounded least squares)"
    sources["rig.stiction"] = "the nominal description's breakaway (not identified), at least the identified Coulomb"
    return p, sources


def _entry(value, unit, source) -> str:
    if isinstance(value, (tuple, list)):
        v = "[" + ", ".join(repr(float(x)) if not isinstance(x, int) else str(x) for x in value) + "]"
    elif isinstance(value, int) and not isinstance(value, bool):
        v = str(value)
    else:
        v = repr(float(value))
    return f'{{ value = {v}, unit = "{unit}", source = {json.dumps(source)} }}'


def description_toml(p: Parameters, sources: dict, nominal: Parameters, note: str = "") -> str:
    """A complete description (schema 1) of ``p``; sources from ``sources``, else the nominal's."""
    def src(key):
        return sources.get(key) or nominal.sources.get(key) or "nominal description"

    lines = ["# Written by `fivebar identify`: the nominal description with the identified values.", f"# {note}" if note else "",
             "schema = 1", f"name = {json.dumps(nominal.name + ' (identified)')}", "", "[geometry]"]
    for k, attr in (("a11", "a11"), ("a21", "a21"), ("a12", "a12"), ("a13", "a13"), ("a22", "a22"), ("a23", "a23"),
                    ("tool_offset", "b")):
        lines.append(f"{k} = {_entry(getattr(p, attr), 'm', src('geometry.' + k))}")
    for k in _LINKS:
        lines += ["", f"[links.{k}]",
                  f"mass = {_entry(getattr(p, 'm' + k), 'kg', src(f'links.{k}.mass'))}",
                  f"com = {_entry(getattr(p, 'a' + k + 'g'), 'm', src(f'links.{k}.com'))}",
                  f"inertia = {_entry(getattr(p, 'I' + k), 'kg*m^2', src(f'links.{k}.inertia'))}"]
    lines += ["", "[gravity]", f"vector = {_entry((p.gx, p.gy), 'm/s^2', src('gravity.vector'))}", "", "[drive]",
              f"gear_ratio = {_entry(p.gear_ratio, '1', src('drive.gear_ratio'))}",
              f"torque_to_voltage = {_entry(p.torque_to_voltage, 'V/(N*m)', src('drive.torque_to_voltage'))}",
              f"motor_nominal_torque = {_entry(p.motor_nominal_torque, 'N*m', src('drive.motor_nominal_torque'))}",
              "", "[modes]", f"assembly = {_entry(int(p.assembly), '1', src('modes.assembly'))}",
              f"working = {_entry([int(w) for w in p.working], '1', src('modes.working'))}", "", "[rig]"]
    rig = (("sample_rate", "Hz"), ("dac_range", "V"), ("dac_bits", "1"), ("counts_per_rev", "1"),
           ("calibration_pose", "rad"), ("rotor_inertia", "kg*m^2"), ("viscous", "N*m*s/rad"), ("coulomb", "N*m"),
           ("stiction", "N*m"), ("amplifier_gain", "1"), ("amplifier_limit", "V"), ("motor_torque_constant", "N*m/A"),
           ("motor_resistance", "ohm"))
    for k, unit in rig:
        v = getattr(p, k)
        v = int(v) if k in ("dac_bits", "counts_per_rev") else v
        lines.append(f"{k} = {_entry(v, unit, src('rig.' + k))}")
    if p.joint_limits is not None:
        lines += ["", "[limits]"] + [f"{j} = {_entry(lim, 'rad', src('limits.' + j))}"
                                     for j, lim in zip(("psi11", "psi21"), p.joint_limits)]
    return "\n".join(line for line in lines if line is not None) + "\n"


def result_json(result: Identified, robot, log_path, description: Parameters | None = None) -> dict:
    info = {b.name: b for b in robot.base_parameter_info()}
    quantities = {}
    for n, v, s, u in zip(result.names, result.values, result.std, result.units):
        base = n.replace("+rotor", "")
        entry = {"value": float(v), "std": float(s), "unit": u,
                 "interval_95": [float(v - 1.96 * s), float(v + 1.96 * s)]}
        if base in info:
            entry["expression"] = info[base].in_description + (" + gear_ratio**2*rotor_inertia" if n.endswith("+rotor") else "")
        if n.endswith("+rotor"):
            joint = "1" if base == "zz12R" else "2"
            entry["grouped"] = {"of": [base, "gear_ratio**2*rotor_inertia"],
                                "why": f"both multiply q''_{joint} alone (one column of the regressor): the data "
                                       "determine their sum, whatever the excitation",
                                "separate_by": "fixing either share from elsewhere -- the rotor from a run with the "
                                               "links detached, or the link from its drawing"}
        quantities[n] = entry
    out = {"log": str(log_path), "model": robot.model, "condition_number": result.condition_number,
           "residual_rms_nm": result.residual_rms.tolist(), "holdout_rms_nm": result.holdout_rms.tolist(),
           "residual_rms_v": (result.residual_rms / robot.parameters.gear_ratio * robot.parameters.torque_to_voltage).tolist(),
           "holdout_rms_v": (result.holdout_rms / robot.parameters.gear_ratio * robot.parameters.torque_to_voltage).tolist(),
           "measured_torque_rms_nm": result.torque_rms.tolist(), "fit_samples": result.rows,
           "holdout_samples": result.holdout_rows, "settings": result.settings, "quantities": quantities,
           "not_identifiable": {"rotor_inertia": "same column as zz12R and zz22R (both multiply q''_i): identified as "
                                                 "zz12R+rotor and zz22R+rotor; the description's split takes the links' "
                                                 "share from the nominal description"}}
    if description is not None:
        out["description"] = {"rotor_inertia": description.rotor_inertia,
                              "masses": [getattr(description, f"m{k}") for k in _LINKS],
                              "com": [getattr(description, f"a{k}g") for k in _LINKS],
                              "inertia": [getattr(description, f"I{k}") for k in _LINKS]}
    return out


def write_report(result: Identified, robot, out: Path, data: dict) -> list[Path]:
    """Figures (measured against predicted torque; each parameter with its interval) and report.md."""
    from matplotlib.figure import Figure

    files = []
    s = result.series
    t, meas, pred = s["t"], s["measured"], s["predicted"]
    fig = Figure(figsize=(10, 6))
    for j in range(2):
        ax = fig.add_subplot(2, 1, j + 1)
        ax.plot(t, meas[:, j], lw=0.8, label="measured (drive, filtered)")
        ax.plot(t, pred[:, j], lw=0.8, ls="--", label="predicted (identified)")
        if s["holdout_start"] < len(t):
            ax.axvspan(t[s["holdout_start"]], t[-1], color="0.9", label="hold-out")
        ax.set_ylabel(f"joint {j + 1} torque (N m)")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel("t (s)")
    fig.tight_layout()
    files.append(out / "torque.png")
    fig.savefig(files[-1], dpi=110)
    fig = Figure(figsize=(10, 4))
    ax = fig.add_subplot(1, 1, 1)
    rel = np.where(result.values != 0, result.std / np.maximum(np.abs(result.values), 1e-300), np.nan)
    ax.errorbar(np.arange(len(result.names)), np.zeros(len(result.names)), yerr=196 * rel, fmt="o", capsize=3)
    ax.set_xticks(np.arange(len(result.names)), result.names, rotation=45, ha="right", fontsize=8)
    ax.set_ylabel("95 % interval (% of value)")
    fig.tight_layout()
    files.append(out / "parameters.png")
    fig.savefig(files[-1], dpi=110)
    lines = ["# Identification report", "", f"Log: `{data['log']}`; model variant `{data['model']}`.", "",
             f"Condition number of the weighted, column-normalised regressor: {data['condition_number']:.3g}; "
             f"{data['fit_samples']} samples in the fit, {data['holdout_samples']} held out.", "",
             f"Residual RMS (N m): {', '.join(f'{v:.3g}' for v in data['residual_rms_nm'])}; hold-out RMS: "
             f"{', '.join(f'{v:.3g}' for v in data['holdout_rms_nm'])} (measured torque RMS "
             f"{', '.join(f'{v:.3g}' for v in data['measured_torque_rms_nm'])}).", "",
             "| quantity | value | std | unit | in the description's quantities |", "|---|---:|---:|---|---|"]
    for n, q in data["quantities"].items():
        lines.append(f"| {n} | {q['value']:.6g} | {q['std']:.2g} | {q['unit']} | `{q.get('expression', '')}` |")
    lines += ["", "![torque](torque.png)", "", "![parameters](parameters.png)", ""]
    files.append(out / "report.md")
    files[-1].write_text("\n".join(lines), encoding="utf-8")
    return files


def write_outputs(result: Identified, robot, out, log_path) -> dict:
    """identified.json, identified.toml and the report in ``out``; returns the JSON data."""
    out = Path(out)
    if result.names[:1] == ("rotor_1",):  # the drives alone: nothing of the links to describe
        p, sources, failure = None, None, ("a fit of the drives with the links detached describes no robot; give "
                                           "its identified.json to the assembled fit (`fivebar identify --rotors`)")
    else:
        try:
            p, sources = to_description(result, robot)
        except IdentificationError as exc:
            p, sources, failure = None, None, str(exc)
        else:
            failure = None
    data = result_json(result, robot, log_path, p)
    rotor_from = result.settings.get("rotor_from")
    if rotor_from:
        data["not_identifiable"] = {}
        data["rotor_inertia_from"] = rotor_from
    if p is not None:
        split = (f"The rotor inertia is from {rotor_from}" if rotor_from else
                 "The rotor inertia is not identified apart from zz12R and zz22R (one column each): this split keeps "
                 "the links' share closest to the nominal description (an assumption, not a measurement)")
        text = description_toml(p, sources, robot.parameters, note=f"from {Path(log_path).name}. {split}")
        (out / "identified.toml").write_text(text, encoding="utf-8")
    else:
        data["description_failure"] = failure
    (out / "identified.json").write_text(json.dumps(data, indent=2, default=_plain) + "\n", encoding="utf-8")
    write_report(result, robot, out, data)
    return data


def _plain(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, float) and not math.isfinite(v):
        return None
    raise TypeError(type(v).__name__)
