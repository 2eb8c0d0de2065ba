"""docs/example.ipynb runs headless: its code cells, in order, in one namespace (as a kernel would run
them; nbclient needs a Jupyter kernel, which the test environment does not install)."""
from __future__ import annotations

import json

import pytest
from matplotlib.figure import Figure

from tests.conftest import ROOT

NOTEBOOK = ROOT / "docs" / "example.ipynb"


def _code_cells() -> list[str]:
    doc = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    assert doc["nbformat"] == 4
    return ["".join(c["source"]) for c in doc["cells"] if c["cell_type"] == "code"]


@pytest.mark.slow
def test_the_example_notebook_runs_and_shows_the_api(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # the notebook finds the demos through the package, not the folder it runs in
    cells = _code_cells()
    assert len(cells) >= 5
    space: dict = {}
    for i, source in enumerate(cells):
        exec(compile(source, f"{NOTEBOOK.name}[{i}]", "exec"), space)  # noqa: S102 - the project's own notebook
    out = capsys.readouterr().out
    assert "prehension 'prehension-l-plate': optimal" in out and "agrees" in out
    assert space["result"].ok and space["ff"].ok
    assert isinstance(space["fig"], Figure)
    assert "<img" in space["ff"]._repr_html_()
    assert json.loads(space["text"]) == space["result"].to_dict()
