"""The shared core, across families: backend and stacked solves, registry, API, results, and the
frame/scale/tolerance rules every family obeys. Needs CasADi."""
