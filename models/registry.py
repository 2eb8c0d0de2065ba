"""The family registry: everything optigrip knows about a problem kind, declared by its family.

A family (one package under ``formulations/``) declares, in a light ``family.py`` module that imports
no solver code, its problem kinds with their spec models, its objective names and senses, the module
that solves it (imported only when a problem of that kind is solved), its meaning checks, and optional
plot and benchmark hooks, and calls :func:`register`. Every lookup by kind goes through here, so adding a
family is one package plus its registration.

Families are found by :func:`families`, on first use: every ``formulations/<package>/family.py`` file on
disk (the folder is located with :func:`importlib.util.find_spec`, which runs no package code, and only the
``family`` modules found are imported), plus the modules named by the ``optigrip.families`` entry-point
group (families installed by other packages). This module imports nothing of ``optigrip.formulations``, so
the registry stays on the ground floor: a family points at it, never the other way round.
"""
from __future__ import annotations

import importlib
import importlib.util
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from importlib.metadata import entry_points
from pathlib import Path
from types import MappingProxyType
from typing import Any

from optigrip.models.errors import InputError


@dataclass(frozen=True)
class Family:
    """One problem family's declaration.

    Attributes
    ----------
    name
        The family's name (its package under ``formulations/``).
    kinds
        Problem kind (the YAML ``problem:`` value) -> its pydantic spec model, whose ``problem`` field
        is ``Literal[kind]``.
    objectives
        ``(kind, objective)`` -> ``(objective name, sense)``; ``objective`` is the spec's ``objective``
        key, or ``None`` for kinds without one.
    module
        Module exposing ``solve(problem, settings) -> Result`` and ``nlps(problem)`` (the compiled
        structures, for ``optigrip compile``); imported on first use.
    validate
        The meaning pass: ``validate(spec, data, geometry) -> geometry or None``, given the part already
        read and validated (:class:`~optigrip.models.spec.Geometry`, or None when the spec has no
        ``object``), raising :class:`InputError` for input that is well-typed but means nothing.
    searches
        Kind -> the YAML keys of a whole-polygon search on that kind (benchmarks generate such problems).
    extras
        The frozen dataclasses (subclasses of :class:`~optigrip.models.result.Extras`) the family's results
        and fingers carry in ``Result.extras`` / ``Finger.extras``, declared in its ``extras.py``.
    plot
        Optional dotted name of the family's plot hook module, imported on demand by :func:`plot_hook`
        (never by ``import optigrip`` or a solve; it imports matplotlib only inside its functions and
        nothing of ``optigrip.reporting``). It provides ``draw(ax, problem, result, panel)``, drawing
        what the kind adds to the grip panel with the panel's helpers
        (:class:`optigrip.reporting.plots.grip.Panel`), and optionally ``panels(result)`` (names of the
        extra wrench-space panels to draw beside it: ``"hull"``, ``"curve"``),
        ``force_scale_floor(result)`` (a force the arrows' scale must include) and
        ``pushing(result, finger)`` (fingers drawn in the push colour).
    bench
        Optional benchmark script stem under ``benchmarks/`` (``bench_<family>.py``).
    search_limit
        Optional ``search_limit(data) -> n or None``: the most vertices a raw document may have when it
        asks for a whole-polygon search (None: the document fixes its features, no search limit).
    placement
        Optional ``placement(problem) -> Placement or None``
        (:class:`optigrip.formulations.robust.model.Placement`): how a placement error moves this kind's
        fingers and scores their grip; the pipeline then gives every solved result its ``robustness``.
    """

    name: str
    kinds: Mapping[str, type]
    objectives: Mapping[tuple[str, str | None], tuple[str, str]]
    module: str
    validate: Callable[[Any, dict, Any], Any]
    searches: Mapping[str, Mapping[str, Any]] = field(default_factory=dict)
    extras: tuple[type, ...] = ()
    plot: str | None = None
    bench: str | None = None
    search_limit: Callable[[dict], int | None] | None = None
    placement: Callable[[Any], Any] | None = None

    def solver_module(self):
        """The family's solving module (imports CasADi and friends on first call)."""
        return importlib.import_module(self.module)


_FAMILIES: dict[str, Family] = {}
_KINDS: dict[str, Family] = {}
_DISCOVERED = False


def register(family: Family) -> Family:
    """Make a family's kinds known; a kind claimed by two families is a programming error."""
    for kind in family.kinds:
        owner = _KINDS.get(kind)
        if owner is not None and owner.name != family.name:
            raise ValueError(f"problem kind {kind!r} is registered by {owner.name!r} and {family.name!r}")
    _FAMILIES[family.name] = family
    for kind in family.kinds:
        _KINDS[kind] = family
    return family


#: The package whose sub-packages are searched for ``family.py`` declarations.
FAMILIES_PACKAGE = "optigrip.formulations"
#: The entry-point group naming the family modules of other distributions.
ENTRY_POINT_GROUP = "optigrip.families"


def family_modules() -> tuple[str, ...]:
    """Dotted names of the bundled family declarations: ``formulations/<package>/family.py`` files on disk,
    sorted by package name (found without importing anything)."""
    spec = importlib.util.find_spec(FAMILIES_PACKAGE)
    folders = [] if spec is None else list(spec.submodule_search_locations or ())
    found = {d.name for f in folders for d in Path(f).iterdir()
             if d.is_dir() and (d / "__init__.py").is_file() and (d / "family.py").is_file()}
    return tuple(f"{FAMILIES_PACKAGE}.{name}.family" for name in sorted(found))


def _discover() -> None:
    global _DISCOVERED
    if _DISCOVERED:
        return
    _DISCOVERED = True
    for name in family_modules():
        importlib.import_module(name)
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        importlib.import_module(ep.value)


@contextmanager
def isolated() -> Iterator[None]:
    """Within the block, :func:`register` may add or replace families freely; on leaving, the registry is
    as it was (the bundled families discovered). For tests that register a family of their own."""
    global _DISCOVERED
    _discover()
    saved = dict(_FAMILIES), dict(_KINDS), _DISCOVERED
    try:
        yield
    finally:
        _FAMILIES.clear()
        _FAMILIES.update(saved[0])
        _KINDS.clear()
        _KINDS.update(saved[1])
        _DISCOVERED = saved[2]


def families() -> Mapping[str, Family]:
    """All registered families by name."""
    _discover()
    return MappingProxyType(dict(sorted(_FAMILIES.items())))


def kinds() -> tuple[str, ...]:
    """All problem kinds, sorted (registration order depends on what was imported first)."""
    _discover()
    return tuple(sorted(_KINDS))


def family_for(kind: str) -> Family:
    """The family that owns ``kind``; an unknown kind is an input error listing the known ones."""
    _discover()
    if kind not in _KINDS:
        raise InputError(f"unknown problem {kind!r}; allowed: {', '.join(sorted(_KINDS))}", key="problem")
    return _KINDS[kind]


def objective_for(kind: str, objective: str | None = None) -> tuple[str, str]:
    """(name, sense) of the objective of a problem kind (``objective``: the spec's key, if any)."""
    table = family_for(kind).objectives
    return table.get((kind, objective)) or table[(kind, None)]


def plot_hook(kind: str):
    """The plot hook module of ``kind``'s family (see :class:`Family`), or None when it declares none."""
    name = family_for(kind).plot
    return None if name is None else importlib.import_module(name)


def searches() -> dict[str, Mapping[str, Any]]:
    """Kind -> YAML keys of a whole-polygon search, over every family that declares one."""
    return {kind: keys for fam in families().values() for kind, keys in fam.searches.items()}
