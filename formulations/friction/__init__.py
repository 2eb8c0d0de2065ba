"""Friction grasps (issue 12)."""
