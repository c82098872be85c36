"""Reading runs: the run-data accessors (``runs``), the continuum fields of a snapshot, the
steady-state summary and the validation of the paper's claims. Reads files only; nothing here
imports Taichi or matplotlib."""
