"""The studies built on the reproduction: sensitivity (one at a time and factorial), the
population of buildings, the baselines and their tuning. May import every other part of
``experiments`` and the layers below it."""
