"""A generated NumPy law evaluated on Python floats, for a per-sample loop.

The laws of the closed loop are written once (derive/laws.py) and generated as NumPy
(``fivebar.generated.laws``), broadcasting over any batch. A loop that runs one sample at
a time on two joints pays NumPy's per-call overhead (~1 us per ufunc on a 2-vector, ~15 us
per PID step) for a few flops. :func:`scalar_law` runs the *same generated code object*
with ``np`` bound to scalar stand-ins from :mod:`math` and :mod:`operator` (np.where ->
a conditional, np.sign -> the sign of a float, ...): the same arithmetic in the same order,
so the results are bit-identical to the NumPy law's on floats (tests/test_drawing_client.py
checks it over random inputs and every branch), at ~1 us per call.

A law that uses a NumPy function the stand-ins lack fails at once, naming it.
"""
from __future__ import annotations

import builtins
import math
import operator
import types

__all__ = ["scalar_law"]


def _sign(x):
    return (x > 0) - (x < 0)


def _where(c, a, b):
    return a if c else b


class _ScalarNumPy:
    """The part of NumPy's namespace the generated laws use, on Python floats."""

    where = staticmethod(_where)
    less = staticmethod(operator.lt)
    less_equal = staticmethod(operator.le)
    greater = staticmethod(operator.gt)
    greater_equal = staticmethod(operator.ge)
    equal = staticmethod(operator.eq)
    not_equal = staticmethod(operator.ne)
    logical_and = staticmethod(operator.and_)
    logical_or = staticmethod(operator.or_)
    sign = staticmethod(_sign)
    minimum = staticmethod(min)
    maximum = staticmethod(max)
    abs = staticmethod(abs)
    absolute = staticmethod(abs)
    exp = staticmethod(math.exp)
    sqrt = staticmethod(math.sqrt)
    sin = staticmethod(math.sin)
    cos = staticmethod(math.cos)
    tanh = staticmethod(math.tanh)
    pi = math.pi

    def __getattr__(self, name):
        raise AttributeError(f"scalar_law: the generated law uses numpy.{name}, which has no scalar stand-in in "
                             f"fivebar.runtime.drawing.scalar (add it there)")


def _names_used_on_np(code) -> set:
    """Attribute names loaded from the global ``np`` in ``code`` (np.where -> 'where')."""
    import dis
    names, last_np = set(), False
    for ins in dis.get_instructions(code):
        if last_np and ins.opname in ("LOAD_ATTR", "LOAD_METHOD"):
            names.add(ins.argval)
        last_np = ins.opname == "LOAD_GLOBAL" and ins.argval == "np"
    return names


def scalar_law(fn):
    """``fn`` (a generated NumPy law) as a function of Python floats, same code and results.

    Raises AttributeError at once if ``fn`` uses a NumPy function without a stand-in.
    """
    shim = _ScalarNumPy()
    for name in _names_used_on_np(fn.__code__):
        getattr(shim, name)
    return types.FunctionType(fn.__code__, {"np": shim, "__builtins__": builtins}, fn.__name__, fn.__defaults__)
