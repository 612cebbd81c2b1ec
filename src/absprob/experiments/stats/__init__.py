"""The statistics of the verdicts: inference with targets and orderings as random effects,
significance tests, confidence intervals, factorial effects. Pure numerics: imports nothing of
``experiments`` and, below it, only ``support`` and ``errors``."""
