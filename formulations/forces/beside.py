"""What the forces family adds beside the other families' answers (issue 23 §3): the least friction the
returned grip of a ``friction-grasp`` needs, and the slack of each prehension finger's friction cone.

Small pure functions of a result (and its problem), for the other families' solvers to call where they
build their results; nothing here imports them.
"""
from __future__ import annotations

import numpy as np

from optigrip.formulations.forces.contacts import Contacts
from optigrip.formulations.forces.requirement import nguyen, requirement


def friction_required(fingers, center) -> float | None:
    """μ* of a grip's contacts (result fingers with ``point`` and inward normal ``direction``), every contact
    taking the same μ: the least friction at which the grip is force closure (``inf``: none; None: no grip).

    Closure does not depend on the point torques are taken about, so ``center`` only fixes the frame."""
    fingers = [f for f in fingers if f.point is not None and f.direction is not None]
    if len(fingers) < 2:
        return None
    P = np.array([f.point for f in fingers], dtype=float)
    N = np.array([f.direction for f in fingers], dtype=float)
    N = N / np.linalg.norm(N, axis=1, keepdims=True)
    T = np.c_[-N[:, 1], N[:, 0]]
    contacts = Contacts(P, N, T, (None,) * len(P), np.asarray(center, float))
    return float(nguyen(contacts)) if len(P) == 2 else float(requirement(contacts).mu)  # a jaw: closed form


def cone_slack(friction: float, normal_force: float | None, tangential_load: float | None) -> float | None:
    """The slack of a finger's friction cone, ``μ·F − |w|`` (normal force ``F``, the load ``w`` friction
    carries, in the same units): 0 for a finger about to slip, None when either is unknown."""
    if normal_force is None or tangential_load is None:
        return None
    return float(friction) * float(normal_force) - abs(float(tangential_load))
