"""docs/experiments.md's section "LG's merge tests on a budget" and docs/decisions.md's row of
that name against the data benchmarks/lg_test_budget.py wrote (docs/lg-budget.json): the
section's three tables are the data's, rendered here (:func:`tables`), and every number of the
prose beside them is a listed phrase checked against the data (tests/docs/prose.py).
The chosen N is LG's rule in the code (``planning.grouping.TEST_ITERATIONS``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from absprob.experiments.run.config import scale_config
from absprob.planning.grouping import TEST_ITERATIONS

from .prose import CONST, problems

ROOT = Path(__file__).resolve().parents[2]
DATA = json.loads((ROOT / "docs" / "lg-budget.json").read_text(encoding="utf-8"))
EXPERIMENTS = (ROOT / "docs" / "experiments.md").read_text(encoding="utf-8")
DECISIONS = (ROOT / "docs" / "decisions.md").read_text(encoding="utf-8")
POOLED = DATA["pooled"]
CHECK = DATA["check"]
GRID = [str(n) for n in DATA["criterion"]["grid"]]
CHOSEN = str(POOLED["chosen"])
MAP = {m["label"]: m for m in DATA["maps"]}


def section(text: str) -> str:
    i = text.index("### LG's merge tests on a budget")
    return text[i:min(text.index("\n## ", i), text.index("\n### ", i + 1))]


def decisions_row() -> str:
    return next(line for line in DECISIONS.splitlines() if line.startswith("| LG's merge tests on a budget"))


def _share(part: float, whole: float) -> str:
    return f"{100 * part / whole:.0f} %"


def _cost(rule: dict[str, Any], full: dict[str, Any] | None = None) -> list[str]:
    """plans, task-iterations and time of a rule (with their shares of the full rule's)."""
    if full is None:
        return [f"{rule['plans']:,}", f"{rule['task_iterations']:,}", f"{rule['seconds']:.1f} s"]
    return [f"{rule['plans']:,}", f"{rule['task_iterations']:,} ({_share(rule['task_iterations'], full['task_iterations'])})",
            f"{rule['seconds']:.1f} s ({_share(rule['seconds'], full['seconds'])})"]


def _rows(rows: list[list[str]]) -> str:
    return "\n".join("| " + " | ".join(r) + " |" for r in rows)


def tables(data: dict[str, Any]) -> list[str]:
    """The section's tables, rendered from the data: per map, pooled per N, the fv2006 check."""
    grid = [str(n) for n in data["criterion"]["grid"]]
    pooled, maps, check = data["pooled"], data["maps"], data["check"]
    groupings = maps[0]["groupings"]
    head = ["map", "states", "full rule: plans", "task-iterations", "time",
            *(f"N = {n}" for n in grid)]
    rows = [head, ["---"] * len(head)]
    for m in maps:
        rows.append([f"{m['label']} ({m['family']})", str(m["states"]), *_cost(m["full"]),
                     *(str(m["budgets"][n]["moved"]) for n in grid)])
    rows.append([f"all {len(maps)} maps", "", *_cost(pooled["full"]), *(str(pooled["budgets"][n]["moved"]) for n in grid)])
    per_map = _rows(rows)
    head = ["merge tests", "groupings ending in other groups", "agree, pooled", "agree, worst map", "plans",
            "task-iterations", "time", "criterion"]
    rows = [head, ["---"] * len(head), ["each the union's full plan", "-", "-", "-", *_cost(pooled["full"]), "-"]]
    for n in grid:
        b = pooled["budgets"][n]
        rows.append([f"on {n} iterations", f"{b['moved']} of {b['groupings']}", f"{100 * b['agree']:.1f} %",
                     f"{100 * b['worst_map']:.1f} %", *_cost(b, pooled["full"]), "passes" if b["passes"] else "fails"])
    summary = _rows(rows)
    head = ["merge tests", "groupings ending in other groups", "plans", "task-iterations", "time",
            "a test's W per task at most"]
    rows = [head, ["---"] * len(head), ["each the union's full plan", "-", *_cost(check["full"]), "-"]]
    for n in grid:
        b = check["budgets"][n]
        listed = 0 < b["moved"] <= 3  # the n of a few
        moved = f"{b['moved']} of {groupings}" + (f" (n = {', '.join(str(x) for x in b['moved_n'])})" if listed else "")
        rows.append([f"on {n} iterations", moved, *_cost(b, check["full"]), f"{100 * b['test_gap']:.1f} % off"])
    return [per_map, summary, _rows(rows)]


def test_the_sections_tables_are_the_datas():
    text = section(EXPERIMENTS)
    for table in tables(DATA):
        assert table in text, table.splitlines()[0]


def test_the_chosen_budget_is_lgs_rule_and_follows_the_declared_criterion():
    c = DATA["criterion"]
    assert c["max_iterations"] == scale_config("paper").knowledge.max_iterations
    assert POOLED["chosen"] == TEST_ITERATIONS == scale_config("paper").knowledge.group_test_iterations
    passing = [int(n) for n in GRID if POOLED["budgets"][n]["agree"] >= c["pooled"]
               and min(m["budgets"][n]["agree"] for m in DATA["maps"]) >= c["per_map"]]
    assert passing and min(passing) == POOLED["chosen"]
    assert all(POOLED["budgets"][n]["passes"] == (int(n) in passing) for n in GRID)
    assert "partial" not in DATA and all(m["family"] != "shipped" for m in DATA["maps"])
    assert all(b["same_policies"] for m in [*DATA["maps"], CHECK] for b in m["budgets"].values())


def prose_quotes() -> list[tuple[str, list[float]]]:
    """The section's phrases that quote numbers, with the values the data (or the design) give."""
    c, maps, b = DATA["criterion"], DATA["maps"], POOLED["budgets"][CHOSEN]
    n = float(CHOSEN)
    families = {f: sum(m["family"] == f for m in maps) for f in ("building", "minigrid")}
    check = CHECK["budgets"][CHOSEN]
    full, check_full = POOLED["full"], CHECK["full"]
    failing = max((int(x) for x in GRID if int(x) < int(CHOSEN)), default=None)
    worst = min(maps, key=lambda m: m["budgets"][str(failing)]["agree"]) if failing else None
    return [
        (f"`[knowledge] group_test_iterations = {CHOSEN}`, the default) plans each candidate union with at most "
         f"{CHOSEN} updates", [CONST(n), CONST(n)]),
        ("`group_test_iterations = 0`", [CONST(0)]),
        (f"(default {CHOSEN}; 0 the full plans)", [CONST(n), CONST(0)]),
        (f"the smallest N of {{{', '.join(GRID)}}} (the cap `max_iterations` is 200)",
         [*(CONST(float(x)) for x in GRID), CONST(c["max_iterations"])]),
        ("on at least 95 % of the development groupings pooled over the development maps and on at least 90 % of "
         "each map's", [CONST(100 * c["pooled"]), CONST(100 * c["per_map"])]),
        ("with n from 2 (n = 1 makes no test) to 20 in each of the 4 orderings: 76 groupings per map",
         [CONST(c["min_n"]), CONST(1), CONST(20), CONST(4), CONST(maps[0]["groupings"])]),
        (f"The development maps are never the shipped ones: {families['building']} generated buildings",
         [CONST(families["building"])]),
        ("(size uniform in [200, 600] cells, 20 sources and 10 targets)", [CONST(200), CONST(600), CONST(20), CONST(10)]),
        (f"and {families['minigrid']} MiniGrid layouts", [CONST(families["minigrid"])]),
        ("from MiniGrid seeds 0-99", [CONST(0), CONST(99)]),
        (f"a load average of {DATA['started']['load']:.1f} at the start and {DATA['ended']['load']:.1f} at the end",
         [DATA["started"]["load"], DATA["ended"]["load"]]),
        (f"on {DATA['started']['date'][:10]}", [CONST(2026), CONST(12), CONST(25)]),
        ("work on the 2 cores", [CONST(2)]),
        ("per development map and N (of 76 each)", [CONST(maps[0]["groupings"])]),
        (f"So **N = {CHOSEN}**: {b['moved']} of {b['groupings']} development groupings end in other groups "
         f"({100 * b['agree']:.1f} % pooled, {100 * b['worst_map']:.1f} % on the worst map)",
         [CONST(n), b["moved"], b["groupings"], 100 * b["agree"], 100 * b["worst_map"]]),
        (f"(N = {failing} on {worst['label']}, {100 * worst['budgets'][str(failing)]['agree']:.1f} %)",
         [CONST(float(failing)), 100 * worst["budgets"][str(failing)]["agree"]]),
        (f"the tests at {CHOSEN} cost {_share(b['task_iterations'], full['task_iterations'])} of the full rule's "
         f"task-iterations and {_share(b['seconds'], full['seconds'])} of its planning time",
         [CONST(n), 100 * b["task_iterations"] / full["task_iterations"], 100 * b["seconds"] / full["seconds"]]),
        ("b2 has 4 groupings in other groups at 150 and none at 50 or 100",
         [MAP["b2"]["budgets"]["150"]["moved"], CONST(150), CONST(50), CONST(100)]),
        (f"fv2006, the check: {check['moved']} of {CHECK['groupings']} groupings end in other groups at N = {CHOSEN}, "
         f"at {_share(check['task_iterations'], check_full['task_iterations'])} of the full rule's task-iterations and "
         f"{_share(check['seconds'], check_full['seconds'])} of its planning time",
         [check["moved"], CHECK["groupings"], CONST(n), 100 * check["task_iterations"] / check_full["task_iterations"],
          100 * check["seconds"] / check_full["seconds"]]),
        ("ρ(i) = 1/(1 + i)", [CONST(1), CONST(1)]),
    ]


def test_the_sections_prose_numbers_are_the_datas():
    text = section(EXPERIMENTS)
    for table in tables(DATA):
        text = text.replace(table, " ")
    assert problems(text, prose_quotes()) == []


def row_quotes() -> list[tuple[str, list[float]]]:
    """The decisions row's phrases that quote numbers, with their values."""
    c, b, n = DATA["criterion"], POOLED["budgets"][CHOSEN], float(CHOSEN)
    failing = max(int(x) for x in GRID if int(x) < int(CHOSEN))
    worst = min(m["budgets"][str(failing)]["agree"] for m in DATA["maps"])
    families = {f: sum(m["family"] == f for m in DATA["maps"]) for f in ("building", "minigrid")}
    check = CHECK["budgets"][CHOSEN]
    return [
        (f"`group_test_iterations` = {CHOSEN} updates", [CONST(n)]),
        ("`max_iterations` (200)", [CONST(c["max_iterations"])]),
        (f"the smallest N of {{{', '.join(GRID)}}}", [CONST(float(x)) for x in GRID]),
        ("on at least 95 % of the development groupings pooled and on at least 90 % of each map's",
         [CONST(100 * c["pooled"]), CONST(100 * c["per_map"])]),
        (f"with n >= 2 on {families['building']} generated buildings and {families['minigrid']} MiniGrid layouts "
         "(MiniGrid seeds 0-99)", [CONST(c["min_n"]), CONST(families["building"]), CONST(families["minigrid"]),
                                   CONST(0), CONST(99)]),
        (f"N = {CHOSEN} passes ({b['moved']} of {b['groupings']} groupings move, {100 * b['worst_map']:.1f} % on the "
         f"worst map), N = {failing} fails ({100 * worst:.1f} % on one building)",
         [CONST(n), b["moved"], b["groupings"], 100 * b["worst_map"], CONST(float(failing)), 100 * worst]),
        (f"at {CHOSEN} the tests cost {_share(b['task_iterations'], POOLED['full']['task_iterations'])} of the full "
         "plans' task-iterations", [CONST(n), 100 * b["task_iterations"] / POOLED["full"]["task_iterations"]]),
        (f"{check['moved']} of {CHECK['groupings']} groupings move at {CHOSEN}", [check["moved"], CHECK["groupings"],
                                                                                 CONST(n)]),
        ("`group_test_iterations = 0`", [CONST(0)]),
        ("yes (0: the full plans)", [CONST(0)]),
    ]


def test_the_decisions_row_quotes_the_data():
    assert problems(decisions_row(), row_quotes()) == []


def test_the_committed_studies_check_is_its_file():
    data = json.loads((ROOT / "docs" / "runtime" / "lg-check-20-orderings.json").read_text(encoding="utf-8"))
    check, full = data["check"]["budgets"][str(TEST_ITERATIONS)], data["check"]["full"]
    text = " ".join(EXPERIMENTS.split())
    assert check["same_policies"] and check["moved"] == 0
    assert (f"--check-orderings {data['orderings']} --json docs/runtime/lg-check-20-orderings.json` (2026-12-25) finds "
            f"{check['moved']} of {data['check']['groupings']} groupings in other groups and the same policies, at "
            f"{check['task_iterations'] / full['task_iterations']:.0%} % of the full-plan tests' task-iterations and "
            f"{check['seconds'] / full['seconds']:.0%} % of their planning time").replace("% %", " %") in text
