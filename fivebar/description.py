"""Robot description files: TOML in, a validated, immutable :class:`Parameters` out.

The loader is light (tomllib + dataclasses + math) so that both the runtime and the
derivation can import it; it never imports SymPy or NumPy. Every field is
``{ value = ..., unit = "...", source = "..." }``; the unit must be the SI unit the field
is defined in (no silent conversion of millimetres), and the source says where the number
comes from (a source starting with "assumed" marks an assumed value).

What is refused, always as a :class:`~fivebar.errors.DescriptionError` naming the
file and the field (``<file>: <field>: <what is wrong and what is allowed>``):

- file problems: no such file, a directory or other non-regular file, unreadable
  (permissions), larger than 1 MiB, empty, a byte-order mark, UTF-16/UTF-32 or other
  non-UTF-8 bytes, NUL bytes, not TOML;
- unknown sections and keys (a typo such as ``[Rig]`` or ``inertiaa`` would otherwise
  silently drop the user's number): the message names the closest valid one;
- a missing field, a wrong type, a unit other than the SI one, an empty source;
- a magnitude outside the physically plausible range of :data:`RANGES` (inclusive):

  ==========================  ==================  ==============================
  field                       allowed             unit
  ==========================  ==================  ==============================
  geometry.a12 a13 a22 a23    1e-4 .. 10          m (0.1 mm .. 10 m)
  geometry.a11 a21            -10 .. 10           m
  geometry.tool_offset        0 .. 10             m
  links.*.mass                1e-6 .. 1e3         kg (1 mg .. 1 t)
  links.*.com                 0 .. the link       m
  links.*.inertia             1e-18 .. 1e4        kg*m^2
  gravity.vector              |g| <= 100          m/s^2 (about 10 g)
  drive.gear_ratio            1e-2 .. 1e4         1
  drive.torque_to_voltage     1e-3 .. 1e5         V/(N*m)
  drive.motor_nominal_torque  1e-6 .. 1e3         N*m
  rig.sample_rate             1 .. 1e5            Hz
  rig.dac_range               0.1 .. 100          V
  rig.dac_bits                whole, 1 .. 24      1
  rig.counts_per_rev          whole, 4 .. 2^24    1
  rig.calibration_pose        -2 pi .. 2 pi each  rad (and see below)
  rig.rotor_inertia           0 .. 1              kg*m^2
  rig.viscous                 0 .. 100 each       N*m*s/rad
  rig.coulomb                 0 .. 100 each       N*m
  rig.stiction                coulomb .. 100      N*m (breakaway >= Coulomb)
  rig.amplifier_gain          1e-2 .. 1e3         1
  rig.amplifier_limit         0.1 .. 1e3          V
  rig.motor_torque_constant   1e-5 .. 10          N*m/A
  rig.motor_resistance        1e-3 .. 1e4         ohm
  limits.psi11 psi21          lo < hi, each in -2 pi .. 2 pi   rad
  control.derivative_cutoff   1e-2 .. 1e6         Hz (optional; default 200)
  control.velocity_cutoff     1e-2 .. 1e6         Hz (optional; default 50)
  ==========================  ==================  ==============================

- a geometry whose loop can never close, for any active angles;
- a calibration pose (``rig.calibration_pose``, or the default (150 deg, 30 deg) when the
  description has no ``[rig]``) at which the loop does not close in the description's
  assembly mode, or closes within :data:`CALIBRATION_SINGULAR_MARGIN` of the parallel
  singularity, or lies outside ``[limits]``.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import os
import stat
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, Mapping

from .contract import PARAMETER_ORDER
from .errors import DescriptionError

__all__ = ["Parameters", "load_description", "parse_description", "default_description_path", "PARAMETER_ORDER",
           "RANGES", "CALIBRATION_SINGULAR_MARGIN", "closure_point", "MAX_FILE_BYTES", "DEFAULT_DERIVATIVE_CUTOFF",
           "DEFAULT_VELOCITY_CUTOFF"]


_LINKS = ("12", "13", "22", "23")
_TWO_PI = 2.0 * math.pi

#: The controllers' filters when the description has no [control] (Hz): the PID's derivative
#: (eq 6.7) and the encoder-rate estimate of the model-based controllers.
DEFAULT_DERIVATIVE_CUTOFF = 200.0
DEFAULT_VELOCITY_CUTOFF = 50.0

#: A description file larger than this is refused unread (it is not a description).
MAX_FILE_BYTES = 1 << 20

#: The calibration pose must close the loop with |sin(angle between links 13 and 23)| at
#: least this (about 2.9 degrees from alignment): every rig run starts there.
CALIBRATION_SINGULAR_MARGIN = 0.05

#: Allowed (inclusive) ranges of each kind of number, SI: (lo, hi, unit, what).
RANGES = {
    "length": (1e-4, 10.0, "m", "a link length"),
    "base": (-10.0, 10.0, "m", "a base joint position"),
    "tool_offset": (0.0, 10.0, "m", "a tool offset"),
    "mass": (1e-6, 1e3, "kg", "a link mass"),
    "inertia": (1e-18, 1e4, "kg*m^2", "an inertia"),
    "gravity": (0.0, 100.0, "m/s^2", "the magnitude of gravity"),
    "gear_ratio": (1e-2, 1e4, "1", "a gear ratio"),
    "torque_to_voltage": (1e-3, 1e5, "V/(N*m)", "a torque-to-voltage constant"),
    "motor_nominal_torque": (1e-6, 1e3, "N*m", "a nominal motor torque"),
    "sample_rate": (1.0, 1e5, "Hz", "a sample rate"),
    "dac_range": (0.1, 100.0, "V", "a DAC range"),
    "dac_bits": (1, 24, "1", "a DAC resolution in bits"),
    "counts_per_rev": (4, 2**24, "1", "an encoder resolution"),
    "angle": (-_TWO_PI, _TWO_PI, "rad", "an angle"),
    "rotor_inertia": (0.0, 1.0, "kg*m^2", "a rotor inertia"),
    "viscous": (0.0, 100.0, "N*m*s/rad", "a viscous friction coefficient"),
    "coulomb": (0.0, 100.0, "N*m", "a Coulomb friction torque"),
    "stiction": (0.0, 100.0, "N*m", "a breakaway torque"),
    "amplifier_gain": (1e-2, 1e3, "1", "an amplifier gain"),
    "amplifier_limit": (0.1, 1e3, "V", "an amplifier output limit"),
    "motor_torque_constant": (1e-5, 10.0, "N*m/A", "a motor torque constant"),
    "motor_resistance": (1e-3, 1e4, "ohm", "a motor resistance"),
    "cutoff": (1e-2, 1e6, "Hz", "a filter cut-off"),
}

# Every section and key a description may hold: section -> key -> unit.
_LINK_KEYS = {"mass": "kg", "com": "m", "inertia": "kg*m^2"}
_SCHEMA: dict[str, dict[str, Any]] = {
    "geometry": {"a11": "m", "a21": "m", "a12": "m", "a13": "m", "a22": "m", "a23": "m", "tool_offset": "m"},
    "links": {link: _LINK_KEYS for link in _LINKS},
    "gravity": {"vector": "m/s^2"},
    "drive": {"gear_ratio": "1", "torque_to_voltage": "V/(N*m)", "motor_nominal_torque": "N*m"},
    "modes": {"assembly": "1", "working": "1"},
    "rig": {"sample_rate": "Hz", "dac_range": "V", "dac_bits": "1", "counts_per_rev": "1",
            "calibration_pose": "rad", "rotor_inertia": "kg*m^2", "viscous": "N*m*s/rad", "coulomb": "N*m",
            "stiction": "N*m", "amplifier_gain": "1", "amplifier_limit": "V", "motor_torque_constant": "N*m/A",
            "motor_resistance": "ohm"},
    "limits": {"psi11": "rad", "psi21": "rad"},
    "control": {"derivative_cutoff": "Hz", "velocity_cutoff": "Hz"},
}
_TOP_LEVEL = ("schema", "name", *_SCHEMA)
_ENTRY_KEYS = ("value", "unit", "source")


@dataclass(frozen=True)
class Parameters:
    """Validated physical description of a five-bar robot, SI units throughout.

    Lengths in m, masses in kg, inertias (about each link's centre of mass) in kg*m^2,
    gravity in m/s^2 in the base frame, angles in rad. ``sources`` maps each field
    ("section.key") to where its number comes from. ``joint_limits`` is
    ((lo11, hi11), (lo21, hi21)) in rad for the active joints psi11, psi21, or None when
    the description has no ``[limits]`` table.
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
    joint_limits: tuple[tuple[float, float], tuple[float, float]] | None = None
    derivative_cutoff: float = DEFAULT_DERIVATIVE_CUTOFF
    velocity_cutoff: float = DEFAULT_VELOCITY_CUTOFF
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


# --- reading the file --------------------------------------------------------------------

def load_description(path=None) -> Parameters:
    """Read and validate a robot description file.

    Parameters
    ----------
    path : str or os.PathLike, optional
        TOML file (UTF-8, no byte-order mark); the embedded Quanser 2-DOF description
        when omitted.

    Raises
    ------
    DescriptionError
        ``<file>: <field>: <message>`` naming what is wrong and what is allowed: a file
        that cannot be read as UTF-8 TOML, an unknown section or key (with the closest
        valid one), a missing field, a wrong type or unit, a magnitude outside
        :data:`RANGES`, a geometry whose loop can never close, or a calibration pose that
        does not close the loop clear of the parallel singularity.
    """
    if path is None:
        path = default_description_path()
    elif not isinstance(path, (str, os.PathLike)):
        raise DescriptionError(repr(path), "<file>", f"a description path must be a str or a path, got {type(path).__name__}")
    path = Path(path)
    src = str(path)
    text = _read_text(path, src)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DescriptionError(src, "<file>", f"not valid TOML: {exc}") from None
    return parse_description(data, src)


def _read_text(path: Path, src: str) -> str:
    """The file's text, or a DescriptionError saying why it is not a UTF-8 text file."""
    try:
        info = path.stat()
    except FileNotFoundError:
        raise DescriptionError(src, "<file>", "no such file") from None
    except PermissionError:
        raise DescriptionError(src, "<file>", "cannot be read: permission denied (on a folder of its path)") from None
    except OSError as exc:
        raise DescriptionError(src, "<file>", f"cannot be read: {exc.strerror or exc}") from None
    if stat.S_ISDIR(info.st_mode):
        raise DescriptionError(src, "<file>", "is a directory, not a description file (give the .toml file in it)")
    if not stat.S_ISREG(info.st_mode):
        raise DescriptionError(src, "<file>", "is not a regular file (a device, pipe or socket); give a .toml file")
    if info.st_size > MAX_FILE_BYTES:
        raise DescriptionError(src, "<file>", f"is {info.st_size} bytes; a description is at most {MAX_FILE_BYTES} bytes")
    try:
        with open(path, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except PermissionError:
        raise DescriptionError(src, "<file>", "cannot be read: permission denied") from None
    except OSError as exc:
        raise DescriptionError(src, "<file>", f"cannot be read: {exc.strerror or exc}") from None
    for bom, name in ((b"\x00\x00\xfe\xff", "UTF-32"), (b"\xff\xfe\x00\x00", "UTF-32"),
                      (b"\xef\xbb\xbf", "UTF-8 with a byte-order mark"), (b"\xff\xfe", "UTF-16"), (b"\xfe\xff", "UTF-16")):
        if raw.startswith(bom):
            raise DescriptionError(src, "<file>", f"is encoded as {name}; save it as UTF-8 without a byte-order mark")
    if not raw.strip():
        raise DescriptionError(src, "<file>", "is empty; a description needs schema = 1, name and the tables of robots/quanser_2dof.toml")
    if b"\x00" in raw:
        line = raw.count(b"\n", 0, raw.index(b"\x00")) + 1
        raise DescriptionError(src, "<file>", f"contains NUL bytes (line {line}): a binary or UTF-16 file, not UTF-8 TOML text")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        column = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise DescriptionError(src, "<file>", f"is not UTF-8 text: byte 0x{raw[exc.start]:02x} at line {line}, column {column} "
                                              "(save it as UTF-8)") from None


# --- validating the content --------------------------------------------------------------

def _closest(word: str, valid) -> str:
    """' did you mean `x`?' for the closest valid name (case first, then difflib), plus the list."""
    valid = list(valid)
    word = str(word)
    match = [v for v in valid if v.lower() == word.lower()]
    # A prefix ("gear" for gear_ratio) before difflib's similarity ("inertiaa" for inertia).
    match = match or [v for v in valid if len(word) >= 3 and (v.startswith(word) or word.startswith(v))]
    match = match or difflib.get_close_matches(word, valid, n=1, cutoff=0.5)
    hint = f"; did you mean `{match[0]}`?" if match else ""
    return f"{hint} (valid: {', '.join(valid)})"


def _check_known(data: Mapping[str, Any], src: str) -> None:
    """Refuse every section or key the schema does not know, naming the closest valid one."""
    for key in data:
        if key not in _TOP_LEVEL:
            what = "section" if isinstance(data[key], Mapping) else "key"
            raise DescriptionError(src, str(key), f"unknown top-level {what}{_closest(key, _TOP_LEVEL)}")
    for section, keys in _SCHEMA.items():
        node = data.get(section)
        if node is None:
            continue
        if not isinstance(node, Mapping):
            raise DescriptionError(src, section, f"must be a table [{section}], got {node!r}")
        for key, entry in node.items():
            where = f"{section}.{key}"
            if key not in keys:
                raise DescriptionError(src, where, f"unknown key in [{section}]{_closest(key, keys)}")
            sub = keys[key]
            if isinstance(sub, Mapping):  # [links.NN]: a table of fields
                if not isinstance(entry, Mapping):
                    raise DescriptionError(src, where, f"must be a table [{where}], got {entry!r}")
                for k, e in entry.items():
                    if k not in sub:
                        raise DescriptionError(src, f"{where}.{k}", f"unknown key in [{where}]{_closest(k, sub)}")
                    _check_entry_keys(e, src, f"{where}.{k}")
            else:
                _check_entry_keys(entry, src, where)


def _check_entry_keys(entry, src, where) -> None:
    if isinstance(entry, Mapping):
        for k in entry:
            if k not in _ENTRY_KEYS:
                raise DescriptionError(src, where, f"unknown key `{k}` in the field{_closest(k, _ENTRY_KEYS)}")


def parse_description(data: Mapping[str, Any], src: str = "<description>") -> Parameters:
    """Validate an already parsed description (the dict tomllib returns)."""
    if not isinstance(data, Mapping):
        raise DescriptionError(src, "<file>", f"must be a table of sections, got {type(data).__name__}")
    _check_known(data, src)
    if "schema" not in data:
        raise DescriptionError(src, "schema", "missing (expected schema = 1 as the first line)")
    if isinstance(data["schema"], bool) or data["schema"] != 1:
        raise DescriptionError(src, "schema", f"must be 1, got {data.get('schema')!r}")
    name = data.get("name")
    if not isinstance(name, str) or not name.strip():
        raise DescriptionError(src, "name", f"must be a non-empty string, got {name!r}")
    sources: dict[str, str] = {}
    values: dict[str, Any] = {"name": name, "source_path": src}

    def get(section: str, key: str, kind="real", optional=False):
        where = f"{section}.{key}"
        node: Any = data
        for part in section.split("."):
            node = node.get(part) if isinstance(node, Mapping) else None
            if node is None:
                if optional:
                    return None
                raise DescriptionError(src, section, f"missing section [{section}]")
        unit = _unit(section, key)
        template = f"{{ value = ..., unit = \"{unit}\", source = \"...\" }}"
        entry = node.get(key)
        if entry is None:
            if optional:
                return None
            raise DescriptionError(src, where, f"missing field (expected {key} = {template})")
        if not isinstance(entry, Mapping) or "value" not in entry:
            raise DescriptionError(src, where, f"must be a table {template}, got {entry!r}")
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
        values[key] = _ranged(get("geometry", key), src, f"geometry.{key}", "base")
    for key in ("a12", "a13", "a22", "a23"):
        values[key] = _ranged(get("geometry", key), src, f"geometry.{key}", "length")
    values["b"] = _ranged(get("geometry", "tool_offset"), src, "geometry.tool_offset", "tool_offset")
    for link in _LINKS:
        sec = f"links.{link}"
        m = _ranged(get(sec, "mass"), src, f"{sec}.mass", "mass")
        c = get(sec, "com")
        length = values[f"a{link}"]
        if not (0.0 <= c <= length):
            raise DescriptionError(src, f"{sec}.com", f"must lie on the link, 0 <= com <= a{link} = {length} m, got {c}")
        inertia = get(sec, "inertia", optional=True)
        if inertia is None:
            inertia = m * length**2 / 12.0  # uniform rod, as eqs 5.34/5.35 assume
            sources[f"{sec}.inertia"] = f"uniform rod of length a{link}: m*a^2/12"
        inertia = _ranged(inertia, src, f"{sec}.inertia", "inertia")
        values[f"m{link}"] = m
        values[f"a{link}g"] = c
        values[f"I{link}"] = inertia
    values["gx"], values["gy"] = _gravity_pair(get("gravity", "vector", kind="pair"), src, "gravity.vector")
    for key in ("gear_ratio", "torque_to_voltage", "motor_nominal_torque"):
        values[key] = _ranged(get("drive", key), src, f"drive.{key}", key)
    if "rig" in data:
        for key in ("sample_rate", "dac_range", "rotor_inertia", "amplifier_gain", "amplifier_limit",
                    "motor_torque_constant", "motor_resistance"):
            values[key] = _ranged(get("rig", key), src, f"rig.{key}", key)
        values["dac_bits"] = _whole(get("rig", "dac_bits"), src, "rig.dac_bits", "dac_bits")
        values["counts_per_rev"] = _whole(get("rig", "counts_per_rev"), src, "rig.counts_per_rev", "counts_per_rev")
        values["calibration_pose"] = tuple(_ranged(v, src, "rig.calibration_pose", "angle")
                                           for v in get("rig", "calibration_pose", kind="pair"))
        for key in ("viscous", "coulomb", "stiction"):
            values[key] = tuple(_ranged(v, src, f"rig.{key}", key) for v in get("rig", key, kind="pair"))
        for joint, c, s in zip(("psi11", "psi21"), values["coulomb"], values["stiction"]):
            if s < c:
                raise DescriptionError(src, "rig.stiction",
                                       f"the breakaway torque of joint {joint} ({s:g} N*m) is below its Coulomb torque "
                                       f"rig.coulomb = {c:g} N*m; breakaway must be >= Coulomb (give stiction = coulomb "
                                       "for no extra breakaway)")
    values["assembly"] = get("modes", "assembly", kind="sign")
    values["working"] = get("modes", "working", kind="signs")
    if "limits" in data:
        values["joint_limits"] = tuple(_limit_pair(get("limits", j, kind="pair"), src, f"limits.{j}")
                                       for j in ("psi11", "psi21"))
    _check_closable(values, src)
    for key in ("derivative_cutoff", "velocity_cutoff"):
        cutoff = get("control", key, optional=True)
        if cutoff is not None:
            values[key] = _ranged(cutoff, src, f"control.{key}", "cutoff")
    _check_calibration_pose(values, src, given="rig" in data)
    return Parameters(sources=sources, **values)


def _unit(section: str, key: str) -> str:
    node: Any = _SCHEMA
    for part in section.split("."):
        node = node[part]
    return node[key]


def _real(value, src, where) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise DescriptionError(src, where, f"must be a number, got {value!r}")
    try:
        value = float(value)
    except OverflowError:  # an integer beyond the float range
        raise DescriptionError(src, where, f"must be finite, got an integer of {len(str(abs(value)))} digits") from None
    if not math.isfinite(value):
        raise DescriptionError(src, where, f"must be finite, got {value}")
    return value


def _sign(value, src, where) -> int:
    if isinstance(value, bool) or value not in (1, -1):
        raise DescriptionError(src, where, f"must be +1 or -1, got {value!r}")
    return int(value)


def _ranged(value: float, src, where, kind: str) -> float:
    lo, hi, unit, what = RANGES[kind]
    if not lo <= value <= hi:
        raise DescriptionError(src, where, f"must be {what} in [{lo:g}, {hi:g}] {unit}, got {value:g}")
    return value


def _whole(value: float, src, where, kind: str) -> int:
    lo, hi, _, what = RANGES[kind]
    if value != int(value) or not lo <= value <= hi:
        raise DescriptionError(src, where, f"must be a whole number in [{lo}, {hi}] ({what}), got {value:g}")
    return int(value)


def _limit_pair(pair, src, where) -> tuple[float, float]:
    lo, hi = (_ranged(v, src, where, "angle") for v in pair)
    if not lo < hi:
        raise DescriptionError(src, where, f"must be [lo, hi] with lo < hi (rad), got [{lo:g}, {hi:g}]")
    return (lo, hi)


def _gravity_pair(gravity, src, where) -> tuple[float, float]:
    try:
        gx, gy = gravity
    except (TypeError, ValueError):
        raise DescriptionError(src, where, f"must be a pair (gx, gy) in m/s^2, got {gravity!r}") from None
    gx, gy = _real(gx, src, where), _real(gy, src, where)
    lo, hi, unit, _ = RANGES["gravity"]
    if not math.hypot(gx, gy) <= hi:
        raise DescriptionError(src, where, f"|g| = {math.hypot(gx, gy):g} {unit} is not plausible: allowed |g| <= {hi:g} {unit} "
                                           "(Earth: 9.81)")
    return gx, gy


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


def closure_point(v, psi11: float, psi21: float, assembly: int | None = None):
    """The closure point of the loop at active angles (psi11, psi21), plain math.

    The elbows are E1 = (a11 + a12 cos psi11, a12 sin psi11) and E2 likewise; the closure
    point is where the circles of radius a13 about E1 and a23 about E2 meet, on the left
    of the line E1 -> E2 for assembly +1 (eq 4.11's two solutions).

    Parameters
    ----------
    v : Parameters or mapping with a11, a12, a13, a21, a22, a23 (m) and assembly
    psi11, psi21 : float
        Active angles (rad).
    assembly : +1 or -1, optional
        The description's when omitted.

    Returns
    -------
    (x, y, sin_angle) or None
        The closure point (m) and sin of the angle from link 13 to link 23 (its absolute
        value is the parallel-singularity measure the Robot uses); None when the circles do
        not meet (the loop does not close there).
    """
    get = v.__getitem__ if isinstance(v, Mapping) else lambda k: getattr(v, k)
    s = get("assembly") if assembly is None else assembly
    a13, a23 = get("a13"), get("a23")
    e1 = (get("a11") + get("a12") * math.cos(psi11), get("a12") * math.sin(psi11))
    e2 = (get("a21") + get("a22") * math.cos(psi21), get("a22") * math.sin(psi21))
    dx, dy = e2[0] - e1[0], e2[1] - e1[1]
    d = math.hypot(dx, dy)
    if d == 0.0 or d > a13 + a23 or d < abs(a13 - a23):
        return None
    along = (a13**2 - a23**2 + d**2) / (2.0 * d)
    h = math.sqrt(max(a13**2 - along**2, 0.0))
    ux, uy = dx / d, dy / d
    x = e1[0] + along * ux - s * h * uy
    y = e1[1] + along * uy + s * h * ux
    # sin of the angle between (P - E1)/a13 and (P - E2)/a23: the cross product.
    sin_angle = ((x - e1[0]) * (y - e2[1]) - (y - e1[1]) * (x - e2[0])) / (a13 * a23)
    return x, y, sin_angle


def _check_calibration_pose(v: Mapping[str, Any], src: str, given: bool) -> None:
    """The calibration pose closes the loop in the assembly mode, clear of the singularity."""
    psi11, psi21 = v.get("calibration_pose", Parameters.calibration_pose)
    where = "rig.calibration_pose"
    pose = f"({math.degrees(psi11):.6g} deg, {math.degrees(psi21):.6g} deg)"
    fix = "" if given else " (the default, used when the description has no [rig]: give [rig] with a calibration_pose)"
    closed = closure_point(v, psi11, psi21)
    if closed is None:
        raise DescriptionError(src, where, f"the loop does not close at {pose}{fix}: choose active angles inside the workspace")
    if abs(closed[2]) < CALIBRATION_SINGULAR_MARGIN:
        raise DescriptionError(src, where, f"{pose} is within {CALIBRATION_SINGULAR_MARGIN:g} of the parallel singularity "
                                           f"(|sin(angle between links 13 and 23)| = {abs(closed[2]):.3g}){fix}: "
                                           "choose a pose with the distal links clearly apart")
    limits = v.get("joint_limits")
    if limits:
        for joint, angle, (lo, hi) in zip(("psi11", "psi21"), (psi11, psi21), limits):
            if not lo <= angle <= hi:
                raise DescriptionError(src, where, f"{joint} = {angle:.6g} rad is outside limits.{joint} = "
                                                   f"[{lo:.6g}, {hi:.6g}] rad{fix}")
