"""The verdicts of the report's claims: the rules that turn a measured difference into holds /
does not hold / unclear, the verdict of a claim the configuration cannot test, and the same
rules in words (printed in every report).

The words follow the code of the rules here rule by rule: a change of a rule changes its
sentence (tests/experiments/report/test_report_text.py checks the report carries it).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

NOT_TESTED = "not tested at this scale"
BY_CONSTRUCTION = "identical by construction"
"""Not a verdict: the compared cells learn with the very same inputs, so they carry no evidence."""
IDENTICAL = "identical in the data"
"""A comparison whose two sides hold the very same value in every execution (both at the ceiling
of the success rate, say): no test can tell them apart, and none is needed to say so."""
VERDICTS = ("holds", "does not hold", "unclear", NOT_TESTED, BY_CONSTRUCTION, IDENTICAL)
ALPHA = 0.05


def order_verdict(diff: float, p: float, alpha: float = ALPHA) -> str:
    """A claimed positive difference: holds if positive and significant, does not hold if
    negative and significant, unclear otherwise."""
    if p < alpha:
        return "holds" if diff > 0 else "does not hold" if diff < 0 else "unclear"
    return "unclear"


def combine_verdicts(verdicts: list[str]) -> str:
    """A claim made of several pairs: holds when every pair holds, does not hold as soon as one
    does not hold; identical in the data when every pair that does not hold is identical; unclear
    otherwise."""
    if all(v == "holds" for v in verdicts):
        return "holds"
    if "does not hold" in verdicts:
        return "does not hold"
    return IDENTICAL if all(v in ("holds", IDENTICAL) for v in verdicts) else "unclear"


def ordering_verdict(margins: list[float], p: list[float] | np.ndarray, alpha: float = ALPHA) -> str:
    """"A better than each B": each pair by :func:`order_verdict`, combined."""
    each = [order_verdict(d, q, alpha) for d, q in zip(margins, p)]
    return combine_verdicts(each) if each else "unclear"

DOCS = Path(__file__).resolve().parents[4] / "docs"
"""The repository's docs/ folder (absent from an installed package: then pages are named, not linked)."""


def doc_link(page: str, out: Path, docs: Path = DOCS) -> str:
    """A Markdown link from a report in ``out`` to ``docs/page`` when ``out`` lies inside the
    source checkout whose docs folder is ``docs`` (docs/reproduction, ./reproduction), else the
    page's name: a link that climbs out of the checkout breaks as soon as either folder moves."""
    path, root = docs / page.split("#")[0], docs.parent
    if not path.is_file() or not out.resolve().is_relative_to(root):
        return f"`docs/{page}` of the absprob repository"
    anchor = f"#{page.split('#', 1)[1]}" if "#" in page else ""
    return f"[docs/{page}]({Path(os.path.relpath(path, out.resolve())).as_posix()}{anchor})"


def interval_words(design: str) -> str:
    """What an interval of the report is, in a few words, under the run's ``[evaluation] design``."""
    if design == "crossed":
        return ("the crossed bootstrap with targets and orderings as crossed random effects (one ordering draw "
                "for all targets, executions within each cell; t interval on its standard error)")
    return "the hierarchical bootstrap with targets and orderings as random effects"


def rules_section(out: Path, evaluation: Any = None) -> str:
    """The section "How a verdict is decided" of REPORT.md (``evaluation``: the run's
    EvaluationConfig, whose declared numbers the words quote)."""
    resamples, level, seed, margin, success_margin, alpha, design = (
        (2000, 0.95, 2014, 0.01, 0.02, ALPHA, "crossed") if evaluation is None else
        (evaluation.resamples, evaluation.level, evaluation.seed, evaluation.margin, evaluation.success_margin,
         evaluation.alpha, evaluation.design))
    if design == "crossed":
        interval = f"""with its {100 * level:g} % interval from a **crossed
bootstrap** ({resamples:,} resamples, seed {seed}): each ordering's libraries serve every target, so
one resample draws the targets with replacement and, once for all of them, the orderings with
replacement (the same draw for both methods when both are built from the orderings), then the
executions within each drawn (target, ordering) cell. The interval is the difference ± Student's t
times the bootstrap's standard error, at the Satterthwaite degrees of freedom of the crossed
random-effects variance (targets, orderings and their interaction; stated in each rule as t(df)):
over four orderings a percentile interval covers the truth too seldom. Its p is that t test's
two-sided p-value"""
        tost_words = ("two one-sided t tests on the crossed bootstrap's standard error, at the same "
                      "degrees of freedom")
    else:
        interval = f"""with its {100 * level:g} % interval from a
hierarchical bootstrap ({resamples:,} resamples, seed {seed}): the targets are resampled, then the
orderings within a target (paired by index when both methods are built from the same orderings),
then the executions within an ordering. Its p is the two-sided bootstrap p-value of "difference = 0"
(never below 2/(B + 1))"""
        tost_words = "two one-sided paired t-tests on the per-target differences, targets as the unit"
    return f"""## How a verdict is decided

**Two readings.** The paper's "rewards" are read two ways and every claim is judged on both, in two
verdict columns: the **discounted gain** (c_k, the cumulative average of the discounted gains up to
episode k) and the **success rate** (the share of episodes that reached the goal). Neither reading is
chosen per claim. "Early" is the declared window of episodes starting at 1 (c_10), "on average" the
whole run (c_K), "after episode 10" every declared window starting after the early one.

**Targets and orderings as random effects.** The headline of every comparison is the **paired
per-target difference** (method minus comparator: per target, the mean over the library orderings of
the mean over executions, then the mean over targets), {interval}, "k of N targets" counts the targets whose difference is positive, and the
interval labelled **fixed effects** beside it treats the targets and orderings as fixed (executions
as the unit), as the earlier reports did. The p-values of one claim's comparisons are adjusted
together by **BH**, the Benjamini-Hochberg false-discovery-rate adjustment: a difference whose
adjusted p is below α = {alpha:g} is called significant, and among the differences of a claim called
significant the expected share of false ones stays at most α. α = {alpha:g} unless the claim names
another level.

**A claimed order of two methods** ("A beats B"): it *holds* when the paired difference A − B is
above 0 and significant, it *does not hold* when it is below 0 and significant, and it is *unclear*
when it is not significant. A comparison whose two methods hold the very same value in every
execution (both at the ceiling of the success rate, say) is **{IDENTICAL}**, with that value.

**A claim made of several such pairs** ("every transfer method beats no transfer", "the generalized
policy is best", "generalized best for every n", "L0 is the weakest", "L25 slightly better than L50
and L100", the extra rows of LG): it holds only when every pair holds; it does not hold as soon as
one pair does not hold; it is identical in the data when every pair that does not hold is; otherwise
it is unclear. So one pair without a significant difference makes the claim unclear, however small
the p-values of the other pairs are.

Claims with a rule of their own:

- *Generalized differs from every library after episode 10 at >99.9% (BH)*: the generalized policy
  minus each library in each declared window after episode 10, as claimed orders at the level the
  claim names, 0.001 (BH over the libraries and windows); a difference below 0 with BH p < α also
  does not hold.
- *L25, L50, L100 cannot be told apart after episode 10*: equivalence by **TOST** ({tost_words})
  within the declared margin,
  ±{margin:g} on the discounted gain and ±{success_margin:g} on the success rate, for each pair in
  each window after episode 10. It holds when every pair is equivalent (TOST p < α, i.e. the
  {100 * (1 - 2 * alpha):g} % interval inside the margin; no adjustment, since the claim needs every pair),
  does not hold when some pair's {100 * (1 - 2 * alpha):g} % interval lies wholly outside the margin, and is
  unclear otherwise.
- *L0 is the weakest transfer method* is judged twice, early (c_10) and on average (c_K).
- *Generalized best for every n*: an n at which every method reuses the very same policies (n = 1:
  the generalized policy of one task is that task's own policy, the only member of every library)
  is left out, since the methods cannot differ there.
- *Every method rises with n to a maximum* and *L100 declines for large n* pick an n from the data,
  so they use the **split-half rule**: each (method, n, ordering)'s executions are split in two halves
  by a permutation seeded from the declared seed and the cell's identity; the n of the highest value
  is chosen on the first half and tested on the second (against the first n for a rise, against the
  largest n for a decline), so the choice does not bias the test. Where a method's first half peaks
  at the first n, its next highest n is tested against the first n the same way (a significant fall
  does not hold); when L100's first half peaks at the largest n, the decline does not hold if the
  second half confirms that lead over the next highest n, and is unclear otherwise.
- *L25 and L50 flat where they stop adding policies*: at consecutive n where a library holds the
  same policies in every ordering, both n learn with identical inputs, so the row says **{BY_CONSTRUCTION}**
  and gives no verdict: no test of equal inputs is evidence for the claim.
- *Library sizes after 20 tasks are 1, 5, 11, 20*: it holds when each library's mean size over the
  orderings is within max(1, 20 %) of the paper's size, and does not hold otherwise (both readings
  alike: sizes are not learned).

**{NOT_TESTED}**: the configuration lacks what the claim needs: the methods it names, the declared
windows (one starting at episode 1 for "early", one after it for "after episode 10"), two targets for
an equivalence test, enough n values (two for a rise, three for a decline, an n at which the methods
reuse different policies, two consecutive n values between which a library stays the same in every
ordering), or 20 source tasks for the library sizes.

The claims, the scales and the statistics are described in {doc_link("experiments.md", out)}; every
choice the paper leaves open, in {doc_link("decisions.md", out)}.
"""
