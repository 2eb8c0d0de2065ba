"""Part outlines from what real tools produce: vertex lists, WKT, GeoJSON, DXF and SVG drawings.

:func:`read_outline` turns the ``object:`` block of a problem (already type-checked) into an
:class:`Outline`: the exterior ring (open, in the order read), the holes, the unit, and a record of
every change made on the way (closing repeat dropped, curves flattened, simplification), so that the
user's outline is never changed silently.  The DXF and SVG readers import ezdxf and svgpathtools only
when such a file is read.

Every failure is an :class:`~optigrip.models.errors.InputError` naming the key (``object.file``,
``object.wkt``, …) and what is allowed; the caller adds the problem file.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from optigrip.models.errors import InputError
from optigrip.models.outlines.limits import MAX_OUTLINE_FILE_BYTES, VertexLimit, check_coordinates
from optigrip.models.outlines.rings import (
    Loop,
    check_holes,
    drop_closing_repeat,
    simplify_rings,
    split_outer_holes,
)

#: Units of length a problem may state; geometry stays in this unit, the unit is only recorded.
UNITS = ("mm", "cm", "m", "in")
#: Default chordal tolerance of curve flattening, relative to the largest side of the part's bounding box.
DEFAULT_RELATIVE_TOLERANCE = 1e-3
FILE_FORMATS = {".dxf": "dxf", ".svg": "svg", ".wkt": "wkt", ".geojson": "geojson", ".json": "geojson"}


@dataclass(frozen=True, eq=False)
class Outline:
    """A part outline ready for :meth:`Polygon.from_vertices`: exterior ring, holes and what was done.

    Attributes
    ----------
    exterior : ndarray (n, 2)
        Open ring (no closing repeat), in the order read; edge ``i`` runs from vertex ``i`` to ``i + 1``.
    holes : tuple of ndarray
        Open rings of the holes (they move the centre of mass; fingers never touch them).
    report : dict
        JSON-ready record: format, file, units, tolerance, vertex counts read / flattened / final, and for
        flattened curves the smooth vertices and the chords' largest angular error.
    smooth : tuple of int
        Exterior vertices that flattening a curve created (not corners, issue 20 §2).
    chords : tuple of (int, float)
        Exterior edges that are chords of a flattened curve, with their angular error (radians): the
        largest angle between the chord's normal and the true curve's.
    """

    exterior: np.ndarray
    holes: tuple[np.ndarray, ...] = ()
    report: dict[str, Any] = field(default_factory=dict)
    smooth: tuple[int, ...] = ()
    chords: tuple[tuple[int, float], ...] = ()


def resolve_file(name: str, base_dir: Path, *, allow_outside: bool = False) -> Path:
    """``name`` as a resolved path (relative ones against the problem file's folder): it must be a regular
    file of at most :data:`MAX_OUTLINE_FILE_BYTES` bytes inside ``base_dir`` (symlinks followed), unless
    ``allow_outside``."""
    base = Path(base_dir).resolve()
    try:
        path = (base / Path(name).expanduser()).resolve()
    except (OSError, RuntimeError, ValueError) as exc:  # a symlink loop, a NUL byte
        raise InputError(f"cannot resolve the path {name!r} ({type(exc).__name__})", key="object.file") from None
    if not allow_outside and not path.is_relative_to(base):
        raise InputError(f"{name!r} leads outside the problem file's folder {str(base)!r} (to {str(path)!r}); "
                         "outline files are read from inside it: move the file there, or allow it explicitly "
                         "(optigrip --allow-outside, or allow_outside=True in the library)", key="object.file")
    try:
        info = path.stat()
    except OSError:
        info = None
    if info is None:
        raise InputError(f"no such file {str(path)!r} (relative paths are read from the problem file's folder, "
                         f"{str(base)!r})", key="object.file")
    if not path.is_file():
        raise InputError(f"{str(path)!r} is not a regular file (a folder, a device or a pipe); expected an outline "
                         "file", key="object.file")
    if info.st_size > MAX_OUTLINE_FILE_BYTES:
        raise InputError(f"{str(path)!r} has {info.st_size} bytes, more than the limit of {MAX_OUTLINE_FILE_BYTES} "
                         "for an outline file; export only the part's outline", key="object.file")
    return path


def read_outline(obj, base_dir: Path | str = ".", *, limit: VertexLimit | None = None,
                 allow_outside: bool = False) -> Outline:
    """Read the outline an ``ObjectSpec`` describes.

    Parameters
    ----------
    obj : ObjectSpec
        The type-checked ``object:`` block (exactly one of vertices, wkt, geojson, file).
    base_dir : path
        Folder that relative ``file:`` paths are read from (the problem file's folder); files outside it
        are refused unless ``allow_outside``.
    limit : VertexLimit, optional
        Most vertices of the outline once read, flattened and simplified, holes included (default: the
        1000 of any outline); reading stops as soon as it cannot hold.
    """
    given = [k for k in ("vertices", "wkt", "geojson", "file") if getattr(obj, k) is not None]
    if len(given) != 1:
        what = "none of them" if not given else ", ".join(given)
        raise InputError(f"give exactly one of vertices, wkt, geojson or file (got {what})", key="object")
    source = given[0]
    if obj.units is not None and obj.units not in UNITS:
        raise InputError(f"unknown unit {obj.units!r}; allowed: {', '.join(UNITS)}", key="object.units")
    for key in ("tolerance", "simplify"):
        value = getattr(obj, key)
        if value is not None and not value > 0:
            raise InputError(f"must be a length > 0 in the part's unit (got {value})", key=f"object.{key}")
    if obj.holes is not None and source != "vertices":
        raise InputError(f"'holes' goes with 'vertices'; {source} states its own holes", key="object.holes")
    for key, fmt in (("layer", "dxf"), ("id", "svg")):
        if getattr(obj, key) is not None and _file_format(obj) != fmt:
            raise InputError(f"'{key}' selects an entity of a .{fmt} file only", key=f"object.{key}")
    if obj.tolerance is not None and _file_format(obj) not in ("dxf", "svg"):
        raise InputError("'tolerance' is the chordal tolerance of curve flattening, for .dxf and .svg files "
                         "only; use 'simplify' to thin a polygon", key="object.tolerance")

    limit = VertexLimit(simplify=obj.simplify is not None) if limit is None else limit
    file_units = None
    curves: list = []
    report: dict[str, Any] = {"format": source, "file": None}
    if source == "vertices":
        outer = _plain_loop(obj.vertices, "object.vertices")
        holes = [_plain_loop(h, f"object.holes[{i}]") for i, h in enumerate(obj.holes or ())]
        key = "object.vertices"
        limit.check_read(outer.read + sum(h.read for h in holes), key)
    elif source in ("wkt", "geojson"):
        from optigrip.models.outlines.text import read_geojson, read_wkt

        key = f"object.{source}"
        outer, holes = (read_wkt if source == "wkt" else read_geojson)(getattr(obj, source), key, None, limit)
    else:
        key = "object.file"
        fmt = _file_format(obj)
        path = resolve_file(obj.file, Path(base_dir), allow_outside=allow_outside)
        report.update(format=fmt, file=str(path))
        if fmt in ("wkt", "geojson"):
            from optigrip.models.outlines.text import read_geojson, read_wkt

            outer, holes = (read_wkt if fmt == "wkt" else read_geojson)(_read_text(path), key, str(path), limit)
        else:
            reader = _dxf_reader() if fmt == "dxf" else _svg_reader()
            loops, info = reader(path, obj.tolerance, DEFAULT_RELATIVE_TOLERANCE,
                                 obj.layer if fmt == "dxf" else obj.id, limit)
            file_units = info.pop("file_units", None)
            curves = info.pop("curves", [])
            report.update(info)
            outer, holes = split_outer_holes(loops, key, str(path))
    check_coordinates([outer.points, *(h.points for h in holes)], key, report["file"])
    check_holes(outer, holes, key)
    units = obj.units or file_units
    report["units"] = units
    if file_units is not None and obj.units is not None and file_units != obj.units:
        report["file_units"] = file_units
        report["note"] = (f"the file declares {file_units}; object.units says {obj.units}: coordinates are "
                          f"taken as {obj.units}, unscaled")
    exterior, dropped = drop_closing_repeat(outer.points)
    hole_rings = [drop_closing_repeat(h.points)[0] for h in holes]
    report.update(vertices_read=outer.read, closing_repeat_dropped=dropped)
    if report["format"] in ("dxf", "svg"):
        report["vertices_flattened"] = len(exterior)
    if obj.simplify is not None:
        exterior, hole_rings = simplify_rings(exterior, hole_rings, obj.simplify)
        report["simplify"] = obj.simplify
    report.update(vertices=len(exterior), holes=len(hole_rings), hole_vertices=int(sum(len(h) for h in hole_rings)))
    limit.check_final(report["vertices"] + report["hole_vertices"], key)
    smooth, chords = _smooth_marks(exterior, curves, report)
    for arr in (exterior, *hole_rings):
        arr.setflags(write=False)
    return Outline(exterior, tuple(hole_rings), report, smooth, chords)


def _smooth_marks(exterior: np.ndarray, curves: list, report: dict) -> tuple[tuple[int, ...], tuple]:
    """The smooth vertices and chords of the exterior (curves flattened by a reader), recorded in the
    report: which vertices are smooth and the chords' largest angular error (issue 20 §2)."""
    if not curves:
        return (), ()
    from optigrip.models.outlines.smooth import mark

    smooth, chords = mark(exterior, curves, float(report.get("tolerance") or 0.0))
    worst = max(chords.values(), default=0.0)
    report.update(smooth_vertices=list(smooth), chords=len(chords),
                  angular_error={"radians": worst, "degrees": float(np.degrees(worst))})
    return smooth, tuple(sorted(chords.items()))


def _file_format(obj) -> str | None:
    if obj.file is None:
        return None
    suffix = Path(obj.file).suffix.lower()
    if suffix not in FILE_FORMATS:
        raise InputError(f"unknown outline file type {suffix or '(none)'!r}; allowed: .dxf, .svg, .wkt, .geojson "
                         "(or .json holding GeoJSON)", key="object.file")
    return FILE_FORMATS[suffix]


def _read_text(path: Path) -> str:
    try:
        with path.open("rb") as fh:  # at most the limit: the file may have grown since its size was checked
            raw = fh.read(MAX_OUTLINE_FILE_BYTES + 1)
        if len(raw) > MAX_OUTLINE_FILE_BYTES:
            raise InputError(f"{str(path)!r} has more than {MAX_OUTLINE_FILE_BYTES} bytes, the limit for an outline "
                             "file", key="object.file")
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(f"cannot read {str(path)!r}: byte {exc.start} is not UTF-8 text; expected a UTF-8 "
                         "text file", key="object.file") from None
    except OSError as exc:
        raise InputError(f"cannot read {str(path)!r} ({type(exc).__name__})", key="object.file") from None


def _plain_loop(points, key: str) -> Loop:
    v = np.array(points, dtype=float)
    if v.ndim != 2 or v.shape[1] != 2:
        raise InputError("expected a list of [x, y] pairs", key=key)
    return Loop(v, read=len(v), label=key)


def _dxf_reader():
    from optigrip.models.outlines.dxf import read_dxf

    return read_dxf


def _svg_reader():
    from optigrip.models.outlines.svg import read_svg

    return read_svg
