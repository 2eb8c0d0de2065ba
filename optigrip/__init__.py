"""optigrip: optimal, certified finger placements on planar parts."""
from __future__ import annotations

from pathlib import Path

__version__ = "0.2.0"

# In a source checkout the sub-packages live beside this folder (models/, formulations/, reporting/,
# problems/, as the repository lays them out); an install copies them in here.
_root = Path(__file__).resolve().parent.parent
if not (Path(__file__).parent / "models").is_dir() and (_root / "models" / "__init__.py").is_file():
    __path__.append(str(_root))  # noqa: F821 - the package's own __path__
