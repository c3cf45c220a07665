"""Form-free candidates, one per place in the chain where an unmodelled force can act, each a
flexible shape fitted with regularisation and read back as a place and a shape class
(``reading.ShapeReading``): a verdict names where and what shape, not which module.

Modules (each defines ``EFFECT``, an ``tuner.effects.Effect`` with ``place`` and ``read_shape``, so it
composes, simulates and fits like any library effect, in the one simulation core):
``reading`` the places, the shape classes, the curve classifier every shape reads with;
``library`` the parametric effects and the faults read the same way (``read`` picks the reader).
"""
from __future__ import annotations

from .reading import PLACES, SHAPES, Curve, ShapeReading, classify_curve, curve_grid

__all__ = ["Curve", "PLACES", "SHAPES", "ShapeReading", "classify_curve", "curve_grid", "read"]


def read(member, values: dict, baseline: dict, context: dict | None = None) -> ShapeReading:
    """The place and shape class of one fitted member of a candidate (an effect, a form-free shape or a
    fault): its own ``read_shape`` when it has one, else the library's reading (``library``)."""
    if getattr(member, "read_shape", None) is not None:
        return member.read_shape(values, baseline, context or {})
    from .library import read_library
    return read_library(member, values, baseline, context)
