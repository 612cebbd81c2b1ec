"""Relational core: terms, atoms, canonical abstraction and background knowledge.

Knows nothing of any domain; domain classes are built on top of it.
"""

from .abstraction import AbstractState, abstract_state, core, parse_abstract_state
from .atoms import Atom, GroundState, atom, conjunction, constants, is_variable, substitute
from .background import ActionsDeclared, EachObjectHasOne, ExactlyOne, Precondition, Rule
from .domain_class import DomainClass, available_abstract_actions

__all__ = [
    "AbstractState", "Atom", "ActionsDeclared", "DomainClass", "EachObjectHasOne", "ExactlyOne",
    "GroundState", "Precondition", "Rule", "abstract_state", "atom", "available_abstract_actions",
    "conjunction", "constants", "core", "is_variable", "parse_abstract_state", "substitute",
]
