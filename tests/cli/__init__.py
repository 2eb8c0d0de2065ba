"""The command line and its runners, as a user runs them (subprocesses, batches, Dask, fuzzing, packaging)."""
