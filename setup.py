"""Maps the repository's top-level folders into the one ``optigrip`` namespace (see pyproject.toml)."""
from setuptools import find_packages, setup

MAPPED = ("models", "formulations", "reporting", "problems")

setup(
    packages=["optigrip", *(f"optigrip.{p}" for p in find_packages(include=[*MAPPED, *(f"{m}.*" for m in MAPPED)]))],
    package_dir={"optigrip": "optigrip", **{f"optigrip.{m}": m for m in MAPPED}},
    # py.typed: the typed results count for type checkers; problems/: the demos (`optigrip demos DIR` copies them)
    package_data={"optigrip": ["py.typed"],
                  "optigrip.problems": ["*.yaml", "*.yml", "*.json", "*.dxf", "*.svg", "*.wkt", "*.geojson"]},
)
