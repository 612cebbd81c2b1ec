"""Experiments of the paper (§VI) and the studies built on them. The registries of experiment
kinds (:mod:`.kinds`) and of methods (:mod:`.methods`) sit here; ``run`` (configurations, cells,
the runner), ``stats``, ``claims``, ``report`` and ``studies`` are the layers above them, each
importing only those below it (docs/architecture.md)."""
