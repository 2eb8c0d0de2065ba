"""The best-first search driver (formulations/search.py) against brute-force enumeration on synthetic
candidates: random values, valid bounds (>= values for max, <= for min), keys grouping candidates,
stacked batches, refinement, streamed blocks and families.  The reference is a plain sort of every value."""
from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from optigrip.formulations.search import (
    Block,
    Family,
    InvalidBound,
    SearchContext,
    Solved,
    beats,
    best_first,
)


def _problem(seed: int, n: int, sense: str, ties: bool = False):
    rng = np.random.default_rng(seed)
    vals = rng.integers(0, 8, n).astype(float) if ties else rng.normal(size=n)
    slack = rng.exponential(0.5, n) * (rng.random(n) < 0.8)  # some bounds exact
    bounds = vals + slack if sense == "max" else vals - slack
    return vals, bounds


def _brute(vals, sense, top, keys=None):
    """Top ``top`` keys by best value, ties broken by the first candidate index of the key."""
    keys = np.arange(len(vals)) if keys is None else keys
    best = {}
    for i, (k, v) in enumerate(zip(keys, vals)):
        s = -v if sense == "max" else v
        if k not in best or s < best[k][0]:
            best[k] = (s, i)
    return sorted(best.values())[:top]


def _solver(vals, keys=None, calls=None):
    def solve(picks):
        if calls is not None:
            calls.append(len(picks))
        return [Solved(float(vals[p.item]), key=None if keys is None else int(keys[p.item]), nlps=1) for p in picks]
    return solve


@pytest.mark.parametrize("sense", ["max", "min"])
@pytest.mark.parametrize("seed", range(6))
def test_top_k_equals_brute_force(sense, seed):
    vals, bounds = _problem(seed, 300, sense)
    for top in (1, 3, 7):
        out = best_first([Block(np.arange(len(vals)), bounds)], _solver(vals), SearchContext(top=top),
                         sense=sense)
        ref = _brute(vals, sense, top)
        assert [float(s.value) for _, s in out.top] == [float(vals[i]) for _, i in ref]
        assert [p.item for p, _ in out.top] == [i for _, i in ref]
        st = out.stats
        assert st.certified and st.solved + st.pruned == st.candidates == len(vals)
        assert st.nlps == st.solved < len(vals)  # the bounds pruned something
        assert st.kth == pytest.approx(vals[ref[-1][1]])
        assert not beats(st.kth, vals[ref[-1][1]] + (1e-3 if sense == "max" else -1e-3), sense)


@pytest.mark.parametrize("sense", ["max", "min"])
def test_ties_are_deterministic(sense):
    vals, bounds = _problem(11, 200, sense, ties=True)
    runs = [best_first([Block(np.arange(len(vals)), bounds)], _solver(vals), SearchContext(top=6), sense=sense)
            for _ in range(2)]
    ref = _brute(vals, sense, 6)
    assert sorted(float(s.value) for _, s in runs[0].top) == sorted(float(vals[i]) for _, i in ref)
    assert [p.index for p, _ in runs[0].top] == [p.index for p, _ in runs[1].top]


@pytest.mark.parametrize("sense", ["max", "min"])
def test_streamed_blocks_keys_and_stacks(sense):
    """Candidates in blocks (bounded by a vectorised callable), several candidates per key (the best one
    counts), stacked batches that never take a candidate the K-th value already beats, known seeds."""
    vals, bounds = _problem(5, 400, sense)
    keys = np.arange(400) // 3
    blocks = [np.arange(i, i + 64) if i + 64 <= 400 else np.arange(i, 400) for i in range(0, 400, 64)]
    calls = []
    seed_value = float(np.sort(vals)[-20] if sense == "max" else np.sort(vals)[19])
    out = best_first(iter(blocks), _solver(vals, keys, calls), SearchContext(top=5), sense=sense,
                     bound=lambda items: bounds[items], known=[Solved(seed_value, key="seed")], stack=8)
    full = np.r_[vals, seed_value]
    allkeys = np.r_[keys, -1]
    ref = _brute(full, sense, 5, allkeys)
    assert [float(s.value) for _, s in out.top] == [float(full[i]) for _, i in ref]
    assert max(calls) == 8 and out.stats.certified and out.stats.seeded == 1
    assert out.stats.solved + out.stats.pruned == 400


@pytest.mark.parametrize("sense", ["max", "min"])
def test_refinement_and_families(sense):
    """Loose bounds refined when they reach the top of the queue, and families of candidates pruned by one
    bound: still the brute force's top K, with fewer solves than candidates."""
    vals, bounds = _problem(8, 240, sense)
    sign = 1.0 if sense == "max" else -1.0
    loose = bounds + sign * 2.0
    out = best_first([Block(np.arange(240), loose)], _solver(vals), SearchContext(top=4), sense=sense,
                     refine=lambda p, level: float(bounds[p.item]) if level == 0 else None)
    ref = _brute(vals, sense, 4)
    assert [p.item for p, _ in out.top] == [i for _, i in ref]
    assert out.stats.refined > 0 and out.stats.certified

    groups = [np.arange(g, g + 20) for g in range(0, 240, 20)]
    fams = [Family(float(bounds[g].max() if sense == "max" else bounds[g].min()),
                   lambda g=g: [Block(g, bounds[g])], len(g)) for g in groups]
    calls = []
    out = best_first(fams, _solver(vals, calls=calls), SearchContext(top=4), sense=sense)
    assert [p.item for p, _ in out.top] == [i for _, i in ref]
    assert out.stats.candidates == 240 and out.stats.solved + out.stats.pruned == 240
    assert out.stats.bounded < 240  # some families never expanded


def test_exhaustive_solves_everything_and_stop_rule_is_the_kth():
    vals, bounds = _problem(3, 120, "min")
    out = best_first([Block(np.arange(120), bounds)], _solver(vals), SearchContext(top=5, exhaustive=True),
                     sense="min", refine=lambda p, level: pytest.fail("exhaustive never refines"))
    assert out.stats.solved == 120 and out.stats.pruned == 0 and out.stats.best_discarded is None
    # the stop rule uses the K-th value, not the best: bounds between the best and the 5th are solved
    pruned = best_first([Block(np.arange(120), bounds)], _solver(vals), SearchContext(top=5), sense="min")
    solved = {p.item for p, _ in pruned.solved}
    kth = np.sort(vals)[4]
    assert all(i in solved for i in np.flatnonzero(bounds < kth))
    assert pruned.stats.gap is not None and pruned.stats.gap <= 0


def test_failed_and_proved_candidates_are_counted_not_ranked():
    vals, bounds = _problem(4, 60, "max")

    def solve(picks):
        return [Solved(None, status="failed", nlps=1) if p.item % 7 == 0 else
                Solved(None, status="proved") if p.item % 5 == 0 else Solved(float(vals[p.item]), nlps=1)
                for p in picks]
    out = best_first([Block(np.arange(60), bounds)], solve, SearchContext(top=3, exhaustive=True))
    ok = [i for i in range(60) if i % 7 and i % 5]
    assert [p.item for p, _ in out.top] == [ok[j] for j in np.argsort(-vals[ok], kind="stable")[:3]]
    assert out.stats.failed == len(range(0, 60, 7)) and out.stats.proved == len([i for i in range(60)
                                                                                  if i % 5 == 0 and i % 7])


@pytest.mark.parametrize("sense", ["max", "min"])
def test_invalid_bounds_are_detected(sense):
    vals, bounds = _problem(2, 100, sense)
    bad = bounds.copy()
    winner = int(np.argmax(vals) if sense == "max" else np.argmin(vals))
    bad[winner] = vals[winner] - (1.0 if sense == "max" else -1.0)  # beaten by its own value
    with pytest.raises(InvalidBound):
        best_first([Block(np.arange(100), bad)], _solver(vals), SearchContext(top=100, assert_bounds=True),
                   sense=sense)
    out = best_first([Block(np.arange(100), bad)], _solver(vals), SearchContext(top=1), sense=sense)
    assert out.top[0][0].item != winner  # a wrong bound loses the optimum: why bounds must be valid


def test_progress_is_reported_as_it_goes_and_discarded_in_order():
    vals, bounds = _problem(9, 200, "max")
    seen = []
    ctx = replace(SearchContext(top=3), progress=lambda d, t, label: seen.append((d, t, label)), label="synthetic")
    out = best_first([Block(np.arange(200), bounds)], _solver(vals), ctx)
    assert len(seen) >= out.stats.solved and seen[0] == (0, 200, "synthetic: 0 solved, 0 NLPs")
    done = [d for d, _, _ in seen]
    assert done == sorted(done) and seen[-1][:2] == (200, 200)  # every candidate decided: solved or pruned
    assert all(t == 200 and label.startswith("synthetic: ") for _, t, label in seen)
    assert seen[-1][2] == f"synthetic: {out.stats.solved} solved, {out.stats.nlps} NLPs, best {vals.max():.4g}"
    left = [p.bound for p in out.discarded("max")]
    assert len(left) == out.stats.pruned and left == sorted(left, reverse=True)
    assert left[0] == out.stats.best_discarded and beats(out.stats.kth, left[0])


def test_context_from_settings_keeps_the_default_knobs(monkeypatch):
    from optigrip.formulations import search
    from optigrip.formulations.settings import Settings

    monkeypatch.setattr(search, "DEFAULT", replace(search.DEFAULT, stack_k=8))
    ctx = SearchContext.from_settings(Settings(top=2, exhaustive=True))
    assert (ctx.top, ctx.exhaustive, ctx.stack_k, ctx.progress) == (2, True, 8, None)


@pytest.mark.parametrize("sense", ["max", "min"])
def test_solve_sees_the_kth_value_and_may_prove_candidates_out(sense):
    """``Pick.kth`` is the K-th best value when the candidate is taken: a solve that proves the candidates
    not beating it out (without solving) still gives the brute force's top K."""
    vals, bounds = _problem(13, 300, sense)
    seen = []

    def solve(picks):
        out = []
        for p in picks:
            seen.append(p.kth)
            worse = p.kth is not None and (vals[p.item] <= p.kth if sense == "max" else vals[p.item] >= p.kth)
            out.append(Solved(None, status="proved") if worse else Solved(float(vals[p.item]), nlps=1))
        return out
    out = best_first([Block(np.arange(300), bounds)], solve, SearchContext(top=4), sense=sense)
    assert [p.item for p, _ in out.top] == [i for _, i in _brute(vals, sense, 4)]
    assert seen[:4] == [None] * 4 and all(k is not None for k in seen[4:]) and out.stats.proved > 0


def test_rtol_is_relative_to_the_kth_value():
    """A bound within rtol of the K-th value cannot beat it, in either sense and at any scale."""
    for scale in (1e-6, 1.0, 1e6):
        k = 2.0 * scale
        assert beats(k, k * (1 + 1e-9), "max", rtol=1e-8) and not beats(k, k * (1 + 1e-7), "max", rtol=1e-8)
        assert beats(k, k * (1 - 1e-9), "min", rtol=1e-8) and not beats(k, k * (1 - 1e-7), "min", rtol=1e-8)
        assert beats(-k, -k * (1 - 1e-9), "max", rtol=1e-8) and not beats(-k, -k * (1 - 1e-7), "max", rtol=1e-8)
    assert not beats(None, 0.0) and beats(1.0, 1.0) and beats(1.0, 1.0, "min") and not beats(1.0, 1.5)
