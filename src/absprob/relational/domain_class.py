"""A domain class ⟨P_S, P_A, B⟩ (paper §III): the vocabulary every task of the class shares.

Tasks of one class share the abstract state and action spaces, which is what lets one
abstract policy be applied to any of them (and to maps never seen during planning).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import product
from typing import Iterable

from ..support.checks import cut
from ..errors import BackgroundKnowledgeError
from .abstraction import AbstractState, abstract_state, parse_abstract_state
from .atoms import Atom, is_variable
from .background import ActionsDeclared, EachObjectHasOne, ExactlyOne, Precondition, Rule


@dataclass(frozen=True)
class DomainClass:
    """State predicates (in the order abstract states are printed), abstract actions (action
    predicates, in a fixed order that also breaks ties deterministically), primitive moves
    and background knowledge."""

    name: str
    state_predicates: tuple[str, ...]
    action_predicates: tuple[str, ...]
    moves: tuple[str, ...]
    background: tuple[Rule, ...] = ()
    arities: tuple[int, ...] = ()
    """Arity of each state predicate, aligned with ``state_predicates`` (empty: not checked)."""
    _rank: dict[str, int] = field(default_factory=dict, init=False, repr=False, compare=False)
    _preconditions: dict[str, list[Rule]] = field(default_factory=dict, init=False, repr=False, compare=False)

    _renaming_invariant: list[bool] = field(default_factory=list, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._rank.update({p: i for i, p in enumerate(self.state_predicates)})
        for rule in self.background:
            if isinstance(rule, Precondition):
                self._preconditions.setdefault(rule.action.predicate, []).append(rule)
        self._renaming_invariant.append(all(_invariant(rule) for rule in self.background))

    def shape(self, state: frozenset[Atom], actions: Iterable[Atom]) -> tuple | None:
        """A key that two (state, actions) pairs share only if a renaming of the constants turns
        one into the other, so that :meth:`check` and :meth:`abstract` give both the same verdict
        and abstract state: for each constant the predicates of the state and action atoms about
        it, as a multiset, and the 0-ary atoms. None when an atom has two or more arguments, or
        when some rule of B might tell constants apart (a rule type of its own, or a constant in
        a precondition)."""
        if not self._renaming_invariant[0]:
            return None
        # two loops spelled out, not one over (state, actions): this runs once per ground state
        # of every compiled task, and the single loop cost 6-9 % of bench_compile's time
        about: dict[str, tuple[list[str], list[str]]] = {}
        nullary: list[str] = []
        for a in state:
            args = a.args
            if not args:
                nullary.append(a.predicate)
            elif len(args) == 1:
                entry = about.get(args[0])
                if entry is None:
                    entry = about[args[0]] = ([], [])
                entry[0].append(a.predicate)
            else:
                return None
        nullary_actions: list[str] = []
        for a in actions:
            args = a.args
            if not args:
                nullary_actions.append(a.predicate)
            elif len(args) == 1:
                entry = about.get(args[0])
                if entry is None:
                    entry = about[args[0]] = ([], [])
                entry[1].append(a.predicate)
            else:
                return None
        nullary.sort()
        nullary_actions.sort()
        for preds, acts in about.values():
            preds.sort()
            acts.sort()
        return tuple(sorted((tuple(p), tuple(q)) for p, q in about.values())), tuple(nullary), tuple(nullary_actions)

    def rank(self, predicate: str) -> int:
        return self._rank.get(predicate, len(self._rank))

    @property
    def abstract_actions(self) -> tuple[str, ...]:
        """In these classes every action is one atom, so α is named by its predicate."""
        return self.action_predicates

    def alpha_index(self, alpha: str) -> int:
        try:
            return self.action_predicates.index(alpha)
        except ValueError:
            raise KeyError(
                f"{alpha!r} is not an abstract action of domain class {self.name!r} "
                f"(its abstract actions are {', '.join(self.action_predicates)})"
            ) from None

    def abstract(self, state: Iterable[Atom], existential: bool = False) -> AbstractState:
        """ξ(s) with this class's predicate order for the readable form."""
        return abstract_state(state, existential=existential, rank=self.rank)

    def parse_abstract(self, text: str, existential: bool = False) -> AbstractState:
        return parse_abstract_state(text, existential=existential, rank=self.rank)

    def vocabulary_problems(self, atoms: Iterable[Atom]) -> list[str]:
        """What in a conjunction is outside the class's vocabulary: unknown state predicates and
        atoms with the wrong number of arguments."""
        out = []
        known = dict(zip(self.state_predicates, self.arities)) if self.arities else {}
        for a in sorted(atoms):
            if a.predicate not in self._rank:
                out.append(f"{cut(a.predicate)} is not a state predicate of domain class {self.name!r} "
                           f"(known: {', '.join(self.state_predicates)})")
            elif a.predicate in known and len(a.args) != known[a.predicate]:
                n = known[a.predicate]
                out.append(f"{cut(str(a))} has {len(a.args)} argument{'s' if len(a.args) != 1 else ''}, but {a.predicate} "
                           f"takes {n} in domain class {self.name!r}")
        return out

    def state_problems(self, state: frozenset[Atom]) -> list[str]:
        """The background-knowledge rules a conjunction breaks (actions aside)."""
        return [v for rule in self.background for v in rule.violations(state, [])]

    def check(self, state: frozenset[Atom], actions: Iterable[Atom], where: str) -> None:
        """Raise BackgroundKnowledgeError naming the state and every rule it breaks."""
        actions = list(actions)
        if self._holds(state, actions):
            return
        problems = [v for rule in self.background for v in rule.violations(state, actions)]
        if problems:
            shown = " & ".join(sorted(str(a) for a in state))
            raise BackgroundKnowledgeError(
                f"ground state {where} of domain class {self.name!r} violates the background "
                f"knowledge:\n  state: {shown}\n  actions: {', '.join(map(str, actions)) or 'none'}\n  "
                + "\n  ".join(problems)
            )


    def _holds(self, state: frozenset[Atom], actions: list[Atom]) -> bool:
        """True when no rule is broken: each action meets only the preconditions of its own
        predicate (a fast path; a broken rule is reported by the full scan in :meth:`check`)."""
        for rule in self.background:
            if not isinstance(rule, Precondition) and rule.violations(state, actions):
                return False
        return not any(rule.violations(state, (a,)) for a in actions for rule in self._preconditions.get(a.predicate, ()))


def _invariant(rule: Rule) -> bool:
    """The rule types of this module whose verdict cannot change under a renaming of constants."""
    if type(rule) in (ExactlyOne, EachObjectHasOne, ActionsDeclared):
        return True
    return type(rule) is Precondition and all(
        is_variable(t) for a in (rule.action, *rule.conditions) for t in a.args)


def available_abstract_actions(domain_class: DomainClass, actions: Iterable[Atom]) -> dict[str, list[Atom]]:
    """A_α(s) for every α with A_α(s) non-empty, keyed by α in the class's order."""
    out: dict[str, list[Atom]] = {}
    by_pred: dict[str, list[Atom]] = {}
    for a in actions:
        by_pred.setdefault(a.predicate, []).append(a)
    for alpha in domain_class.action_predicates:
        if alpha in by_pred:
            out[alpha] = by_pred[alpha]
    return out


def abstract_actions_of(domain_class: DomainClass, state: Iterable[Atom]) -> tuple[str, ...]:
    """A_ab(σ) read off the atoms through the class's preconditions: α is available when some
    binding of its variables to terms of σ makes every condition hold. Lets a policy file be
    checked without any task at hand."""
    atoms = frozenset(state)
    out = []
    for rule in domain_class.background:
        if not isinstance(rule, Precondition) or rule.action.predicate in out:
            continue
        variables = sorted({v for c in rule.conditions for v in c.args})
        objects = sorted({t for a in atoms for t in a.args})

        def holds(i: int, theta: dict[str, str]) -> bool:
            if i == len(variables):
                return all(c.substitute(theta) in atoms for c in rule.conditions)
            return any(holds(i + 1, {**theta, variables[i]: o}) for o in objects)

        if holds(0, {}):
            out.append(rule.action.predicate)
    return tuple(a for a in domain_class.action_predicates if a in out)


def ground_choices_of(domain_class: DomainClass, state: Iterable[Atom]) -> dict[str, int]:
    """Per abstract action of A_ab(σ), how many ground actions σ's terms give it: the distinct
    bindings of the action's own arguments under which some precondition of it holds."""
    atoms = frozenset(state)
    objects = sorted({t for a in atoms for t in a.args})
    heads: dict[str, set[tuple[str, ...]]] = {}
    for rule in domain_class.background:
        if not isinstance(rule, Precondition):
            continue
        variables = sorted({v for c in rule.conditions for v in c.args} | set(rule.action.args))
        found = heads.setdefault(rule.action.predicate, set())
        for values in product(objects, repeat=len(variables)):
            theta = dict(zip(variables, values))
            if all(c.substitute(theta) in atoms for c in rule.conditions):
                found.add(tuple(theta[v] for v in rule.action.args))
    return {a: len(heads[a]) for a in domain_class.action_predicates if heads.get(a)}
