"""The baselines comparison (docs/baselines/BASELINES.md): data from a run, then every table,
number and verdict of the document rendered from that data alone.

:func:`collect` reads a finished run (its cells' per-execution readings, and the pooled curves
of PRQ-learning's choice among the reused policies, :mod:`.baselines_choice`) into plain data;
:func:`render` turns the data into the document. Intervals are the crossed bootstrap of
:mod:`absprob.experiments.stats.inference` (:func:`~absprob.experiments.stats.inference.crossed_estimate`):
each ordering's libraries serve every target (one permutation of the sources per ordering), so
orderings are crossed with targets; a resample draws the targets and, once for all of them, the
orderings, then the executions within each drawn cell, and the interval is the estimate ± t
times the resamples' standard error at the Satterthwaite degrees of freedom, at the
``RESAMPLING`` declared here. A method that reuses no knowledge (no_transfer and the
exploration baselines) has no orderings: its cells' ordering index only spreads its executions
into blocks, so its executions form one array per target (:func:`nested`). Differences are
paired by target (and by ordering between two methods that reuse knowledge, which is built from
the same orderings: the same ordering draw for both).

The per-method tables describe all executions. Every comparison is held out
(:mod:`.baselines_split`): the methods form families read from their kinds, each family's
variant is chosen on the cells of even ordering index and judged on those of odd index, and the
section "What explains the generalized policy's lead" applies the rules of :data:`RULES_TEXT`,
stated in the document, to those held-out differences only.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ...support import files  # noqa: E402
from ...errors import AbsprobError, ResultsError  # noqa: E402
from ..run.config import load_config  # noqa: E402
from ..run.maps import map_label  # noqa: E402
from ..run.runner import reproduce  # noqa: E402
from ..stats.inference import CROSSED, Estimate, Nested, Resampling, hierarchical_mean, paired_difference  # noqa: E402
from ..methods import GENERALIZED, parse_method  # noqa: E402
from ..kinds import paper_of_kind, stem  # noqa: E402
from . import tuning  # noqa: E402
from . import baselines_choice  # noqa: E402
from .baselines_split import choose, families, family_title, split  # noqa: E402

RESAMPLING = Resampling(resamples=2000, level=0.95, seed=2014, design=CROSSED)
"""Every interval of the document: the crossed bootstrap (module docstring), 2,000 resamples, 95 %."""
READINGS = {"early": "c_10", "final": "c_K", "success": "success", "episode_steps": "steps/episode",
            "greedy_ratio": "greedy W/W*"}
"""The per-execution readings kept, and their column titles."""
DIGITS = 6
"""Significant digits of the values in the data file."""


def collect(run: Any) -> dict[str, Any]:
    """{experiment: {"map", "n", "episodes", "targets", "methods", "values": {method: {reading:
    {target: [per-ordering lists of per-execution values]}}}, "choice": the pooled choice curves
    of the methods that reuse policies (None when a cell lacks them)}} of a finished run."""
    out: dict[str, Any] = {}
    for exp_id, _, _ in paper_of_kind("transfer"):
        if exp_id not in run.config.experiments:
            continue
        exp = run.config.experiment_named(exp_id).record
        values: dict[str, Any] = {m: {r: {t: [] for t in exp.targets} for r in READINGS} for m in exp.methods}
        choices = []
        for cell, result in sorted(run.results.items()):
            if cell.experiment != exp_id:
                continue
            for reading in READINGS:
                array = getattr(result, reading)
                if array is None:
                    raise ResultsError(f"cell {cell.identity} has no {reading} (stored before the readings existed): "
                                       "run it again in a new --out folder")
                orderings = values[cell.method][reading][cell.target]
                while len(orderings) <= cell.ordering:
                    orderings.append([])
                orderings[cell.ordering].extend(float(f"{v:.{DIGITS}g}") for v in array)
            choices.append((cell.method, result.count, result.choice))
        reusing = [m for m in exp.methods if run.config.method(m).uses_knowledge]
        out[stem(exp_id)] = {"map": map_label(exp.map, run.config.domain), "n": exp.n, "episodes": run.config.learning.episodes,
                               "deltas": list(run.config.knowledge.deltas), "sources": len(run.config.knowledge.sources),
                               "targets": list(exp.targets), "methods": list(exp.methods), "values": values,
                               "choice": baselines_choice.collect_choice(choices, reusing, run.config.learning.episodes)}
    return out


def write_data(path: str | Path, data: dict[str, Any]) -> None:
    files.atomic_write(path, json.dumps(data, separators=(",", ":")) + "\n")


def load_data(path: str | Path) -> dict[str, Any]:
    return files.load_json(Path(path), ResultsError, "the baselines data", 64 << 20)


def nested(exp: dict[str, Any], method: str, reading: str) -> Nested:
    """target -> per ordering the executions' values; a method that reuses no knowledge has no
    orderings, so its executions form one array per target (the claims' rule for no transfer)."""
    arrays = {t: [np.asarray(o, dtype=np.float64) for o in orderings if o]
              for t, orderings in exp["values"][method][reading].items()}
    if _knowledge(exp, method):
        return arrays
    return {t: [np.concatenate(parts)] for t, parts in arrays.items()}


def _knowledge(exp: dict[str, Any], method: str) -> bool:
    return parse_method(method, exp["deltas"], exp["sources"]).uses_knowledge


def difference(exp: dict[str, Any], a: str, b: str, reading: str = "final") -> Estimate:
    """``a`` minus ``b`` on a reading, paired by target (and by ordering when both reuse knowledge)."""
    both = _knowledge(exp, a) and _knowledge(exp, b)
    return paired_difference(nested(exp, a, reading), nested(exp, b, reading), RESAMPLING, paired_orderings=both)


def _fmt(e: Estimate, digits: int = 4) -> str:
    return f"{e.estimate:.{digits}f} [{e.low:.{digits}f}, {e.high:.{digits}f}]"


def _diff(e: Estimate) -> str:
    return f"{e.estimate:+.4f} [{e.low:+.4f}, {e.high:+.4f}] (t, {e.df:.1f} df), p = {e.p:.2g}"


def table(exp: dict[str, Any]) -> tuple[str, dict[str, dict[str, Estimate]]]:
    estimates = {m: {r: hierarchical_mean(nested(exp, m, r), RESAMPLING) for r in READINGS} for m in exp["methods"]}
    head = "| method | " + " | ".join(READINGS.values()) + " |\n|" + " --- |" * (1 + len(READINGS))
    rows = []
    for m, values in estimates.items():
        cells = []
        for r, e in values.items():
            digits = 1 if r in ("episode_steps", "success") else 3
            scale = 100.0 if r == "success" else 1.0
            cells.append(f"{scale * e.estimate:.{digits}f} [{scale * e.low:.{digits}f}, {scale * e.high:.{digits}f}]"
                         + ("%" if r == "success" else ""))
        rows.append(f"| {m} | " + " | ".join(cells) + " |")
    return head + "\n" + "\n".join(rows) + "\n", estimates


LEAD_READING = "final"
"""The reading that chooses each family's variant and judges the lead: c_K."""
RULES = {
    0: "rule 0: the lead's interval reaches 0 or below, so there is no lead to explain",
    1: "rule 1: {g} minus {x} has an interval reaching 0 or below",
    2: "rule 2: {g} minus {x} stays above 0 and {x} minus {p} is above 0",
    3: "rule 3: {g} minus {x} stays above 0 and {x} minus {p} reaches 0 or below",
}
"""Which rule decided a verdict, in the words of the document (the rules: :data:`RULES_TEXT`)."""
VERDICTS = {0: "no lead to explain", 1: "closes the lead", 2: "narrows the lead", 3: "does not explain it"}
RULES_TEXT = (
    "The rules, fixed before the run (every difference on the judging half only): "
    "**rule 0**: the lead is the paper's generalized policy minus the paper's best library (of the library "
    "family's variants with the configuration's selector, the one chosen on the choosing half) on c_K; when its "
    "interval reaches 0 or below there is no lead to explain and no family is judged against it. "
    "**Rule 1**: a family *closes the lead* when the generalized family's chosen variant minus that family's "
    "chosen variant has an interval reaching 0 or below. **Rule 2**: otherwise it *narrows the lead* when its "
    "chosen variant minus the paper's best library has an interval above 0. **Rule 3**: otherwise it *does not "
    "explain* it."
)


def _judged(halves: dict[str, dict[str, tuple[Nested, Nested]]], exp: dict[str, Any], a: str, b: str,
            reading: str = LEAD_READING) -> Estimate:
    """``a`` minus ``b`` on the judging half, paired by target (and by ordering when both reuse knowledge)."""
    both = _knowledge(exp, a) and _knowledge(exp, b)
    return paired_difference(halves[reading][a][1], halves[reading][b][1], RESAMPLING, paired_orderings=both)


def selection(exp: dict[str, Any]) -> dict[str, Any]:
    """Each family's variant chosen on the choosing half of c_K, its held-out c_K and greedy
    W/W*, and the generalized family's chosen variant minus it on the judging half; the paper's
    generalized policy and best library chosen the same way (None where the data lack them)."""
    groups = families(exp["methods"], exp["deltas"], exp["sources"])
    halves = {r: split(exp, r) for r in (LEAD_READING, "greedy_ratio")}
    choosing = {m: h[0] for m, h in halves[LEAD_READING].items()}
    chosen: dict[str, dict[str, Any]] = {}
    for f, members in groups.items():
        best, means = choose(choosing, members)
        chosen[f] = {"variants": members, "chosen": best, "choosing_means": means,
                     "judged": {r: hierarchical_mean(halves[r][best][1], RESAMPLING) for r in halves}}
    paper = {f: [m for m in groups.get(f, []) if parse_method(m, exp["deltas"], exp["sources"]).paper]
             for f in (GENERALIZED, "library")}
    out: dict[str, Any] = {"halves": halves, "families": chosen, "paper": {f: choose(choosing, ms)[0] if ms else None
                                                                           for f, ms in paper.items()}}
    if GENERALIZED in chosen:
        g = chosen[GENERALIZED]["chosen"]
        for f, c in chosen.items():
            if f != GENERALIZED:
                c["difference"] = {r: _judged(halves, exp, g, c["chosen"], r) for r in halves}
    return out


def selection_table(sel: dict[str, Any]) -> str:
    """The comparison table: per family its chosen variant and held-out values, and the
    generalized family's chosen variant minus it."""
    g = sel["families"].get(GENERALIZED, {}).get("chosen", "generalized")
    head = (f"| family | variants | chosen (choosing-half c_K) | held-out c_K | held-out greedy W/W* | {g} minus it, "
            f"c_K | {g} minus it, greedy W/W* |\n|" + " --- |" * 7)
    rows = []
    for f, c in sel["families"].items():
        judged = c["judged"]
        diff = c.get("difference")
        rows.append(f"| {family_title(f)} | {len(c['variants'])} | {c['chosen']} ({c['choosing_means'][c['chosen']]:.4f}) "
                    f"| {_fmt(judged[LEAD_READING])} | {_fmt(judged['greedy_ratio'])} | "
                    + (f"{_diff(diff[LEAD_READING])} | {_diff(diff['greedy_ratio'])} |" if diff else "— | — |"))
    return head + "\n" + "\n".join(rows) + "\n"


def explanation(exp: dict[str, Any], sel: dict[str, Any], title: str) -> tuple[str, dict[str, Any]]:
    """The section's paragraph for one experiment and its numbers: the paper's lead, each other
    family's verdict by :data:`RULES_TEXT` with the rule that decided it."""
    g_paper, library = sel["paper"][GENERALIZED], sel["paper"]["library"]
    if g_paper is None or library is None:
        return f"**{title}.** The paper's generalized policy or its libraries are missing: nothing to explain.\n", {}
    g = sel["families"][GENERALIZED]["chosen"]
    lead = _judged(sel["halves"], exp, g_paper, library)
    significant = lead.low > 0
    lines = [f"**{title}.** The lead, held out: {g_paper} minus the paper's best library ({library}, chosen on the "
             f"choosing half) on c_K: {_diff(lead)}: " + ("significant." if significant else f"**{VERDICTS[0]}** ({RULES[0]}).")]
    numbers: dict[str, Any] = {"paper_generalized": g_paper, "paper_library": library, "generalized": g,
                               "lead": _numbers(lead), "significant": significant, "families": {}}
    for f, c in sel["families"].items():
        if f == GENERALIZED:
            continue
        x = c["chosen"]
        residual = c["difference"][LEAD_READING]
        gain = _judged(sel["halves"], exp, x, library)
        rule = 0 if not significant else 1 if residual.low <= 0 else 2 if gain.low > 0 else 3
        said = "it is the paper's best library itself" if x == library else f"{x} minus {library} {_diff(gain)}"
        why = "rule 0" if rule == 0 else RULES[rule].format(g=g, x=x, p=library)
        lines.append(f"- {family_title(f)}: chosen {x} (of {len(c['variants'])}); {g} minus {x} {_diff(residual)}; "
                     f"{said}: **{VERDICTS[rule]}** ({why}).")
        numbers["families"][f] = {"chosen": x, "residual": _numbers(residual), "gain": _numbers(gain),
                                  "rule": rule, "verdict": VERDICTS[rule]}
    return "\n".join(lines) + "\n", numbers


def _side(e: Estimate, above: str, below: str, neither: str) -> str:
    return above if e.low > 0 else below if e.high < 0 else neither


def conclusion(title: str, sel: dict[str, Any], found: dict[str, Any], choice: dict[str, Any] | None) -> str:
    """The conclusion line: only the held-out intervals and the choice curves, every number read
    off them."""
    if not found:
        return ""
    g = found["generalized"]
    lead = found["lead"]
    parts = [f"- conclusion for {title}: the lead of {found['paper_generalized']} over {found['paper_library']}, "
             f"held out, is {_short(lead)}, "
             + ("above 0." if found["significant"] else "not above 0, so no family is judged against it.")]
    versus = []
    for f, c in sel["families"].items():
        if f == GENERALIZED:
            continue
        d = c["difference"][LEAD_READING]
        versus.append(f"minus {c['chosen']} ({family_title(f)}) {_short(_numbers(d))}, "
                      + _side(d, "above 0", "below 0", "its interval holding 0"))
    if versus:
        parts.append(f"Held out, the generalized policy's chosen variant {g} " + "; ".join(versus) + ".")
    if found["significant"]:
        verdicts: dict[str, list[str]] = {}
        for f, v in found["families"].items():
            verdicts.setdefault(v["verdict"], []).append(family_title(f))
        parts.append("; ".join(f"{v.capitalize() if i == 0 else v}: {', '.join(names)}"
                               for i, (v, names) in enumerate(verdicts.items())) + ".")
    library = sel["families"].get("library")
    if library is not None:
        d = library["difference"]["greedy_ratio"]
        parts.append(f"The final greedy W/W* of {g} minus that of {library['chosen']}, held out: {_short(_numbers(d))}"
                     + _side(d, " (above 0).", " (below 0).", " (its interval holds 0)."))
    parts.append(_choice_sentence(choice, [found["paper_generalized"], g, found["paper_library"],
                                           library["chosen"] if library else None]))
    return " ".join(p for p in parts if p)


def _short(n: dict[str, float]) -> str:
    return f"{n['estimate']:+.4f} [{n['low']:+.4f}, {n['high']:+.4f}]"


def _choice_sentence(choice: dict[str, Any] | None, methods: Sequence[str | None]) -> str:
    """The probabilities of π_l and of the most chosen member at the quoted episodes, for the
    paper's and the chosen variants (all executions)."""
    if choice is None:
        return f"The choice probabilities are {baselines_choice.NOT_RECORDED}."
    shown = [m for m in dict.fromkeys(methods) if m is not None and m in choice["methods"]]
    if not shown:
        return ""
    quoted = choice["quoted"]
    each = "; ".join(f"{m} " + ", ".join("{own:.3f} / {most_chosen:.3f}".format(**baselines_choice.at(choice, m, k))
                                         for k in quoted) for m in shown)
    return (f"Probability of choosing π_l / the most chosen member at episodes {', '.join(map(str, quoted))} "
            f"(all executions): {each}.")


def _numbers(e: Estimate) -> dict[str, float]:
    return {"estimate": e.estimate, "low": e.low, "high": e.high, "p": e.p, "se": e.se, "df": e.df}


def figure(path: Path, estimates: dict[str, dict[str, Estimate]], title: str) -> Path:
    """c_K and the final greedy W/W* per method with their intervals, one row per method."""
    methods = list(estimates)
    fig, axes = plt.subplots(1, 2, figsize=(10, 0.32 * len(methods) + 1.4), sharey=True)
    for ax, reading in zip(axes, ("final", "greedy_ratio")):
        e = [estimates[m][reading] for m in methods]
        y = np.arange(len(methods))
        mean = np.array([x.estimate for x in e])
        ax.errorbar(mean, y, xerr=[mean - [x.low for x in e], [x.high for x in e] - mean], fmt="o", ms=4, capsize=2,
                    color="black")
        ax.set_xlabel(READINGS[reading] + " (95% crossed-bootstrap t interval)")
        ax.grid(axis="x", alpha=0.3)
    axes[0].set_yticks(np.arange(len(methods)), methods)
    axes[0].invert_yaxis()
    fig.suptitle(title)
    fig.tight_layout()
    files.atomic_write(path, lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)
    return path


def render(data: dict[str, Any], config_text: str, command: str,
           figures: Path | None = None, tuned: dict[str, Any] | None = None) -> tuple[str, dict[str, Any]]:
    """BASELINES.md and its numbers, from the data alone (and its figures into ``figures``);
    ``tuned``, a tuning.json, adds the tuning's section."""
    described, held, chosen, explained = [], [], [], []
    numbers: dict[str, Any] = {}
    titles = {stem(name): title for name, _, title in paper_of_kind("transfer")}
    for key, exp in data.items():
        title = titles[key]
        heading = f"{title}: {exp['map']}, n = {exp['n']}, {len(exp['targets'])} targets, K = {exp['episodes']}"
        text, estimates = table(exp)
        if figures is not None:
            figure(figures / f"{key}.png", estimates, f"{title}: {exp['map']}, {len(exp['targets'])} targets")
        described.append(f"### {heading}\n\n![{title}](figures/{key}.png)\n\n{text}")
        sel = selection(exp)
        held.append(f"### {heading}\n\n{selection_table(sel)}\n{_halves_sentence(exp)}\n")
        choice = exp.get("choice")
        chosen.append(_choice_part(key, title, exp, choice, figures))
        paragraph, found = explanation(exp, sel, title)
        explained.append(paragraph + (conclusion(title, sel, found, choice) + "\n" if found else ""))
        numbers[key] = {"methods": {m: {r: _numbers(e) for r, e in v.items()} for m, v in estimates.items()},
                        "selection": _selection_numbers(sel), "explanation": found,
                        "choice": None if choice is None else {m: {str(k): baselines_choice.at(choice, m, k)
                                                                   for k in choice["quoted"]}
                                                               for m in choice["methods"]}}
    text = (
        "# Baselines: is it generalization, selection or exploration?\n\n"
        "Generated by `python -m absprob.experiments.studies.baselines` from `data.json` (every number below); "
        "the run's configuration is `config.toml`, its command:\n\n"
        f"```\n{command}\n```\n\n"
        "Each interval: the mean over targets of the per-target mean (the orderings weighing the same), and its 95% "
        "crossed-bootstrap t interval: each ordering's libraries serve every target, so each of "
        f"{RESAMPLING.resamples} resamples draws the targets with replacement and, once for all of them, the "
        "orderings with replacement (a method that reuses no knowledge has none: its executions of a target form "
        "one sample), then the executions within each drawn (target, ordering) cell; the interval is the estimate "
        "± t × standard error at Satterthwaite degrees of freedom, the standard error that of the resampled means "
        "and the degrees of freedom those of the crossed random-effects variance of the targets × orderings table "
        f"of cell means (seed {RESAMPLING.seed}). c_10, c_K: cumulative average of the discounted gains after 10 and K episodes; success: "
        "share of episodes that reached the goal; steps/episode: mean steps of an episode (one that misses the goal "
        "counts its H = 100); greedy W/W*: the exact W of the greedy policy of the final Q over the task's W*. "
        "Differences are paired by target (and by ordering when both methods reuse knowledge: the same ordering "
        "draw for both), with the same crossed bootstrap and t interval, its degrees of freedom beside it; p is "
        "the two-sided p-value of that t test (estimate over standard error).\n\n"
        "Methods: `generalized` (the generalized policy), `L<100δ>` (the paper's libraries, PRQ's softmax with the "
        "paper's τ schedule), `-softmax`/`-ucb`/`-thompson` (the same policies with the softmax, UCB1 or Thompson "
        "sampling, each with its constant tuned for its side: Δτ, c or σ), `L<100δ>-oracle` (the library's one member of "
        "the highest exact W on the target; it still chooses between that member and the policy being learned by "
        "the paper's softmax, so it bounds the choice among members, not the choice between reuse and learning), "
        "`count_bonus` (Q-learning with the bonus β/√n(s, a), Q starting at β/(1-γ)), `optimistic` (Q-learning "
        "with every Q entry starting at a tuned value), `no_transfer`. Every tuned constant was tuned on "
        "the source tasks only (docs/decisions.md; `tuning.json`"
        + ("; the section Tuning below" if tuned else "") + ").\n\n"
        + (tuning.section(tuned) + "\n" if tuned else "") +
        "## Every method on all executions\n\n"
        "A description, not a comparison: picking the best row of these tables would judge a method on the "
        "executions that chose it. Each figure shows c_K and the final greedy W/W* of every method with its "
        "interval.\n\n"
        + "\n".join(described) +
        "\n## Each family's best variant, chosen on one half and judged on the other\n\n"
        "The methods form families, read from their kinds: the generalized policy with any selector; the libraries, "
        "every L<100δ> with any selector (all δ and selectors are variants of one family); the oracle library; "
        "exploration without transfer (`count_bonus`, `optimistic`); no transfer alone; any other kind a family of "
        "its own. The orderings choose and judge apart: each family's variant is the one of the highest mean c_K "
        "over targets on the cells of even ordering index (the 1st, 3rd, ... ordering; the first variant on a tie), "
        "and every number of this table and of the next sections' differences is measured on the cells of odd "
        "ordering index only. A method that reuses no knowledge has no orderings, but its cells carry the runner's "
        "ordering index, which only spreads its executions into blocks: its choosing half is the executions of its "
        "even-index cells and its judging half those of its odd-index cells, each one sample per target.\n\n"
        + "\n".join(held) +
        "\n## Which policy PRQ-learning chooses\n\n"
        "Per episode k, the probability of choosing π_l (the policy being learned, Q-learning's own) / the cell's "
        "most chosen member (the reused policy of the largest summed probability over the cell's last episodes, one "
        "per cell, not per execution) / all its other members together, pooled over the targets, the orderings and "
        "all executions (each weighing the same); m+1 is the number of options (the m reused policies and π_l) and "
        "1/(m+1) the uniform level, both pooled likewise. These are the probabilities of the choice (the softmax of "
        "W_k; 0 or 1 under the ucb and thompson selectors), not the gains they lead to.\n\n"
        + "\n".join(chosen) +
        "\n## What explains the generalized policy's lead\n\n"
        f"{RULES_TEXT} Each verdict names the rule that decided it.\n\n"
        + "\n".join(explained) + "\n"
        f"## Configuration\n\n```toml\n{config_text}```\n"
    )
    return text, numbers


def _halves_sentence(exp: dict[str, Any]) -> str:
    """How many orderings each half holds, and what that leaves the held-out intervals."""
    reusing = [m for m in exp["methods"] if _knowledge(exp, m)]
    if not reusing:
        return "No method reuses knowledge: the halves are blocks of executions only."
    counts = [sum(1 for lists in exp["values"][reusing[0]][LEAD_READING].values() for i, o in enumerate(lists)
                  if i % 2 == parity and o) // len(exp["targets"]) for parity in (0, 1)]
    df = counts[1] - 1
    return (f"The choosing half holds {counts[0]} orderings, the judging half {counts[1]}: the ordering component of "
            f"each held-out interval rests on {df} degree{'s' if df != 1 else ''} of freedom.")


def _choice_part(key: str, title: str, exp: dict[str, Any], choice: dict[str, Any] | None,
                 figures: Path | None) -> str:
    """One map's choice figure and table ("not recorded" without curves)."""
    if choice is None:
        return f"**{title}**: {baselines_choice.NOT_RECORDED}.\n"
    if not choice["methods"]:
        return f"**{title}**: no method reuses policies.\n"
    name = f"choice_{key}.png"
    if figures is not None:
        baselines_choice.figure(figures / name, choice, exp["deltas"], exp["sources"],
                                f"{title}: {exp['map']}: which policy PRQ-learning chooses")
    return (f"**{title}** (the most chosen member decided over the cell's last {choice['last']} episodes):\n\n"
            f"![{title} choice](figures/{name})\n\n{baselines_choice.table(choice)}")


def _selection_numbers(sel: dict[str, Any]) -> dict[str, Any]:
    return {"paper": sel["paper"], "families": {
        f: {"variants": c["variants"], "chosen": c["chosen"], "choosing_means": c["choosing_means"],
            "judged": {r: _numbers(e) for r, e in c["judged"].items()},
            **({"difference": {r: _numbers(e) for r, e in c["difference"].items()}} if "difference" in c else {})}
        for f, c in sel["families"].items()}}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m absprob.experiments.studies.baselines", description=__doc__)
    parser.add_argument("--run", help="a finished run folder to read (its config.toml): writes --folder/data.json")
    parser.add_argument("--folder", default="docs/baselines", help="where data.json, BASELINES.md and figures live")
    parser.add_argument("--command", default="", help="the command of the run, quoted in the document")
    args = parser.parse_args(argv)
    folder = Path(args.folder)
    try:
        if args.run:
            run = reproduce(load_config(Path(args.run) / "config.toml"), args.run, progress=False)
            if run.computed:
                raise ResultsError(f"the run in {args.run} was not finished ({run.computed} cells computed now)")
            write_data(folder / "data.json", collect(run))
        data = load_data(folder / "data.json")
        config_text = (folder / "config.toml").read_text(encoding="utf-8")
        command = args.command or (folder / "command.txt").read_text(encoding="utf-8").strip()
        files.make_folder(folder / "figures", ResultsError, "the figures folder")
        tuned = json.loads((folder / "tuning.json").read_text(encoding="utf-8")) if (folder / "tuning.json").is_file() else None
        text, numbers = render(data, config_text, command, folder / "figures", tuned)
        files.atomic_write(folder / "BASELINES.md", text)
        files.atomic_write(folder / "numbers.json", json.dumps(numbers, indent=1) + "\n")
    except (AbsprobError, OSError) as e:
        print(f"absprob: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
