"""LG's merge tests on a budget of their own (``[knowledge] group_test_iterations``): the paper
scale's groupings (4 orderings, every n of Figs. 10-12 that LG has, auto rule) under LG's
rule (each test is the union's full plan) and with the tests on N iterations, in one process:
how many groupings end in other groups, how many plans of how many iterations each rule made,
its time, and how far a test's W per task lies from the full plan's of the same union. The final groups are planned in full under both, so a grouping with the same
groups has the same policies, to the bit (checked here).

    PYTHONPATH=src python benchmarks/lg_test_budget.py [--budgets 20,50,100]

A grouping ending in other groups changes LG's cells at its (ordering, n): Fig. 11's at
that n, and Figs. 10 and 12's when n is 20.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

from absprob.experiments.run.cells import needed_groupings, orderings
from absprob.experiments.run.config import scale_config
from absprob.planning import AbsProbPIConfig, absprob_pi_multiple, plan_own_policies
from absprob.planning.grouping import GroupPlans, group_sources
from absprob.tasks.compiled import Task, compile_task


class Counted:
    """AbsProb-PI-multiple counting its plans' iterations (the planning work) and keeping each
    plan's W per task, by its tasks and iteration cap."""

    def __init__(self) -> None:
        self.iterations = 0
        self.W: dict[tuple[tuple[str, ...], int], tuple[float, ...]] = {}

    def __call__(self, tasks, config):
        result = absprob_pi_multiple(tasks, config)
        self.iterations += result.iterations * len(tasks)
        self.W[(tuple(t.name for t in tasks), config.max_iterations)] = tuple(result.W)
        return result


def groupings(config, tasks, own, planner, test_config):
    k = config.knowledge
    counted = Counted()
    plans = GroupPlans(counted)
    out = {}
    start = time.perf_counter()
    for n in sorted({n for _, n in needed_groupings(config)}):
        for o, order in enumerate(orderings(config)):
            names = order[:n]
            out[(o, n)] = group_sources([tasks[s] for s in names], "auto", planner, [own[s] for s in names],
                                        k.group_share, plans, [k.sources.index(s) for s in names], test_config)
    return out, plans.planned, counted, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budgets", default="20,50,100")
    budgets = [int(x) for x in parser.parse_args().budgets.split(",")]
    config = scale_config("paper")
    k = config.knowledge
    planner = AbsProbPIConfig(**k.planner())
    tasks = {s: compile_task(Task(k.map, s, config.learning.gamma)) for s in k.sources}
    own = dict(zip(k.sources, plan_own_policies([tasks[s] for s in k.sources],
                                                config=AbsProbPIConfig(**k.planner(own=True)))))
    absprob_pi_multiple([tasks[s] for s in k.sources[:2]], planner)  # compile or load the kernels
    full, plans, counted, seconds = groupings(config, tasks, own, planner, None)
    iterations = counted.iterations
    kept = {frozenset(g) for lib in full.values() for g in lib.groups if len(g) > 1}
    print(f"LG's rule: {len(full)} groupings, {plans} plans, {len(kept)} distinct groups of several sources kept, "
          f"{iterations} task-iterations, {seconds:.1f} s")
    for budget in budgets:
        short, plans, tested, secs = groupings(config, tasks, own, planner,
                                               dataclasses.replace(planner, max_iterations=budget))
        its = tested.iterations
        moved = max(abs(a - b) / b for (names, cap), W in tested.W.items() if cap == budget
                    and (names, planner.max_iterations) in counted.W
                    for a, b in zip(W, counted.W[(names, planner.max_iterations)]))
        other = sorted(key for key in full if short[key].groups != full[key].groups)
        same_policies = all([p.to_dict() for p in short[key].policies] == [p.to_dict() for p in full[key].policies]
                            for key in full if key not in other)
        print(f"tests on {budget} iterations: {len(other)} of {len(full)} groupings end in other groups "
              f"(n = {', '.join(str(n) for _, n in other) or '-'}); the others' policies identical: {same_policies}; "
              f"{plans} plans, {its} task-iterations ({its / iterations:.0%}), {secs:.1f} s ({secs / seconds:.0%}); "
              f"a test's W per task at most {moved:.1%} from the full plan's of the same union")


if __name__ == "__main__":
    main()
