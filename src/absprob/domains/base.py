"""What a domain class hands to the compiler: a ground model of one task, as readable data.

A domain (map + goal) is turned into ground states (sets of atoms), the ground action atoms
available in each with the primitive move each one means, and the outcome distribution of
every primitive move. :mod:`absprob.tasks` compiles it into arrays.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Hashable

from ..relational import Atom, DomainClass

Outcomes = tuple[tuple[int, float], ...]


@dataclass(frozen=True, eq=False)
class GroundModel:
    """One task's ground RMDP ⟨Σ, B, S, {A_s}, T, R, G, b0⟩ before compilation.

    ``outcomes[s][m]`` is empty when move m is not available in s or s is a goal (goals are
    absorbing: no transition leaves them). ``b0`` None means uniform over the non-goal states.
    """

    domain_class: DomainClass
    name: str
    labels: tuple[Hashable, ...]
    state_atoms: tuple[frozenset[Atom], ...]
    actions: tuple[tuple[tuple[Atom, int], ...], ...]
    outcomes: tuple[tuple[Outcomes, ...], ...]
    goals: tuple[int, ...]
    b0: tuple[float, ...] | None = None

    @property
    def n_states(self) -> int:
        return len(self.labels)
