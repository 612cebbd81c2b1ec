"""Background-knowledge rules find exactly the violations they describe."""

from __future__ import annotations

import pytest

from absprob.errors import BackgroundKnowledgeError
from absprob.relational import (
    ActionsDeclared, DomainClass, EachObjectHasOne, ExactlyOne, Precondition, atom, conjunction,
)

DC = DomainClass(
    name="toy",
    state_predicates=("inRoom", "inCorridor", "seeDoor", "closeGoal", "farGoal"),
    action_predicates=("goToDoorAppGoal",),
    moves=("N",),
    background=(
        ExactlyOne(("inRoom", "inCorridor"), name="one location"),
        EachObjectHasOne(("seeDoor",), ("closeGoal", "farGoal")),
        ActionsDeclared(("goToDoorAppGoal",)),
        Precondition.parse("goToDoorAppGoal(X) <- seeDoor(X) & closeGoal(X)"),
    ),
)


def test_valid_state_passes() -> None:
    DC.check(conjunction("inRoom(r) & seeDoor(d) & closeGoal(d)"), [atom("goToDoorAppGoal(d)")], "s")


@pytest.mark.parametrize(
    ("state", "actions", "message"),
    [
        ("seeDoor(d) & closeGoal(d)", [], "expected exactly one atom of inRoom/inCorridor, found 0"),
        ("inRoom(r) & inCorridor(c)", [], "found 2"),
        ("inRoom(r) & seeDoor(d)", [], "object d is observed but has 0 position atoms"),
        ("inRoom(r) & seeDoor(d) & closeGoal(d) & farGoal(d)", [], "has 2 position atoms"),
        ("inRoom(r) & farGoal(e)", [], "position atom about e, which is not observed"),
        ("inRoom(r) & seeDoor(d) & farGoal(d)", ["goToDoorAppGoal(d)"], "closeGoal(d) does not hold"),
        ("inRoom(r)", ["jump(r)"], "action jump(r) has no precondition"),
    ],
)
def test_each_rule_names_its_violation(state: str, actions: list[str], message: str) -> None:
    with pytest.raises(BackgroundKnowledgeError, match="ground state s7") as info:
        DC.check(conjunction(state), [atom(a) for a in actions], "s7")
    assert message in str(info.value)
