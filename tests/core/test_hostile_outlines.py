"""Hostile outline files (issue 18, §3): every limit holds whatever the outline's format, flattening is
bounded, and a parser failure inside an outline file is an input error that says what is wrong.

Every hostile file is built here, in a temporary folder. The limits come from their documented constants
(models/spec.py, models/outlines/limits.py, each family's SEARCH_LIMIT); the vertex counts of the files
are known by construction.
"""
from __future__ import annotations

import json
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from optigrip.formulations.semiclosure.family import SEARCH_LIMIT as SEMI_LIMIT
from optigrip.models import spec
from optigrip.models.errors import InputError
from optigrip.models.outlines import limits
from optigrip.models.spec import parse_problem
from tests.conftest import ROOT

SVG = '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">{}</svg>'


def _ring(n: int, r: float = 40.0, c: float = 50.0) -> np.ndarray:
    a = 2 * np.pi * np.arange(n) / n
    return np.c_[c + r * np.cos(a), c + r * np.sin(a)]


def _wkt(points: np.ndarray) -> str:
    pts = points.tolist() + [points[0].tolist()]
    return "POLYGON ((" + ", ".join(f"{x!r} {y!r}" for x, y in pts) + "))"


def _geojson(points: np.ndarray) -> str:
    return json.dumps({"type": "Polygon", "coordinates": [points.tolist() + [points[0].tolist()]]})


def _svg_polygon(points: np.ndarray) -> str:
    return SVG.format('<polygon points="' + " ".join(f"{x!r},{y!r}" for x, y in points.tolist()) + '"/>')


def _dxf_polyline(path: Path, points: np.ndarray) -> Path:
    ezdxf = pytest.importorskip("ezdxf")
    doc = ezdxf.new()
    doc.modelspace().add_lwpolyline(points.tolist(), close=True)
    doc.saveas(path)
    return path


def _fixed(kind: str = "semiclosure") -> dict:
    """Keys that fix the features (no search): only the 1000-vertex outline limit applies."""
    return {"edges": [0, 1, 2, 3]} if kind == "semiclosure" else {}


def _error(tmp_path: Path, obj: dict, **keys) -> InputError:
    with pytest.raises(InputError) as info:
        parse_problem({"problem": "semiclosure", "object": obj, **keys}, str(tmp_path / "p.yaml"))
    return info.value


def _write(tmp_path: Path, name: str, text: str) -> str:
    (tmp_path / name).write_text(text, encoding="utf-8")
    return name


# --- vertex limits, whatever the format --------------------------------------------------------------
@pytest.mark.parametrize("fmt", ["wkt-file", "wkt-inline", "geojson-file", "geojson-inline", "svg", "dxf"])
def test_the_outline_limit_holds_in_every_format(tmp_path, fmt):
    n = spec.MAX_VERTICES + 1
    pts = _ring(n)
    obj = {"wkt-file": lambda: {"file": _write(tmp_path, "o.wkt", _wkt(pts))},
           "wkt-inline": lambda: {"wkt": _wkt(pts)},
           "geojson-file": lambda: {"file": _write(tmp_path, "o.geojson", _geojson(pts))},
           "geojson-inline": lambda: {"geojson": _geojson(pts)},
           "svg": lambda: {"file": _write(tmp_path, "o.svg", _svg_polygon(pts))},
           "dxf": lambda: {"file": _dxf_polyline(tmp_path / "o.dxf", pts).name}}[fmt]()
    err = _error(tmp_path, obj, **_fixed())
    assert err.key == "object." + ("file" if "file" in obj else fmt.split("-")[0])
    assert f"more than the limit of {spec.MAX_VERTICES} for an outline" in err.message
    assert "simplify" in err.message


def test_a_text_outline_gets_the_message_of_the_same_inline_outline(tmp_path):
    """Same part, same limit, same words: only the key differs."""
    pts = _ring(SEMI_LIMIT + 7)
    inline = _error(tmp_path, {"vertices": pts.tolist()})
    for obj in ({"wkt": _wkt(pts)}, {"geojson": _geojson(pts)}, {"file": _write(tmp_path, "o.wkt", _wkt(pts))}):
        assert _error(tmp_path, obj).message == inline.message
    assert f"{SEMI_LIMIT + 7} vertices, more than the limit of {SEMI_LIMIT} for a semiclosure search" in inline.message


@pytest.mark.parametrize("fmt", ["svg", "dxf"])
def test_a_drawing_searched_by_semiclosure_holds_the_search_limit(tmp_path, fmt):
    pts = _ring(2000)
    name = (_write(tmp_path, "o.svg", _svg_polygon(pts)) if fmt == "svg"
            else _dxf_polyline(tmp_path / "o.dxf", pts).name)
    err = _error(tmp_path, {"file": name})
    assert err.key == "object.file" and f"the limit of {SEMI_LIMIT} for a semiclosure search" in err.message


def test_the_search_limit_counts_the_outline_after_simplification(tmp_path):
    """2000 vertices on a circle, simplified to about 1% of the size, leave a few dozen: the search is
    allowed; the same drawing without simplify is not. Exactly the limit is accepted."""
    pts = _ring(2000)
    name = _write(tmp_path, "o.svg", _svg_polygon(pts))
    p = parse_problem({"problem": "semiclosure", "object": {"file": name, "simplify": 0.8}}, str(tmp_path / "p.yaml"))
    assert p.outline["vertices_read"] == 2000 and 3 < p.polygon.n <= SEMI_LIMIT
    at = _write(tmp_path, "at.wkt", _wkt(_ring(SEMI_LIMIT)))
    assert parse_problem({"problem": "semiclosure", "object": {"file": at}}, str(tmp_path / "p.yaml")).polygon.n \
        == SEMI_LIMIT


def test_a_huge_ring_is_refused_before_the_polygon_is_built(tmp_path, monkeypatch):
    """20k vertices of GeoJSON or WKT, 2k of DXF: each an input error at once, not a run past any time limit
    (the polygon checks are quadratic in the vertex count). With simplify, reading stops at its own cap."""
    big = _ring(20_000)
    assert "more than the limit" in _error(tmp_path, {"file": _write(tmp_path, "r.geojson", _geojson(big))},
                                           **_fixed()).message
    assert "more than the limit" in _error(tmp_path, {"wkt": _wkt(big)}, **_fixed()).message
    name = _dxf_polyline(tmp_path / "r.dxf", _ring(2000)).name
    assert "more than the limit" in _error(tmp_path, {"file": name}, **_fixed()).message
    monkeypatch.setattr(limits, "MAX_READ_VERTICES", 5000)
    with_simplify = _error(tmp_path, {"wkt": _wkt(_ring(5001)), "simplify": 1.0})
    assert "5001 vertices, more than the limit of 5000 before simplification" in with_simplify.message
    drawn = _error(tmp_path, {"file": _write(tmp_path, "r.svg", _svg_polygon(_ring(5001))), "simplify": 1.0})
    assert "more than 5000 vertices read (reading stopped there)" in drawn.message


def test_an_svg_of_many_shapes_is_refused_from_its_text(tmp_path):
    """400 small triangles (1200 vertices) are refused before svgpathtools parses them; the one shape
    picked by ``id`` among them is read alone."""
    tris = "".join(f'<path d="M {i % 20 * 5} {i // 20 * 5} l 2 0 l 0 2 z"/>' for i in range(400))
    name = _write(tmp_path, "many.svg", SVG.format(tris + '<path id="part" d="M 0 0 L 100 0 L 100 100 L 0 100 Z"/>'))
    err = _error(tmp_path, {"file": name}, **_fixed())
    assert f"more than {spec.MAX_VERTICES} vertices read (reading stopped there)" in err.message
    p = parse_problem({"problem": "semiclosure", "object": {"file": name, "id": "part"}}, str(tmp_path / "p.yaml"))
    assert p.polygon.n == 4


def test_a_dxf_of_many_entities_is_refused_from_its_text(tmp_path):
    """1200 LINE entities (a closed 1200-gon) are refused before ezdxf reads them (seconds per megabyte)."""
    ezdxf = pytest.importorskip("ezdxf")
    pts = _ring(spec.MAX_VERTICES + 200)
    doc = ezdxf.new()
    for a, b in zip(pts, np.roll(pts, -1, axis=0)):
        doc.modelspace().add_line(tuple(a), tuple(b))
    doc.saveas(tmp_path / "lines.dxf")
    err = _error(tmp_path, {"file": "lines.dxf"}, **_fixed())
    assert f"more than {spec.MAX_VERTICES} vertices read (reading stopped there)" in err.message


@pytest.mark.slow
def test_the_stress_campaign_sizes_are_refused(tmp_path):
    """The sizes of the issue: a 100k GeoJSON ring, a 50k LWPOLYLINE DXF (seconds to write and read)."""
    assert "more than the limit" in _error(tmp_path, {"file": _write(tmp_path, "r.geojson", _geojson(_ring(100_000)))},
                                           **_fixed()).message
    name = _dxf_polyline(tmp_path / "r.dxf", _ring(50_000)).name
    assert "more than the limit" in _error(tmp_path, {"file": name}, **_fixed()).message


# --- flattening bombs ----------------------------------------------------------------------------------
ARC_SVG = SVG.format('<path d="M 10 50 L 90 50 A 40 40 0 0 1 10 50 Z"/>')  # size 80 across
CURVE_SVG = SVG.format('<path d="M 10 50 L 90 50 C 90 -30 10 -30 10 50 Z"/>')


@pytest.mark.parametrize("tol", [1e-13, 1e-300, 0.5 * limits.MIN_RELATIVE_TOLERANCE * 80])
def test_a_tolerance_below_its_bound_is_refused(tmp_path, tol):
    err = _error(tmp_path, {"file": _write(tmp_path, "a.svg", ARC_SVG), "tolerance": tol}, **_fixed())
    assert err.key == "object.tolerance" and "allowed ≥" in err.message and "size" in err.message


@pytest.mark.parametrize("drawing", ["arc-svg", "curve-svg", "circle-dxf"])
def test_flattening_stops_at_the_vertex_limit(tmp_path, drawing):
    """At the smallest tolerance allowed a curve would make tens of thousands of chords: flattening stops
    at the limit with its message."""
    tol = 2 * limits.MIN_RELATIVE_TOLERANCE * 80
    if drawing == "circle-dxf":
        ezdxf = pytest.importorskip("ezdxf")
        doc = ezdxf.new()
        doc.modelspace().add_circle((50, 50), 40)
        doc.saveas(tmp_path / "c.dxf")
        name = "c.dxf"
    else:
        name = _write(tmp_path, "a.svg", ARC_SVG if drawing == "arc-svg" else CURVE_SVG)
    err = _error(tmp_path, {"file": name, "tolerance": tol}, **_fixed())
    assert err.key == "object.file"
    assert f"more than {spec.MAX_VERTICES} vertices read (reading stopped there)" in err.message
    assert "object.tolerance" in err.message


# --- file size -----------------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".wkt", ".geojson", ".dxf", ".svg"])
def test_an_oversized_outline_file_is_refused_before_it_is_read(tmp_path, suffix):
    path = tmp_path / f"big{suffix}"
    with path.open("wb") as fh:  # sparse: 2 GB that cost no disk
        fh.truncate(2 * 1024 ** 3)
    err = _error(tmp_path, {"file": path.name}, **_fixed())
    assert err.key == "object.file" and f"limit of {limits.MAX_OUTLINE_FILE_BYTES}" in err.message


# --- parser failures inside outline files ----------------------------------------------------------------
SQ = [[10, 10], [90, 10], [90, 90], [10, 90], [10, 10]]


def _geo(coords_text: str) -> str:
    return '{"type": "Polygon", "coordinates": [' + coords_text + "]}"


PARSER_FAILURES = {
    "geojson-400-digit-int": ("o.geojson", _geo("[[0, 0], [" + "9" * 400 + ", 0], [1, 2], [0, 0]]"), "float range"),
    "geojson-5000-digit-int": ("o.geojson", _geo("[[0, 0], [" + "9" * 5000 + ", 0], [1, 2], [0, 0]]"), "digits"),
    "geojson-deep": ("o.geojson", _geo("[" * 100_000 + "]" * 100_000), "nested too deeply"),
    "geojson-nan": ("o.geojson", _geo("[[0, 0], [NaN, 0], [1, 2], [0, 0]]"), "NaN or Infinity"),
    "geojson-overflow": ("o.geojson", _geo("[[0, 0], [1e999, 0], [1, 2], [0, 0]]"), "finite"),
    "geojson-bad-shape": ("o.geojson", _geo('{"a": 1}'), "hold a dict; expected numbers"),
    "geojson-string-coordinates": ("o.geojson", _geo('[["0", "0"], ["4", "0"], ["4", "3"], ["0", "0"]]'),
                                   "hold a str; expected numbers"),
    "geojson-ragged": ("o.geojson", _geo("[[0, 0], [4], [4, 3], [0, 0]]"), "not a valid GeoJSON geometry"),
    "geojson-latin1": ("o.geojson", None, "not UTF-8"),
    "wkt-malformed": ("o.wkt", "POLYGON ((0 0, 1 0, 1 1, 0 0)", "line 1, column 30: expected ',' or ')'"),
    "wkt-nan": ("o.wkt", "POLYGON ((0 0, nan 0, 1 1, 0 0))", "finite"),
    "dxf-corrupt-binary": ("o.dxf", None, "not a valid DXF"),
    "svg-scale-nan": ("o.svg", SVG.format('<path transform="scale(nan)" d="M 10 10 L 90 10 L 50 90 Z"/>'),
                      "transform"),
    "svg-negative-rect": ("o.svg", SVG.format('<path d="M 0 0 L 100 0 L 100 100 L 0 100 Z"/>'
                                              '<rect x="40" y="40" width="-10" height="10"/>'), "negative"),
    "svg-infinite": ("o.svg", SVG.format('<path d="M 10 10 L 1e999 10 L 50 90 Z"/>'), "finite"),
    "svg-not-xml": ("o.svg", "<svg><path d='M 0 0'></svg", "not well-formed XML at line 1"),
}


def _hostile(tmp_path: Path, case: str) -> str:
    name, text, _ = PARSER_FAILURES[case]
    if case == "geojson-latin1":
        (tmp_path / name).write_bytes(_geo(json.dumps(SQ)).encode() + b' , "n": "caf\xe9"')
    elif case == "dxf-corrupt-binary":
        rng = np.random.default_rng(18)
        (tmp_path / name).write_bytes(b"AutoCAD Binary DXF\r\n\x1a\x00" + rng.bytes(4000))
    else:
        _write(tmp_path, name, text)
    return name


@pytest.mark.parametrize("case", sorted(PARSER_FAILURES))
def test_a_parser_failure_is_an_input_error_that_says_what(tmp_path, case):
    name = _hostile(tmp_path, case)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        err = _error(tmp_path, {"file": name}, **_fixed())
    assert err.key == "object.file" and PARSER_FAILURES[case][2] in err.message, err.message
    assert str(tmp_path / name) in err.message and "internal error" not in err.message
    assert not caught, [str(w.message) for w in caught]  # refused, not skipped with a warning


@pytest.mark.parametrize("obj", [
    {"wkt": "POLYGON ((0 0, nan 0, 1 1, 0 1, 0 0))"},
    {"vertices": [[0, 0], [1e200, 0], [1e200, 1e200], [0, 1e200]]},
    {"geojson": {"type": "Polygon", "coordinates": [[[0, 0], [float("inf"), 0], [1, 1], [0, 0]]]}},
])
def test_numeric_warnings_never_escape_validation(tmp_path, obj):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        err = _error(tmp_path, obj)
    assert "finite" in err.message or "rescale" in err.message
    assert not caught, [str(w.message) for w in caught]


# --- margins --------------------------------------------------------------------------------------------
@pytest.mark.parametrize("margin", [1e300, 2.0 + 1e-9])
def test_a_margin_that_leaves_no_room_is_refused(tmp_path, margin):
    """The 4 x 3 rectangle's longest edge is 4: a margin up to 2 leaves room, above it none."""
    rect = [[0, 0], [4, 0], [4, 3], [0, 3]]
    err = _error(tmp_path, {"vertices": rect}, margin=margin)
    assert err.key == "margin" and "≤ 2" in err.message and "half the edge's length" in err.message
    parse_problem({"problem": "semiclosure", "object": {"vertices": rect}, "margin": 2.0})  # the boundary


# --- end to end: the CLI -----------------------------------------------------------------------------------
CLI_CASES = ["geojson-5000-digit-int", "geojson-deep", "dxf-corrupt-binary", "svg-scale-nan", "wkt-malformed"]


def _cli_folder(tmp_path: Path) -> Path:
    for case in CLI_CASES:
        name = _hostile(tmp_path, case)
        outline = f"{case}{Path(name).suffix}"
        (tmp_path / name).rename(tmp_path / outline)
        (tmp_path / f"{case}.yaml").write_text(f"problem: semiclosure\nedges: [0, 1, 2, 3]\nobject: {{file: {outline}}}\n")
    return tmp_path


def _assert_one_line_each(code: int, out: str, err: str) -> None:
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == len(CLI_CASES) and all(ln.startswith("input error: ") for ln in lines), err
    assert "Traceback" not in err + out and "internal error" not in err and "Warning" not in err


def test_cli_prints_one_line_per_hostile_outline_and_exits_2(tmp_path, capsys):
    from optigrip import cli

    code = cli.main(["solve", str(_cli_folder(tmp_path))])
    out, err = capsys.readouterr()
    _assert_one_line_each(code, out, err)


@pytest.mark.slow
def test_cli_subprocess_prints_one_line_per_hostile_outline_and_exits_2(tmp_path):
    run = subprocess.run([sys.executable, str(ROOT / "solve.py"), "solve", str(_cli_folder(tmp_path))],
                         capture_output=True, text=True, timeout=300)
    _assert_one_line_each(run.returncode, run.stdout, run.stderr)
