"""Geometry and problem data: the validated spec, polygons, contacts, wrenches and results."""
