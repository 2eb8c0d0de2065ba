"""Independent references and sampling baselines, callable on their own (what benchmarks compare with).

* :func:`proposition3`: paper 001's analytic case enumeration for one free finger (raw wrench form);
* :func:`contact_sampler`: the exact ε of many contact placements at once, vectorised with numpy, for a
  force-closure or friction-grasp problem, with each edge's admissible fraction range: what a
  practitioner's random-sampling baseline scores its samples with;
* :func:`edge_triple_optimum`: docs/theory.md §2's closed form (else its boundary enumeration) for three fingers
  on three given edges of a prehension problem — the quality ``Q`` (total force ``W/(μQ)``) and ``H*``;
  :func:`closed_forms` times the closed form alone over many problems;
* :func:`friction_bound`: which bound the friction-grasp branch and bound proves its answers with (the
  second-order bound, or the first-order one it replaced — for side-by-side comparisons);
* :func:`placement_box`, :func:`box_quality`, :func:`box_worst_case`, :func:`robust_optimum`: placement
  error (docs/theory.md §5) — a grip's exact worst case over ``±δ`` and the certified robust optimum on fixed edges.

Importing this module loads numpy and the families' geometry (no solver).
"""
from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

__all__ = ["ContactSampler", "EdgeTripleOptimum", "box_quality", "box_worst_case", "closed_forms", "contact_sampler",
           "edge_triple_optimum", "friction_bound", "placement_box", "proposition3", "robust_optimum"]


def proposition3(angles: Sequence[float], torques: Sequence[float], free_angle: float,
                 torque_range: tuple[float, float], torque_weight: float = 1.0):
    """Paper 001's Proposition 3 for three fixed wrenches (``angles`` of their forces in radians, their
    ``torques``) and a free one (its force angle and the range of its torque): the optimum ``Q``,
    ``tau_opt``, ``R_fc`` and every candidate it compared (a record with those attributes)."""
    from optigrip.formulations import force_closure

    return force_closure.enumerate_case(list(angles), list(torques), float(free_angle), tuple(torque_range),
                                        float(torque_weight))


@dataclass(frozen=True)
class EdgeTripleOptimum:
    """The optimum of three prehension fingers on given edges: ``Q`` (the total force is ``W/(μQ)``; 0: no
    grip), the common point ``H`` of the lines of action (the part's frame; None without a grip), and the
    route (``closed-form``, ``enumeration``, ``direction-test``, ``empty-region``)."""

    Q: float
    H: tuple[float, float] | None
    method: str


def _edge_features(problem, edges):
    from optigrip.formulations import prehension

    edges = [c.edge for c in problem.spec.contacts] if edges is None else list(edges)
    frame = prehension.frame_for(problem.polygon, problem.center)
    return frame, tuple(prehension.edge_feature(problem.polygon, int(e), frame, problem.spec.margin) for e in edges)


def edge_triple_optimum(problem, edges: Sequence[int] | None = None) -> EdgeTripleOptimum:
    """docs/theory.md §2 for three fingers on ``edges`` (default: the problem's ``contacts``) of a prehension problem,
    by the analytic route alone (no NLP): the closed form ``H*`` where it lands, else the enumeration."""
    from optigrip.formulations import prehension

    frame, feats = _edge_features(problem, edges)
    a = prehension.edge_triple(feats)
    H = None if a.H is None else tuple(float(x) for x in frame.to_world(a.H))
    return EdgeTripleOptimum(float(a.Q), H, a.method)


def closed_forms(problems) -> Callable[[], list]:
    """A function evaluating docs/theory.md §2's closed form ``H*`` (no admissibility test, no enumeration) of every
    one of ``problems``' three edge contacts, their features prepared once: what a timing of the closed
    form alone measures."""
    from optigrip.formulations import prehension

    prepared = [_edge_features(p, None)[1] for p in problems]
    return lambda: [prehension.edge_closed_form(f) for f in prepared]


@dataclass(frozen=True)
class ContactSampler:
    """Exact ε of contact placements on a problem's part: ``epsilon(edges, at)`` for ``edges`` (N, k)
    edge indices and ``at`` (N, k) fractions along them; ``lo``/``hi`` (per edge) the admissible fractions
    (NaN for an edge with no room); ``contacts`` the k a placement has."""

    lo: np.ndarray
    hi: np.ndarray
    contacts: int
    epsilon: Callable[[np.ndarray, np.ndarray], np.ndarray]

    @property
    def n_edges(self) -> int:
        return len(self.lo)


def contact_sampler(problem) -> ContactSampler:
    """A :class:`ContactSampler` for a ``force-closure`` (four frictionless fingers) or ``friction-grasp``
    problem (its contacts, μ and quality), with the problem's λ and margin."""
    if problem.kind == "force-closure":
        from optigrip.formulations import force_closure as fc
        from optigrip.formulations.edges import EdgeArrays

        ed = EdgeArrays.from_polygon(problem.polygon, problem.center, problem.spec.margin,
                                      fc.torque_weight(problem))
        return ContactSampler(ed.lo, ed.hi, 4, lambda edges, at: fc.epsilon(ed, np.asarray(edges),
                                                                            np.asarray(at, float)))
    if problem.kind == "friction-grasp":
        from optigrip.formulations import friction

        spec, poly, g = problem.spec, problem.polygon, problem.center
        lam, mu, quality = friction.torque_weight(spec, poly, g), float(spec.friction), spec.quality

        def epsilon(edges, at):
            a = np.asarray(at, float)
            b = friction.make_batch(poly, g, np.asarray(edges), a, a, mu, lam, quality)
            W = np.concatenate([b.D, (b.Z0 + b.Z1 * a[:, b.owner])[..., None]], axis=-1)
            return friction.epsilon_batch(W, quality, b.per)

        return ContactSampler(np.zeros(poly.n), np.ones(poly.n), spec.n_contacts, epsilon)
    raise ValueError(f"no contact sampler for {problem.kind!r}; it covers force-closure and friction-grasp")


@contextmanager
def friction_bound(order: str) -> Iterator[None]:
    """Within the block, friction-grasp searches prove their answers with the ``"second"``-order bound
    (the default: :mod:`optigrip.formulations.friction.second_order`) or the ``"first"``-order one alone
    (exact support over the box for directions fixed at its centre; gaps close as O(width))."""
    from optigrip.formulations import friction

    with friction.bound_order(order):
        yield


# --- placement error (docs/theory.md §5, issue 21) ----------------------------------------------------------
def placement_box(problem, edges, at, delta: float, quality: str = "l1", friction: float = 0.0,
                  torque_weight: float | None = None, margin: float = 0.0):
    """The box of fingers on ``edges`` at fractions ``at``, each ``±delta`` (a length) along its edge,
    clipped to the edge and ``margin``; ``quality`` ``l1``/``linf`` (ε) or ``total``/``max`` (semiclosure
    F); λ defaults to ``1/ρ``.  Score it with :func:`box_quality` and :func:`box_worst_case`."""
    from optigrip.formulations.robust import corners

    lam = 1.0 / problem.polygon.radius_about(problem.center) if torque_weight is None else float(torque_weight)
    return corners.box(problem.polygon, problem.center, list(edges), np.asarray(at, float), float(delta),
                       quality, float(friction), lam, margin)


def box_quality(box, at) -> np.ndarray:
    """The exact quality of the box's grips at fractions ``at`` (rows), vectorised (ε ≥ 0 or F)."""
    from optigrip.formulations.robust import corners

    return corners.values(box, np.atleast_2d(at))


def box_worst_case(box):
    """The exact worst case over the box (the corner theorem): ``.value``, ``.side`` (low/high), ``.at``."""
    from optigrip.formulations.robust import corners

    return corners.worst_case(box)


def robust_optimum(problem, edges, delta: float, friction: float = 0.0, torque_weight: float | None = None,
                   margin: float = 0.0):
    """The certified robust optimum on fixed ``edges`` for four primitive wrenches (four frictionless
    fingers, or two with friction): ``.lower``/``.upper`` bracket ``max`` over centres of the worst ε over
    ``±delta``, ``.centre`` the grip, ``.nominal`` the edges' best ε."""
    from optigrip.formulations.robust.optimum import robust_optimum as solve

    lam = 1.0 / problem.polygon.radius_about(problem.center) if torque_weight is None else float(torque_weight)
    return solve(problem.polygon, problem.center, list(edges), float(friction), lam, float(delta), margin)
