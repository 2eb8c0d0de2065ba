"""The unit tier: geometry, parsing, closed forms, bounds. Runs without CasADi installed
(tests/cli/test_unit_tier.py runs this folder with ``import casadi`` failing)."""
