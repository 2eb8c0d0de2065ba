"""Paper 001's analytic placement of a fourth finger (Section III): R_fc (eq. 13–19), the force-space
bound Q_f, the internal bound C_ij, the four cases of Proposition 3 with their candidate roots
(quartics ``D_a = D_b`` and eq. 11's ``∂D_k/∂τ = 0``) and the clipping to the edge's range (III-C).

Written with plain floats (``math``) and one batched eigenvalue call for the quartics, and sharing no
code with the NLP.  Torques enter the wrench as ``z = λ τ``; everything is computed in ``z`` and
reported in ``τ``.  Fixed fingers are numbered 1, 2, 3 and the free one is finger 4 (paper order);
``names`` maps them to the user's finger numbers for the report.

Two points the paper leaves implicit are made explicit here (docs/theory.md §3.1 follows the paper otherwise):
eq. 19 divides by ``cos α_2`` (singular for a vertical force, as in Case 3), so the sign test uses the
equivalent Cramer form ``β_a = sin(α_b − α_4)/sin(α_b − α_a)``, ``β_b = sin(α_4 − α_a)/sin(α_b − α_a)``;
and the face ``ω_1 ω_2 ω_3`` (constant in τ_4) is also a face of the tetrahedron, so the reported
``Q`` is ``min(Q(τ_4), D_123)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from optigrip.models.result import interval

INF = math.inf
_EPS = 1e-12


@dataclass(frozen=True)
class Enumeration:
    """Outcome of Proposition 3 for one fourth-finger instance (torques in the user's units)."""

    feasible: bool
    case: int | None
    R_fc: tuple[float, float] | None
    R_4: tuple[float, float]
    Q_f: float
    Q_f_side: str
    C: float
    C_name: str
    tau_opt_free: float | None  # τ_4opt before clipping to R_4 (±inf in Cases 1 and 4)
    tau_opt: float | None  # after clipping to R_4 ∩ R_fc
    Q: float | None
    D_fixed: float
    candidates: tuple[tuple[str, float, float, bool], ...]  # (equation, τ, Q(τ), in R_fc and on Q)

    def details(self) -> dict:
        """The ``check`` block's details (docs/theory.md §3.1: case, R_fc, Q_f, C)."""
        return {"case": self.case, "R_fc": None if self.R_fc is None else interval(*self.R_fc), "Q_f": self.Q_f,
                "Q_f_side": self.Q_f_side, self.C_name: self.C, "C": self.C_name, "tau_opt": self.tau_opt,
                "tau_opt_unclipped": _inf_str(self.tau_opt_free), "D_fixed_face": self.D_fixed,
                "R_4": interval(*self.R_4)}


def _inf_str(x):
    """A scalar for JSON: an infinite one (an optimum at an unbounded end of R_fc) is null; its side is
    the null side of ``R_fc``."""
    return x if x is None or math.isfinite(x) else None


def _face_k(a1, z1, a2, z2, a3):
    """Eq. 4–10: ``k1..k7`` of the distance from 0 to the plane of ω1, ω2, ω3 as a function of z3."""
    s1, c1, s2, c2, s3, c3 = math.sin(a1), math.cos(a1), math.sin(a2), math.cos(a2), math.sin(a3), math.cos(a3)
    k1 = math.sin(a3 - a2) * z1 + math.sin(a1 - a3) * z2
    k2 = math.sin(a2 - a1)
    k3 = (s2 - s3) * z1 + (s3 - s1) * z2
    k4 = s1 - s2
    k5 = (c3 - c2) * z1 + (c1 - c3) * z2
    k6 = c2 - c1
    k7 = math.sin(a2 - a3) + math.sin(a3 - a1) + math.sin(a1 - a2)
    return (k1, k2, k3, k4, k5, k6, k7)


def _dist(k, z: float) -> float:
    """Eq. 3."""
    k1, k2, k3, k4, k5, k6, k7 = k
    den = (k3 + k4 * z) ** 2 + (k5 + k6 * z) ** 2 + k7 * k7
    return abs(k1 + k2 * z) / math.sqrt(den) if den > 0.0 else 0.0  # 0: collinear wrenches, a flat hull


def _limit(k) -> float:
    """Property 3: ``lim D`` as ``z → ±∞``."""
    h = math.hypot(k[3], k[5])
    return abs(k[1]) / h if h > 0.0 else _dist(k, 0.0)  # parallel f_ν, f_σ: D is constant


def _tau_max(k, zs: float = 1.0) -> float | None:
    """Eq. 11: the single maximiser of D (None when its denominator vanishes).

    ``zs`` is the torque coordinates' scale: the denominator is proportional to it, so its zero test is
    relative (a small ``λ`` must not make every maximiser vanish).
    """
    k1, k2, k3, k4, k5, k6, k7 = k
    P = k3 * k4 + k5 * k6
    den = -k2 * P + k1 * (k4 * k4 + k6 * k6)
    if abs(den) < _EPS * zs:
        return None
    return ((k3 * k3 + k7 * k7 + k5 * k5) * k2 - P * k1) / den


def _quartic(ka, kb) -> tuple[float, float, float, float, float]:
    """Coefficients (descending) of ``N_a² Den_b − N_b² Den_a``, whose roots are ``D_a = D_b``."""
    def n2(k):
        return (k[1] * k[1], 2 * k[0] * k[1], k[0] * k[0])

    def den(k):
        return (k[3] * k[3] + k[5] * k[5], 2 * (k[2] * k[3] + k[4] * k[5]), k[2] * k[2] + k[4] * k[4] + k[6] * k[6])

    def mul(a, b):
        return (a[0] * b[0], a[0] * b[1] + a[1] * b[0], a[0] * b[2] + a[1] * b[1] + a[2] * b[0],
                a[1] * b[2] + a[2] * b[1], a[2] * b[2])

    pa, pb = mul(n2(ka), den(kb)), mul(n2(kb), den(ka))
    return tuple(x - y for x, y in zip(pa, pb))


def _real_roots(polys, zs: float = 1.0) -> list[list[float]]:
    """Real roots of several quartics in ``z``: one batched companion-matrix eigenvalue call.

    The variable is scaled first (``z = zs·u``, ``zs`` the torque coordinates' size) so that the
    coefficients are balanced and the degree-drop and imaginary-part tests are relative: with
    ``λ = 1000`` the raw coefficients span twelve orders and a real leading one looked like zero.
    """
    out: list[list[float] | None] = [None] * len(polys)
    batch, where = [], []
    polys = [tuple(x * zs ** (4 - j) for j, x in enumerate(c)) for c in polys]
    for idx, c in enumerate(polys):
        scale = max(abs(x) for x in c) or 1.0
        if abs(c[0]) > 1e-10 * scale:
            c0 = c[0]
            batch.append(((-c[1] / c0, -c[2] / c0, -c[3] / c0, -c[4] / c0),
                          (1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0)))
            where.append(idx)
        else:  # degree drops (equal limits): rare, use the general routine
            lead = [x for x in c]
            while lead and abs(lead[0]) <= 1e-10 * scale:
                lead.pop(0)
            r = np.roots(lead) if len(lead) > 1 else np.array([])
            out[idx] = [float(z.real) for z in r if abs(z.imag) <= 1e-7 * (1 + abs(z.real))]
    if batch:
        for idx, ev in zip(where, np.linalg.eigvals(np.array(batch))):
            out[idx] = [float(z.real) for z in ev if abs(z.imag) <= 1e-7 * (1 + abs(z.real))]
    return [[zs * u for u in r] for r in out]


def _plane_distance(a, b, c) -> float:
    """Distance from the origin to the plane through three wrenches (0 when they are collinear)."""
    u = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    v = (c[0] - a[0], c[1] - a[1], c[2] - a[2])
    n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    nn = math.sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2])
    return abs(n[0] * a[0] + n[1] * a[1] + n[2] * a[2]) / nn if nn > 0 else 0.0


def _cross(a: float, b: float) -> float:
    return math.sin(b - a)  # cross((cos a, sin a), (cos b, sin b))


def range_fc(alpha, z, a4, zs: float = 1.0) -> tuple[float, float] | None:
    """R_fc in z (eq. 13 candidates, eq. 14–19 sign test); None when no τ_4 gives closure.

    ``zs`` is the torque coordinates' size; coincidence tests between candidates are relative to it.
    """
    f4 = (math.cos(a4), math.sin(a4))
    cands, valid = [], []
    for j in range(3):
        a, b = [m for m in range(3) if m != j]
        C = _cross(alpha[a], alpha[b])  # z-coefficient of the plane through 0, ω_a, ω_b
        if abs(C) < 1e-12:
            continue  # parallel forces: the candidate does not exist
        A = math.sin(alpha[a]) * z[b] - z[a] * math.sin(alpha[b])
        B = z[a] * math.cos(alpha[b]) - math.cos(alpha[a]) * z[b]
        tau = -(A * f4[0] + B * f4[1]) / C  # eq. 13
        beta_a = _cross(a4, alpha[b]) / C  # f4 = β_a f_a + β_b f_b (eq. 15–16, 18–19)
        beta_b = _cross(alpha[a], a4) / C
        cands.append(tau)
        if beta_a <= 1e-12 and beta_b <= 1e-12:
            valid.append(tau)
    if not valid:
        return None
    # f4 anti-parallel to a fixed force puts the line through an edge of the cone: two planes meet it
    # at the same point, which is one extreme, not a limited range [t, t]
    valid = sorted(valid)
    valid = [t for n, t in enumerate(valid) if n == 0 or t - valid[n - 1] > 1e-9 * (zs + abs(t))]
    if len(valid) >= 2:
        return (min(valid), max(valid))
    t = valid[0]
    others = [c for c in cands if abs(c - t) > 1e-12 * (zs + abs(t))]
    if others and all(c > t for c in others):
        return (-INF, t)
    if others and all(c < t for c in others):
        return (t, INF)
    # no other candidate to orient the ray (not met with three fixed fingers): test closure beside t
    w = [(math.cos(alpha[m]), math.sin(alpha[m]), z[m]) for m in range(3)]
    return (t, INF) if _closure(w, (f4[0], f4[1], t + zs + abs(t))) else (-INF, t)


def _closure(w, w4) -> bool:
    """Origin strictly inside conv{ω1, ω2, ω3, ω4}: ``ω4 = Σ β_a ω_a`` with all ``β_a < 0``."""
    beta = np.linalg.solve(np.array(w).T, np.array(w4))
    return bool(np.all(beta < 0))


def _segment_distance(a: float, b: float) -> float:
    """Distance from the origin to the segment between unit forces at angles a and b."""
    return abs(math.cos(0.5 * (b - a)))


def _force_polygon(angles4):
    """Q_f (eq. 12) and its side: unit forces lie on the circle, so sides join angular neighbours."""
    order = sorted(range(4), key=lambda m: angles4[m] % (2 * math.pi))
    best, side = INF, ""
    for p in range(4):
        m, n = order[p], order[(p + 1) % 4]
        gap = (angles4[n] - angles4[m]) % (2 * math.pi)
        if gap < 1e-12:
            continue  # parallel forces: one vertex of P_f
        if gap >= math.pi:
            return 0.0, f"f{m + 1}f{n + 1}"  # origin not inside P_f
        d = math.cos(0.5 * gap)
        if d < best:
            best, side = d, (m, n)
    return best, side


def enumerate_case(alpha_fixed, tau_fixed, alpha_free, torque_range, torque_weight: float = 1.0,
                   names=(1, 2, 3, 4)) -> Enumeration:
    """Proposition 3 with the edge constraint of Section III-C for fixed fingers 1–3 and free finger 4."""
    lam = float(torque_weight)
    al = [float(a) for a in alpha_fixed]
    z = [lam * float(t) for t in tau_fixed]
    a4 = float(alpha_free)
    R4 = (float(torque_range[0]), float(torque_range[1]))
    angles4 = al + [a4]
    Qf, side = _force_polygon(angles4)
    side_name = side if isinstance(side, str) else "".join(f"f{n}" for n in sorted((names[side[0]], names[side[1]])))
    # i, j: the fixed forces next to f4 in angular order (their diagonal C_ij avoids f4); k: opposite.
    rel = [(a - a4) % (2 * math.pi) for a in al]
    order = sorted(range(3), key=lambda m: rel[m])
    i, k, j = order
    # parallel forces make i / k (or the diagonal avoiding f4) ambiguous
    tie = min(rel[order[0]], 2 * math.pi - rel[order[2]], rel[order[1]] - rel[order[0]],
              rel[order[2]] - rel[order[1]]) < 1e-9
    C = _segment_distance(al[i], al[j])
    C_name = "C" + "".join(str(names[m]) for m in sorted((i, j)))
    w = [(math.cos(al[m]), math.sin(al[m]), z[m]) for m in range(3)]
    D_fixed = _plane_distance(*w)
    # the torque coordinates' size: every tolerance in z below is relative to it, and distances
    # (ε ≤ min(1, zs)) are judged against kappa
    zs = max(abs(x) for x in (*z, lam * R4[0], lam * R4[1])) or 1.0
    kappa = min(1.0, zs)
    # ω1, ω2, ω3 coplanar with the origin: 0 is on the face ω1ω2ω3 for every τ4, so no closure
    Rz = range_fc(al, z, a4, zs) if D_fixed > 1e-12 * kappa else None
    R = None if Rz is None else (Rz[0] / lam, Rz[1] / lam)
    lo, hi = (max(R4[0], R[0]), min(R4[1], R[1])) if R is not None else (1.0, 0.0)
    if R is None or lo > hi or Qf <= 1e-12:  # Lemma 1: Q ≤ Q_f, and Q_f = 0 when f1..f4 miss a half-plane
        return Enumeration(False, None, R, R4, Qf, side_name, C, C_name, None, None, None, D_fixed, ())
    infinite = not (math.isfinite(Rz[0]) and math.isfinite(Rz[1]))
    case = (1 if C >= Qf else 4) if infinite else (2 if C >= Qf else 3)
    # D_ρ: distance to the face of ω_ν, ω_σ, ω_4 ({ρ, ν, σ} = {i, j, k}) as a function of z_4.
    ks = {}
    for rho in (i, j, k):
        nu, sg = [m for m in range(3) if m != rho]
        ks[rho] = _face_k(al[nu], z[nu], al[sg], z[sg], a4)

    def q_of(zz):
        return min(_dist(ks[i], zz), _dist(ks[j], zz), _dist(ks[k], zz))

    pairs, stationary = [], []
    if tie:  # two fixed forces parallel: i/k ambiguous, so take every candidate of every case
        pairs, stationary = [(i, j), (i, k), (j, k)], [i, j, k]
    elif case in (2, 3):
        pairs = [(i, j), (i, k), (j, k)]
        stationary = [k] if case == 3 else []
    elif case == 4:
        pairs, stationary = [(k, i), (k, j)], [k]
    polys = [_quartic(ks[a], ks[b]) for a, b in pairs]
    found = [(f"D{names[a]}=D{names[b]}", a, r) for (a, b), rs in zip(pairs, _real_roots(polys, zs) if polys else [])
             for r in rs]
    found += [(f"dD{names[rho]}/dtau=0", rho, _tau_max(ks[rho], zs)) for rho in stationary]
    considered, cands = [], []
    for eq, a, r in found:
        if r is None:
            continue
        q = q_of(r)
        # a candidate counts when it lies in R_fc and on Q(τ) (its piece is the minimum there)
        ok = Rz[0] - 1e-9 * zs <= r <= Rz[1] + 1e-9 * zs and abs(q - _dist(ks[a], r)) <= 1e-9 * (q + kappa)
        considered.append((eq, r / lam, q, ok))
        if ok:
            cands.append((eq, r, q))
    ray = -INF if Rz[0] == -INF else INF  # the open end of an infinite R_fc
    if case == 1 or not cands:
        z_opt = ray
    else:
        best = max(cands, key=lambda c: c[2])
        z_opt = best[1]
        if infinite and min(_limit(ks[i]), _limit(ks[j]), _limit(ks[k])) > best[2]:
            z_opt = ray  # Q still rises towards the open end
    tau_free = z_opt / lam
    tau_opt = min(max(tau_free, lo), hi)  # III-C: the extreme of R_4 ∩ R_fc nearest τ_4opt
    Q = min(q_of(lam * tau_opt), D_fixed)
    return Enumeration(True, case, R, R4, Qf, side_name, C, C_name, tau_free, tau_opt, Q, D_fixed,
                       tuple(considered))
