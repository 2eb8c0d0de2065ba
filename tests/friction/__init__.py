"""Grasps with friction (issue 12). Needs CasADi."""
