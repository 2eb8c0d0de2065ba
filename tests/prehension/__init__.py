"""Three-finger prehension (SPEC §2): closed forms, the NLP, the certified search. Needs CasADi."""
