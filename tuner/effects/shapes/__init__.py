"""Form-free candidates, one per place in the chain where an unmodelled force can act, each a
flexible shape fitted with regularisation and read back as a place and a shape class
(``reading.ShapeReading``): a verdict names where and what shape, not which module.

Modules (each defines ``EFFECT``, an ``tuner.effects.Effect`` with ``place`` and ``read_shape``, so it
composes, simulates and fits like any library effect, in the one simulation core):
``reading`` the places, the shape classes, the curve classifier every shape reads with.
"""
from __future__ import annotations

from .reading import PLACES, SHAPES, Curve, ShapeReading, classify_curve, curve_grid

__all__ = ["Curve", "PLACES", "SHAPES", "ShapeReading", "classify_curve", "curve_grid"]
