"""Drawing DXF files with the five-bar (thesis section 7.1, "OpenDXF", figs 40-41).

    from fivebar.runtime.drawing import draw
    result = draw("examples/drawings/house.dxf", out="out/house", true_size=True)

Modules: :mod:`.dxf` (reading with ezdxf), :mod:`.order` (stroke order, k-d tree + 2-opt), :mod:`.fit` (the usable workspace and the
largest fit), :mod:`.trajectory` (time law, joint set-points, drive check), :mod:`.client`
(the HIL client streaming set-points), :mod:`.evaluate` (traced path vs drawing),
:mod:`.preview` (figures), :mod:`.api` (the pipeline), :mod:`.cli` (``fivebar draw``),
:mod:`.defaults`. The names below are loaded on first use, so that ``fivebar`` starts
without SciPy's image tools or ezdxf.
"""
from importlib import import_module

_WHERE = {
    "draw": "api", "prepare": "api", "DrawResult": "api", "DrawingRunError": "api", "DEFAULT_TOLERANCE": "defaults",
    "Drawing": "dxf", "DrawingError": "dxf", "DrawingWarning": "dxf", "flatten": "dxf", "order_strokes": "dxf",
    "read_dxf": "dxf", "DEFAULT_CONDITIONING": "defaults", "Transform": "fit", "fit_drawing": "fit",
    "usable": "fit", "Limits": "trajectory", "Plan": "trajectory", "plan": "trajectory", "stream": "client",
    "plan_order": "order", "apply_order": "order",
}

__all__ = sorted(_WHERE)


def __getattr__(name):
    if name in _WHERE:
        return getattr(import_module(f".{_WHERE[name]}", __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
