"""WKT and GeoJSON outlines: one polygon (with holes), through shapely."""
from __future__ import annotations

import json
from collections.abc import Mapping

import numpy as np
import shapely
import shapely.wkt
from shapely.geometry import shape

from optigrip.models.errors import InputError
from optigrip.models.outlines.rings import Loop

_GEOJSON_KINDS = "a Polygon (or a MultiPolygon of one polygon), a Feature holding one, or a FeatureCollection of one"


def _where(file: str | None) -> str:
    return f" in {file}" if file else ""


def _loops(geom, key: str, file: str | None, what: str) -> tuple[Loop, list[Loop]]:
    if geom.geom_type == "MultiPolygon" and len(geom.geoms) == 1:
        geom = geom.geoms[0]
    if geom.geom_type != "Polygon":
        n = f" of {len(geom.geoms)} polygons" if geom.geom_type == "MultiPolygon" else ""
        raise InputError(f"{what}{_where(file)} is a {geom.geom_type}{n}; allowed: one POLYGON (holes allowed)",
                         key=key)
    if geom.is_empty:
        raise InputError(f"{what}{_where(file)} is an empty polygon", key=key)
    ext = np.asarray(geom.exterior.coords)[:, :2]
    outer = Loop(ext, read=len(ext), label="the exterior ring")
    holes = [Loop(np.asarray(r.coords)[:, :2], read=len(r.coords), label=f"interior ring {i}")
             for i, r in enumerate(geom.interiors)]
    return outer, holes


def read_wkt(text: str, key: str, file: str | None = None) -> tuple[Loop, list[Loop]]:
    """The exterior and hole loops of a WKT ``POLYGON``."""
    try:
        geom = shapely.wkt.loads(text)
    except (shapely.errors.ShapelyError, ValueError, TypeError) as exc:
        raise InputError(f"not valid WKT{_where(file)} ({exc}); expected e.g. 'POLYGON ((0 0, 4 0, 4 3, 0 0))'",
                         key=key) from None
    return _loops(geom, key, file, "the WKT")


def read_geojson(value: str | Mapping, key: str, file: str | None = None) -> tuple[Loop, list[Loop]]:
    """The exterior and hole loops of a GeoJSON geometry, Feature or FeatureCollection (one polygon)."""
    if isinstance(value, str):
        try:
            value = json.loads(value)
        except json.JSONDecodeError as exc:
            raise InputError(f"not valid JSON{_where(file)} ({exc.msg} at line {exc.lineno}); expected GeoJSON: "
                             f"{_GEOJSON_KINDS}", key=key) from None
    if not isinstance(value, Mapping) or "type" not in value:
        raise InputError(f"expected a GeoJSON object with a 'type'{_where(file)}: {_GEOJSON_KINDS}", key=key)
    kind = value["type"]
    if kind == "FeatureCollection":
        feats = value.get("features") or []
        polys = [f for f in feats if isinstance(f, Mapping) and (f.get("geometry") or {}).get("type")
                 in ("Polygon", "MultiPolygon")]
        if len(polys) != 1:
            names = ", ".join(str((f.get("properties") or {}).get("name", f"feature {i}"))
                              for i, f in enumerate(polys))
            raise InputError(f"the FeatureCollection{_where(file)} holds {len(polys)} polygon features"
                             f"{' (' + names + ')' if names else ''}; allowed: exactly one", key=key)
        value = polys[0]
        kind = "Feature"
    if kind == "Feature":
        value = value.get("geometry")
        if not isinstance(value, Mapping):
            raise InputError(f"the Feature{_where(file)} has no geometry; allowed: {_GEOJSON_KINDS}", key=key)
    try:
        geom = shape(value)
    except (shapely.errors.ShapelyError, ValueError, TypeError, KeyError, IndexError) as exc:
        raise InputError(f"not a valid GeoJSON geometry{_where(file)} ({type(exc).__name__}: {exc}); allowed: "
                         f"{_GEOJSON_KINDS}", key=key) from None
    return _loops(geom, key, file, "the GeoJSON geometry")
