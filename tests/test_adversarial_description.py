"""Description files under misuse: every problem a DescriptionError naming file and field.

Each case asserts the error type, that the message starts with ``<file>: <field>:`` and a
fragment saying what is allowed. File-level cases go through real files on disk.
"""
import copy
import math
import os
import re
import tomllib

import numpy as np
import pytest

from fivebar.runtime import description
from fivebar.runtime.description import (CALIBRATION_SINGULAR_MARGIN, closure_point, default_description_path,
                                         load_description, parse_description)
from fivebar.runtime.errors import DescriptionError

DEFAULT_TEXT = default_description_path().read_text(encoding="utf-8")


def _data():
    return tomllib.loads(DEFAULT_TEXT)


def _expect(call, src, field, fragment):
    """call() raises a DescriptionError whose message is '<src>: <field>: ...fragment...'."""
    with pytest.raises(DescriptionError) as info:
        call()
    exc = info.value
    text = str(exc)
    assert exc.source == str(src) and exc.field == field, text
    assert text.startswith(f"{src}: {field}: "), text
    assert re.search(fragment, text), f"{fragment!r} not in {text!r}"
    return exc


def _write(tmp_path, content, name="robot.toml"):
    path = tmp_path / name
    if isinstance(content, str):
        path.write_text(content, encoding="utf-8")
    else:
        path.write_bytes(content)
    return path


# --- file problems -------------------------------------------------------------------------

def test_missing_file(tmp_path):
    path = tmp_path / "missing.toml"
    _expect(lambda: load_description(path), path, "<file>", "no such file")


def test_dangling_symlink(tmp_path):
    path = tmp_path / "link.toml"
    path.symlink_to(tmp_path / "gone.toml")
    _expect(lambda: load_description(path), path, "<file>", "no such file")


def test_symlink_loop(tmp_path):
    path = tmp_path / "loop.toml"
    path.symlink_to(path)
    _expect(lambda: load_description(path), path, "<file>", "cannot be read: .*symbolic links")


def test_directory(tmp_path):
    _expect(lambda: load_description(tmp_path), tmp_path, "<file>", "is a directory, not a description file")


def test_empty_string_path_is_the_current_directory():
    _expect(lambda: load_description(""), ".", "<file>", "is a directory")


def test_parent_is_a_file(tmp_path):
    parent = _write(tmp_path, DEFAULT_TEXT)
    path = parent / "x.toml"
    _expect(lambda: load_description(path), path, "<file>", "cannot be read: Not a directory")


def test_fifo_is_refused_unread(tmp_path):
    path = tmp_path / "pipe.toml"
    os.mkfifo(path)
    _expect(lambda: load_description(path), path, "<file>", "is not a regular file")


def test_device_is_refused():
    _expect(lambda: load_description("/dev/zero"), "/dev/zero", "<file>", "is not a regular file")


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file: run the tests as a normal user to check unreadable files")
def test_unreadable_file(tmp_path):
    path = _write(tmp_path, DEFAULT_TEXT)
    path.chmod(0)
    _expect(lambda: load_description(path), path, "<file>", "permission denied")


def test_permission_denied_on_open(tmp_path, monkeypatch):
    # Works as root too: the open itself fails as it would for another user's 0600 file.
    path = _write(tmp_path, DEFAULT_TEXT)

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(description, "open", refuse, raising=False)
    _expect(lambda: load_description(path), path, "<file>", "cannot be read: permission denied")


def test_io_error_on_read(tmp_path, monkeypatch):
    path = _write(tmp_path, DEFAULT_TEXT)

    def broken(*args, **kwargs):
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(description, "open", broken, raising=False)
    _expect(lambda: load_description(path), path, "<file>", "cannot be read: Input/output error")


def test_path_of_wrong_type():
    _expect(lambda: load_description(123), "123", "<file>", "must be a str or a path, got int")


def test_too_large(tmp_path):
    path = _write(tmp_path, DEFAULT_TEXT + "#" * (description.MAX_FILE_BYTES + 1))
    _expect(lambda: load_description(path), path, "<file>", r"a description is at most 1048576 bytes")


def test_empty_file(tmp_path):
    path = _write(tmp_path, b"")
    _expect(lambda: load_description(path), path, "<file>", "is empty")


def test_whitespace_only_file(tmp_path):
    path = _write(tmp_path, "\n   \n\t\n")
    _expect(lambda: load_description(path), path, "<file>", "is empty")


def test_utf16_with_bom(tmp_path):
    path = _write(tmp_path, DEFAULT_TEXT.encode("utf-16"))
    _expect(lambda: load_description(path), path, "<file>", "encoded as UTF-16; save it as UTF-8")


def test_utf16_big_endian_with_bom(tmp_path):
    path = _write(tmp_path, b"\xfe\xff" + DEFAULT_TEXT.encode("utf-16-be"))
    _expect(lambda: load_description(path), path, "<file>", "encoded as UTF-16")


def test_utf16_without_bom(tmp_path):
    path = _write(tmp_path, DEFAULT_TEXT.encode("utf-16-le"))
    _expect(lambda: load_description(path), path, "<file>", "NUL bytes .*not UTF-8 TOML text")


def test_utf32(tmp_path):
    path = _write(tmp_path, DEFAULT_TEXT.encode("utf-32"))
    _expect(lambda: load_description(path), path, "<file>", "encoded as UTF-32")


def test_utf8_bom(tmp_path):
    path = _write(tmp_path, b"\xef\xbb\xbf" + DEFAULT_TEXT.encode("utf-8"))
    _expect(lambda: load_description(path), path, "<file>", "UTF-8 with a byte-order mark; save it as UTF-8 without")


def test_latin1_byte_names_line_and_column(tmp_path):
    text = DEFAULT_TEXT.replace("# Quanser 2-DOF", "# Quanser 2-DOF (Ch\u00e9telat)", 1)
    path = _write(tmp_path, text.encode("latin-1"))
    _expect(lambda: load_description(path), path, "<file>", r"not UTF-8 text: byte 0xe9 at line 1, column 20")


def test_binary_garbage(tmp_path):
    path = _write(tmp_path, bytes(range(256)) * 4)
    _expect(lambda: load_description(path), path, "<file>", "NUL bytes")


def test_high_bytes_without_nul(tmp_path):
    path = _write(tmp_path, bytes(range(0x80, 0x100)) * 4)
    _expect(lambda: load_description(path), path, "<file>", "not UTF-8 text: byte 0x80 at line 1, column 1")


def test_gzip_of_the_description(tmp_path):
    import gzip
    path = _write(tmp_path, gzip.compress(DEFAULT_TEXT.encode()), "robot.toml.gz")
    _expect(lambda: load_description(path), path, "<file>", "NUL bytes|not UTF-8 text")


def test_not_toml(tmp_path):
    path = _write(tmp_path, "schema = 1\nname = = 2\n")
    _expect(lambda: load_description(path), path, "<file>", r"not valid TOML: .*\(at line 2, column 8\)")


def test_json_is_not_toml(tmp_path):
    path = _write(tmp_path, '{"schema": 1, "name": "x"}')
    _expect(lambda: load_description(path), path, "<file>", "not valid TOML")


def test_duplicate_key(tmp_path):
    path = _write(tmp_path, 'schema = 1\n' + DEFAULT_TEXT)
    _expect(lambda: load_description(path), path, "<file>", "not valid TOML")


def test_python_source_is_not_a_description(tmp_path):
    path = _write(tmp_path, description.__doc__ and "import math\nprint(math.pi)\n", "robot.py")
    _expect(lambda: load_description(path), path, "<file>", "not valid TOML")


# --- unknown sections and keys: refused, naming the closest valid one ----------------------

def _edit(text_from, text_to, count=1):
    assert text_from in DEFAULT_TEXT
    return DEFAULT_TEXT.replace(text_from, text_to, count)


@pytest.mark.parametrize("old, new, field, fragment", [
    ("[rig]", "[Rig]", "Rig", r"unknown top-level section; did you mean `rig`\?"),
    ("[gravity]", "[gravitty]", "gravitty", r"did you mean `gravity`\?"),
    ("[drive]", "[drives]", "drives", r"did you mean `drive`\?"),
    ("schema = 1", "shema = 1\nschema = 1", "shema", r"unknown top-level key; did you mean `schema`\?"),
    ("[modes]", "[limit]\n[modes]", "limit", r"did you mean `limits`\?"),
    ("[links.13]", "[links.14]", "links.14", r"unknown key in \[links\]; did you mean `13`\?"),
    ('mass = { value = 0.04483', 'masse = { value = 0.04483', "links.13.masse", r"did you mean `mass`\?"),
    ("a23 = {", "a32 = {", "geometry.a32", r"unknown key in \[geometry\]; did you mean `a\d\d`\?"),
    ("tool_offset = {", "tooloffset = {", "geometry.tooloffset", r"did you mean `tool_offset`\?"),
    ("gear_ratio = {", "gear = {", "drive.gear", r"did you mean `gear_ratio`\?"),
    ("sample_rate = {", "samplerate = {", "rig.samplerate", r"did you mean `sample_rate`\?"),
    ("assembly = {", "assembley = {", "modes.assembly", None),  # a typo of a required key
    ("vector = {", "Vector = {", "gravity.Vector", r"did you mean `vector`\?"),
    ("stiction = {", "sticton = {", "rig.sticton", r"did you mean `stiction`\?"),
    ("rotor_inertia = {", "rotor_intertia = {", "rig.rotor_intertia", r"did you mean `rotor_inertia`\?"),
])
def test_unknown_name_is_refused_with_the_closest(tmp_path, old, new, field, fragment):
    path = _write(tmp_path, _edit(old, new))
    if fragment is None:  # assembley: both unknown (reported first) and the real key missing
        field, fragment = "modes.assembley", r"did you mean `assembly`\?"
    _expect(lambda: load_description(path), path, field, fragment)


def test_misspelled_optional_inertia_is_not_silently_dropped(tmp_path):
    text = _edit('com = { value = 0.05750, unit = "m", source = "Table 8 (a13g = 57.50 mm)" }',
                 'com = { value = 0.05750, unit = "m", source = "Table 8 (a13g = 57.50 mm)" }\n'
                 'inertiaa = { value = 1e-4, unit = "kg*m^2", source = "measured" }')
    path = _write(tmp_path, text)
    _expect(lambda: load_description(path), path, "links.13.inertiaa", r"did you mean `inertia`\?")


@pytest.mark.parametrize("key, closest", [("sorce", "source"), ("units", "unit"), ("val", "value"), ("comment", None)])
def test_unknown_key_inside_a_field(key, closest):
    data = _data()
    data["geometry"]["a13"][key] = "x"
    fragment = rf"unknown key `{key}` in the field" + (rf"; did you mean `{closest}`\?" if closest else r" \(valid: value, unit, source\)")
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", "geometry.a13", fragment)


def test_unknown_name_lists_the_valid_ones():
    data = _data()
    data["zzz"] = {}
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", "zzz", r"\(valid: schema, name, geometry, links")


@pytest.mark.parametrize("path, value, field, fragment", [
    ("geometry", 5, "geometry", r"must be a table \[geometry\], got 5"),
    ("links.13", 0.5, "links.13", r"must be a table \[links\.13\], got 0\.5"),
    ("geometry.a13", 0.125, "geometry.a13", r'must be a table \{ value = \.\.\., unit = "m"'),
])
def test_wrong_shapes(path, value, field, fragment):
    data = _data()
    node = data
    *parents, last = path.split(".")
    for k in parents:
        node = node[k]
    node[last] = value
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", field, fragment)


# --- absurd magnitudes: refused with the allowed range ------------------------------------

def _set_value(data, where, value):
    node = data
    for k in where.split("."):
        node = node[k]
    node["value"] = value


@pytest.mark.parametrize("where, value, field, fragment", [
    ("geometry.a13", 1e300, "geometry.a13", r"must be a link length in \[0\.0001, 10\] m, got 1e\+300"),
    ("geometry.a12", 1e-300, "geometry.a12", r"link length in \[0\.0001, 10\] m"),
    ("geometry.a22", 0.0, "geometry.a22", r"link length in \[0\.0001, 10\] m, got 0"),
    ("geometry.a11", -1e6, "geometry.a11", r"base joint position in \[-10, 10\] m"),
    ("geometry.tool_offset", 50.0, "geometry.tool_offset", r"tool offset in \[0, 10\] m"),
    ("links.12.mass", 1e-300, "links.12.mass", r"link mass in \[1e-06, 1000\] kg, got 1e-300"),
    ("links.23.mass", 1e9, "links.23.mass", r"link mass in \[1e-06, 1000\] kg"),
    ("links.13.com", -0.01, "links.13.com", r"must lie on the link, 0 <= com <= a13 = 0\.125 m"),
    ("drive.gear_ratio", 0.0, "drive.gear_ratio", r"gear ratio in \[0\.01, 10000\] 1"),
    ("drive.torque_to_voltage", 1e12, "drive.torque_to_voltage", r"in \[0\.001, 100000\] V/\(N\*m\)"),
    ("drive.motor_nominal_torque", -1.0, "drive.motor_nominal_torque", r"nominal motor torque in \[1e-06, 1000\] N\*m"),
    ("rig.sample_rate", 1e9, "rig.sample_rate", r"sample rate in \[1, 100000\] Hz"),
    ("rig.sample_rate", 1e-3, "rig.sample_rate", r"sample rate in \[1, 100000\] Hz, got 0\.001"),
    ("rig.dac_range", 1e6, "rig.dac_range", r"DAC range in \[0\.1, 100\] V"),
    ("rig.dac_bits", 64, "rig.dac_bits", r"whole number in \[1, 24\]"),
    ("rig.dac_bits", 11.5, "rig.dac_bits", r"whole number in \[1, 24\].*got 11\.5"),
    ("rig.counts_per_rev", 0, "rig.counts_per_rev", r"whole number in \[4, 16777216\]"),
    ("rig.counts_per_rev", 1e12, "rig.counts_per_rev", r"whole number in \[4, 16777216\]"),
    ("rig.rotor_inertia", 10.0, "rig.rotor_inertia", r"rotor inertia in \[0, 1\] kg\*m\^2"),
    ("rig.viscous", [-1.0, 0.0], "rig.viscous", r"viscous friction coefficient in \[0, 100\] N\*m\*s/rad, got -1"),
    ("rig.coulomb", [1e5, 0.0], "rig.coulomb", r"Coulomb friction torque in \[0, 100\] N\*m"),
    ("rig.amplifier_gain", 0.0, "rig.amplifier_gain", r"amplifier gain in \[0\.01, 1000\]"),
    ("rig.amplifier_limit", 1e9, "rig.amplifier_limit", r"amplifier output limit in \[0\.1, 1000\] V"),
    ("rig.motor_torque_constant", 100.0, "rig.motor_torque_constant", r"in \[1e-05, 10\] N\*m/A"),
    ("rig.motor_resistance", 0.0, "rig.motor_resistance", r"motor resistance in \[0\.001, 10000\] ohm"),
    ("rig.calibration_pose", [10.0, 0.5], "rig.calibration_pose", r"angle in \[-6\.28319, 6\.28319\] rad, got 10"),
    ("gravity.vector", [0.0, 1e6], "gravity.vector", r"\|g\| = 1e\+06 m/s\^2 is not plausible: allowed \|g\| <= 100"),
    ("gravity.vector", [80.0, -80.0], "gravity.vector", r"allowed \|g\| <= 100 m/s\^2"),
    ("geometry.a13", math.inf, "geometry.a13", r"must be finite, got inf"),
    ("geometry.a13", math.nan, "geometry.a13", r"must be finite, got nan"),
    ("gravity.vector", [0.0, math.nan], "gravity.vector", r"must be finite, got nan"),
    ("geometry.a13", 10**400, "geometry.a13", r"must be finite, got an integer of 401 digits"),
    ("geometry.a13", True, "geometry.a13", r"must be a number, got True"),
    ("geometry.a13", "0.125", "geometry.a13", r"must be a number, got '0\.125'"),
    ("rig.viscous", [0.1, 0.1, 0.1], "rig.viscous", r"must be a list of two numbers"),
    ("modes.working", [1, 0], "modes.working", r"must be \+1 or -1, got 0"),
    ("modes.assembly", True, "modes.assembly", r"must be \+1 or -1, got True"),
])
def test_absurd_values_are_refused_with_the_range(where, value, field, fragment):
    data = _data()
    _set_value(data, where, value)
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", field, fragment)


def test_explicit_inertia_out_of_range(tmp_path):
    for value, fragment in ((1e-300, "got 1e-300"), (1e20, "got 1e\\+20")):
        data = _data()
        data["links"]["12"]["inertia"] = {"value": value, "unit": "kg*m^2", "source": "x"}
        _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", "links.12.inertia",
                r"inertia in \[1e-18, 10000\] kg\*m\^2, " + fragment)


def test_inf_written_in_the_file(tmp_path):
    path = _write(tmp_path, _edit("a13 = { value = 0.125,", "a13 = { value = inf,"))
    _expect(lambda: load_description(path), path, "geometry.a13", "must be finite, got inf")


def test_huge_length_written_in_the_file(tmp_path):
    path = _write(tmp_path, _edit("a13 = { value = 0.125,", "a13 = { value = 1e300,"))
    _expect(lambda: load_description(path), path, "geometry.a13", r"link length in \[0\.0001, 10\] m, got 1e\+300")


def test_schema_and_name():
    for key, value, fragment in (("schema", 2, "must be 1, got 2"), ("schema", True, "must be 1, got True"),
                                 ("name", "", "must be a non-empty string"), ("name", 5, "must be a non-empty string, got 5")):
        data = _data()
        data[key] = value
        _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", key, fragment)
    data = _data()
    del data["schema"]
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", "schema", "missing")


# --- stiction below Coulomb: refused (it used to be raised silently) -----------------------

@pytest.mark.parametrize("joint, stiction", [("psi11", [0.5, 2.2]), ("psi21", [1.4, 1.0])])
def test_stiction_below_coulomb_is_refused(joint, stiction):
    data = _data()
    data["rig"]["stiction"]["value"] = stiction
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", "rig.stiction",
            rf"breakaway torque of joint {joint} .* is below its Coulomb torque rig\.coulomb")


def test_stiction_equal_to_coulomb_is_accepted():
    data = _data()
    data["rig"]["stiction"]["value"] = list(data["rig"]["coulomb"]["value"])
    p = parse_description(data, "ok.toml")
    assert p.stiction == p.coulomb == tuple(data["rig"]["coulomb"]["value"])


# --- the calibration pose, checked at load by name ----------------------------------------

def _elbows(p, q):
    return (np.array([p["a11"] + p["a12"] * np.cos(q[0]), p["a12"] * np.sin(q[0])]),
            np.array([p["a21"] + p["a22"] * np.cos(q[1]), p["a22"] * np.sin(q[1])]))


def _geometry():
    d = _data()["geometry"]
    return {k: d[k]["value"] for k in ("a11", "a12", "a13", "a21", "a22", "a23")}


def _pose_at_elbow_distance(target, psi11=2.8):
    """psi21 (rad) at which the elbows are `target` m apart (bisection in the test itself)."""
    g = _geometry()

    def dist(psi21):
        e1, e2 = _elbows(g, (psi11, psi21))
        return np.linalg.norm(e2 - e1) - target

    lo, hi = 0.0, math.pi  # the distance grows as psi21 opens away from chain 1 here
    assert dist(lo) * dist(hi) < 0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if dist(lo) * dist(mid) > 0 else (lo, mid)
    return psi11, 0.5 * (lo + hi)


def test_calibration_pose_outside_the_workspace():
    data = _data()
    data["rig"]["calibration_pose"]["value"] = [math.pi, 0.0]  # elbows folded outwards: too far apart
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", "rig.calibration_pose",
            r"the loop does not close at \(180 deg, 0 deg\): choose active angles inside the workspace")


def test_calibration_pose_at_the_parallel_singularity():
    g = _geometry()
    # Elbows a13 + a23 apart (less a hair): the distal links are stretched into one line.
    pose = _pose_at_elbow_distance(g["a13"] + g["a23"] - 1e-9)
    data = _data()
    data["rig"]["calibration_pose"]["value"] = list(pose)
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", "rig.calibration_pose",
            r"within 0\.05 of the parallel singularity \(\|sin\(angle between links 13 and 23\)\| = ")


def test_calibration_pose_clear_of_the_singularity_is_accepted():
    g = _geometry()
    # Elbow distance d with the distal links at 30 degrees: d^2 = a13^2 + a23^2 + 2 a13 a23 cos 30.
    d = math.sqrt(g["a13"] ** 2 + g["a23"] ** 2 + 2 * g["a13"] * g["a23"] * math.cos(math.radians(30)))
    pose = _pose_at_elbow_distance(d)
    data = _data()
    data["rig"]["calibration_pose"]["value"] = list(pose)
    p = parse_description(data, "ok.toml")
    assert p.calibration_pose == pose
    assert abs(closure_point(p, *pose)[2]) == pytest.approx(math.sin(math.radians(30)), rel=1e-9)


def test_default_calibration_pose_is_checked_without_rig():
    data = _data()
    del data["rig"]
    # Long proximal links: (150 deg, 30 deg) puts the elbows 0.57 m apart, beyond a13 + a23 = 0.24 m.
    data["geometry"]["a12"]["value"] = 0.3
    data["geometry"]["a22"]["value"] = 0.3
    data["links"]["12"]["com"]["value"] = 0.1
    data["links"]["22"]["com"]["value"] = 0.1
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", "rig.calibration_pose",
            r"does not close at \(150 deg, 30 deg\) \(the default, used when the description has no \[rig\]")


def test_closure_point_agrees_with_the_generated_kinematics():
    # Independent check of the plain-math closure point: the generated tool position lies on
    # the ray from elbow 11 through it, (a13 + b) from the elbow (eq 4.35).
    from fivebar.runtime import Robot
    robot = Robot.default(backend="numpy")
    p = robot.parameters
    rng = np.random.default_rng(7)
    checked = 0
    for q in rng.uniform([1.2, -0.2], [3.0, 1.8], (300, 2)):
        closed = closure_point(p, *q)
        tool = robot.tool_position(q, masked=True)
        if closed is None:
            assert np.ma.is_masked(tool)
            continue
        if np.ma.is_masked(tool):  # within singular_tol of the singularity
            assert abs(closed[2]) < 1e-3
            continue
        e1, _ = _elbows({"a11": p.a11, "a12": p.a12, "a21": p.a21, "a22": p.a22}, q)
        expected = e1 + (p.a13 + p.b) / p.a13 * (np.array(closed[:2]) - e1)
        assert np.allclose(np.asarray(tool), expected, atol=1e-12)
        checked += 1
    assert checked > 100


# --- [limits] and Parameters.joint_limits ---------------------------------------------------

def _with_limits(lo11=-1.0, hi11=3.5, lo21=-1.0, hi21=3.0, unit="rad"):
    data = _data()
    data["limits"] = {"psi11": {"value": [lo11, hi11], "unit": unit, "source": "measured stops"},
                      "psi21": {"value": [lo21, hi21], "unit": unit, "source": "assumed"}}
    return data


def test_limits_are_read():
    p = parse_description(_with_limits(), "ok.toml")
    assert p.joint_limits == ((-1.0, 3.5), (-1.0, 3.0))
    assert p.sources["limits.psi21"] == "assumed"
    assert load_description().joint_limits is None  # the embedded description has none


@pytest.mark.parametrize("kwargs, field, fragment", [
    ({"lo11": 2.0, "hi11": 1.0}, "limits.psi11", r"must be \[lo, hi\] with lo < hi \(rad\), got \[2, 1\]"),
    ({"lo21": 1.0, "hi21": 1.0}, "limits.psi21", r"lo < hi"),
    ({"lo11": -7.0}, "limits.psi11", r"angle in \[-6\.28319, 6\.28319\] rad, got -7"),
    ({"hi21": 100.0}, "limits.psi21", r"angle in \[-6\.28319, 6\.28319\] rad, got 100"),
    ({"unit": "deg"}, "limits.psi11", r'unit must be "rad" \(SI\), got \'deg\''),
    ({"hi11": 2.0}, "rig.calibration_pose", r"psi11 = 2\.61799 rad is outside limits\.psi11 = \[-1, 2\] rad"),
    ({"lo21": 0.6}, "rig.calibration_pose", r"psi21 = 0\.523599 rad is outside limits\.psi21 = \[0\.6, 3\] rad"),
])
def test_bad_limits(kwargs, field, fragment):
    data = _with_limits(**kwargs)
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", field, fragment)


def test_limits_missing_a_joint():
    data = _with_limits()
    del data["limits"]["psi21"]
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", "limits.psi21", "missing field")


def test_limits_not_a_pair():
    data = _with_limits()
    data["limits"]["psi11"]["value"] = 1.0
    _expect(lambda: parse_description(data, "bad.toml"), "bad.toml", "limits.psi11", "must be a list of two numbers")


def test_parse_description_of_a_non_table():
    _expect(lambda: parse_description([1, 2], "bad.toml"), "bad.toml", "<file>", "must be a table of sections, got list")


def test_the_embedded_description_still_loads_unchanged():
    p = load_description()
    assert p.joint_limits is None and p.stiction >= p.coulomb
    assert copy.deepcopy(p) == p


# --- the same checks through the Robot API --------------------------------------------------

@pytest.mark.parametrize("gravity, fragment", [
    ((0.0, 1e6), r"\|g\| = 1e\+06 m/s\^2 is not plausible: allowed \|g\| <= 100 m/s\^2"),
    ((0.0, math.nan), "must be finite, got nan"),
    ((0.0,), r"must be a pair \(gx, gy\) in m/s\^2"),
])
def test_gravity_override_is_checked(gravity, fragment):
    from fivebar.runtime import Robot
    _expect(lambda: Robot.default(backend="numpy", gravity=gravity), default_description_path(), "gravity", fragment)


def test_robot_from_a_directory(tmp_path):
    from fivebar.runtime import Robot
    _expect(lambda: Robot.from_file(tmp_path, backend="numpy"), tmp_path, "<file>", "is a directory")
