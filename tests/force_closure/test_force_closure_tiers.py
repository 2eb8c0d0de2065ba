"""The lazy tiers that hand the force-closure search's candidates to the shared driver."""
from __future__ import annotations

import numpy as np

from optigrip.formulations.force_closure.search import tiers
from optigrip.formulations.search import Block, Family, SearchContext, Solved, best_first


def _flatten(entries):
    for e in entries:
        if isinstance(e, Family):
            members = list(_flatten(e.expand()))
            assert len(members) == e.size
            assert all(e.bound >= b for _, b in members)  # the family's bound is valid for every member
            yield from members
        else:
            assert isinstance(e, Block)
            yield from zip(e.items.tolist(), e.bounds.tolist())


def test_tiers_deliver_every_candidate_once_under_valid_bounds():
    rng = np.random.default_rng(5)
    bound = rng.choice(rng.uniform(0, 1, 300), 5000).astype(np.float32)  # many ties
    got = list(_flatten(tiers(bound, np.arange(5000), size=64)))
    assert sorted(i for i, _ in got) == list(range(5000))
    assert all(bound[i] == b for i, b in got)


def test_driver_over_tiers_finds_the_sorted_top():
    """The driver's top K over lazily expanded tiers is the top K of a plain sort (values = bounds)."""
    rng = np.random.default_rng(8)
    bound = rng.uniform(0, 1, 20000)
    out = best_first(tiers(bound, np.arange(20000), size=32), lambda ps: [Solved(bound[p.item]) for p in ps],
                     SearchContext(top=7), sense="max")
    assert [s.value for _, s in out.top] == sorted(bound, reverse=True)[:7]
    assert out.stats.certified and out.stats.solved < 200 and out.stats.candidates == 20000
