"""Experiments of the paper (§VI): configurations, runs, statistics and figures."""
