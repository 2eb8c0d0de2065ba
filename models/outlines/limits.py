"""What reading an outline may cost: file size, vertex counts, flattening tolerance (hostile input).

Every outline, whatever its form (inline vertices, WKT, GeoJSON, DXF, SVG), is held to the same limits:

- an outline file has at most :data:`MAX_OUTLINE_FILE_BYTES` bytes (checked with ``stat`` before it is
  opened, so a sparse file of gigabytes costs nothing);
- the outline as read — after flattening and simplification, holes included — has at most
  :attr:`VertexLimit.limit` vertices (1000, or a family's smaller limit for a whole-polygon search);
- reading stops as soon as that cannot hold any more: at the limit without ``simplify``, at
  :data:`MAX_READ_VERTICES` with it (simplification may still bring the outline under the limit);
- a flattening tolerance is at least :data:`MIN_RELATIVE_TOLERANCE` times the part's size.
"""
from __future__ import annotations

from dataclasses import dataclass

from optigrip.models.errors import InputError

#: Largest outline file read (.wkt, .geojson, .dxf, .svg), in bytes.
MAX_OUTLINE_FILE_BYTES = 16 * 1024 * 1024
#: Most vertices read or flattened before simplification (with ``object.simplify``).
MAX_READ_VERTICES = 100_000
#: Smallest flattening tolerance, relative to the largest side of the part's bounding box.
MIN_RELATIVE_TOLERANCE = 1e-9
#: Largest coordinate magnitude and smallest part size (squares of lengths must stay within float range).
MAX_COORDINATE = 1e100
MIN_PART_SIZE = 1e-100


@dataclass(frozen=True)
class VertexLimit:
    """The most vertices the outline may have once read, and how a message names the limit.

    Attributes
    ----------
    limit : int
        Most vertices of the final outline (exterior and holes together).
    what : str
        What the limit is for, as messages say it: "an outline", "a semiclosure search".
    fix : str
        Extra advice after "simplify the outline" (a search: fix the features instead).
    simplify : bool
        Whether the object asks for simplification: then reading may go on to :data:`MAX_READ_VERTICES`.
    """

    limit: int = 1000
    what: str = "an outline"
    fix: str = ""
    simplify: bool = False

    @property
    def cap(self) -> int:
        """Most vertices reading may produce before it stops."""
        return max(self.limit, MAX_READ_VERTICES) if self.simplify else self.limit

    def error(self, n: int, key: str, *, stopped: bool = False) -> InputError:
        """The message for an outline of ``n`` vertices over the limit (``stopped``: reading stopped at
        ``n`` and there would have been more)."""
        count = f"more than {self.cap} vertices read (reading stopped there)" if stopped else f"{n} vertices"
        if stopped and self.simplify and self.cap > self.limit:
            return InputError(f"{count}, more than the limit of {self.cap} before simplification; raise "
                              "object.tolerance or thin the drawing", key=key)
        hint = "a larger object.simplify" if self.simplify else "object.simplify, e.g. about 1% of the part size"
        flat = " or raise object.tolerance" if stopped else ""
        return InputError(f"{count}, more than the limit of {self.limit} for {self.what}; simplify the outline "
                          f"({hint}){flat}{self.fix}", key=key)

    def check_read(self, n: int, key: str) -> None:
        """Raise when ``n`` vertices read (before simplification) are more than reading may produce."""
        if n > self.cap:
            if self.simplify and self.cap > self.limit:
                raise InputError(f"{n} vertices, more than the limit of {self.cap} before simplification; thin "
                                 "the outline before giving it", key=key)
            raise self.error(n, key)

    def check_final(self, n: int, key: str) -> None:
        """Raise when the final outline's ``n`` vertices are over the limit."""
        if n > self.limit:
            raise self.error(n, key)


def check_tolerance(tolerance: float | None, size: float, file: str) -> None:
    """A flattening tolerance must be at least :data:`MIN_RELATIVE_TOLERANCE` times the part's size."""
    low = MIN_RELATIVE_TOLERANCE * size
    if tolerance is not None and not tolerance >= low:
        raise InputError(f"{tolerance:g} is too fine for a part of size {size:.6g} in {file}: allowed ≥ "
                         f"{MIN_RELATIVE_TOLERANCE:g} × the part's size, here ≥ {low:.3g} (the default is 1e-3 × "
                         "the size)", key="object.tolerance")


def check_coordinates(rings, key: str, file: str | None) -> None:
    """Every coordinate finite and within ±:data:`MAX_COORDINATE`, the part at least :data:`MIN_PART_SIZE`
    across (lengths squared must neither overflow nor vanish)."""
    import numpy as np

    where = f" in {file}" if file else ""
    points = np.vstack([np.asarray(r, dtype=float).reshape(-1, 2) for r in rings])
    if not np.isfinite(points).all():
        raise InputError(f"the outline{where} has a coordinate that is not a finite number (NaN or infinite); "
                         "expected finite numbers", key=key)
    size = float(np.ptp(points, axis=0).max()) if len(points) else 0.0
    if np.abs(points).max(initial=0.0) > MAX_COORDINATE or 0 < size < MIN_PART_SIZE:
        raise InputError(f"the outline{where} has coordinates beyond ±{MAX_COORDINATE:g} or is smaller than "
                         f"{MIN_PART_SIZE:g} across; rescale it (state it in other units)", key=key)
