"""Four-finger force closure and the fourth finger (docs/theory.md §3.1). Needs CasADi."""
