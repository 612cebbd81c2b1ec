"""What a policy does in an abstract state it never saw: the fallback (docs/transfer.md).

The paper acts uniformly over A_ab(σ) there. Two better guesses are offered as
options of a policy, ``fallback``:

* ``"existential"``: the policy's distribution for the *existential reading* of σ (the core of
  the conjunction: which patterns occur, not how often), when some seen abstract state has
  that reading. The distributions per existential reading are kept beside the policy
  (``AbstractPolicy.existential_table``), each the occupancy-weighted mean of the seen
  abstract states that share it (built by :func:`absprob.planning.fallback.with_fallback`).
* ``"nearest"``: the distribution of the most similar seen abstract state whose abstract
  actions are exactly A_ab(σ), so it carries over one to one, action by action (abstract
  actions are named by their predicate), and in which every object of σ has a counterpart
  of its kind (:func:`counterparts`). The similarity is the Jaccard index of the two atom
  sets after the best renaming of variables, see :func:`similarity`. Only seen states with σ's
  atoms without arguments compete (:func:`same_situation`: navigation's ``nearGoal``), and the
  winner stands in only when every abstract action it prefers gives σ as many ground actions
  as it gave the winner (:func:`same_choices`); otherwise σ gets the uniform distribution.

* ``"nearest-strict"``: ``"nearest"`` whose winner stands in only if it is the same kind of
  state as σ (:func:`same_objects`): every object of either has a counterpart in the other
  (one to one) and both have as many atoms of each predicate. On imported MiniGrid layouts
  ``"nearest"`` lowered W below uniform's by up to 0.15 (benchmarks/backoff_floor.py), where a
  match differed from σ in one object's kind (a door where the match sees a free cell, a free
  cell more) and its planned commitment led σ into a dead end. Measured there, this rule
  lowers no target, but it raises none either: it stands in almost never, so it is an
  option, not the default.

* ``"nearest-blend"``: ``"nearest"`` whose winner stands in only if σ is embedded in it
  (:func:`embedded`: the winner is σ with more objects, every object of σ seen there as in σ),
  and then only mixed with the uniform distribution: ``BLEND`` of the winner's distribution,
  ``1 - BLEND`` uniform over A_ab(σ). The one rule of these that meets the floor of
  benchmarks/backoff_floor.py (no target more than 0.01 below uniform) while raising targets:
  where ``"nearest"`` lowered W, the winner's near-certain move led σ into a dead end (the
  goal behind a wall, the Manhattan-closer cell a cul-de-sac), which σ's atoms cannot show; a
  mixed move keeps the uniform's way out. The figures are in docs/transfer.md.

Each falls back to the uniform distribution over A_ab(σ) when nothing fits, and
``"uniform"`` (the paper's) always uses it. This module is pure lookup: it knows nothing of
tasks, maps or planning.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Iterable, Mapping

import numpy as np
from scipy.optimize import linear_sum_assignment

from .fallback_names import check_fallback
from ..relational import Atom, DomainClass
from ..relational.domain_class import abstract_actions_of, ground_choices_of

BLEND = 0.1
"""``"nearest-blend"``: the winner's share of the mixture. The largest of 0.1, 0.15, 0.2, 0.25,
0.3, 0.5, 0.75, 0.9 whose largest drop below uniform on the development set of
benchmarks/backoff_floor.py is at most half the tolerance (0.005): 0.1 (0.0045; 0.15: 0.0067)."""


def existential_key(domain_class: DomainClass, key: tuple[Atom, ...]) -> tuple[Atom, ...]:
    """The key of the existential reading of an (object-identity) abstract state."""
    return domain_class.abstract(key, existential=True).key


# -- similarity of abstract states -------------------------------------------------------------


def _profiles(key: Iterable[Atom]) -> tuple[dict[str, frozenset], frozenset]:
    """Per variable, the set of (predicate, arity, position) of the atoms it occurs in; and
    the atoms without arguments."""
    by_var: dict[str, set] = defaultdict(set)
    nullary = set()
    for a in key:
        if not a.args:
            nullary.add(a.predicate)
        for i, t in enumerate(a.args):
            by_var[t].add((a.predicate, len(a.args), i))
    return {v: frozenset(p) for v, p in by_var.items()}, frozenset(nullary)


def best_renaming(a: tuple[Atom, ...], b: tuple[Atom, ...]) -> dict[str, str]:
    """An injective renaming of b's variables onto a's that maximises the shared atoms.

    Found as a maximum-weight assignment (SciPy's ``linear_sum_assignment``) between the two
    variable sets, the weight of a pair the number of (predicate, position) patterns the two
    variables share. For atoms of arity <= 1 (both shipped domain classes) this is exactly the
    best renaming; for higher arities it is a good renaming, not always the best."""
    pa, _ = _profiles(a)
    pb, _ = _profiles(b)
    va, vb = sorted(pa), sorted(pb)
    if not va or not vb:
        return {}
    weight = np.array([[len(pa[x] & pb[y]) for x in va] for y in vb], dtype=float)
    rows, cols = linear_sum_assignment(weight, maximize=True)
    return {vb[r]: va[c] for r, c in zip(rows, cols)}


def counterparts(a: tuple[Atom, ...], b: tuple[Atom, ...]) -> bool:
    """Every variable of a is renamed onto a variable of b that shares a pattern with it (so a
    corridor cell is never stood in for by a room cell: inCorridor(X0) and inRoom(X0) share none)."""
    pa, _ = _profiles(a)
    pb, _ = _profiles(b)
    rho = {x: y for y, x in best_renaming(a, b).items()}
    return all(x in rho and pa[x] & pb[rho[x]] for x in pa)


def _image(a: tuple[Atom, ...], b: tuple[Atom, ...]) -> set[Atom]:
    """b's atoms under the renaming of :func:`best_renaming` onto a's variables."""
    rho = best_renaming(a, b)
    fresh = iter(f"_Y{i}" for i in range(10**6))  # b's variables left unmatched stay apart from a's
    renamed = {v: rho.get(v) or next(fresh) for v in sorted({t for x in b for t in x.args})}
    return {Atom(x.predicate, tuple(renamed[t] for t in x.args)) for x in b}


def similarity(a: tuple[Atom, ...], b: tuple[Atom, ...]) -> float:
    """|a ∩ ρ(b)| / |a ∪ ρ(b)| for the renaming ρ of :func:`best_renaming` (1 for the same
    abstract state, 0 when nothing is shared). Symmetric for unary atoms."""
    image = _image(a, b)
    shared = len(set(a) & image)
    union = len(set(a) | image)
    return shared / union if union else 1.0


def same_situation(a: tuple[Atom, ...], b: tuple[Atom, ...]) -> bool:
    """The two states have the same atoms without arguments. Those describe the agent's whole
    situation (navigation: ``nearGoal``, the goal is within reach) and the similarity counts
    each as one atom among many: a match without σ's ``nearGoal`` sends the agent on as if the
    goal were far (along the corridor past the goal room's door)."""
    return {x for x in a if not x.args} == {x for x in b if not x.args}


def same_choices(domain_class: DomainClass, key: tuple[Atom, ...], match: tuple[Atom, ...], p: np.ndarray) -> bool:
    """Every abstract action the match prefers (more than the uniform share of ``p``) gives σ
    as many ground actions as it gave the match. Its mass was planned spread over that many
    choices; with fewer it turns into one forced move the sources never tried (a corridor cell
    with one way towards the goal, matched to a junction with two)."""
    mine, theirs = ground_choices_of(domain_class, key), ground_choices_of(domain_class, match)
    share = 1.0 / len(theirs) if theirs else 0.0
    names = domain_class.abstract_actions
    return all(mine.get(a) == n for a, n in theirs.items() if p[names.index(a)] > share)


def same_objects(a: tuple[Atom, ...], b: tuple[Atom, ...]) -> bool:
    """Every object of a has a counterpart in b and every object of b one in a, and the two
    states have as many atoms of each predicate: they differ only in which object an atom
    is about (navigation: which of two free cells is the closer to the goal)."""
    return (counterparts(a, b) and counterparts(b, a)
            and sorted(x.predicate for x in a) == sorted(x.predicate for x in b))


def embedded(a: tuple[Atom, ...], b: tuple[Atom, ...]) -> bool:
    """Every atom of a is an atom of b after the best renaming: b is a with more objects, and
    every object of a is seen in b exactly as in a (navigation: a is b with a wall where b has a
    free cell; a door of a is never matched to a free cell of b)."""
    return set(a) <= _image(a, b)


# -- the lookup ---------------------------------------------------------------------------------


def uniform(domain_class: DomainClass, key: tuple[Atom, ...]) -> np.ndarray:
    """The uniform distribution over A_ab(σ), read off σ's atoms."""
    names = domain_class.abstract_actions
    avail = abstract_actions_of(domain_class, key)
    out = np.zeros(len(names))
    if avail:
        out[[names.index(a) for a in avail]] = 1.0 / len(avail)
    return out


def _carried(p: np.ndarray, available: np.ndarray) -> np.ndarray | None:
    """p restricted to A_ab(σ) and renormalised; None when it has no mass there."""
    q = np.where(available, p, 0.0)
    total = q.sum()
    return q / total if total > 0 else None


class FallbackLookup:
    """Resolves unseen abstract states for one policy (cached: a policy meets the same unseen
    states task after task)."""

    def __init__(self, domain_class: DomainClass, table: Mapping[tuple, np.ndarray],
                 existential_table: Mapping[tuple, np.ndarray], fallback: str, existential: bool):
        self.domain_class = domain_class
        self.table = table
        self.existential_table = existential_table
        self.fallback = check_fallback(fallback)
        self.existential = existential
        self._cache: dict[tuple, tuple[np.ndarray, str]] = {}
        self._by_actions: dict[tuple[str, ...], list[tuple]] | None = None

    def resolve(self, key: tuple[Atom, ...]) -> tuple[np.ndarray, str]:
        """(distribution, how it was found: "seen", "existential", "nearest" or "uniform")."""
        p = self.table.get(key)
        if p is not None:
            return p, "seen"
        hit = self._cache.get(key)
        if hit is None:
            hit = self._cache[key] = self._unseen(key)
        return hit

    def _unseen(self, key: tuple[Atom, ...]) -> tuple[np.ndarray, str]:
        base = uniform(self.domain_class, key)
        if self.fallback == "existential" and not self.existential:
            p = self.existential_table.get(existential_key(self.domain_class, key))
            q = None if p is None else _carried(p, base > 0)
            if q is not None:
                return q, "existential"
        elif self.fallback in ("nearest", "nearest-strict", "nearest-blend"):
            match = self.nearest(key)
            if self.fallback == "nearest-strict" and match is not None and not same_objects(key, match):
                match = None
            if self.fallback == "nearest-blend" and match is not None and not embedded(key, match):
                match = None
            if match is not None and same_choices(self.domain_class, key, match, self.table[match]):
                p = np.array(self.table[match], dtype=np.float64)
                if self.fallback == "nearest-blend":
                    p = BLEND * p + (1.0 - BLEND) * base
                return p, "nearest"
        return base, "uniform"

    def nearest(self, key: tuple[Atom, ...]) -> tuple[Atom, ...] | None:
        """The most similar seen abstract state with the same A_ab, a counterpart of every object
        of σ and σ's atoms without arguments (ties: the smallest canonical string); None when
        no seen state fits."""
        if self._by_actions is None:
            groups: dict[tuple[str, ...], list[tuple]] = defaultdict(list)
            for seen in self.table:
                groups[abstract_actions_of(self.domain_class, seen)].append(seen)
            self._by_actions = {k: sorted(v, key=_text) for k, v in groups.items()}
        candidates = self._by_actions.get(abstract_actions_of(self.domain_class, key), [])
        best, best_score = None, -1.0
        for seen in candidates:
            if not counterparts(key, seen) or not same_situation(key, seen):
                continue
            score = similarity(key, seen)
            if score > best_score:
                best, best_score = seen, score
        return best


def _text(key: tuple[Atom, ...]) -> str:
    return " & ".join(str(a) for a in key)
