"""Four-finger force closure and the fourth finger (SPEC §3.1). Needs CasADi."""
