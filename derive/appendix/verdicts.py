"""Before calling a printed table row "not reproduced": the misreadings tried first.

For a forward-kinematics row (Table 6) the printed angles are put through every reading a
typesetting or bookkeeping slip could produce -- the two angles swapped, either negated,
offset by +-90, 180 or 360 degrees (another zero direction), single-digit typos, the other
assembly mode, the tool offset left out (the closure point), and the printed x, y swapped
or mirrored -- and the nearest results are kept. For an inverse-kinematics row (Table 7) the
printed point is solved in every working and assembly mode, with x and y swapped and
without the tool offset, and the printed four angles are checked for loop closure.
"""
from __future__ import annotations

import dataclasses
import itertools

import numpy as np

from fivebar.errors import FivebarError

from .model import GeneratedModel

__all__ = ["table6_hypotheses", "table7_hypotheses"]

_OFFSETS = (0, 90, -90, 180, -180, 360)
_OUTPUTS = {"x, y": lambda p: p, "y, x": lambda p: p[::-1], "-x, y": lambda p: p * [-1, 1], "x, -y": lambda p: p * [1, -1]}


def _variants(params):
    """(description, robot) for both assembly modes, with and without the tool offset."""
    out = []
    for asm, no_tool in itertools.product((params.assembly, -params.assembly), (False, True)):
        name = (f"assembly {asm:+d}" if asm != params.assembly else "") + (", closure point (b = 0)" if no_tool else "")
        out.append((name.strip(", "), GeneratedModel(dataclasses.replace(params, assembly=asm, b=0.0 if no_tool else params.b))))
    return out


def _typos(value: float):
    """Single-digit slips of a printed integer angle: substitution, transposition, deletion."""
    text = str(int(value)) if float(value).is_integer() else None
    if text is None:
        return []
    out = set()
    for i in range(len(text)):
        for d in "0123456789":
            out.add(text[:i] + d + text[i + 1:])
        out.add(text[:i] + text[i + 1:])
        if i + 1 < len(text):
            out.add(text[:i] + text[i + 1] + text[i] + text[i + 2:])
    return sorted(float(t) for t in out if t and t != text)


def table6_hypotheses(params, psi_deg, printed_mm, keep=3, tol_mm=0.01) -> dict:
    """Every reading of a Table 6 row; the ``keep`` nearest to the printed point (mm).

    Returns {"tried", "best": [{"reading", "angles_deg", "point_mm", "distance_mm"}],
    "reproduced_by": the readings within tol_mm}.
    """
    a, b = (float(v) for v in psi_deg)
    target = np.asarray(printed_mm, float)
    readings = []
    for swap in (False, True):
        p1, p2 = (b, a) if swap else (a, b)
        for s1, s2, o1, o2 in itertools.product((1, -1), (1, -1), _OFFSETS, _OFFSETS):
            parts = (["angles swapped"] if swap else []) + \
                    [f"psi{j}1 -> {'-' if s < 0 else ''}psi{j}1{f'{o:+d}' if o else ''}" for j, s, o in ((1, s1, o1), (2, s2, o2))
                     if (s, o) != (1, 0)]
            readings.append(("; ".join(parts) or "as printed", (s1 * p1 + o1, s2 * p2 + o2)))
    for t in _typos(a):
        readings.append((f"typo psi11 {a:g} -> {t:g}", (t, b)))
    for t in _typos(b):
        readings.append((f"typo psi21 {b:g} -> {t:g}", (a, t)))
    # Simplest reading first (fewest changes), so that equal readings keep the plainest name.
    readings.sort(key=lambda r: 0 if r[0] == "as printed" else r[0].count(";") + 1 + r[0].count("-psi") + r[0].count("psi11+")
                  + r[0].count("psi11-") + r[0].count("psi21+") + r[0].count("psi21-"))
    seen, unique = set(), []
    for rname, angles in readings:  # readings equal modulo 360 deg are one reading (the first named)
        key = tuple(np.round(np.mod(angles, 360.0), 9))
        if key not in seen:
            seen.add(key)
            unique.append((rname, angles))
    results, tried = [], 0
    for vname, robot in _variants(params):
        for rname, angles in unique:
            try:
                p = robot.tool_position(np.radians(angles)) * 1e3
            except FivebarError:
                tried += len(_OUTPUTS)
                continue
            for oname, f in _OUTPUTS.items():
                tried += 1
                pp = f(p)
                label = "; ".join(x for x in (rname, vname, f"printed as ({oname})" if oname != "x, y" else "") if x)
                results.append({"reading": label, "angles_deg": [round(v, 2) for v in angles],
                                "point_mm": [round(float(v), 3) for v in pp],
                                "distance_mm": round(float(np.linalg.norm(pp - target)), 3)})
    results.sort(key=lambda r: (r["distance_mm"], r["reading"]))
    return {"tried": tried, "best": results[:keep], "reproduced_by": [r for r in results if r["distance_mm"] < tol_mm]}


def table7_hypotheses(params, point_mm, printed_deg, tol_deg=0.01) -> dict:
    """A Table 7 row: its four angles' loop closure, and the point solved in every mode.

    Returns {"closure_gap_mm": (2,), "distal_angle_shift_deg": printed - closed absolute
    angles of links 13 and 23 (deg), "best": the mode/reading whose four angles are nearest,
    "reproduced_by": readings within tol_deg on all four, "tried"}.
    """
    P = params
    pr = np.asarray(printed_deg, float)
    q11, q21, q12, q22 = np.radians(pr)
    c1 = np.array([P.a11 + P.a12 * np.cos(q11) + P.a13 * np.cos(q11 + q12), P.a12 * np.sin(q11) + P.a13 * np.sin(q11 + q12)])
    c2 = np.array([P.a21 + P.a22 * np.cos(q21) + P.a23 * np.cos(q21 + q22), P.a22 * np.sin(q21) + P.a23 * np.sin(q21 + q22)])
    base = GeneratedModel(P)
    closed = np.degrees(base.full_coordinates(np.radians(pr[:2])))
    shift = [round(float((pr[0] + pr[2]) - (closed[0] + closed[2])), 3), round(float((pr[1] + pr[3]) - (closed[1] + closed[3])), 3)]
    results, tried = [], 0
    for vname, robot in _variants(P):
        for swap in (False, True):
            pt = np.asarray(point_mm, float)[::-1] if swap else np.asarray(point_mm, float)
            for wm in itertools.product((1, -1), (1, -1)):
                tried += 1
                try:
                    got = np.degrees(robot.inverse_kinematics(pt * 1e-3, working_mode=wm, full=True))
                except FivebarError:
                    continue
                err = np.abs((got - pr + 180) % 360 - 180)
                label = "; ".join(x for x in (f"working mode ({wm[0]:+d}, {wm[1]:+d})", vname, "x and y swapped" if swap else "") if x)
                results.append({"reading": label, "angles_deg": np.round(got, 3).tolist(),
                                "max_error_deg": round(float(err.max()), 3), "max_error_passive_deg": round(float(err[2:].max()), 3)})
    results.sort(key=lambda r: (r["max_error_deg"], r["reading"]))
    return {"tried": tried, "closure_gap_mm": np.round((c1 - c2) * 1e3, 3).tolist(), "distal_angle_shift_deg": shift,
            "best": results[:3], "reproduced_by": [r for r in results if r["max_error_deg"] < tol_deg]}
