"""The verdicts of the report's claims: the rules that turn a measured difference into holds /
does not hold / unclear, the verdict of a claim the configuration cannot test, and the same
rules in words (printed in every report).

The words follow the code of the rules here rule by rule: a change of a rule changes its
sentence (tests/experiments/test_report_text.py checks the report carries it).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

NOT_TESTED = "not tested at this scale"
VERDICTS = ("holds", "does not hold", "unclear", NOT_TESTED)
ALPHA = 0.05


def order_verdict(diff: float, p: float, alpha: float = ALPHA) -> str:
    """A claimed positive difference: holds if positive and significant, does not hold if
    negative and significant, unclear otherwise."""
    if p < alpha:
        return "holds" if diff > 0 else "does not hold" if diff < 0 else "unclear"
    return "unclear"


def combine_verdicts(verdicts: list[str]) -> str:
    """A claim made of several pairs: holds when every pair holds, does not hold as soon as one
    does not hold, unclear otherwise."""
    if all(v == "holds" for v in verdicts):
        return "holds"
    return "does not hold" if "does not hold" in verdicts else "unclear"


def ordering_verdict(margins: list[float], p: list[float] | np.ndarray, alpha: float = ALPHA) -> str:
    """"A better than each B": each pair by :func:`order_verdict`, combined."""
    each = [order_verdict(d, q, alpha) for d, q in zip(margins, p)]
    return combine_verdicts(each) if each else "unclear"

DOCS = Path(__file__).resolve().parents[3] / "docs"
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


def rules_section(out: Path) -> str:
    """The section "How a verdict is decided" of REPORT.md."""
    return f"""## How a verdict is decided

Each claim compares methods by c_k, the cumulative average of the discounted gains up to episode k,
averaged over the targets (each target weighs the same). A comparison of two methods is a two-sided
Welch t-test of their two means, the targets as strata (at one episode, or at every episode). The
p-values of one claim's comparisons are adjusted together by **BH**, the Benjamini-Hochberg
false-discovery-rate adjustment: a difference whose adjusted p is below α is called significant, and
among the differences of a claim called significant the expected share of false ones stays at most α.
α = 0.05 unless the claim names another level. Every p in the table is BH-adjusted over the
comparisons of its row, except in "L100 declines for large n", which makes one comparison.

**A claimed order of two methods** ("A beats B"): it *holds* when A's mean is above B's and the
difference is significant, it *does not hold* when A's mean is below B's and the difference is
significant, and it is *unclear* when the difference is not significant.

**A claim made of several such pairs** ("every transfer method beats no transfer", "generalized best
for every n", "L0 is the weakest", "L25 slightly better than L50 and L100", the extra rows of LG):
it holds only when every pair holds; it does not hold as soon as one pair does not hold; otherwise
it is unclear. So one pair without a significant difference makes the claim unclear, however small
the p-values of the other pairs are.

Claims with a rule of their own:

- *The generalized policy is best on average*: if the generalized policy has the highest c_K, the
  claim holds when it is significantly above every other method and is unclear otherwise; if
  another method has the highest c_K, the claim does not hold when that method is significantly
  above the generalized policy and is unclear otherwise.
- *Generalized differs from every library after episode 10 at >99.9% (BH)*: per library, the
  p-values of every episode, BH-adjusted together, give the first episode from which every later
  episode is significant at 0.001 ("from episode e"). The library's pair holds when e ≤ 11 and the
  generalized policy ends above the library; it does not hold when the library ends above the
  generalized policy with the last episode significant at 0.001; otherwise it is unclear. The pairs
  combine as above.
- *L25, L50, L100 cannot be told apart after episode 10*: the p-values of every pair at every
  episode after 10, BH-adjusted together. It holds when no episode of any pair is significant, does
  not hold when more than half of the episodes of some pair are, and is unclear otherwise.
- *Every method rises with n to a maximum*: per method, its highest c_K over n against its c_K at
  the smallest n, as a claimed order (BH over the methods); a method whose highest c_K is at the
  smallest n does not hold.
- *Generalized best for every n*: the generalized policy against every other method at every n,
  as claimed orders; an n at which every method reuses the very same policies (n = 1: the
  generalized policy of one task is that task's own policy, the only member of every library) is
  left out, since the methods cannot differ there.
- *L25 and L50 flat where they stop adding policies*: every step between consecutive n at which
  the library is the same in every ordering; it holds when no step's difference is significant and
  does not hold otherwise.
- *L100 declines for large n*: L100's highest c_K over n against its c_K at the largest n (one
  Welch test, no adjustment): it holds when the highest is significantly above, and is unclear
  otherwise; when the largest n itself has the highest c_K, the claim does not hold if that lead
  over the next highest n is significant, and is unclear otherwise.
- *Library sizes after 20 tasks are 1, 5, 11, 20*: it holds when each library's mean size over the
  orderings is within max(1, 20 %) of the paper's size, and does not hold otherwise.

**{NOT_TESTED}**: the configuration lacks what the claim needs: the methods it names, enough
episodes (10 for c_10, more than 10 for the claims after episode 10), enough n values (two for a
rise, three for a decline, an n at which the methods reuse different policies, two consecutive n
values between which a library stays the same in every ordering), or 20 source tasks for the
library sizes. At the quick scale's n = 1, 5, 20, for instance, L25 and L50 grow between every two
consecutive n values, so their flatness is not tested there; the paper scale (n = 1..20) tests it.

The claims, the scales and the statistics are described in {doc_link("experiments.md", out)}; every
choice the paper leaves open, in {doc_link("decisions.md", out)}.
"""
