"""Three-finger prehension (docs/theory.md §2): closed forms, the NLP, the certified search. Needs CasADi."""
