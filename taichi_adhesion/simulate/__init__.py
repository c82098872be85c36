"""Running the model: the run driver (run, resume, ensembles), sweeps and the runs chosen by
their files, the stability guards, the observables, the relaxed starting slab, the writers and
their triggers. Above the engine, below the studies (docs/architecture.md)."""
