"""Reading a DXF drawing with ezdxf: entities -> 2-D curves -> flattened strokes.

Everything geometric is ezdxf's: block references (nested, scaled, rotated, also
non-uniformly: ezdxf then turns circles and arcs into ellipses) are expanded by
``ezdxf.disassemble.recursive_decompose``, every drawable entity becomes an
``ezdxf.path.Path`` by ``ezdxf.path.make_path`` (OCS -> WCS, bulges, splines), and
curves are flattened by ``Path.flattening(distance)`` (adaptive: the chord's midpoint is
within ``distance`` of the curve); a SPLINE by its own ``BSpline.flattening(distance)``. Nothing here parses DXF or flattens a curve by hand.

Drawable: LINE, ARC, CIRCLE, ELLIPSE, LWPOLYLINE, POLYLINE (2-D, or 3-D lying in a plane
parallel to XY), SPLINE -- in model space, in a plane parallel to XY (any elevation; the
drawing is projected onto XY). Everything else (TEXT, MTEXT, ATTRIB, HATCH, SOLID, POINT,
3DFACE, MESH, curves out of the XY plane ...) is counted by type in ``Drawing.skipped``
and reported in a warning, never dropped silently.

Coordinates stay in drawing units here; :mod:`fivebar.runtime.drawing.fit` maps them to
metres.
"""
from __future__ import annotations

import contextlib
import logging
import warnings
from dataclasses import dataclass, field
from pathlib import Path as FsPath

import numpy as np

from ..errors import FivebarError

__all__ = ["DrawingError", "DrawingWarning", "Drawing", "CurveInfo", "read_dxf", "flatten", "order_strokes",
           "DRAWABLE_TYPES", "CURVE_TYPES", "TEXT_TYPES", "AREA_TYPES", "MAX_COORDINATE", "UNIT_TO_M"]

#: DXF entity types this reader draws as curves (others are listed in the warning).
CURVE_TYPES = ("LINE", "ARC", "CIRCLE", "ELLIPSE", "LWPOLYLINE", "POLYLINE", "SPLINE")
#: Text entities, drawn in a single-stroke font (:mod:`.text`).
TEXT_TYPES = ("TEXT", "ATTRIB", "MTEXT")
#: Areas: outlines always, fills with ``fill`` (:func:`flatten`).
AREA_TYPES = ("HATCH", "MPOLYGON", "SOLID", "TRACE", "3DFACE")
#: Everything drawn.
DRAWABLE_TYPES = CURVE_TYPES + TEXT_TYPES + AREA_TYPES + ("POINT",)
#: Largest |coordinate| (drawing units) accepted: beyond it a drawing is refused at once.
MAX_COORDINATE = 1e12

#: $INSUNITS code -> metres per drawing unit (0 = unitless: no true size).
UNIT_TO_M = {1: 0.0254, 2: 0.3048, 3: 1609.344, 4: 1e-3, 5: 1e-2, 6: 1.0, 7: 1e3, 8: 2.54e-8, 9: 2.54e-5,
             10: 0.9144, 11: 1e-10, 12: 1e-9, 13: 1e-6, 14: 0.1, 15: 10.0, 16: 100.0, 17: 1e9,
             18: 1.495978707e11, 19: 9.4607304725808e15, 20: 3.0856775814913673e16}

# ezdxf builds arcs and ellipses from cubic Bezier pieces; at least 16 per full turn keeps
# that approximation ~1e-6 of the radius, far below any chord tolerance.
_BEZIER_SEGMENTS = 16


class _SplineCurve:
    """A SPLINE as ezdxf's B-spline construction tool: flattened on the B-spline itself
    (``BSpline.flattening``), not on make_path's cubic Bezier approximation of it, which
    for other than non-rational cubics deviates by ~1e-4 of the size."""

    def __init__(self, bspline):
        self.bspline = bspline

    def flattening(self, distance, segments=4):
        return self.bspline.flattening(distance, segments)

    def control_vertices(self):
        return list(self.bspline.control_points)

    def __len__(self):
        return 1


class DrawingError(FivebarError, ValueError):
    """A drawing that cannot be drawn: unreadable, empty, nothing drawable, too large..."""


class DrawingWarning(UserWarning):
    """Something of the drawing is not drawn (undrawable entities) or was repaired."""


@dataclass
class Drawing:
    """The drawable content of a DXF file, in drawing units.

    Attributes
    ----------
    paths : list
        One continuous curve each (ezdxf.path.Path with sub-paths split, or a SPLINE's
        B-spline), WCS, projected on XY when flattened.
    insunits : int
        The file's $INSUNITS (0 unitless).
    unit_to_m : float or None
        Metres per drawing unit from $INSUNITS, None when unitless.
    skipped : dict
        Entity type (with a reason in parentheses where it is not the type itself) -> count.
    extent : float
        Diagonal of the bounding box of the drawable content (drawing units).
    source : str
    notes : list of str
        Repairs made while reading (from ezdxf's recover module).
    """

    paths: list
    insunits: int
    unit_to_m: float | None
    skipped: dict = field(default_factory=dict)
    extent: float = 0.0
    source: str = ""
    notes: list = field(default_factory=list)
    #: Per path: CurveInfo (layer, colour, dash pattern, kind).
    info: list = field(default_factory=list)
    #: Areas that --fill covers: list of (rings [(k, 2) drawing units], CurveInfo).
    fills: list = field(default_factory=list)
    #: Layers left out by their state (name -> "off" / "frozen" / "not plotted") or by selection.
    layers_skipped: dict = field(default_factory=dict)
    #: Far entities left out by the outlier guard: count, types, distance range (drawing units).
    outliers: dict = field(default_factory=dict)
    #: Hints on an implausible input ($INSUNITS), said once in the summary and as a warning.
    hints: list = field(default_factory=list)
    #: Crop box (x0, y0, x1, y1) in drawing units, or None.
    crop: tuple | None = None
    #: Characters the single-stroke font lacks (drawn as '?'): char -> count.
    missing_glyphs: dict = field(default_factory=dict)

    def warning_text(self) -> str | None:
        """One line naming what is not drawn (type and count), or None."""
        if not self.skipped:
            return None
        parts = ", ".join(f"{n} {t}" for t, n in sorted(self.skipped.items()))
        return f"{self.source}: not drawn: {parts}"


@dataclass(frozen=True)
class CurveInfo:
    """Where a curve comes from: its layer, ACI colour (1-255), dash pattern (dash, gap, ...
    in drawing units, None solid) and kind (the entity type it was made of)."""

    layer: str = "0"
    color: int = 7
    pattern: tuple | None = None
    kind: str = "LINE"


class _Polyline:
    """A curve that is a polyline already (text strokes, SOLID outlines): flattening is itself."""

    def __init__(self, points):
        self.points = np.asarray(points, float)[:, :2]

    def flattening(self, distance, segments=4):
        from ezdxf.math import Vec3
        return [Vec3(x, y, 0.0) for x, y in self.points]

    def control_vertices(self):
        from ezdxf.math import Vec3
        return [Vec3(x, y, 0.0) for x, y in self.points]

    def __len__(self):
        return 1


class _Dot(_Polyline):
    """A POINT: drawn as a small closed polygon of the pen's width (see :func:`flatten`)."""


class _Collect(logging.Handler):
    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages = []

    def emit(self, record):
        self.messages.append(record.getMessage())


@contextlib.contextmanager
def _ezdxf_log():
    """ezdxf's log warnings (values it repaired while reading) collected, not printed."""
    logger = logging.getLogger("ezdxf")
    handler, propagate = _Collect(), logger.propagate
    logger.addHandler(handler)
    logger.propagate = False
    try:
        yield handler.messages
    finally:
        logger.removeHandler(handler)
        logger.propagate = propagate


def _load_document(path: FsPath):
    with _ezdxf_log() as messages:
        doc, notes = _load_document_quietly(path)
    if messages:
        notes.append(f"ezdxf repaired {len(messages)} values while reading (first: {messages[0]})")
    return doc, notes


def _load_document_quietly(path: FsPath):
    import ezdxf
    from ezdxf import recover

    notes = []
    try:
        head = path.read_bytes()
    except OSError as exc:
        raise DrawingError(f"{path}: cannot read the file ({exc.strerror or exc})") from None
    if not head.strip():
        raise DrawingError(f"{path}: the file is empty (a DXF file was expected)")
    binary = head.startswith(b"AutoCAD Binary DXF")
    if not binary:
        # An ASCII DXF ends with the group (0, EOF): a file without it was cut short.
        tail = head[-200:].split()
        if not tail or tail[-1].strip().upper() != b"EOF":
            raise DrawingError(f"{path}: truncated or corrupt DXF (it does not end with the EOF marker)")
    try:
        doc = ezdxf.readfile(str(path))
    except ezdxf.DXFStructureError as exc:
        try:
            doc, auditor = recover.readfile(str(path))
        except Exception as exc2:  # noqa: BLE001 - ezdxf's repair of a broken file may fail in any way
            raise DrawingError(f"{path}: corrupt DXF ({exc}; not repairable: {type(exc2).__name__})") from None
        if auditor.has_errors:
            raise DrawingError(f"{path}: corrupt DXF ({len(auditor.errors)} unrecoverable errors; first: "
                               f"{auditor.errors[0].message})") from None
        notes.append(f"structural flaws repaired by ezdxf's recover module ({exc}; {len(auditor.fixes)} fixes)")
    except OSError as exc:
        raise DrawingError(f"{path}: not a DXF file ({exc})") from None
    except Exception as exc:  # noqa: BLE001 - the parser's failure on a malformed file, whatever its type
        raise DrawingError(f"{path}: corrupt DXF ({type(exc).__name__}: {exc})") from None
    return doc, notes


def _points(path, distance: float) -> np.ndarray:
    pts = list(path.flattening(distance, segments=4))
    return np.array([(v.x, v.y, v.z) for v in pts], dtype=float).reshape(-1, 3)


def _layer_states(doc):
    """Layer name (lower case) -> why it is not plotted ("off", "frozen", "not plotted"), for those."""
    out = {"defpoints": "not plotted"}
    for layer in doc.layers:
        name = layer.dxf.name.lower()
        if layer.is_frozen():
            out[name] = "frozen"
        elif layer.is_off():
            out[name] = "off"
        elif not int(layer.dxf.get("plot", 1) or 0):
            out[name] = "not plotted"
    return out


def _resolver(doc):
    """entity -> (layer, colour, dash pattern or None), BYLAYER resolved (BYBLOCK: the layer's)."""
    ltscale = float(doc.header.get("$LTSCALE", 1.0) or 1.0)
    layers = {layer.dxf.name.lower(): layer for layer in doc.layers}
    patterns = {}

    def pattern(name, scale):
        key = name.lower()
        if key not in patterns:
            try:
                pat = tuple(abs(float(x)) for x in doc.linetypes.get(name).simplified_line_pattern())
            except Exception:  # noqa: BLE001 - unknown or complex line type: drawn solid
                pat = ()
            patterns[key] = pat if len(pat) >= 2 and sum(pat) > 0 else None
        pat = patterns[key]
        return None if pat is None else tuple(x * scale for x in pat)

    def resolve(e):
        d = e.dxf
        layer_name = str(d.get("layer", "0") or "0")
        layer = layers.get(layer_name.lower())
        color = int(d.get("color", 256) or 256)
        if color in (0, 256):
            color = abs(int(layer.dxf.get("color", 7))) if layer is not None else 7
        lt = str(d.get("linetype", "BYLAYER") or "BYLAYER")
        if lt.upper() in ("BYLAYER", "BYBLOCK"):
            lt = str(layer.dxf.get("linetype", "Continuous")) if layer is not None else "Continuous"
        pat = None if lt.upper() == "CONTINUOUS" else pattern(lt, ltscale * float(d.get("ltscale", 1.0) or 1.0))
        return layer_name, color, pat

    return resolve


def _render_missing_dimensions(msp, notes):
    """DIMENSIONs whose geometry block is missing: computed by ezdxf's dimension renderer."""
    n_ok = n_bad = 0
    for dim in msp.query("DIMENSION"):
        try:
            if dim.get_geometry_block() is not None:
                continue
        except Exception:  # noqa: BLE001
            pass
        try:
            dim.render()
            n_ok += 1
        except Exception:  # noqa: BLE001 - ezdxf cannot compute this one: reported by type below
            n_bad += 1
    if n_ok:
        notes.append(f"{n_ok} DIMENSION without a block: geometry computed by ezdxf's dimension renderer")
    return n_bad


def _check_coordinates(cps, kind, path):
    if not np.isfinite(cps).all():
        raise DrawingError(f"{path}: a {kind} has a coordinate that is not a finite number; every coordinate "
                           f"must be finite and within +-{MAX_COORDINATE:g} drawing units")
    big = float(np.abs(cps).max()) if cps.size else 0.0
    if big > MAX_COORDINATE:
        raise DrawingError(f"{path}: a {kind} reaches the coordinate {big:.3g} drawing units: absurd for a drawing "
                           f"(allowed: within +-{MAX_COORDINATE:g}); remove it or give --crop X0,Y0,X1,Y1")


def _area_rings(entity, kind, distance_hint):
    """Closed rings (k, 2) of a HATCH / MPOLYGON / SOLID / TRACE / 3DFACE, WCS."""
    from ezdxf import path as ezpath
    if kind in ("SOLID", "TRACE", "3DFACE"):
        v = [entity.dxf.get(f"vtx{i}") for i in range(4)]
        v = [np.array(p, float)[:2] for p in v if p is not None]
        if kind != "3DFACE" and len(v) == 4:
            v = [v[0], v[1], v[3], v[2]]          # SOLID / TRACE vertex order is a Z
        if kind != "3DFACE" and hasattr(entity, "ocs") and entity.dxf.hasattr("extrusion"):
            ocs = entity.ocs()
            v = [np.array(ocs.to_wcs((p[0], p[1], float(entity.dxf.get("elevation", 0) or 0))), float)[:2]
                 if not isinstance(entity.dxf.get("elevation", 0), tuple) else p for p in v]
        ring = np.array(v + v[:1], float)
        return [ring]
    rings = []
    for p in ezpath.from_hatch(entity) if kind == "HATCH" else ezpath.from_hatch(entity):
        pts = np.array([(q.x, q.y) for q in p.flattening(distance_hint, segments=4)], float)
        if len(pts) >= 3:
            if np.hypot(*(pts[-1] - pts[0])) > 0:
                pts = np.vstack([pts, pts[:1]])
            rings.append(pts)
    return rings


def read_dxf(path, layers=None, exclude_layers=None, hidden_layers=False, text=True, outlier_guard=True,
             crop=None) -> Drawing:
    """Read a DXF file's model space into drawable curves.

    Parameters
    ----------
    layers, exclude_layers : list of str, optional
        Layer names (shell patterns, case-insensitive) to draw / leave out.
    hidden_layers : bool
        Draw layers that are OFF, frozen or not plotted too (default: left out, reported).
    text : bool
        Draw TEXT / MTEXT / ATTRIB (and dimension text) in the single-stroke font.
    outlier_guard : bool
        Leave out a few entities far from the rest (:func:`.select.far_entities`), reported.
    crop : (x0, y0, x1, y1), optional
        Keep only what lies in this box (drawing units); curves are clipped when flattened.

    Raises
    ------
    DrawingError
        Unreadable, truncated or corrupt file, no entity at all, a coordinate beyond
        +-MAX_COORDINATE or not finite, or nothing drawable (naming what was found instead).

    Warns
    -----
    DrawingWarning
        Entities not drawn, by type and count; layers left out; far entities left out;
        repairs made while reading; hints on the units.
    """
    path = FsPath(path)
    if crop is not None:
        crop = tuple(float(c) for c in crop)
        if len(crop) != 4 or not all(np.isfinite(crop)) or crop[2] <= crop[0] or crop[3] <= crop[1]:
            raise DrawingError(f"crop must be X0,Y0,X1,Y1 with X1 > X0 and Y1 > Y0 (drawing units), got {crop}")
    doc, notes = _load_document(path)
    insunits = int(doc.header.get("$INSUNITS", 0) or 0)
    unit_to_m = UNIT_TO_M.get(insunits)
    msp = doc.modelspace()
    states = _layer_states(doc)
    resolve = _resolver(doc)
    with _ezdxf_log() as messages:
        result = _collect(doc, msp, path, states, resolve, layers, exclude_layers, hidden_layers, text, notes)
    if messages:
        notes.append(f"ezdxf reported {len(messages)} messages while decomposing (first: {messages[0]})")
    return _finish(path, result, insunits, unit_to_m, notes, crop, outlier_guard)


def _collect(doc, msp, path, states, resolve, layers, exclude_layers, hidden_layers, text, notes):
    """The drawable curves of model space: (paths, infos, fills, skipped, layers_skipped, missing glyphs, n)."""
    from ezdxf import disassemble
    from ezdxf import path as ezpath

    from .select import layer_selected
    from .text import entity_text_strokes
    paths, infos, fills, skipped, layers_skipped = [], [], [], {}, {}
    missing = {}
    n_entities = 0

    def skip(kind):
        skipped[kind] = skipped.get(kind, 0) + 1

    n_dim_bad = _render_missing_dimensions(msp, notes)
    if n_dim_bad:
        skipped["DIMENSION (no block; ezdxf could not compute it)"] = n_dim_bad
    # A rough size for flattening hatch boundaries before the scale is known: refined below.
    try:
        ext_lo, ext_hi = doc.header.get("$EXTMIN"), doc.header.get("$EXTMAX")
        hint = float(np.hypot(ext_hi[0] - ext_lo[0], ext_hi[1] - ext_lo[1])) * 1e-4
        hint = hint if np.isfinite(hint) and 0 < hint < MAX_COORDINATE else None
    except Exception:  # noqa: BLE001
        hint = None

    def add(curve, info, kind, cps):
        _check_coordinates(cps, kind, path)
        size = float(np.ptp(cps[:, :2], axis=0).max()) if len(cps) else 0.0
        if cps.shape[1] > 2 and np.ptp(cps[:, 2]) > 1e-9 * max(size, 1e-12) + 1e-12:
            skip(f"{kind} (not in the XY plane)")
            return
        if size == 0.0 and not isinstance(curve, _Dot):
            skip(f"{kind} (zero length)")
            return
        paths.append(curve)
        infos.append(info)

    for entity in disassemble.recursive_decompose(msp):
        n_entities += 1
        kind = entity.dxftype()
        layer, color, pattern = resolve(entity)
        why = states.get(layer.lower())
        if why and not hidden_layers:
            layers_skipped[layer] = why
            continue
        if not layer_selected(layer, layers, exclude_layers):
            layers_skipped.setdefault(layer, "not selected")
            continue
        if kind not in DRAWABLE_TYPES:
            skip(kind)
            continue
        info = CurveInfo(layer, color, pattern, kind)
        try:
            if kind in TEXT_TYPES:
                if not text:
                    skip(f"{kind} (text not drawn)")
                    continue
                if kind == "ATTRIB" and entity.is_invisible:
                    skip("ATTRIB (invisible)")
                    continue
                plain = CurveInfo(layer, color, None, kind)
                for s in entity_text_strokes(entity, missing):
                    add(_Polyline(s), plain, kind, np.column_stack([s, np.zeros(len(s))]))
                continue
            if kind in AREA_TYPES:
                rings = _area_rings(entity, kind, hint or 1e-3)
                good = []
                for ring in rings:
                    _check_coordinates(ring, kind, path)
                    good.append(ring)
                    add(_Polyline(ring), CurveInfo(layer, color, None, kind), kind,
                        np.column_stack([ring, np.zeros(len(ring))]))
                if good:
                    fills.append((good, CurveInfo(layer, color, None, kind)))
                else:
                    skip(f"{kind} (no boundary)")
                continue
            if kind == "POINT":
                loc = np.array(entity.dxf.location, float)
                add(_Dot(loc[None, :2]), CurveInfo(layer, color, None, kind), kind, loc[None, :])
                continue
            if kind == "POLYLINE" and (entity.is_polygon_mesh or entity.is_poly_face_mesh):
                skip("POLYLINE (mesh)")
                continue
            if kind == "SPLINE":
                subs = [_SplineCurve(entity.construction_tool())]
            else:
                p = ezpath.make_path(entity, segments=_BEZIER_SEGMENTS)
                subs = [s for s in (p.sub_paths() if p.has_sub_paths else [p]) if len(s) > 0]
        except DrawingError:
            raise
        except (TypeError, ValueError, ZeroDivisionError, IndexError, KeyError, AttributeError) as exc:
            skip(f"{kind} (degenerate: {type(exc).__name__})")
            continue
        if not subs:
            skip(f"{kind} (zero length)")
            continue
        for sub in subs:
            cps = np.array([(v.x, v.y, v.z) for v in sub.control_vertices()], float).reshape(-1, 3)
            add(sub, info, kind, cps)
    return paths, infos, fills, skipped, layers_skipped, missing, n_entities


def _finish(path, result, insunits, unit_to_m, notes, crop, outlier_guard):
    """Outlier guard / crop, extent, hints and warnings: the Drawing."""
    from .select import far_entities
    paths, infos, fills, skipped, layers_skipped, missing, n_entities = result
    if n_entities == 0:
        raise DrawingError(f"{path}: the drawing is empty (no entity in model space)")
    outliers = {}
    if paths:
        boxes = [np.array([(v.x, v.y) for v in p.control_vertices()], float) for p in paths]
        lo = np.array([b.min(axis=0) for b in boxes])
        hi = np.array([b.max(axis=0) for b in boxes])
        if crop is not None:
            inside = (hi[:, 0] >= crop[0]) & (lo[:, 0] <= crop[2]) & (hi[:, 1] >= crop[1]) & (lo[:, 1] <= crop[3])
            n_out = int((~inside).sum())
            if n_out:
                notes.append(f"--crop: {n_out} curves outside the box left out")
            keep = inside
        elif outlier_guard:
            far, gap = far_entities(lo, hi)
            keep = ~far
            if far.any():
                kinds = {}
                for i in np.flatnonzero(far):
                    kinds[infos[i].kind] = kinds.get(infos[i].kind, 0) + 1
                core = np.flatnonzero(keep)
                size = float(np.hypot(*(hi[core].max(axis=0) - lo[core].min(axis=0))))
                outliers = {"count": int(far.sum()), "types": kinds, "min_distance_units": float(gap[far].min()),
                            "max_distance_units": float(gap[far].max()), "drawing_size_units": size}
        else:
            keep = np.ones(len(paths), bool)
        paths = [p for p, k in zip(paths, keep) if k]
        infos = [i for i, k in zip(infos, keep) if k]
        kept_lo, kept_hi = lo[keep], hi[keep]
        if crop is None and outliers:
            fills = [(r, i) for r, i in fills if _box_inside(r, kept_lo, kept_hi)]
    if not paths:
        found = ", ".join(f"{n} {t}" for t, n in sorted(skipped.items())) or "nothing"
        hidden = f"; layers left out: {', '.join(f'{k} ({v})' for k, v in sorted(layers_skipped.items()))}" \
            if layers_skipped else ""
        raise DrawingError(f"{path}: nothing drawable in the XY plane (found {found}{hidden}; drawable: "
                           f"{', '.join(DRAWABLE_TYPES)})")
    lo_all, hi_all = kept_lo.min(axis=0), kept_hi.max(axis=0)
    if crop is not None:
        lo_all, hi_all = np.maximum(lo_all, crop[:2]), np.minimum(hi_all, crop[2:])
    extent = float(np.hypot(*(hi_all - lo_all)))
    if not extent > 0:
        raise DrawingError(f"{path}: the drawing has no extent (all its points coincide at "
                           f"({lo_all[0]:.6g}, {lo_all[1]:.6g}))")
    drawing = Drawing(paths=paths, insunits=insunits, unit_to_m=unit_to_m, skipped=skipped, extent=extent,
                      source=str(path), notes=notes, info=infos, fills=fills, layers_skipped=layers_skipped,
                      outliers=outliers, crop=crop, missing_glyphs=missing)
    drawing.hints = _unit_hints(drawing, hi_all - lo_all)
    for text_ in _warnings(drawing):
        warnings.warn(text_, DrawingWarning, stacklevel=2)
    return drawing


def _box_inside(rings, lo, hi):
    pts = np.concatenate(rings)
    return bool(np.any((pts.min(axis=0) >= lo.min(axis=0)) & (pts.max(axis=0) <= hi.max(axis=0))))


def _unit_hints(drawing, size_units):
    """What was assumed about the units, and what was probably meant, where it looks implausible."""
    w, h = (float(x) for x in size_units)
    if drawing.insunits == 0:
        return [f"$INSUNITS = 0 (unitless): the drawing has no true size; --scale takes 1 unit as 1 mm "
                f"({w:.4g} x {h:.4g} mm at --scale 1)"]
    if drawing.insunits == 6 and max(w, h) > 10.0:
        return [f"$INSUNITS = 6 (metres, ezdxf's default): at true size the drawing is {w:.4g} x {h:.4g} m; "
                f"probably millimetres were meant ({w:.4g} x {h:.4g} mm: give --scale 0.001 for that size)"]
    return []


def _warnings(drawing):
    out = []
    text = drawing.warning_text()
    if text:
        out.append(text)
    if drawing.layers_skipped:
        parts = ", ".join(f"{k} ({v})" for k, v in sorted(drawing.layers_skipped.items()))
        out.append(f"{drawing.source}: layers not drawn: {parts} (--hidden-layers draws OFF/frozen/no-plot layers)")
    o = drawing.outliers
    if o:
        kinds = ", ".join(f"{n} {t}" for t, n in sorted(o["types"].items()))
        out.append(f"{drawing.source}: {o['count']} entities far from the rest not drawn ({kinds}, "
                   f"{o['min_distance_units']:.4g}-{o['max_distance_units']:.4g} units away from a drawing of "
                   f"{o['drawing_size_units']:.4g} units): they would decide the scale; --keep-outliers draws them, "
                   f"--crop X0,Y0,X1,Y1 selects a region")
    if drawing.missing_glyphs:
        chars = "".join(sorted(drawing.missing_glyphs))
        out.append(f"{drawing.source}: characters the single-stroke font lacks drawn as '?': {chars!r}")
    for note in drawing.notes:
        out.append(f"{drawing.source}: {note}")
    out += [f"{drawing.source}: {h}" for h in drawing.hints]
    return out


def flatten(drawing: Drawing, distance: float, pen_width: float | None = None, fill: bool = False,
            with_info: bool = False):
    """Flatten every curve to a polyline within ``distance`` (drawing units) of the curve.

    ``pen_width`` (drawing units): the size of a POINT's dot and the spacing of fill strokes
    (default 10 x ``distance``); ``fill``: cover HATCH / SOLID / TRACE / 3DFACE areas with
    parallel strokes (their outlines are drawn anyway). Curves are clipped to the drawing's
    crop box. Returns a list of (points (n, 2), closed) in file order, drawing units
    (duplicate consecutive points removed); with ``with_info`` also a parallel list of
    :class:`CurveInfo`.
    """
    from .select import clip_polyline, dot, fill_lines
    if not (np.isfinite(distance) and distance > 0):
        raise ValueError(f"flattening distance must be > 0 drawing units, got {distance!r}")
    pen = 10 * distance if pen_width is None else float(pen_width)
    out, infos = [], []
    eps = 1e-12 * max(drawing.extent, 1.0)
    info_of = drawing.info or [CurveInfo()] * len(drawing.paths)

    def emit(pts, info):
        if len(pts) < 2:
            return
        keep = np.ones(len(pts), bool)
        keep[1:] = np.hypot(*np.diff(pts, axis=0).T) > eps
        pts = pts[keep]
        if len(pts) < 2:
            return
        pieces = clip_polyline(pts, drawing.crop) if drawing.crop is not None else [pts]
        for q in pieces:
            closed = bool(np.hypot(*(q[-1] - q[0])) <= 1e-9 * max(drawing.extent, 1.0))
            out.append((q, closed))
            infos.append(info)

    for p, info in zip(drawing.paths, info_of):
        if isinstance(p, _Dot):
            emit(dot(p.points[0], 0.5 * pen), info)
            continue
        emit(_points(p, distance)[:, :2], info)
    if fill:
        for rings, info in drawing.fills:
            for seg in fill_lines(rings, pen):
                emit(seg, info)
    return (out, infos) if with_info else out


def order_strokes(strokes, start=None, join_tol: float | None = None,
                  two_opt_evaluations: int | None = None) -> list[np.ndarray]:
    """Order and join strokes [(points (n, 2), closed)] to keep pen-up travel short: see
    :func:`fivebar.runtime.drawing.order.order_strokes` (k-d tree nearest neighbour from
    ``start``, default the lower-left corner, then 2-opt; strokes meeting within
    ``join_tol``, default 1e-6 of the extent, joined). Returns a list of (n, 2) arrays."""
    from .order import TWO_OPT_EVALUATIONS, order_strokes as _order
    return _order(strokes, start, join_tol, TWO_OPT_EVALUATIONS if two_opt_evaluations is None else two_opt_evaluations)
