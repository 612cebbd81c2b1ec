"""Planning with stochastic abstract policies: exact evaluation (eqs. 1-3), AbsProb-PI(-multiple)
(paper Fig. 1) and the policy-library builder (paper Fig. 2)."""

from .evaluation import (
    Evaluation,
    evaluate,
    evaluate_ground_policy,
    evaluate_many,
    greedy_moves,
    move_probabilities,
    optimal_values,
    policy_transition,
)

__all__ = [
    "Evaluation", "evaluate", "evaluate_ground_policy", "evaluate_many", "greedy_moves",
    "move_probabilities", "optimal_values", "policy_transition",
]
from .absprob_pi import AbsProbPIConfig, PlanningResult, absprob_pi, absprob_pi_multiple
from .library import LibraryEntry, LibraryResult, build_library, plan_own_policies
from .fallback import Coverage, coverage, with_fallback
from .grouping import GroupedLibrary, group_sources

__all__ += [
    "AbsProbPIConfig", "PlanningResult", "absprob_pi", "absprob_pi_multiple",
    "LibraryEntry", "LibraryResult", "build_library", "plan_own_policies",
]

__all__ += ["Coverage", "coverage", "with_fallback", "GroupedLibrary", "group_sources"]
