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

__all__ = ["DrawingError", "DrawingWarning", "Drawing", "read_dxf", "flatten", "order_strokes",
           "DRAWABLE_TYPES", "UNIT_TO_M"]

#: DXF entity types this reader draws (others are listed in the warning).
DRAWABLE_TYPES = ("LINE", "ARC", "CIRCLE", "ELLIPSE", "LWPOLYLINE", "POLYLINE", "SPLINE")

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

    def warning_text(self) -> str | None:
        """One line naming what is not drawn (type and count), or None."""
        if not self.skipped:
            return None
        parts = ", ".join(f"{n} {t}" for t, n in sorted(self.skipped.items()))
        return f"{self.source}: not drawn (no drawable curve in the XY plane): {parts}"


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


def read_dxf(path) -> Drawing:
    """Read a DXF file's model space into drawable curves.

    Raises
    ------
    DrawingError
        Unreadable, truncated or corrupt file, no entity at all, or nothing drawable in
        the XY plane (naming what was found instead).

    Warns
    -----
    DrawingWarning
        Entities not drawn, by type and count; repairs made while reading.
    """
    from ezdxf import disassemble
    from ezdxf import path as ezpath

    path = FsPath(path)
    doc, notes = _load_document(path)
    insunits = int(doc.header.get("$INSUNITS", 0) or 0)
    unit_to_m = UNIT_TO_M.get(insunits)
    paths, skipped = [], {}
    n_entities = 0

    def skip(kind):
        skipped[kind] = skipped.get(kind, 0) + 1

    for entity in disassemble.recursive_decompose(doc.modelspace()):
        n_entities += 1
        kind = entity.dxftype()
        if kind not in DRAWABLE_TYPES:
            skip(kind)
            continue
        if kind == "POLYLINE" and (entity.is_polygon_mesh or entity.is_poly_face_mesh):
            skip("POLYLINE (mesh)")
            continue
        try:
            if kind == "SPLINE":
                subs = [_SplineCurve(entity.construction_tool())]
            else:
                p = ezpath.make_path(entity, segments=_BEZIER_SEGMENTS)
                subs = [s for s in (p.sub_paths() if p.has_sub_paths else [p]) if len(s) > 0]
        except (TypeError, ValueError, ZeroDivisionError, IndexError, KeyError, AttributeError) as exc:
            skip(f"{kind} (degenerate: {type(exc).__name__})")
            continue
        if not subs:
            skip(f"{kind} (zero length)")
            continue
        for sub in subs:
            # Planar in XY: the control points span no depth (relative to the curve's size).
            cps = np.array([(v.x, v.y, v.z) for v in sub.control_vertices()], float)
            size = float(np.ptp(cps[:, :2], axis=0).max()) if len(cps) else 0.0
            if np.ptp(cps[:, 2]) > 1e-9 * max(size, 1e-12) + 1e-12:
                skip(f"{kind} (not in the XY plane)")
                continue
            if size == 0.0:
                skip(f"{kind} (zero length)")
                continue
            paths.append(sub)
    if n_entities == 0:
        raise DrawingError(f"{path}: the drawing is empty (no entity in model space)")
    if not paths:
        found = ", ".join(f"{n} {t}" for t, n in sorted(skipped.items()))
        raise DrawingError(f"{path}: nothing drawable in the XY plane (found {found}; drawable: "
                           f"{', '.join(DRAWABLE_TYPES)})")
    allv = np.concatenate([np.array([(v.x, v.y) for v in p.control_vertices()], float) for p in paths])
    extent = float(np.hypot(*np.ptp(allv, axis=0)))
    drawing = Drawing(paths=paths, insunits=insunits, unit_to_m=unit_to_m, skipped=skipped, extent=extent,
                      source=str(path), notes=notes)
    text = drawing.warning_text()
    if text:
        warnings.warn(text, DrawingWarning, stacklevel=2)
    for note in notes:
        warnings.warn(f"{path}: {note}", DrawingWarning, stacklevel=2)
    return drawing


def flatten(drawing: Drawing, distance: float) -> list[tuple[np.ndarray, bool]]:
    """Flatten every curve to a polyline within ``distance`` (drawing units) of the curve.

    Returns a list of (points (n, 2), closed) in file order, drawing units; duplicate
    consecutive points removed.
    """
    if not (np.isfinite(distance) and distance > 0):
        raise ValueError(f"flattening distance must be > 0 drawing units, got {distance!r}")
    out = []
    eps = 1e-12 * max(drawing.extent, 1.0)
    for p in drawing.paths:
        pts = _points(p, distance)[:, :2]
        if len(pts) < 2:
            continue
        keep = np.ones(len(pts), bool)
        keep[1:] = np.hypot(*np.diff(pts, axis=0).T) > eps
        pts = pts[keep]
        if len(pts) < 2:
            continue
        closed = bool(np.hypot(*(pts[-1] - pts[0])) <= 1e-9 * max(drawing.extent, 1.0))
        out.append((pts, closed))
    return out


def order_strokes(strokes, start=None, join_tol: float | None = None, budget_s: float = 2.0) -> list[np.ndarray]:
    """Order and join strokes [(points (n, 2), closed)] to keep pen-up travel short: see
    :func:`fivebar.runtime.drawing.order.order_strokes` (k-d tree nearest neighbour from
    ``start``, default the lower-left corner, then 2-opt; strokes meeting within
    ``join_tol``, default 1e-6 of the extent, joined). Returns a list of (n, 2) arrays."""
    from .order import order_strokes as _order
    return _order(strokes, start, join_tol, budget_s)
