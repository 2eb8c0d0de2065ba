"""The one definition of agreement between an answer and its independent check, and its tolerances.

Every comparison is relative to the problem's own scale: the band around a reference ``r`` is
``rtol · (|r| + scale)``, where ``scale`` is the size of the quantity compared when ``r`` alone may be
near zero (force closure's ε: ``κ = min(1, λℓ)``, its upper bound; friction grasps' ε: the unit normal
component of the primitive wrenches), and 0 where the reference itself is the scale (finger forces,
which are bounded below by ``W/μ`` or by the unit push). No comparison uses a bare absolute.

The tolerances are named here, one per kind of comparison; a family that needs a different one
names it here with the reason, never as a private constant.
"""
from __future__ import annotations

import math

#: An NLP's value against an independent reference (closed form, Proposition 3, the primal game,
#: qhull, a bisection certificate, dense sampling): prehension, semiclosure and force closure.
RTOL = 1e-5
#: Friction grasps (issue 12): the certified bracket must close to this relative gap, and the NLP's
#: value must match qhull's ε at the NLP's own grip to it.
BRACKET_RTOL = 1e-6
#: ``optigrip compare``: another solver's answer against the certified answer of the same problem (the
#: plugins stop at their own tolerances, looser than the certificates').
COMPARE_RTOL = 1e-4
#: ε's own scale for friction grasps: the primitive wrenches' force parts are unit vectors.
EPSILON_UNIT = 1.0
#: The two-contact bisection certificate's bracket is closed to ``BRACKET_RTOL · BISECTION_SCALE`` =
#: 1e-9 of ε's unit scale; comparing a bracket end with the answer allows that much besides the gap.
BISECTION_SCALE = 1e-3


def _finite(*xs) -> bool:
    return all(x is not None and math.isfinite(float(x)) for x in xs)


def band(reference: float, rtol: float = RTOL, scale: float = 0.0) -> float:
    """The half-width of agreement around ``reference``: ``rtol · (|reference| + scale)``."""
    return rtol * (abs(float(reference)) + scale)


def agree(value: float | None, reference: float | None, rtol: float = RTOL, scale: float = 0.0) -> bool:
    """``|value − reference| ≤ rtol · (|reference| + scale)``; two Nones (both: no answer) agree, one None
    or a non-finite number does not."""
    if value is None or reference is None:
        return value is None and reference is None
    return _finite(value, reference) and abs(float(value) - float(reference)) <= band(reference, rtol, scale)


def above(value: float, reference: float, rtol: float = RTOL, scale: float = 0.0) -> bool:
    """``value`` exceeds ``reference`` by more than the band (e.g. a certified bound beats an answer)."""
    return float(value) > float(reference) + band(reference, rtol, scale)


def below(value: float, reference: float, rtol: float = RTOL, scale: float = 0.0) -> bool:
    """``value`` is under ``reference`` by more than the band."""
    return float(value) < float(reference) - band(reference, rtol, scale)


def within(value: float, lower: float, upper: float, rtol: float = RTOL, scale: float = 0.0) -> bool:
    """``value`` lies in the bracket ``[lower, upper]`` up to the band at each end."""
    return not below(value, lower, rtol, scale) and not above(value, upper, rtol, scale)


#: How many units of the coordinates' round-off a re-derived value may differ by (a value computed from
#: differences of coordinates carries a few of them; 64 leaves room for the longer chains of the checks).
ROUNDOFF_UNITS = 64.0


def input_roundoff(vertices, size: float | None = None) -> float:
    """The relative precision of a part's own numbers: coordinates of magnitude ``R`` are known to
    ``eps · R``, so lengths, normals and torques derived from them are known to about ``eps · R / size``
    of the part's size (1e-8 for a unit part moved by 4e8).  Checks that re-derive a value from the raw
    coordinates compare with ``max(rtol, ROUNDOFF_UNITS · input_roundoff)``, never a bare constant."""
    import numpy as np

    v = np.asarray(vertices, dtype=float)
    if size is None:
        size = float((v.max(axis=0) - v.min(axis=0)).max())
    return float(np.finfo(float).eps * np.abs(v).max() / max(size, np.finfo(float).tiny))

