"""Four-finger form semiclosure (docs/theory.md §3.2). Needs CasADi."""
