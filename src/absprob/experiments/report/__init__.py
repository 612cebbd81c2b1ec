"""``REPORT.md`` and its figures: the document (:mod:`.document`), the Fig. 10, 11, 12 analogues,
the rliable measures and the sections of the methods beyond the paper. May import ``claims``,
``run``, ``stats``, the registries and the layers below ``experiments``."""
