"""Values as JSON can hold them (numpy types to Python, non-finite floats to null): shared by the result
records (:mod:`optigrip.models.result`, :mod:`optigrip.models.robustness`) without an import circle."""
from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np


def jsonable(value):
    """A value as JSON can hold it: numpy types to Python, non-finite floats to null, -0 to 0."""
    if isinstance(value, np.ndarray):
        return [jsonable(v) for v in value.tolist()]
    if isinstance(value, (np.floating, float)):
        v = float(value)
        return (v + 0.0) if math.isfinite(v) else None  # + 0.0 turns -0.0 into 0.0
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    return value
