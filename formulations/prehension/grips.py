"""Candidates (which features the fingers touch) and evaluated grips, plus the NLP solves of a
candidate through the compiled structures of :mod:`nlp`.

Every NLP answer is re-evaluated with the independent numpy evaluator of :mod:`analytic` before it is
trusted, so a grip's numbers (forces, shares, sides) never come from the NLP's own expressions.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from optigrip.formulations import backend
from optigrip.formulations.prehension import analytic, nlp
from optigrip.formulations.prehension.geometry import Feature, kinds
from optigrip.formulations.prehension.options import nlp_attempts


@dataclass(frozen=True, eq=False)
class Candidate:
    """Three features (``"triple"``, edges first) or an anti-parallel pair (``"pair"``: finger 1 on
    ``features[0]``, fingers 2 and 3 on ``features[1]``).  ``order[k]`` is the user's finger index of
    internal finger k (identity in a search)."""

    kind: str
    features: tuple[Feature, ...]
    order: tuple[int, ...] = (0, 1, 2)

    @property
    def kinds(self) -> str:
        return "AP" if self.kind == "pair" else kinds(self.features)

    @property
    def finger_features(self) -> tuple[Feature, ...]:
        """Feature of each internal finger (a pair's edge b appears twice)."""
        return self.features if self.kind == "triple" else (self.features[0], self.features[1], self.features[1])

    @property
    def label(self) -> str:
        return " + ".join(f.label for f in self.finger_features)


@dataclass(frozen=True, eq=False)
class Grip:
    """An admissible grip of a candidate, evaluated in the local frame (G at the origin)."""

    candidate: Candidate
    Q: float                     # quality: total force = W / (mu Q)
    sigma: np.ndarray            # force shares
    lam: np.ndarray              # barycentric coordinates of G (vertical loads / W)
    points: np.ndarray           # contact points, local frame
    directions: np.ndarray       # unit force directions
    fractions: tuple             # per finger: edge fraction or None
    sides: tuple                 # per finger: +1 ahead, -1 behind (vertex), None (edge)
    H: np.ndarray | None = None
    method: str = ""
    solution: backend.Solution | None = None
    extra: dict = field(default_factory=dict)

    def score(self, objective: str) -> float:
        """The maximised quantity: ``Q`` (total) or ``Q / max sigma`` (max)."""
        return self.Q if objective == "total" else self.Q / float(np.max(self.sigma))

    def forces(self, weight: float, mu: float) -> tuple[float, float]:
        """(total force, largest force) for weight W and friction mu."""
        total = weight / (mu * self.Q) if self.Q > 0 else np.inf
        return total, total * float(np.max(self.sigma))

    def clearance(self) -> float:
        """Smallest distance (world length) of an edge contact from its edge's ends."""
        d = [min(x, 1 - x) * f.length for f, x in zip(self.candidate.finger_features, self.fractions)
             if x is not None]
        return float(min(d)) if d else 0.0


#: Admissibility tolerance for grips returned by an NLP (its constraint tolerance is ~1e-8).
NLP_TOL = 1e-7


def grip_at(cand: Candidate, H=None, fractions=None, method: str = "", solution=None, tol: float = 1e-9,
            **extra) -> Grip | None:
    """Evaluate a candidate at ``H`` (triple) or ``fractions`` (pair); None when not admissible."""
    feats = cand.finger_features
    if cand.kind == "pair":
        Q, sigma, lam, P = analytic.pair_quality(feats[0], feats[1], fractions, tol=tol)
        if Q <= 0:
            return None
        D = np.array([feats[0].n, feats[1].n, feats[1].n])
        return Grip(cand, Q, sigma, lam, P, D, tuple(float(x) for x in fractions), (None, None, None),
                    None, method, solution, extra)
    Q, sides, sigma, lam, P, D = analytic.triple_quality(feats, np.asarray(H, dtype=float)[None, :], tol=tol)
    if Q[0] <= 0:
        return None
    fr = tuple(float((H - f.a) @ f.e / (f.e @ f.e)) if f.kind == "E" else None for f in feats)
    sd = tuple(None if f.kind == "E" else int(s) for f, s in zip(feats, sides[0]))
    return Grip(cand, float(Q[0]), sigma[0], lam[0], P[0], D[0], fr, sd, np.asarray(H, dtype=float), method,
                solution, extra)


# --- NLP solves ------------------------------------------------------------------------------------
def _signed_area(P) -> float:
    return float((P[1, 0] - P[0, 0]) * (P[2, 1] - P[0, 1]) - (P[1, 1] - P[0, 1]) * (P[2, 0] - P[0, 0]))


def triple_instance(cand: Candidate, H0, objective: str = "total") -> backend.Instance | None:
    """The NLP instance started at ``H0``, its sign pattern (o, sA, sides) read off the grip there."""
    g = grip_at(cand, H=H0)
    if g is None:
        return None
    D = g.directions
    o = np.sign(D[1, 0] * D[2, 1] - D[1, 1] * D[2, 0])
    sides = [s for s in g.sides if s is not None]
    return nlp.triple_instance(cand.features, H0, o, np.sign(_signed_area(g.points)), sides, box=100.0,
                               t0=g.score(objective))


def pair_instance(cand: Candidate, x0, objective: str = "total") -> backend.Instance:
    one, two = cand.features
    g = grip_at(cand, fractions=x0)
    P = np.array([one.a + x0[0] * one.e, two.a + x0[1] * two.e, two.a + x0[2] * two.e])
    return nlp.antiparallel_instance(one, two, x0, np.sign(_signed_area(P)) or 1.0,
                                     t0=g.score(objective) if g is not None else 0.0)


def structure(cand: Candidate, objective: str):
    return nlp.antiparallel_nlp(objective) if cand.kind == "pair" else nlp.triple_nlp(cand.kinds, objective)


def solve_nlp(cand: Candidate, objective: str, inst: backend.Instance, solver: str, options) -> Grip | None:
    """Solve one instance; the answer re-evaluated independently (None if not admissible)."""
    nlp = structure(cand, objective)
    sol = backend.solve_attempts(nlp, inst, nlp_attempts(solver, options))
    if not np.all(np.isfinite(sol.x)):
        return None
    if cand.kind == "pair":
        g = grip_at(cand, fractions=np.clip(sol.x[:3], inst.lbx[:3], inst.ubx[:3]), method="nlp", solution=sol,
                    tol=NLP_TOL)
    else:
        g = grip_at(cand, H=sol.x[:2], method="nlp", solution=sol, tol=NLP_TOL)
    return g


def pair_start(cand: Candidate) -> np.ndarray | None:
    """A start inside the pair's box with finger 1 between 2 and 3 (None: the edges do not overlap)."""
    one, two = cand.features
    u = two.e / np.linalg.norm(two.e)
    sa = sorted(float(u @ (one.a + x * one.e)) for x in (one.lo, one.hi))
    sb = (float(u @ (two.a + two.lo * two.e)), float(u @ (two.a + two.hi * two.e)))
    lo, hi = max(sa[0], sb[0]), min(sa[1], sb[1])
    if lo >= hi:
        return None
    s1 = (lo + hi) / 2
    s2, s3 = (sb[0] + s1) / 2, (s1 + sb[1]) / 2
    ua, ub = u @ one.a, u @ two.a
    return np.array([(s1 - ua) / (u @ one.e), (s2 - ub) / (u @ two.e), (s3 - ub) / (u @ two.e)])
