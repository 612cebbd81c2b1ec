"""Running experiments: the configuration, its cells, the resumable runner with its back-ends
(joblib, Ray, Dask), the store of results and the guards of a run folder. May import the
registries (``kinds``, ``methods``), ``stats`` and every layer below ``experiments``."""
