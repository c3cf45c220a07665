"""Form-free candidates, one per place in the chain where an unmodelled force can act, each a
flexible shape fitted with regularisation and read back as a place and a shape class
(``reading.ShapeReading``): a verdict names where and what shape, not which module.

Modules (each defines ``EFFECT``, an ``tuner.effects.Effect`` with ``place`` and ``read_shape``, so it
composes, simulates and fits like any library effect, in the one simulation core):
``reading`` the places, the shape classes, the curve classifier every shape reads with;
``library`` the parametric effects and the faults read the same way (``read`` picks the reader);
``context`` what a reading needs to know of the records (the ranges they cover).
``pivots`` (``pivots_shape``) friction and presliding: Maxwell-slip elements whose loop is fitted.
``damper_mount`` (``damper_mount_shape``) parallel Maxwell branches: a frequency-dependent mount.
``cushion`` (``cushion_shape``) a payload share on a spring of fitted shape (hinges per side), a
relaxing branch and a slipping element, that lets go of its payload above 1 g of pull.
``frame`` (``frame_shape``) the frame under the suspension on a spring of fitted shape (its sides apart)
with a slipping joint.
A shape module that holds library effects as special cases says how in ``LIBRARY_FORMS`` ({library
effect name: its fitted values -> this shape's values}); the diagnosis starts such a shape again from
that effect's fit when its own ended above it (``tuner.analysis.diagnosis.candidates``).
``main_spring`` (``main_spring_shape``) and ``damper`` (``damper_shape``): hinges in travel and in
relative velocity at shares of the records' reach (``knots``), fitted with a ridge whose strength is
chosen on held-out train data (``freedom``).
``SHAPE_EFFECTS``: name -> Effect of the shape modules (not among the diagnosis's default candidates).
"""

from __future__ import annotations

import importlib

from .reading import PLACES, SHAPES, Curve, ShapeReading, classify_curve, curve_grid

SHAPE_MODULES = ("pivots", "damper_mount", "cushion", "main_spring", "damper", "frame")
SHAPE_EFFECTS = {}
for _m in SHAPE_MODULES:
    _e = importlib.import_module(f"{__name__}.{_m}").EFFECT
    SHAPE_EFFECTS[_e.name] = _e


def read(member, values: dict, baseline: dict, context: dict | None = None) -> ShapeReading:
    """The place and shape class of one fitted member of a candidate (an effect, a form-free shape or a
    fault): its own ``read_shape`` when it has one, else the library's reading (``library``)."""
    if getattr(member, "read_shape", None) is not None:
        return member.read_shape(values, baseline, context or {})
    from .library import read_library

    return read_library(member, values, baseline, context)


__all__ = [
    "Curve",
    "PLACES",
    "SHAPES",
    "SHAPE_EFFECTS",
    "SHAPE_MODULES",
    "ShapeReading",
    "classify_curve",
    "curve_grid",
    "read",
]
