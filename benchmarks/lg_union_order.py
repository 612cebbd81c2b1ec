"""LG's groupings under the ordering's order of a union's tasks (the previous rule, with the
per-process memo planning.grouping.GroupPlans) and under the sources' order (LG's rule now):
the quick scale's groupings (4 orderings, n = 5 and 20, auto rule), in one process; groups
compared, the policies' largest difference of a probability, and the plans each rule made.
Its merge tests are the unions' full plans by default (``--test-iterations 0``, the rule when the
union order was decided, 2026-12-18: docs/experiments.md); ``--test-iterations 150`` tests on LG's
budget as LG's rule does now.

    PYTHONPATH=src python benchmarks/lg_union_order.py [--ns 5,20] [--test-iterations N]
"""

from __future__ import annotations

import argparse

import numpy as np

from absprob.experiments.run.cells import orderings
from absprob.experiments.run.config import scale_config
from absprob.planning import AbsProbPIConfig, plan_own_policies
from absprob.planning.grouping import FULL_TESTS, GroupPlans, group_sources, merge_test_config
from absprob.tasks.compiled import Task, compile_task


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ns", default="5,20")
    parser.add_argument("--test-iterations", type=int, default=FULL_TESTS,
                        help="the merge tests' budget (default 0: each test the union's full plan)")
    args = parser.parse_args()
    ns = [int(x) for x in args.ns.split(",")]
    config = scale_config("paper")
    k = config.knowledge
    planner = AbsProbPIConfig(**k.planner())
    tests = merge_test_config(planner, args.test_iterations)
    tasks = {s: compile_task(Task(k.map, s)) for s in k.sources}
    own = dict(zip(k.sources, plan_own_policies([tasks[s] for s in k.sources],
                                                config=AbsProbPIConfig(**k.planner(own=True)))))
    before, now = GroupPlans(), GroupPlans()
    same, worst, total = 0, 0.0, 0
    for order in orderings(config):
        for n in ns:
            names = order[:n]
            ts, ps = [tasks[s] for s in names], [own[s] for s in names]
            a = group_sources(ts, "auto", planner, own_policies=ps, share=k.group_share, planner=before,
                              test_config=tests)
            b = group_sources(ts, "auto", planner, own_policies=ps, share=k.group_share, planner=now, test_config=tests,
                              rank=[k.sources.index(s) for s in names])
            total += 1
            if a.groups == b.groups:
                same += 1
                registry = ts[0].registry
                for pa, pb in zip(a.policies, b.policies):
                    worst = max(worst, float(np.abs(pa.to_matrix(registry) - pb.to_matrix(registry)).max()))
    print(f"groupings with the same groups: {same} of {total}; largest difference of a probability in them: "
          f"{worst:.3g}; plans: {before.planned} in the orderings' order, {now.planned} in the sources' order")


if __name__ == "__main__":
    main()
