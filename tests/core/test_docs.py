"""The user documentation (issue 24 §1): the mathematics is in docs/theory.md, which ships with the
repository; nothing cites the specification that is not in it, and every problem kind has its section."""
from __future__ import annotations

import re

from tests.conftest import ROOT

THEORY = ROOT / "docs" / "theory.md"
#: What is installed (the package's folders) and what a newcomer reads first.
SHIPPED = ("optigrip", "models", "formulations", "reporting", "problems")
#: A citation of the specification kept outside the repository.
OUTSIDE = re.compile(r"SPEC\.md|SPEC §|SPEC's|\bshared/")


def _shipped_files():
    for folder in SHIPPED:
        for path in (ROOT / folder).rglob("*"):
            if path.is_file() and path.suffix in (".py", ".yaml", ".yml", ".md", ".txt"):
                yield path
    yield ROOT / "README.md"


def _headings() -> list[str]:
    return [line for line in THEORY.read_text().splitlines() if line.startswith("#")]


def test_nothing_shipped_cites_the_outside_specification():
    cites = [f"{p.relative_to(ROOT)}:{i}" for p in _shipped_files()
             for i, line in enumerate(p.read_text(errors="replace").splitlines(), 1) if OUTSIDE.search(line)]
    assert not cites, f"cite docs/theory.md instead: {cites}"


def test_every_problem_kind_has_a_section():
    from optigrip.models import registry

    headings = "\n".join(_headings())
    missing = [k for k in registry.kinds() if f"`{k}`" not in headings]
    assert not missing, f"docs/theory.md has no section heading naming problem kind(s) {missing}"


def test_placement_error_keys_are_documented():
    text = THEORY.read_text()
    for key in ("**`placement_tolerance: δ`**", "**`objective: robust`**", "robustness: {tolerance, worst_case"):
        assert key in text


def test_every_cited_section_exists():
    numbers = {m.group(1) for h in _headings() if (m := re.match(r"#+ (\d+(?:\.\d+)?)\.? ", h))}
    cited = {(str(p.relative_to(ROOT)), n) for p in _shipped_files()
             for n in re.findall(r"docs/theory\.md §(\d+(?:\.\d+)?)", p.read_text(errors="replace"))}
    assert cited, "the code cites docs/theory.md by section"
    dangling = sorted(c for c in cited if c[1] not in numbers)
    assert not dangling, f"sections cited but not in docs/theory.md: {dangling}"
