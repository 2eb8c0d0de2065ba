"""The bisection certificate of docs/theory.md §3 for ε with fixed edges and any number of free fingers.

Every face normal ``n_m`` and signed determinant ``D_m`` is affine in the fractions, so for a trial
``t`` the set ``{at in box : t·‖n_m(at)‖ ≤ s·D_m(at), m = 0..3}`` is convex (second-order cones).  Its
emptiness is monotone in ``t``: bisection on ``t`` over conic feasibility problems (Clarabel, its cone
data built here with numpy) brackets the global maximum of ε.  The affine maps are taken numerically (numpy ``cross``/``det`` at
the box origin and the unit fractions), independently of the NLP's symbolic faces.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from optigrip.formulations.bisection import Probe, bisect
from optigrip.formulations.force_closure.verify import epsilon_qhull


@dataclass(frozen=True)
class Certificate:
    """``lower ≤ max ε ≤ upper`` (None: no closure anywhere in the box); witness attains ≥ lower."""

    lower: float | None
    upper: float | None
    orientation: int | None
    witness: np.ndarray | None
    witness_epsilon: float | None
    steps: int

    def details(self) -> dict:
        return {"lower": self.lower, "upper": self.upper, "orientation": self.orientation,
                "witness_epsilon": self.witness_epsilon, "bisection_steps": self.steps}


def _wrenches(dirs, tau0, tau1, lam, at) -> np.ndarray:
    return np.column_stack([dirs, lam * (tau0 + at * tau1)])


def tetra_faces(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Face normals (4x3) and ``(−1)^m det(others)`` (4,) of four wrenches (rows of ``w``)."""
    normals, dets = np.empty((4, 3)), np.empty(4)
    for m in range(4):
        a, b, c = w[[k for k in range(4) if k != m]]
        normals[m] = np.cross(b - a, c - a)
        dets[m] = (-1) ** m * np.linalg.det(np.array([a, b, c]))
    return normals, dets


def affine_faces(dirs, tau0, tau1, lam):
    """``(N0, N1, D0, D1)`` with ``n_m(at) = N0[m] + N1[m] @ at`` and ``D_m(at) = D0[m] + D1[m] @ at``."""
    zero = np.zeros(4)
    N0, D0 = tetra_faces(_wrenches(dirs, tau0, tau1, lam, zero))
    N1, D1 = np.empty((4, 3, 4)), np.empty((4, 4))
    for q in range(4):
        e = np.eye(4)[q]
        Nq, Dq = tetra_faces(_wrenches(dirs, tau0, tau1, lam, e))
        N1[:, :, q], D1[:, q] = Nq - N0, Dq - D0
    return N0, N1, D0, D1


@dataclass(frozen=True)
class Cone:
    """A convex constraint on the fractions ``at``: ``‖b[1:] − A[1:] @ at‖ ≤ b[0] − A[0] @ at`` (a
    second-order cone in Clarabel's ``b − A x ∈ K`` form), e.g. a jaw's opening."""

    b: np.ndarray
    A: np.ndarray


#: Clarabel's statuses that count as solved (cvxpy's ``optimal`` and ``optimal_inaccurate``).
_SOLVED = ("Solved", "AlmostSolved")


def face_level_test(N0, N1, D0, D1, lo, hi, s: int, extra: Sequence[Cone] = ()):
    """``feasible(t)``: a point ``at`` of the box with ``t·‖n_m(at)‖ < s·D_m(at)`` on every face (the grip
    closes with quality ≥ t in orientation ``s``), or None.

    One conic program over ``z = (at, δ)``: maximise ``δ ≤ 1`` subject to the box and, per face, the cone
    ``(s·D_m(at) − δ, t·n_m(at))``; ``extra`` adds further cones (:class:`Cone`).  Its data are built once;
    per level only the rows of ``t·n_m`` are scaled, and Clarabel solves it with its default settings."""
    import clarabel
    from scipy import sparse

    n = len(lo)
    eye = np.eye(n)
    rows = [np.c_[-eye, np.zeros(n)], np.c_[eye, np.zeros(n)], np.r_[np.zeros(n), 1.0][None, :]]
    b = [-np.asarray(lo, float), np.asarray(hi, float), np.ones(1)]
    t_rows = []
    start = 2 * n + 1
    for m in range(len(N0)):  # (s D_m(at) − δ, t n_m(at)) in the second-order cone of dimension 4
        rows.append(np.r_[-s * D1[m], 1.0][None, :])
        b.append(np.array([s * D0[m]]))
        rows.append(np.c_[-N1[m], np.zeros(3)])
        b.append(np.asarray(N0[m], float))
        t_rows.extend(range(start + 1, start + 4))
        start += 4
    for cone in extra:
        rows.append(np.c_[cone.A, np.zeros(len(cone.b))])
        b.append(np.asarray(cone.b, float))
    A, b = np.vstack(rows), np.concatenate(b)
    cones = [clarabel.NonnegativeConeT(2 * n + 1), *(clarabel.SecondOrderConeT(4) for _ in N0),
             *(clarabel.SecondOrderConeT(len(c.b)) for c in extra)]
    P, q = sparse.csc_matrix((n + 1, n + 1)), np.r_[np.zeros(n), -1.0]
    settings = clarabel.DefaultSettings()
    settings.verbose = False

    def feasible(value: float):
        At, bt = A.copy(), b.copy()
        At[t_rows] *= value
        bt[t_rows] *= value
        try:
            sol = clarabel.DefaultSolver(P, q, sparse.csc_matrix(At), bt, cones, settings).solve()
        except Exception:  # Clarabel refused the data (cvxpy's SolverError): no proof either way
            return None
        z = np.asarray(sol.x, dtype=float)
        if str(sol.status) in _SOLVED and np.all(np.isfinite(z)) and z[n] >= (1e-9 if value == 0.0 else 0.0):
            return np.clip(z[:n], lo, hi)
        return None

    return feasible


def bisect_level(feasible, t_max: float, tol: float):
    """``(lower, upper, witness, steps)`` by the shared bisection, or None when no closure at ``t = 0``."""
    wit = feasible(0.0)
    if wit is None:
        return None

    def probe(value: float) -> Probe:
        x = feasible(value)
        return Probe(x is not None, witness=x)

    br = bisect(probe, 0.0, t_max, sense="max", atol=tol, rtol=0.0)
    return br.lower, br.upper, (wit if br.witness is None else br.witness), br.steps + 1


def certify(lines, torque_weight: float = 1.0, tol: float = 1e-8, t_max: float = 1.0) -> Certificate:
    """Bracket ``max ε`` over the fraction boxes of ``lines`` (four :class:`FingerLine`) by bisection.

    The conic problems see O(1) numbers whatever the part's size and ``λ``: torques are divided by
    ``ℓ`` (the largest ``|τ|`` over the boxes), ``ζ = λℓ``, and the bisection runs on ``t' = ε/κ`` with
    ``κ = min(1, ζ)``, which bounds ε (the hull must reach ``(0, 0, ε)``, so ``ε ≤ max|λτ| = ζ``;
    and ``ε ≤ Q_f ≤ 1`` for unit forces, paper 001 Lemma 1).  Each face row is divided by ``ζ``
    (``det ∝ ζ``).  ``tol`` is relative to ``κ``; ``t_max`` (≤ 1) caps ``t'``.
    """
    dirs = np.array([ln.direction for ln in lines], dtype=float)
    tau0 = np.array([ln.tau0 for ln in lines], dtype=float)
    tau1 = np.array([ln.tau1 for ln in lines], dtype=float)
    lo = np.array([ln.lo for ln in lines], dtype=float)
    hi = np.array([ln.hi for ln in lines], dtype=float)
    lam = float(torque_weight)
    ell = float(max(np.abs(tau0 + lo * tau1).max(), np.abs(tau0 + hi * tau1).max())) or 1.0
    zeta = lam * ell
    kappa = min(1.0, zeta)
    N0, N1, D0, D1 = affine_faces(dirs, tau0 / ell, tau1 / ell, zeta)
    N0, N1, D0, D1 = N0 * (kappa / zeta), N1 * (kappa / zeta), D0 / zeta, D1 / zeta
    best = Certificate(None, None, None, None, None, 0)
    steps = 0
    for s in (1, -1):
        found = bisect_level(face_level_test(N0, N1, D0, D1, lo, hi, s), t_max, tol)
        steps += 1 if found is None else found[3]
        if found is None:
            continue  # no closure with this orientation
        a, b, wit, _ = found
        if best.lower is None or kappa * a > best.lower:
            eps = epsilon_qhull(_wrenches(dirs, tau0, tau1, lam, wit))
            best = Certificate(kappa * a, kappa * b, s, wit, eps, 0)
    return Certificate(best.lower, best.upper, best.orientation, best.witness, best.witness_epsilon, steps)
