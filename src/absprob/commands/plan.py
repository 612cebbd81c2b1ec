"""``absprob plan``, ``absprob library`` and ``absprob policy show``: the planning layer's faces.

plan          AbsProb-PI-multiple on source tasks -> one generalized policy (paper Fig. 1)
library       the policy-library builder over source tasks in some order (paper Fig. 2), or with
              --generalized a library of generalized policies, one per group of similar sources
library show  the members of a library file: their source tasks and W
policy show   a policy (or one member of a library) on a task: the most likely move per cell
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path
from typing import TYPE_CHECKING, Callable

from ..support import files
from ..support.checks import LIMITS as RANGES
from ..support.checks import ITERATION_SECONDS, check_options, check_work, integer, number, shown
from ..errors import ParameterError, PolicyFileError
from ..tasks.fallback_names import FALLBACKS
from . import _sources as sources
from . import add_domain_options, add_memory_option, check_compile, chosen_domain, import_domain_module, plural
from ..domains import domain_record
from ..domains.navigation.mapfile import map_size
from ..domains.navigation.recorded_map import map_for

if TYPE_CHECKING:  # the heavy modules are imported when a command runs: a fast --help
    from ..planning.absprob_pi import AbsProbPIConfig, PlanningResult
    from ..tasks.policies import AbstractPolicy
    from ..tasks.compiled import CompiledTask

# AbsProbPIConfig's defaults and step rules, written out so that building the parser imports
# no SciPy (tests/commands/test_plan_commands.py checks that they agree)
PLANNER_DEFAULTS = {"epsilon": 0.05, "max_iterations": 200, "step": "paper"}
LINE_SEARCH_GAP_TOLERANCE = 1e-6  # absprob.planning.absprob_pi's, written out for the same reason
STEPS = ("paper", "line-search")
LG_TEST_ITERATIONS = 150  # absprob.planning.grouping.TEST_ITERATIONS (LG's rule), written out for the same reason
DEFAULT_FALLBACK = "nearest"  # chosen by measurement, docs/transfer.md (the reproduction keeps "uniform")

ORDER = 30
BUILDING_SEED = 2014  # PopulationConfig.seed, written out so that building the parser imports no SciPy
PLAN_DESCRIPTION = """AbsProb-PI-multiple (paper Fig. 1): plan one generalized stochastic abstract policy that
maximises the sum of W over the source tasks, print W of that policy, of each task's own policy
(AbsProb-PI) and the optimum W* per task (W = b0·V, the paper's eq. 3), and write the policy as JSON."""
LIBRARY_DESCRIPTION = """The policy-library builder (paper Fig. 2): plan each source task's own policy, visit the
tasks in the given order and keep a policy when no policy already kept reaches delta times its W
on its task. Print each task's W and whether its policy entered, and write the library as JSON.

With --generalized (instead of --delta): group the sources by how well each one's own policy
serves the others, and plan one AbsProb-PI-multiple policy per group (docs/transfer.md).

"absprob library show FILE" lists the members of a library file instead."""
POLICY_DESCRIPTION = """Draw a policy's most likely move in every cell of a navigation task, as text (and as a
PNG with --png), print its W beside the optimum W* on that task, and how many of the task's
abstract states the policy never saw (its coverage)."""


def register(subparsers) -> None:
    plan = subparsers.add_parser("plan", help="AbsProb-PI-multiple: one generalized abstract policy for source tasks",
                                 description=PLAN_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    _task_options(plan)
    _planner_options(plan)
    plan.add_argument("--out", metavar="FILE", help="write the policy JSON here")
    plan.set_defaults(run=run_plan)

    library = subparsers.add_parser("library", help="build a policy library (PRPL) over source tasks, or show one",
                                    description=LIBRARY_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    library.add_argument("show", nargs="*", metavar="show FILE",
                         help="list the members of the library FILE (their source tasks and W) instead of building one")
    _task_options(library)
    _planner_options(library)
    library.add_argument("--order", metavar="SEED|G1,G2,..", help="an integer seed shuffling the goals, or the goals in order")
    library.add_argument("--delta", type=number, help="similarity threshold δ in [0, 1] (needed to build a library)")
    library.add_argument("--generalized", action="store_true",
                         help="a library of generalized policies instead: group the sources, one AbsProb-PI-multiple "
                              "policy per group")
    library.add_argument("--groups", default="auto", metavar="K|auto",
                         help="with --generalized: K groups, or 'auto' (merge while the merged policy keeps 80%% "
                              "of each member's own W; the default)")
    library.add_argument("--test-iterations", type=integer, default=None, metavar="N",
                         help="with --generalized --groups auto: plan the trial merges with at most N updates "
                              f"each, then each final group with --max-iterations (default {LG_TEST_ITERATIONS}, "
                              "LG's rule; 0: each trial merge is the group's full plan)")
    library.add_argument("--out", metavar="FILE", help="write the library JSON here")
    library.set_defaults(run=run_library)

    policy = subparsers.add_parser("policy", help="look at abstract policies",
                                   description="Look at abstract policies (docs/policy-format.md).")
    actions = policy.add_subparsers(dest="policy_command", required=True, metavar="ACTION")
    show = actions.add_parser("show", help="draw a policy's most likely move in every cell of a task",
                              description=POLICY_DESCRIPTION)
    show.add_argument("policy", metavar="POLICY.json", help="a policy file, or a library file with --member")
    show.add_argument("--member", type=integer, metavar="K",
                      help="the member K (0, 1, ...) of a library file (absprob library show FILE lists them)")
    show.add_argument("--map", default=None,
                      help="shipped map name or map file (default: the map the policy was planned on, else fv2006)")
    show.add_argument("--goal", required=True, help="goal name on the map")
    show.add_argument("--gamma", type=number, default=0.95, help="discount γ in (0, 1) of the task (default 0.95)")
    show.add_argument("--png", metavar="FILE", help="also write a PNG picture")
    show.add_argument("--fallback", choices=FALLBACKS,
                      help="fallback in abstract states the policy never saw (default: the file's)")
    show.add_argument("--mark-unseen", action="store_true",
                      help="draw the cells whose abstract state the policy never saw as '?'")
    add_domain_options(show, domain=False)
    add_memory_option(show)
    show.set_defaults(run=run_policy_show)


def _task_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--map", action="append", default=None,
                   help="shipped map name or map file (default fv2006); of another --domain, its problem. Give it "
                        "again for more maps: each map's source goals are planned (docs/many-maps.md)")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--goals", metavar="G1,G2,..", help="comma-separated goal names (of one map)")
    group.add_argument("--all-sources", action="store_true", help="every source goal of the map (the default)")
    p.add_argument("--sources", metavar="FILE",
                   help="also the maps (and goals) listed in this TOML file (docs/many-maps.md)")
    p.add_argument("--buildings", type=integer, metavar="N",
                   help="also the source goals of N generated buildings, drawn by the population study's rule "
                        f"(1..{RANGES['buildings'][1]})")
    p.add_argument("--building-seed", type=integer, default=None, metavar="S",
                   help=f"with --buildings: the root seed of their draws (default {BUILDING_SEED}, the population "
                        "study's)")
    p.add_argument("--gamma", type=number, default=0.95, help="discount γ in (0, 1) (default 0.95)")
    p.add_argument("--existential", action="store_true",
                   help="read abstract states existentially (repeated patterns collapse; docs/decisions.md)")
    add_domain_options(p)
    add_memory_option(p)


def _planner_options(p: argparse.ArgumentParser) -> None:
    defaults = PLANNER_DEFAULTS
    p.add_argument("--epsilon", type=number, default=defaults["epsilon"], help="ε of the ε-soft policies, in [0, 1)")
    p.add_argument("--max-iterations", type=integer, default=defaults["max_iterations"],
                   help=f"at most this many policy updates (default {defaults['max_iterations']})")
    p.add_argument("--step", choices=STEPS, default=defaults["step"],
                   help="step rule: paper (rho = 1/(1+i), the default) or line-search (docs/planning.md)")
    p.add_argument("--gap-tolerance", type=number, default=None,
                   help="stop when the Frank-Wolfe gap / objective falls below this, >= 0 (0: never; "
                        "default: 1e-6 under line-search, off under the paper rule)")
    p.add_argument("--fallback", choices=FALLBACKS, default=DEFAULT_FALLBACK,
                   help=f"what the written policies do in an abstract state they never saw (default {DEFAULT_FALLBACK}; "
                        "'uniform' is the paper's; docs/transfer.md)")
    p.add_argument("--allow-long", action="store_true",
                   help="plan even when the work is estimated beyond an hour (docs/experiments.md)")


def _config(args) -> AbsProbPIConfig:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..planning.absprob_pi import AbsProbPIConfig

    check_options(args, LIMITS)
    return AbsProbPIConfig(epsilon=args.epsilon, max_iterations=args.max_iterations, step=args.step,
                           gap_tolerance=args.gap_tolerance)


def _check_out(path: str | None) -> None:
    """Refuse an --out the file cannot be written to before any planning is done."""
    if path is not None:
        files.check_writable(path, "--out")


LIMITS = {"gamma": (0.0, 1.0), "epsilon": (0.0, 1.0), "max_iterations": RANGES["max_iterations"], "delta": (0.0, 1.0),
          "gap_tolerance": (0.0, 1.0), "test_iterations": (0, RANGES["max_iterations"][1])}


def _check_work(args, tasks: int, plans: int = 1) -> None:
    """At most ``plans`` AbsProb-PI runs over all ``tasks``, each to --max-iterations."""
    check_work(plans * tasks * args.max_iterations * ITERATION_SECONDS,
               f"--max-iterations {args.max_iterations} on {plural(tasks, 'source task')}", args.allow_long)


def _check_budget(args) -> None:
    """The domain class first (--domain-module imported); then refuse the tasks of --goals
    (default: every source goal) past the memory bound, before the planner's imports and before
    the map is parsed (a parse alone can pass it). The bound is the navigation maps' estimate:
    another class's problems are not weighed. With several maps (docs/many-maps.md) ``args.map``
    stays the list of --map; else it becomes the one map."""
    args.domain = chosen_domain(args)
    if args.building_seed is not None and args.buildings is None:
        raise ParameterError("--building-seed seeds the draws of --buildings: give --buildings N, or leave it out")
    args.several = sources.several(args)  # decided once: args.map becomes the one map below
    if args.several:
        _check_several(args)
        return
    args.map = args.map[0] if args.map else domain_record(args.domain).default_problem
    if args.map is None:
        raise ParameterError(f"--map is needed: name a problem of the domain class {args.domain!r}")
    if args.domain != "navigation":  # the memory bound weighs navigation maps only
        return
    tasks = len([n for n in args.goals.split(",") if n.strip()]) if args.goals else map_size(args.map).goals["source"]
    check_compile(args, max(tasks, 1))


def _check_several(args) -> None:
    if args.domain != "navigation":
        raise ParameterError(f"several maps, --sources and --buildings plan navigation maps; the domain class "
                             f"{args.domain!r} plans one --map with --goals")
    if args.goals is not None:
        raise ParameterError("--goals names goals of one map: with several maps (or --sources, --buildings) each "
                             "map's source goals are planned; list other goals in a --sources file")
    if args.buildings is not None:
        check_options(args, {"buildings": RANGES["buildings"]})
    if args.building_seed is not None:
        check_options(args, {"building_seed": RANGES["seed"]})


def _check_memory(args, pairs: list[tuple[str, str]]) -> None:
    """The memory bound over every map of several (the buildings written, no map parsed yet)."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains.navigation.budget import Cost, check_cost, compile_cost

    per_map: dict[str, int] = {}
    for ref, _ in pairs:
        per_map[ref] = per_map.get(ref, 0) + 1
    costs = [compile_cost(ref, n) for ref, n in per_map.items()]
    check_cost(Cost(f"compiling {plural(len(pairs), 'task')} of {plural(len(per_map), 'map')}",
                    sum(c.bytes for c in costs), sum(c.seconds for c in costs)), args.max_memory)


def _sources(args, folder: str) -> tuple[list[str], list[tuple[str, str]]]:
    """The names the command shows and orders (one map: its goals; several: the tasks' names
    MAP:GOAL) and the (map, goal) of every source task. The buildings are written to ``folder``."""
    if not args.several:
        names = _goal_names(args)
        return names, [(args.map, n) for n in names]
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..tasks.compiled import Task

    maps = sources.source_maps(args)
    if args.buildings is not None:
        seed = BUILDING_SEED if args.building_seed is None else args.building_seed
        maps += sources.building_maps(args.buildings, seed, Path(folder))
    pairs = sources.source_pairs(maps)
    names = [Task(ref, goal).name for ref, goal in pairs]
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise ParameterError(f"source task {name} is given twice (a map named twice, or two maps of one name)")
        seen.add(name)
    _check_memory(args, pairs)
    return names, pairs


def _source_metadata(args, pairs: list[tuple[str, str]]) -> tuple[dict, dict]:
    """What a policy or library file records of its sources, as (``map``, the rest): one map,
    its ``map`` as given; several, the first --map (the default map of policy show) and every
    map by name and hash. Apart, so that ``map`` keeps its place among the file's keys."""
    if not args.several:
        return {"map": str(args.map)}, {}
    first = {"map": str(args.map[0])} if args.map else {}
    rest: dict = {"maps": sources.map_records(pairs, args.domain)}
    if args.buildings is not None:
        rest.update(buildings=args.buildings,
                    building_seed=BUILDING_SEED if args.building_seed is None else args.building_seed)
    return first, rest


def _ordered_sources(args, folder: str) -> tuple[list[str], list[tuple[str, str]]]:
    """:func:`_sources` in the order of ``--order`` (:func:`_ordered`)."""
    shown_names, pairs = _sources(args, folder)
    names = _ordered(args, shown_names)
    pair_of = dict(zip(shown_names, pairs))
    return names, [pair_of[n] for n in names]


def _goal_names(args) -> list[str]:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains.navigation import load_map

    if args.domain != "navigation":
        return _class_goal_names(args)
    navmap = load_map(args.map)
    if args.goals is None:
        names = [g.name for g in navmap.goals_by_role("source")]
        if not names:
            raise ParameterError(f"map {navmap.name} has no source goals; name the goals with --goals")
        return names
    return _listed_goals(args.goals, navmap.goal)  # unknown goal -> ParameterError naming the map's goals


def _listed_goals(text: str, check: Callable[[str], object]) -> list[str]:
    """The goals of --goals, each passed to ``check`` (which raises for an unknown one)."""
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise ParameterError(f"--goals {shown(text)} names no goal")
    for n in names:
        check(n)
    if len(set(names)) != len(names):
        raise ParameterError(f"--goals {shown(text)} names a goal twice")
    return names


def _class_goal_names(args) -> list[str]:
    """--goals of a problem of another class (which has no source goals to default to)."""
    record = domain_record(args.domain)
    try:
        problem = record.load(args.map)
    except Exception as e:  # the class's own loader: its message, in one line
        raise ParameterError(f"--map {shown(args.map)} is not a problem of the domain class {args.domain!r}: {e}") from None
    if args.goals is None:
        raise ParameterError(f"--goals is needed: the domain class {args.domain!r} has no source goals "
                             f"(the goals of {args.map}: {', '.join(record.goals(problem))})")
    return _listed_goals(args.goals, lambda n: record.check_goal(problem, n, "--goals"))


def _compile(args, pairs: list[tuple[str, str]]) -> list[CompiledTask]:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..tasks.compiled import Task, compile_task

    return [compile_task(Task(ref, n, gamma=args.gamma, domain_class=args.domain), existential=args.existential)
            for ref, n in pairs]


def run_plan(args) -> int:
    _check_budget(args)
    return _with_building_folder(_run_plan, args)


def _with_building_folder(run: Callable[..., int], args) -> int:
    """``run(args, folder)`` with a temporary folder for --buildings' maps, kept while they are read."""
    with tempfile.TemporaryDirectory(prefix="absprob-buildings-") as folder:
        return run(args, folder)


def _run_plan(args, folder: str) -> int:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..planning.absprob_pi import absprob_pi, absprob_pi_multiple
    from ..planning.fallback import with_fallback
    from ..planning.evaluation import optimal_values

    config = _config(args)
    _check_out(args.out)
    names, pairs = _sources(args, folder)
    _check_work(args, len(names), plans=2)  # the generalized policy, then each task's own
    tasks = _compile(args, pairs)
    start = time.perf_counter()
    result = absprob_pi_multiple(tasks, config)
    seconds = time.perf_counter() - start
    gap = (f"; Frank-Wolfe gap {result.gap:.3g} = {100 * result.gap / abs(result.objective):.2g} % of the sum of W"
           if result.objective else "")
    if args.out:  # written first: what is computed is kept even if printing fails
        first, rest = _source_metadata(args, pairs)
        result.policy.metadata.update(**first, gamma=args.gamma, converged=result.converged, **rest)
        with_fallback(result.policy, tasks, args.fallback).save(args.out)
    print(f"AbsProb-PI-multiple on {plural(len(tasks), 'source task')}: {why_stopped(result, config)}; "
          f"{seconds:.2f} s, sum of W = {result.objective:.6f}{gap}")
    print(f"{'task':<16} {'W generalized':>14} {'W own':>10} {'W*':>10}")
    for task, W in zip(tasks, result.W):
        own = absprob_pi(task, config).W[0]
        print(f"{task.name:<16} {W:>14.6f} {own:>10.6f} {optimal_values(task)[1]:>10.6f}")
    if args.out:
        print(f"policy written to {args.out}")
    return 0


def why_stopped(result: PlanningResult, config: AbsProbPIConfig) -> str:
    """Why the planner stopped, in the words of the command line's options."""
    done = plural(result.iterations, "iteration")
    if result.stop == "iterations":
        return f"stopped after {done} (the limit; set it with --max-iterations)"
    if result.stop == "gap":
        tolerance = config.gap_tolerance if config.gap_tolerance is not None else LINE_SEARCH_GAP_TOLERANCE
        return (f"converged after {done}: the Frank-Wolfe gap fell below {100 * tolerance:.2g} % of the sum of W "
                f"(--gap-tolerance {tolerance:g})")
    if result.stop == "stationary":
        return f"converged after {done}: no line-search step raises the sum of W any more"
    return f"converged after {done}: the sum of W rose by no more than {config.tolerance:g} in {config.patience} iterations"


def _ordered(args, names: list[str]) -> list[str]:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    import numpy as np

    if args.order is None:
        return names
    text = args.order.strip()
    try:
        seed = integer(text)
    except ValueError:
        ordered = [n.strip() for n in text.split(",") if n.strip()]
        if sorted(ordered) != sorted(names):
            raise ParameterError(f"--order {shown(args.order)} must list exactly the goals {', '.join(names)}") from None
        return ordered
    if seed < 0:
        raise ParameterError(f"--order {shown(args.order)}: a seed must be an integer >= 0")
    return [names[i] for i in np.random.default_rng(seed).permutation(len(names))]


def run_library(args) -> int:
    if args.show:
        import_domain_module(args)  # a library of a user's class names it
        if len(args.show) != 2 or args.show[0] != "show":
            raise ParameterError(f"unexpected arguments {shown(' '.join(args.show))}: give 'show FILE' to list a "
                                 "library, or only options to build one")
        return run_library_show(args.show[1])
    if args.generalized:
        if args.delta is not None:
            raise ParameterError("--delta and --generalized build different libraries: give one of them")
        return run_generalized_library(args)
    if args.test_iterations is not None:
        raise ParameterError("--test-iterations sets the trial merges of --generalized --groups auto: give "
                             "--generalized, or leave it out")
    if args.delta is None:
        raise ParameterError("--delta is needed to build a library (or --generalized for a library of generalized "
                             "policies, or 'show FILE' to list one)")
    _check_budget(args)
    return _with_building_folder(_run_library, args)


def _run_library(args, folder: str) -> int:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..planning.absprob_pi import absprob_pi
    from ..planning.fallback import with_fallback
    from ..planning.library import build_library, plan_own_policies
    from ..tasks.policies import save_library

    config = _config(args)
    if not 0.0 <= args.delta <= 1.0:
        raise ParameterError(f"--delta = {args.delta!r} is out of range: it must lie in [0, 1]")
    _check_out(args.out)
    names, pairs = _ordered_sources(args, folder)
    _check_work(args, len(names))
    tasks = _compile(args, pairs)
    own = plan_own_policies(tasks, absprob_pi, config)
    result = build_library(tasks, args.delta, own_policies=own)
    if args.out:  # written first: what is computed is kept even if printing fails
        by_name = {t.name: t for t in tasks}
        kept = [with_fallback(p, [by_name[e.name]], args.fallback)
                for p, e in zip(result.policies, [e for e in result.entries if e.entered])]
        first, rest = _source_metadata(args, pairs)
        save_library(kept, args.out, delta=args.delta, **first, order=names,
                     entered=[e.name for e in result.entries if e.entered], **rest)
    print(f"library for delta = {args.delta:g}: {len(result)} of {plural(len(tasks), 'policy', 'policies')}")
    print(f"{'task':<16} {'W_i(pi_i)':>10} {'W_max':>10}  entered")
    for e in result.entries:
        w_max = "-" if e.W_max is None else f"{e.W_max:.6f}"
        print(f"{e.name:<16} {e.W_own:>10.6f} {w_max:>10}  {'yes' if e.entered else 'no'}")
    if args.out:
        print(f"library written to {args.out}")
    return 0


def _groups(text: str) -> int | str:
    if text == "auto":
        return "auto"
    try:
        k = integer(text)
    except ValueError:
        k = 0
    if k < 1:
        raise ParameterError(f"--groups {shown(text)} must be an integer >= 1 or 'auto'")
    return k


def run_generalized_library(args) -> int:
    _check_budget(args)
    return _with_building_folder(_run_generalized_library, args)


def _run_generalized_library(args, folder: str) -> int:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..planning.absprob_pi import absprob_pi
    from ..planning.fallback import with_fallback
    from ..planning.evaluation import evaluate
    from ..planning.grouping import group_sources, merge_test_config
    from ..planning.library import plan_own_policies
    from ..tasks.policies import save_library

    config = _config(args)
    groups = _groups(args.groups)
    if args.test_iterations is not None and groups != "auto":
        raise ParameterError(f"--test-iterations sets the trial merges of --groups auto; --groups {shown(groups)} "
                             "makes none: leave it out")
    _check_out(args.out)
    names, pairs = _ordered_sources(args, folder)
    if isinstance(groups, int) and groups > len(names):  # group_sources would make one group per task
        raise ParameterError(f"--groups {shown(groups)} is more than the {plural(len(names), 'source task')}: "
                             f"give at most {len(names)} groups, or 'auto'")
    _check_work(args, len(names), plans=2)  # the own policies, then one policy per group (trial merges aside)
    tasks = _compile(args, pairs)
    own = plan_own_policies(tasks, absprob_pi, config)
    tests = merge_test_config(config, LG_TEST_ITERATIONS if args.test_iterations is None else args.test_iterations)
    result = group_sources(tasks, groups, config, own_policies=own, test_config=tests)
    by_name = {t.name: t for t in tasks}
    policies = [with_fallback(p, [by_name[n] for n in group], args.fallback)
                for p, group in zip(result.policies, result.groups)]
    if args.out:  # written first: what is computed is kept even if printing fails
        first, rest = _source_metadata(args, pairs)
        save_library(policies, args.out, kind="generalized", rule=result.rule, **first, order=names,
                     groups=[list(g) for g in result.groups], **rest)
    print(f"library of generalized policies ({result.rule}): {plural(len(result), 'group')} of "
          f"{plural(len(tasks), 'source task')}")
    own_of = {t.name: p for t, p in zip(tasks, own)}
    for k, (policy, group) in enumerate(zip(policies, result.groups)):
        kept = min(evaluate(by_name[n], policy).W / evaluate(by_name[n], own_of[n]).W for n in group)
        print(f"  group {k + 1}: {', '.join(group)}  (keeps >= {kept:.3f} of each member's own W)")
    if args.out:
        print(f"library written to {args.out}")
    return 0


def run_library_show(path: str) -> int:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..tasks.policies import load_library

    policies = load_library(path)
    meta = _library_metadata(path)
    about = ", ".join(f"{k} {v if not isinstance(v, list) else ','.join(map(str, v))}"
                      for k, v in meta.items() if k in ("delta", "map", "order"))
    print(f"library {path}: {plural(len(policies), 'member')}" + (f" ({about})" if about else ""))
    print(f"{'member':>6}  {'source tasks':<24} {'W on its source (eq. 3)':>24}  planner")
    for k, p in enumerate(policies):
        sources = ", ".join(p.metadata.get("source_tasks", [])) or "-"
        W = p.metadata.get("objective")
        shown = f"{W:.6f}" if isinstance(W, (int, float)) and len(p.metadata.get("source_tasks", [])) == 1 else "-"
        print(f"{k:>6}  {sources:<24} {shown:>24}  {p.metadata.get('planner', '-')}")
    domain = policies[0].domain_class.name if policies else "navigation"
    if domain == "navigation":
        print(f"show one on a task: absprob policy show {path} --member K --goal GOAL")
    else:  # nothing to draw: a class without navigation cells
        print(f"learn with it: absprob learn --library {path} --domain {domain} --goal GOAL")
    return 0


def _library_metadata(path: str) -> dict:
    data = files.load_json(path, PolicyFileError, "policy file")  # already validated by load_library
    meta = data.get("metadata", {}) if isinstance(data, dict) else {}
    return meta if isinstance(meta, dict) else {}


def _chosen_policy(args) -> AbstractPolicy:
    """The policy of POLICY.json, or member --member of a library file."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..tasks.policies import LIBRARY_FORMAT, AbstractPolicy, load_library

    data = files.load_json(args.policy, PolicyFileError, "policy file")  # a pipe or a device: refused here
    is_library = isinstance(data, dict) and data.get("format") == LIBRARY_FORMAT
    if not is_library:
        if args.member is not None:
            raise ParameterError(f"--member {args.member}: {args.policy} is a single policy, not a library")
        return AbstractPolicy.load(args.policy)
    members = load_library(args.policy)
    if args.member is None:
        raise ParameterError(f"{args.policy} is a library of {plural(len(members), 'policy', 'policies')}: choose one "
                             f"with --member K (0..{len(members) - 1}; absprob library show {args.policy} lists them)")
    if not 0 <= args.member < len(members):
        raise ParameterError(f"--member {args.member} is out of range: {args.policy} has members 0..{len(members) - 1}")
    return members[args.member]


def _navigation_policy(args) -> None:
    """policy show draws the cells of a navigation map: a policy of another class is refused."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..tasks.policies import LIBRARY_FORMAT

    data = files.load_json(args.policy, PolicyFileError, "policy file")
    entries = data.get("policies", []) if isinstance(data, dict) and data.get("format") == LIBRARY_FORMAT else [data]
    for entry in entries if isinstance(entries, list) else []:
        name = entry.get("domain_class") if isinstance(entry, dict) else None
        if isinstance(name, str) and name != "navigation":
            raise ParameterError(f"{args.policy} is a policy of the domain class {name!r}: policy show draws the cells "
                                 "of a navigation map, which that class has none of (absprob learn --policy runs it)")


def run_policy_show(args) -> int:

    check_options(args, {"gamma": LIMITS["gamma"]})  # the options first, then the files they name
    import_domain_module(args)  # a policy of a user's class names it: known before the file is read
    _navigation_policy(args)
    args.map, _ = map_for(args.map, args.policy, args.member)  # the policy's own map by default
    check_compile(args)  # first of all: before the heavy imports and the map
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains.navigation import load_map
    from ..domains.navigation.pictures import policy_ascii, policy_png
    from ..planning.fallback import coverage, unseen_states
    from ..planning.evaluation import evaluate, move_probabilities, optimal_values
    from ..tasks.compiled import Task, compile_task

    if args.png is not None:
        files.check_writable(args.png, "--png")
        files.check_picture_format(args.png, "--png")
    policy = _chosen_policy(args)
    if args.fallback:
        policy = policy.with_fallback(args.fallback)
    navmap = load_map(args.map)
    task = compile_task(Task(args.map, args.goal, gamma=args.gamma), existential=policy.existential)  # a navigation task
    P = move_probabilities(task, policy.entry_probabilities(task))
    unseen = unseen_states(policy, task) if args.mark_unseen else None
    print(policy_ascii(task, navmap, P, unseen))
    print(f"{task.name}: W = {evaluate(task, policy).W:.6f}, W* = {optimal_values(task)[1]:.6f}")
    print(coverage(policy, task))
    if args.png:
        name = args.policy if args.member is None else f"{args.policy} member {args.member}"
        policy_png(task, navmap, P, args.png, title=f"{name} on {task.name}: most likely move in every cell",
                   unseen=unseen)
        print(f"picture written to {args.png}")
    return 0
