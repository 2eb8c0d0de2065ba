"""Every key a user writes has a description in the problem schema (``optigrip schema``), for editors."""
from __future__ import annotations

from optigrip.models.spec import spec_schema


def _properties(node, where=""):
    """``(path, property schema)`` of every property anywhere in a JSON schema."""
    if isinstance(node, dict):
        for key, sub in (node.get("properties") or {}).items():
            yield f"{where}.{key}", sub
        for key, sub in node.items():
            yield from _properties(sub, f"{where}/{key}")
    elif isinstance(node, list):
        for i, sub in enumerate(node):
            yield from _properties(sub, f"{where}[{i}]")


def test_every_property_of_the_problem_schema_has_a_description():
    props = list(_properties(spec_schema()))
    assert len(props) > 50  # every kind's keys and the nested blocks (object, fingers, expect, solver, …)
    missing = [path for path, sub in props if not (isinstance(sub, dict) and str(sub.get("description", "")).strip())]
    assert not missing, f"keys without a description: {missing}"


def test_the_problem_key_describes_its_kind_and_points_at_the_docs():
    defs = spec_schema()["$defs"]
    problems = [d["properties"]["problem"] for d in defs.values() if "problem" in d.get("properties", {})]
    assert problems and all("docs/theory.md §" in p["description"] for p in problems)
