"""Maps the repository's top-level folders into the one ``optigrip`` namespace (see pyproject.toml)."""
from setuptools import find_packages, setup

MAPPED = ("models", "formulations", "reporting", "problems")

setup(
    packages=["optigrip", *(f"optigrip.{p}" for p in find_packages(include=[*MAPPED, *(f"{m}.*" for m in MAPPED)]))],
    package_dir={"optigrip": "optigrip", **{f"optigrip.{m}": m for m in MAPPED}},
    package_data={"optigrip.problems": ["*.yaml", "*.yml", "*.dxf", "*.svg", "*.wkt", "*.geojson"]},
)
