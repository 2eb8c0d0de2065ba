"""Four fingers in the NLP's terms: a :class:`~models.closure.FingerLine` per finger (direction, affine
torque, fraction box), built from a polygon problem or from paper 001's raw wrench form, and the
numeric parameter vector / instance of :mod:`formulations.force_closure.nlp`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from optigrip.formulations.backend import Instance
from optigrip.formulations.force_closure.nlp import N_FINGERS, N_PARAMS
from optigrip.models.closure import FingerLine
from optigrip.models.polygon import Polygon
from optigrip.models.spec import Problem
from optigrip.models.wrench import angle_direction, resolve_torque_weight, unit_wrench


@dataclass(frozen=True)
class Fingers:
    """Four fingers: their lines, which are fixed, their edges (None in raw form) and ``λ``."""

    lines: tuple[FingerLine, ...]
    fixed: tuple[bool, ...]
    edges: tuple[int | None, ...]
    torque_weight: float
    raw: bool = False
    given_angles: tuple[float, ...] | None = None  # raw form: the angles as the user wrote them

    @property
    def free(self) -> tuple[int, ...]:
        return tuple(k for k in range(N_FINGERS) if not self.fixed[k])

    @property
    def angles(self) -> np.ndarray:
        """Force directions as angles (the user's own in raw form, else ``atan2`` of the normals)."""
        if self.given_angles is not None:
            return np.array(self.given_angles)
        return np.array([np.arctan2(ln.direction[1], ln.direction[0]) for ln in self.lines])

    def torques(self, at) -> np.ndarray:
        """Torque of each finger's unit force at fractions ``at`` (not weighted by ``λ``)."""
        return np.array([ln.tau0 + a * ln.tau1 for ln, a in zip(self.lines, at)])

    def torque_range(self, k: int) -> tuple[float, float]:
        """``R_k``: the torques finger ``k`` can produce over its fraction box, increasing."""
        ln = self.lines[k]
        a, b = ln.tau0 + ln.lo * ln.tau1, ln.tau0 + ln.hi * ln.tau1
        return (min(a, b), max(a, b))

    def fraction_of_torque(self, k: int, tau: float) -> float:
        ln = self.lines[k]
        return float((tau - ln.tau0) / ln.tau1) if ln.tau1 != 0 else ln.lo

    def wrenches(self, at) -> np.ndarray:
        """The 4x3 unit wrenches ``(d_x, d_y, λ τ)`` at fractions ``at``."""
        return np.array([unit_wrench(ln.direction, t, self.torque_weight)
                         for ln, t in zip(self.lines, self.torques(at))])

    def box(self) -> tuple[np.ndarray, np.ndarray]:
        return (np.array([ln.lo for ln in self.lines]), np.array([ln.hi for ln in self.lines]))

    # --- scales: every tolerance and the NLP's numbers are relative to these ---------------------
    @property
    def torque_scale(self) -> float:
        """``ℓ``: the largest ``|τ|`` any finger reaches over its box (1 if every torque is 0)."""
        ell = max(max(abs(ln.tau0 + ln.lo * ln.tau1), abs(ln.tau0 + ln.hi * ln.tau1)) for ln in self.lines)
        return ell if ell > 0.0 else 1.0

    @property
    def zeta(self) -> float:
        """``ζ = λℓ``: the largest ``|λτ|``, the size of the wrenches' torque coordinate."""
        return self.torque_weight * self.torque_scale

    @property
    def epsilon_scale(self) -> float:
        """``κ = min(1, ζ)``: an upper bound of ε over the box, the scale ε is judged on."""
        return min(1.0, self.zeta)

    def epsilon_at(self, at) -> float:
        """ε of the grip at fractions ``at``: the signed distance from the origin to the nearest face.

        Evaluated directly from the four wrenches (faces ``(b−a)×(c−a)``, ``det(a, b, c)``), for either
        closure orientation: the quality of the grip actually returned, without the NLP's epigraph slack.
        """
        w = self.wrenches(np.clip(np.asarray(at, dtype=float), *self.box()))
        d = np.empty(4)
        for m in range(4):
            a, b, c = w[[k for k in range(4) if k != m]]
            n = np.linalg.norm(np.cross(b - a, c - a))
            d[m] = (-1) ** m * float(np.dot(a, np.cross(b, c))) / n if n > 0 else 0.0
        return float(max(d.min(), (-d).min()))  # s = +1 or s = -1; at most one is positive

    def epsilon_from_nlp(self, x) -> float:
        """ε of an NLP solution ``x = [at; t]`` (``t = ε/κ``): evaluated at its fractions."""
        return self.epsilon_at(np.asarray(x, dtype=float)[:N_FINGERS])

    @property
    def normalized_lines(self) -> tuple[FingerLine, ...]:
        """The lines with torques divided by ``ℓ`` (pair them with ``λ = 1/ℓ·ζ``, or ``1`` for signs)."""
        ell = self.torque_scale
        return tuple(FingerLine(ln.direction, ln.tau0 / ell, ln.tau1 / ell, ln.lo, ln.hi) for ln in self.lines)

    def sign_test(self) -> tuple[tuple[FingerLine, ...], float]:
        """``(lines, torque_weight)`` for the closure sign test with O(1) determinants.

        The signs of the determinants do not change when ``λ`` and the torques are scaled by positive
        factors, so the test runs on the normalized lines with weight 1.
        """
        return self.normalized_lines, 1.0


def edge_line(poly: Polygon, center, edge: int, lo: float, hi: float) -> FingerLine:
    tau0, tau1 = poly.torque_line(edge, center)
    return FingerLine(poly.inward_normal(edge), tau0, tau1, lo, hi)


def on_edges(poly: Polygon, center, edges, margin: float, torque_weight: float) -> Fingers | None:
    """All four fingers free on ``edges`` (the search's multisets); None if an edge has no room."""
    lines = []
    for e in edges:
        box = poly.fraction_interval(e, margin)
        if box is None:
            return None
        lines.append(edge_line(poly, center, e, *box))
    return Fingers(tuple(lines), (False,) * N_FINGERS, tuple(int(e) for e in edges), torque_weight)


def torque_weight(problem: Problem) -> float:
    """The ``λ`` the problem uses (``auto``: ``1/ρ`` for a polygon, 1 in the raw wrench form)."""
    return resolve_torque_weight(problem.spec.torque_weight, problem.polygon, problem.center)


def from_problem(problem: Problem) -> Fingers:
    """The problem's own four fingers (polygon form with ``fingers``, or the raw wrench form)."""
    spec = problem.spec
    lam = torque_weight(problem)
    if problem.raw_form:
        lines = [FingerLine(angle_direction(w.angle), float(w.torque), 0.0, 0.0, 0.0) for w in spec.wrenches]
        lo, hi = spec.free.torque_range
        lines.append(FingerLine(angle_direction(spec.free.angle), float(lo), float(hi - lo), 0.0, 1.0))
        angles = tuple(float(w.angle) for w in spec.wrenches) + (float(spec.free.angle),)
        return Fingers(tuple(lines), (True, True, True, False), (None,) * N_FINGERS, lam, raw=True,
                       given_angles=angles)
    poly, center = problem.polygon, problem.center
    lines, fixed = [], []
    for f in spec.fingers:
        if f.at is not None:
            lines.append(edge_line(poly, center, f.edge, float(f.at), float(f.at)))
        else:
            lines.append(edge_line(poly, center, f.edge, *poly.fraction_interval(f.edge, spec.margin)))
        fixed.append(f.at is not None)
    return Fingers(tuple(lines), tuple(fixed), tuple(f.edge for f in spec.fingers), lam)


def params(fingers: Fingers, orientation: int) -> np.ndarray:
    """The NLP's ``p`` for these fingers and closure orientation ``s`` (normalized, see :mod:`.nlp`)."""
    p = np.empty(N_PARAMS)
    for k, ln in enumerate(fingers.normalized_lines):
        p[4 * k:4 * k + 4] = (ln.direction[0], ln.direction[1], ln.tau0, ln.tau1)
    p[-3:] = (fingers.zeta, fingers.epsilon_scale, orientation)
    return p


def instance(fingers: Fingers, orientation: int, at0) -> Instance:
    """One solve: parameters, start ``[at0, t=0]`` (feasible when ``at0`` is a closure witness), bounds."""
    lo, hi = fingers.box()
    x0 = np.r_[np.clip(np.asarray(at0, dtype=float), lo, hi), 0.0]
    return Instance(p=params(fingers, orientation), x0=x0, lbx=np.r_[lo, -np.inf], ubx=np.r_[hi, np.inf])


def equilibrium_forces(w: np.ndarray) -> np.ndarray:
    """Finger force shares ``β ≥ 0``, ``Σβ = 1``, with ``Σ β_k ω_k = 0`` (the null vector of the wrenches)."""
    _, _, vt = np.linalg.svd(w.T)
    beta = vt[-1]
    beta = beta / beta.sum() if abs(beta.sum()) > 1e-300 else beta
    return beta
