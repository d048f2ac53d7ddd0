"""Text as a pen plotter draws it: single strokes of the Hershey Roman Simplex font.

TEXT, ATTRIB and MTEXT (and the text of dimensions, which ezdxf decomposes into MTEXT)
become polylines in drawing units at the entity's height, rotation, width factor,
oblique angle, alignment and line breaks. The font (``fonts/futural.json``, see
``fonts/LICENSE.md``) has the 95 printable ASCII characters; others are drawn as '?'
and counted. Heights: the font's cap height (21 font units) is the entity's height, as
CAD programs size text by its capitals.
"""
from __future__ import annotations

import json
import math
from functools import lru_cache
from pathlib import Path

import numpy as np

__all__ = ["font", "layout_lines", "text_strokes", "entity_text_strokes"]

_CAP = 21.0            # cap line -12 to base line 9, font units
_BASE = 9.0


@lru_cache(maxsize=1)
def font() -> dict:
    """The font: {char: (advance (font units), [strokes (k, 2) font units, y up from the base line, x from the left])}."""
    data = json.loads((Path(__file__).parent / "fonts" / "futural.json").read_text())
    out = {}
    for ch, g in data["glyphs"].items():
        left, right = g["left"], g["right"]
        strokes = [np.array([[x - left, _BASE - y] for x, y in s], float) for s in g["strokes"] if len(s) >= 2]
        out[ch] = (float(right - left), strokes)
    return out


def _line_strokes(text, missing):
    """Strokes of one line of text (font units) and its advance width."""
    f = font()
    x = 0.0
    strokes = []
    for ch in text:
        if ch not in f:
            missing[ch] = missing.get(ch, 0) + 1
            ch = "?"
        adv, glyph = f[ch]
        strokes += [s + (x, 0.0) for s in glyph]
        x += adv
    return strokes, x


def layout_lines(lines, height, halign=0.0, valign=0.0, line_spacing=5.0 / 3.0, missing=None):
    """Lines of text -> strokes (k, 2) in text units, the first line's base line at y = 0.

    ``height``: cap height; ``halign``: 0 left, 0.5 centre, 1 right (of each line);
    ``valign``: the fraction of the block's height (from its top: 0 top, 0.5 middle, 1
    bottom, of the cap lines / base lines) moved to y = 0, or "baseline".
    """
    missing = {} if missing is None else missing
    k = height / _CAP
    out = []
    n = len(lines)
    pitch = line_spacing * height
    for i, line in enumerate(lines):
        strokes, width = _line_strokes(line, missing)
        dx = -halign * width * k
        dy = -i * pitch
        out += [s * k + (dx, dy) for s in strokes]
    if valign != "baseline":
        top, bottom = height, -(n - 1) * pitch     # cap line of the first, base line of the last
        shift = -(top - valign * (top - bottom))
        out = [s + (0.0, shift) for s in out]
    return out


def text_strokes(lines, insert, height, rotation_deg=0.0, width_factor=1.0, oblique_deg=0.0, halign=0.0,
                 valign="baseline", line_spacing=5.0 / 3.0, mirror_x=False, mirror_y=False, missing=None):
    """Placed text: list of (k, 2) polylines in drawing units (see :func:`layout_lines`)."""
    local = layout_lines(lines, height, halign, valign, line_spacing, missing)
    sh = math.tan(math.radians(oblique_deg))
    c, s = math.cos(math.radians(rotation_deg)), math.sin(math.radians(rotation_deg))
    R = np.array([[c, -s], [s, c]])
    out = []
    for p in local:
        q = p.copy()
        q[:, 0] = width_factor * (q[:, 0] + sh * q[:, 1])
        if mirror_x:
            q[:, 0] = -q[:, 0]
        if mirror_y:
            q[:, 1] = -q[:, 1]
        out.append(q @ R.T + np.asarray(insert, float)[:2])
    return out


# TEXT halign 0 left, 1 centre, 2 right, 3 aligned, 4 middle, 5 fit; valign 0 baseline, 1 bottom, 2 middle, 3 top.
_H = {0: 0.0, 1: 0.5, 2: 1.0, 3: 0.0, 4: 0.5, 5: 0.0}
_V = {0: "baseline", 1: 1.0, 2: 0.5, 3: 0.0}


def _text_entity(e, missing):
    d = e.dxf
    text = e.plain_text()
    height = float(d.get("height", 1.0) or 1.0)
    halign, valign = int(d.get("halign", 0) or 0), int(d.get("valign", 0) or 0)
    insert = np.array(d.get("insert", (0, 0, 0)), float)[:2]
    align_pt = d.get("align_point")
    rotation = float(d.get("rotation", 0.0) or 0.0)
    width = float(d.get("width", 1.0) or 1.0)
    flags = int(d.get("text_generation_flag", 0) or 0)
    if halign == 4:
        valign = 2
    if (halign or valign) and align_pt is not None:
        p2 = np.array(align_pt, float)[:2]
        if halign in (3, 5):          # aligned / fit between the two points
            chord = p2 - insert
            rotation = math.degrees(math.atan2(chord[1], chord[0]))
            natural = _line_strokes(text, {})[1] * height / _CAP
            if natural > 0:
                if halign == 3:        # aligned: height scales with the width
                    height *= float(np.hypot(*chord)) / natural
                else:
                    width = float(np.hypot(*chord)) / natural
            valign = "baseline" if halign == 3 or valign == 0 else _V[valign]
            return text_strokes([text], insert, height, rotation, width, float(d.get("oblique", 0.0) or 0.0), 0.0,
                                valign, mirror_x=bool(flags & 2), mirror_y=bool(flags & 4), missing=missing)
        insert = p2
    return text_strokes([text], insert, height, rotation, width, float(d.get("oblique", 0.0) or 0.0), _H[halign],
                        _V[valign], mirror_x=bool(flags & 2), mirror_y=bool(flags & 4), missing=missing)


def _mtext_entity(e, missing):
    d = e.dxf
    lines = e.plain_text(split=True)
    height = float(d.get("char_height", 1.0) or 1.0)
    ap = int(d.get("attachment_point", 1) or 1)      # 1..9: top/middle/bottom x left/centre/right
    halign = (0.0, 0.5, 1.0)[(ap - 1) % 3]
    valign = (0.0, 0.5, 1.0)[(ap - 1) // 3]
    spacing = 5.0 / 3.0 * float(d.get("line_spacing_factor", 1.0) or 1.0)
    insert = np.array(d.get("insert", (0, 0, 0)), float)[:2]
    return text_strokes(lines, insert, height, float(e.get_rotation()), 1.0, 0.0, halign, valign, spacing,
                        missing=missing)


def entity_text_strokes(entity, missing=None):
    """TEXT / ATTRIB / ATTDEF / MTEXT entity -> list of (k, 2) polylines in drawing units (WCS
    for entities in the XY plane). ``missing`` counts characters the font lacks."""
    missing = {} if missing is None else missing
    kind = entity.dxftype()
    if kind == "MTEXT":
        return _mtext_entity(entity, missing)
    return _text_entity(entity, missing)
