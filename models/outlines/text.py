"""WKT and GeoJSON outlines: one polygon (with holes), through shapely."""
from __future__ import annotations

import json
import re
import warnings
from collections.abc import Mapping

import numpy as np
import shapely
import shapely.wkt
from shapely.geometry import shape

from optigrip.models.errors import InputError
from optigrip.models.outlines.limits import VertexLimit
from optigrip.models.outlines.rings import Loop
from optigrip.models.yamlio import MAX_INT_DIGITS

_GEOJSON_KINDS = "a Polygon (or a MultiPolygon of one polygon), a Feature holding one, or a FeatureCollection of one"


def _where(file: str | None) -> str:
    return f" in {file}" if file else ""


def _loops(geom, key: str, file: str | None, what: str, limit: VertexLimit | None) -> tuple[Loop, list[Loop]]:
    limit = VertexLimit() if limit is None else limit
    if geom.geom_type == "MultiPolygon" and len(geom.geoms) == 1:
        geom = geom.geoms[0]
    if geom.geom_type != "Polygon":
        n = f" of {len(geom.geoms)} polygons" if geom.geom_type == "MultiPolygon" else ""
        raise InputError(f"{what}{_where(file)} is a {geom.geom_type}{n}; allowed: one POLYGON (holes allowed)",
                         key=key)
    if geom.is_empty:
        raise InputError(f"{what}{_where(file)} is an empty polygon", key=key)
    # each ring's closing repeat is dropped later; count the vertices of the outline as it will be
    limit.check_read(sum(len(r.coords) - 1 for r in (geom.exterior, *geom.interiors)), key)
    ext = np.asarray(geom.exterior.coords)[:, :2]
    if not all(np.isfinite(np.asarray(r.coords)).all() for r in (geom.exterior, *geom.interiors)):
        raise InputError(f"{what}{_where(file)} has a coordinate that is not a finite number (NaN, infinite, or "
                         "beyond the float range); expected finite numbers", key=key)
    outer = Loop(ext, read=len(ext), label="the exterior ring")
    holes = [Loop(np.asarray(r.coords)[:, :2], read=len(r.coords), label=f"interior ring {i}")
             for i, r in enumerate(geom.interiors)]
    return outer, holes


_WKT_TOKEN = re.compile(r"\s*(?:(?P<num>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)|(?P<word>[A-Za-z]+)"
                        r"|(?P<sym>[(),]))")


def _wkt_syntax(text: str) -> str | None:
    """Where ``text`` first departs from WKT's POLYGON / MULTIPOLYGON grammar and what was expected there
    ("line 1, column 9: expected a number"), or None when the syntax holds.  It never quotes the text."""
    tokens, pos = [], 0
    while pos < len(text):
        m = _WKT_TOKEN.match(text, pos)
        if m is None or m.end() == pos:
            if text[pos:].strip():  # a character WKT has no use for: the grammar says what was expected there
                tokens.append(("bad", "", pos + len(text[pos:]) - len(text[pos:].lstrip())))
            break
        kind = m.lastgroup
        tokens.append((kind, m.group(kind).upper() if kind == "word" else m.group(kind), m.start(kind)))
        pos = m.end()
    if not tokens or tokens[-1][0] != "bad":
        tokens.append(("end", "", len(text)))
    i = 0

    def take(ok, what: str):
        nonlocal i
        kind, value, at = tokens[i]
        if not ok(kind, value):
            raise _Syntax(_at(text, at, what))
        i += 1
        return value

    def ring():
        nonlocal i
        take(lambda k, v: v == "(", "'(' opening a ring")
        while True:
            take(lambda k, v: k == "num", "a number (x)")
            take(lambda k, v: k == "num", "a number (y)")
            while tokens[i][0] == "num":
                i += 1
            if take(lambda k, v: v in (",", ")"), "',' or ')' after a point") == ")":
                return

    def polygon():
        take(lambda k, v: v == "(", "'(' opening the polygon")
        ring()
        while take(lambda k, v: v in (",", ")"), "',' or ')' after a ring") == ",":
            ring()

    try:
        kind = take(lambda k, v: v in ("POLYGON", "MULTIPOLYGON"), "POLYGON or MULTIPOLYGON")
        if tokens[i][1] in ("Z", "M", "ZM"):
            i += 1
        if tokens[i][1] == "EMPTY":
            i += 1
        elif kind == "POLYGON":
            polygon()
        else:
            take(lambda k, v: v == "(", "'(' opening the multipolygon")
            polygon()
            while take(lambda k, v: v in (",", ")"), "',' or ')' after a polygon") == ",":
                polygon()
        take(lambda k, v: k == "end", "the end of the text after the geometry")
    except _Syntax as exc:
        return str(exc)
    return None


class _Syntax(Exception):
    """A departure from the WKT grammar (its message says where and what was expected)."""


def _at(text: str, offset: int, what: str) -> str:
    line = text.count("\n", 0, offset) + 1
    column = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return f"line {line}, column {column}: expected {what}"


def read_wkt(text: str, key: str, file: str | None = None,
             limit: VertexLimit | None = None) -> tuple[Loop, list[Loop]]:
    """The exterior and hole loops of a WKT ``POLYGON``.  A parse error says where and what was expected,
    never the text itself (the file may be anything)."""
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # NaN / overflow: refused in _loops, by name
            geom = shapely.wkt.loads(text)
    except (shapely.errors.ShapelyError, ValueError, TypeError) as exc:
        syntax = _wkt_syntax(text)
        example = "a polygon reads e.g. 'POLYGON ((0 0, 4 0, 4 3, 0 0))'"
        if syntax is not None:
            raise InputError(f"not valid WKT{_where(file)} at {syntax} ({example})", key=key) from None
        reason = str(exc) if "'" not in str(exc) and '"' not in str(exc) else type(exc).__name__  # never file text
        raise InputError(f"not a valid WKT polygon{_where(file)} ({reason}; {example})", key=key) from None
    return _loops(geom, key, file, "the WKT", limit)


class _BadNumber(ValueError):
    """A JSON number GeoJSON cannot hold (too many digits, NaN, Infinity)."""


def _int(text: str) -> int:
    if len(text.lstrip("-")) > MAX_INT_DIGITS:
        raise _BadNumber(f"an integer with more than {MAX_INT_DIGITS} digits")
    return int(text)


def _constant(text: str):
    raise _BadNumber("NaN or Infinity, which JSON does not allow")


def _json(text: str, key: str, file: str | None):
    """Parse JSON text; every failure is an input error saying where and what (never the text)."""
    try:
        return json.loads(text, parse_int=_int, parse_constant=_constant)
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON{_where(file)} ({exc.msg} at line {exc.lineno}, column {exc.colno}); "
                         f"expected GeoJSON: {_GEOJSON_KINDS}", key=key) from None
    except _BadNumber as exc:
        raise InputError(f"not valid GeoJSON{_where(file)}: it holds {exc}; expected finite coordinates",
                         key=key) from None
    except RecursionError:
        raise InputError(f"not valid GeoJSON{_where(file)}: nested too deeply to read (a polygon needs 4 levels of "
                         "brackets)", key=key) from None
    except ValueError as exc:  # e.g. Python's limit on integer digits
        raise InputError(f"not valid GeoJSON{_where(file)}: a number cannot be read ({type(exc).__name__})",
                         key=key) from None


def _numbers_only(coordinates, key: str, file: str | None) -> None:
    """GeoJSON coordinates are nested lists of numbers; shapely would cast strings ("0") silently."""
    todo = [coordinates]
    while todo:
        item = todo.pop()
        if isinstance(item, (list, tuple)):
            todo.extend(item)
        elif isinstance(item, bool) or not isinstance(item, (int, float)):
            raise InputError(f"the GeoJSON coordinates{_where(file)} hold a {type(item).__name__}; expected numbers "
                             "in nested lists, [[[x, y], ...], ...]", key=key)


def read_geojson(value: str | Mapping, key: str, file: str | None = None,
                 limit: VertexLimit | None = None) -> tuple[Loop, list[Loop]]:
    """The exterior and hole loops of a GeoJSON geometry, Feature or FeatureCollection (one polygon)."""
    if isinstance(value, str):
        value = _json(value, key, file)
    if not isinstance(value, Mapping) or "type" not in value:
        raise InputError(f"expected a GeoJSON object with a 'type'{_where(file)}: {_GEOJSON_KINDS}", key=key)
    kind = value["type"]
    if kind == "FeatureCollection":
        feats = value.get("features") or []
        feats = feats if isinstance(feats, list) else []
        polys = [f for f in feats if isinstance(f, Mapping) and isinstance(f.get("geometry"), Mapping)
                 and f["geometry"].get("type") in ("Polygon", "MultiPolygon")]
        if len(polys) != 1:
            props = [f.get("properties") if isinstance(f.get("properties"), Mapping) else {} for f in polys]
            names = ", ".join(str(p.get("name", f"feature {i}"))[:60] for i, p in enumerate(props))
            raise InputError(f"the FeatureCollection{_where(file)} holds {len(polys)} polygon features"
                             f"{' (' + names + ')' if names else ''}; allowed: exactly one", key=key)
        value = polys[0]
        kind = "Feature"
    if kind == "Feature":
        value = value.get("geometry")
        if not isinstance(value, Mapping):
            raise InputError(f"the Feature{_where(file)} has no geometry; allowed: {_GEOJSON_KINDS}", key=key)
    _numbers_only(value.get("coordinates"), key, file)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # NaN / overflow: refused in _loops, by name
            geom = shape(value)
    except OverflowError:
        raise InputError(f"the GeoJSON geometry{_where(file)} has a coordinate beyond the float range; expected "
                         "finite numbers", key=key) from None
    except (shapely.errors.ShapelyError, ValueError, TypeError, KeyError, IndexError, AttributeError,
            RecursionError) as exc:
        raise InputError(f"not a valid GeoJSON geometry{_where(file)} ({type(exc).__name__}); expected "
                         f"{_GEOJSON_KINDS}, with coordinates as [[[x, y], ...], ...]", key=key) from None
    return _loops(geom, key, file, "the GeoJSON geometry", limit)
