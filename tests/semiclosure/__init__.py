"""Four-finger form semiclosure (SPEC §3.2). Needs CasADi."""
