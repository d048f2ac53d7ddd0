"""Robot description files: TOML in, a validated, immutable :class:`Parameters` out.

The loader is light (tomllib + dataclasses) so that both the runtime and the derivation
can import it. Every field is ``{ value = ..., unit = "...", source = "..." }``; the unit
must be the SI unit the field is defined in (no silent conversion of millimetres), and
the source says where the number comes from.
"""
from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

from .errors import DescriptionError

__all__ = ["Parameters", "load_description", "default_description_path", "PARAMETER_ORDER"]

#: Order of the physical parameter vector handed to the generated code. The generated
#: modules carry the same tuple and the runtime checks that they agree.
PARAMETER_ORDER = (
    "a11", "a12", "a13", "a21", "a22", "a23", "b",
    "m12", "m13", "m22", "m23",
    "a12g", "a13g", "a22g", "a23g",
    "I12", "I13", "I22", "I23",
    "gx", "gy",
)

_LINKS = ("12", "13", "22", "23")


@dataclass(frozen=True)
class Parameters:
    """Validated physical description of a five-bar robot, SI units throughout.

    Lengths in m, masses in kg, inertias (about each link's centre of mass) in kg*m^2,
    gravity in m/s^2 in the base frame. ``sources`` maps each field to where its number
    comes from.
    """

    name: str
    a11: float
    a12: float
    a13: float
    a21: float
    a22: float
    a23: float
    b: float
    m12: float
    m13: float
    m22: float
    m23: float
    a12g: float
    a13g: float
    a22g: float
    a23g: float
    I12: float
    I13: float
    I22: float
    I23: float
    gx: float
    gy: float
    gear_ratio: float
    torque_to_voltage: float
    motor_nominal_torque: float
    assembly: int
    working: tuple[int, int]
    sample_rate: float = 1000.0
    dac_range: float = 10.0
    dac_bits: int = 12
    counts_per_rev: int = 4096
    calibration_pose: tuple[float, float] = (2.6179938779914944, 0.5235987755982988)
    rotor_inertia: float = 0.0
    viscous: tuple[float, float] = (0.0, 0.0)
    coulomb: tuple[float, float] = (0.0, 0.0)
    stiction: tuple[float, float] = (0.0, 0.0)
    amplifier_gain: float = 3.0
    amplifier_limit: float = 24.0
    motor_torque_constant: float = 7.67e-3
    motor_resistance: float = 2.2728
    source_path: str = ""
    sources: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)

    def vector(self, names=PARAMETER_ORDER) -> list[float]:
        """The parameters named in ``names``, in that order (floats)."""
        return [float(getattr(self, n)) for n in names]

    def with_gravity(self, gravity) -> "Parameters":
        """A copy with gravity ``(gx, gy)`` in m/s^2 (base frame)."""
        gx, gy = _gravity_pair(gravity, self.source_path or "<argument>", "gravity")
        return dataclasses.replace(self, gx=gx, gy=gy)


def default_description_path() -> Path:
    """Path of the embedded description of the Quanser 2-DOF robot."""
    return Path(str(resources.files("fivebar.robots").joinpath("quanser_2dof.toml")))


def load_description(path=None) -> Parameters:
    """Read and validate a robot description file.

    Parameters
    ----------
    path : str or Path, optional
        TOML file; the embedded Quanser 2-DOF description when omitted.

    Raises
    ------
    DescriptionError
        Naming the field and what is allowed, for a missing field, a wrong type or unit,
        a non-positive length or mass, or a geometry whose loop can never close.
    """
    path = Path(path) if path is not None else default_description_path()
    src = str(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise DescriptionError(src, "<file>", "no such file") from None
    except tomllib.TOMLDecodeError as exc:
        raise DescriptionError(src, "<file>", f"not valid TOML: {exc}") from None
    return parse_description(data, src)


def parse_description(data: Mapping[str, Any], src: str = "<description>") -> Parameters:
    """Validate an already parsed description (the dict tomllib returns)."""
    if data.get("schema") != 1:
        raise DescriptionError(src, "schema", f"must be 1, got {data.get('schema')!r}")
    name = data.get("name")
    if not isinstance(name, str) or not name:
        raise DescriptionError(src, "name", "must be a non-empty string")
    sources: dict[str, str] = {}
    values: dict[str, Any] = {"name": name, "source_path": src}

    def get(section: str, key: str, unit: str, kind="real", optional=False):
        where = f"{section}.{key}"
        node: Any = data
        for part in section.split("."):
            node = node.get(part) if isinstance(node, Mapping) else None
            if node is None:
                if optional:
                    return None
                raise DescriptionError(src, section, "missing section")
        entry = node.get(key) if isinstance(node, Mapping) else None
        if entry is None:
            if optional:
                return None
            raise DescriptionError(src, where, f"missing field (expected {{ value = ..., unit = \"{unit}\", source = \"...\" }})")
        if not isinstance(entry, Mapping) or "value" not in entry:
            raise DescriptionError(src, where, f"must be a table {{ value = ..., unit = \"{unit}\", source = \"...\" }}")
        if entry.get("unit") != unit:
            raise DescriptionError(src, where, f"unit must be \"{unit}\" (SI), got {entry.get('unit')!r}")
        source = entry.get("source")
        if not isinstance(source, str) or not source.strip():
            raise DescriptionError(src, where, "needs a non-empty `source` saying where the number comes from")
        sources[where] = source
        value = entry["value"]
        if kind == "real":
            return _real(value, src, where)
        if kind == "pair":
            if not isinstance(value, list) or len(value) != 2:
                raise DescriptionError(src, where, f"must be a list of two numbers, got {value!r}")
            return tuple(_real(v, src, where) for v in value)
        if kind == "sign":
            return _sign(value, src, where)
        if kind == "signs":
            if not isinstance(value, list) or len(value) != 2:
                raise DescriptionError(src, where, f"must be a list of two signs (+1 or -1), got {value!r}")
            return tuple(_sign(v, src, where) for v in value)
        raise AssertionError(kind)

    for key in ("a11", "a21"):
        values[key] = get("geometry", key, "m")
    for key in ("a12", "a13", "a22", "a23"):
        values[key] = _positive(get("geometry", key, "m"), src, f"geometry.{key}", "a length")
    values["b"] = _nonnegative(get("geometry", "tool_offset", "m"), src, "geometry.tool_offset", "a length")
    for link in _LINKS:
        sec = f"links.{link}"
        m = _positive(get(sec, "mass", "kg"), src, f"{sec}.mass", "a mass")
        c = get(sec, "com", "m")
        length = values[f"a{link}"]
        if not (0.0 <= c <= length):
            raise DescriptionError(src, f"{sec}.com", f"must lie on the link, 0 <= com <= a{link} = {length} m, got {c}")
        inertia = get(sec, "inertia", "kg*m^2", optional=True)
        if inertia is None:
            inertia = m * length**2 / 12.0  # uniform rod, as eqs 5.34/5.35 assume
            sources[f"{sec}.inertia"] = f"uniform rod of length a{link}: m*a^2/12"
        else:
            inertia = _positive(inertia, src, f"{sec}.inertia", "an inertia")
        values[f"m{link}"] = m
        values[f"a{link}g"] = c
        values[f"I{link}"] = inertia
    values["gx"], values["gy"] = get("gravity", "vector", "m/s^2", kind="pair")
    values["gear_ratio"] = _positive(get("drive", "gear_ratio", "1"), src, "drive.gear_ratio", "a ratio")
    values["torque_to_voltage"] = _positive(get("drive", "torque_to_voltage", "V/(N*m)"), src, "drive.torque_to_voltage", "a constant")
    values["motor_nominal_torque"] = _positive(get("drive", "motor_nominal_torque", "N*m"), src, "drive.motor_nominal_torque", "a torque")
    if "rig" in data:
        values["sample_rate"] = _positive(get("rig", "sample_rate", "Hz"), src, "rig.sample_rate", "a rate")
        values["dac_range"] = _positive(get("rig", "dac_range", "V"), src, "rig.dac_range", "a voltage")
        values["dac_bits"] = _whole(get("rig", "dac_bits", "1"), src, "rig.dac_bits", 1, 24)
        values["counts_per_rev"] = _whole(get("rig", "counts_per_rev", "1"), src, "rig.counts_per_rev", 1, 2**24)
        values["calibration_pose"] = get("rig", "calibration_pose", "rad", kind="pair")
        values["rotor_inertia"] = _nonnegative(get("rig", "rotor_inertia", "kg*m^2"), src, "rig.rotor_inertia", "an inertia")
        for key, unit in (("viscous", "N*m*s/rad"), ("coulomb", "N*m"), ("stiction", "N*m")):
            pair = get("rig", key, unit, kind="pair")
            for v in pair:
                _nonnegative(v, src, f"rig.{key}", "a friction coefficient")
            values[key] = pair
        values["amplifier_gain"] = _positive(get("rig", "amplifier_gain", "1"), src, "rig.amplifier_gain", "a gain")
        values["amplifier_limit"] = _positive(get("rig", "amplifier_limit", "V"), src, "rig.amplifier_limit", "a voltage")
        values["motor_torque_constant"] = _positive(get("rig", "motor_torque_constant", "N*m/A"), src, "rig.motor_torque_constant", "a constant")
        values["motor_resistance"] = _positive(get("rig", "motor_resistance", "ohm"), src, "rig.motor_resistance", "a resistance")
    values["assembly"] = get("modes", "assembly", "1", kind="sign")
    values["working"] = get("modes", "working", "1", kind="signs")
    _check_closable(values, src)
    return Parameters(sources=sources, **values)


def _real(value, src, where) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DescriptionError(src, where, f"must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise DescriptionError(src, where, f"must be finite, got {value}")
    return value


def _sign(value, src, where) -> int:
    if isinstance(value, bool) or value not in (1, -1):
        raise DescriptionError(src, where, f"must be +1 or -1, got {value!r}")
    return int(value)


def _whole(value: float, src, where, lo, hi) -> int:
    if value != int(value) or not lo <= value <= hi:
        raise DescriptionError(src, where, f"must be a whole number in [{lo}, {hi}], got {value}")
    return int(value)


def _positive(value: float, src, where, what) -> float:
    if not value > 0.0:
        raise DescriptionError(src, where, f"must be {what} > 0, got {value}")
    return value


def _nonnegative(value: float, src, where, what) -> float:
    if not value >= 0.0:
        raise DescriptionError(src, where, f"must be {what} >= 0, got {value}")
    return value


def _gravity_pair(gravity, src, where) -> tuple[float, float]:
    try:
        gx, gy = gravity
    except (TypeError, ValueError):
        raise DescriptionError(src, where, f"must be a pair (gx, gy) in m/s^2, got {gravity!r}") from None
    return _real(gx, src, where), _real(gy, src, where)


def _check_closable(v: Mapping[str, float], src: str) -> None:
    """Refuse a geometry whose two chains can never meet, for any active angles.

    The elbows run on circles (centre a_i1 on the x axis, radius a_i2); their distance
    ranges over [d_min, d_max], and the distal links can bridge any distance in
    [|a13 - a23|, a13 + a23]. The loop closes somewhere iff the two intervals meet.
    """
    centres = abs(v["a21"] - v["a11"])
    r1, r2 = v["a12"], v["a22"]
    d_max = centres + r1 + r2
    d_min = max(0.0, centres - r1 - r2, abs(r1 - r2) - centres)
    lo, hi = abs(v["a13"] - v["a23"]), v["a13"] + v["a23"]
    if d_max < lo or d_min > hi:
        raise DescriptionError(
            src,
            "geometry",
            f"the loop can never close: the elbows are {d_min:.6g} to {d_max:.6g} m apart, "
            f"the distal links a13, a23 bridge only {lo:.6g} to {hi:.6g} m",
        )
