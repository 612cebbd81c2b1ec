"""Generated inputs of every kind a user hands absprob (maps, policy files, configurations),
valid and mutated, and the contract each must meet: a result, or one AbsprobError whose every
line names the file (exit status 1 on the command line); never another exception, never a
hang. Shared by the property tests and by the longer fuzz run (run_fuzz.py)."""

from __future__ import annotations

import contextlib
import json
import signal
from typing import Any, Callable, Iterator

from hypothesis import strategies as st

from absprob.domains.navigation.model import ACTION_PREDICATES, NAVIGATION
from absprob.errors import AbsprobError

TIME_BOUND = 10  # seconds any one input may take before it counts as a hang

# -- maps -------------------------------------------------------------------------------------


@st.composite
def valid_maps(draw) -> str:
    """A closed room, maybe split by a wall with a door into a second room, with goals."""
    height, width = draw(st.integers(4, 12)), draw(st.integers(4, 12))
    rows = [["#"] * width] + [["#"] + ["."] * (width - 2) + ["#"] for _ in range(height - 2)] + [["#"] * width]
    if width >= 7 and draw(st.booleans()):
        wall = draw(st.integers(3, width - 4))
        for r in range(1, height - 1):
            rows[r][wall] = "#"
        rows[draw(st.integers(1, height - 2))][wall] = "d"
    free = [(r, c) for r in range(height) for c in range(width) if rows[r][c] == "."]
    goals = draw(st.lists(st.sampled_from(free), min_size=1, max_size=3, unique=True))
    lines = ["".join(r) for r in rows]
    lines += [f"{draw(st.sampled_from(('source', 'target', 'goal')))} G{i} {r} {c}" for i, (r, c) in enumerate(goals)]
    return "\n".join(lines) + "\n"


ODD = ["\r\n", "\r", "\x0b", "\x0c", "\x1c", "\x85", "\u2028", "\x00", "\t", "\ufeff", "é", ";", " ", "d", ":", "#"]


@st.composite
def mutated_text(draw, base: st.SearchStrategy[str]) -> str:
    """Insertions of odd characters, deleted or repeated slices, swapped line endings."""
    text = draw(base)
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        kind = draw(st.sampled_from(("insert", "delete", "repeat", "crlf", "truncate")))
        if kind == "insert":
            text = text[:i] + draw(st.sampled_from(ODD) | st.text(max_size=3)) + text[i:]
        elif kind == "delete":
            text = text[:i] + text[i + draw(st.integers(1, 8)):]
        elif kind == "repeat":
            text = text[:i] + text[i:i + 20] * draw(st.integers(2, 5)) + text[i:]
        elif kind == "crlf":
            text = text.replace("\n", "\r\n")
        else:
            text = text[:i]
    return text


# -- policy files ------------------------------------------------------------------------------

PREDICATES = NAVIGATION.state_predicates + ("inside", "seeDoor")


@st.composite
def abstract_state_texts(draw) -> str:
    """Conjunctions over the vocabulary, with arities and variables right or wrong."""
    atoms = []
    for _ in range(draw(st.integers(1, 8))):
        predicate = draw(st.sampled_from(PREDICATES))
        arity = draw(st.sampled_from((0, 1, 1, 1, 2)))
        args = [draw(st.sampled_from(("X0", "X1", "X2", "x1", "d1"))) for _ in range(arity)]
        atoms.append(predicate + (f"({','.join(args)})" if args else ""))
    return " & ".join(atoms)


def json_values(depth: int = 2) -> st.SearchStrategy[Any]:
    leaves = st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8)
    return st.recursive(leaves, lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner, max_size=3),
                        max_leaves=depth * 4)


VALID_POLICY = {
    "format": "absprob-policy", "version": 1, "domain_class": "navigation", "existential": False,
    "abstract_actions": list(ACTION_PREDICATES),
    "policy": {
        "inRoom(X0) & seeEmptySpace(X1) & closeGoal(X1)": {"goToEmptyAppGoal": 1.0},
        "inCorridor(X0) & seeDoor(X1) & farGoal(X1) & nearGoal": {"goToDoorAwayGoal": 1},
    },
    "metadata": {"note": "generated"},
}


@st.composite
def policy_texts(draw) -> str:
    """The JSON text of a valid policy mutated at the JSON level or the text level."""
    data = json.loads(json.dumps(VALID_POLICY))
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(("state", "value", "drop", "field", "deep", "digits", "text")))
        if kind in ("state", "value") and not isinstance(data.get("policy"), dict):
            data["policy"] = {}
        if kind == "state":
            data["policy"][draw(abstract_state_texts())] = {draw(st.sampled_from(ACTION_PREDICATES)): 1.0}
        elif kind == "value":
            key = draw(st.sampled_from(sorted(data["policy"]) or ["x"]))
            data["policy"][key] = draw(json_values())
        elif kind == "drop" and data:
            data.pop(draw(st.sampled_from(sorted(data))))
        elif kind == "field":
            data[draw(st.sampled_from(("format", "version", "domain_class", "existential", "abstract_actions", "policy")))] = draw(json_values())
        elif kind == "deep":
            n = draw(st.sampled_from((10, 70, 5000)))
            return json.dumps(data)[:-1] + ', "metadata": ' + "[" * n + "]" * n + "}"
        elif kind == "digits":
            return json.dumps(data).replace("1.0", "1" + "0" * draw(st.sampled_from((20, 400, 5001))), 1)
        else:
            return draw(mutated_text(st.just(json.dumps(data, indent=1))))
    return json.dumps(data)


# -- configurations ----------------------------------------------------------------------------

VALID_CONFIG = """scale = "quick"
seed = 7
block = 3
experiments = ["10", "sizes"]

[learning]
episodes = 40

[knowledge]
sources = ["S1", "S2", "S3"]
orderings = 2

[fig10]
targets = ["T1"]
n = 3
executions = 6

[sizes]
n = 3
"""

TOML_VALUES = ["[]", "[[]]", "-1", "0", "1e999", "nan", "\"x\"", "true", "{}", "1" * 5001, "[" * 3000 + "]" * 3000,
               "2014", "[\"S1\", \"S1\"]", "0.5", "9223372036854775808"]


@st.composite
def config_texts(draw) -> str:
    lines = VALID_CONFIG.split("\n")
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(("value", "drop", "table", "text")))
        i = draw(st.integers(0, len(lines) - 1))
        if kind == "value" and "=" in lines[i]:
            lines[i] = lines[i].split("=")[0] + "= " + draw(st.sampled_from(TOML_VALUES))
        elif kind == "drop":
            del lines[i]
        elif kind == "table":
            lines.insert(i, draw(st.sampled_from(("[[fig10]]", "[nowhere]", "[fig10.x]", "experiments = []"))))
        else:
            return draw(mutated_text(st.just("\n".join(lines))))
    return "\n".join(lines)


# -- environment arguments ---------------------------------------------------------------------

import numpy as np  # noqa: E402 - beside the strategies that need it

ODD_VALUES = [None, True, False, np.bool_(True), 0, 1, 2, -1, 1.0, 1.5, float("nan"), "1", "no", "", b"1", [], {},
              (), [1, 2], (1.9, 1.2), np.int64(1), np.float64(1.0), np.array([1, 2]), 10**6, 2**70]


def odd_values() -> st.SearchStrategy[Any]:
    return st.sampled_from(ODD_VALUES) | st.integers(-5, 3000) | st.text(max_size=3)


@st.composite
def env_kwargs(draw) -> dict[str, Any]:
    """NavigationEnv keyword arguments on fv2006, each one valid or odd."""
    valid = {"goal": st.sampled_from(("S1", "T1")), "max_steps": st.integers(1, 300),
             "render_mode": st.sampled_from((None, "ansi", "rgb_array")), "existential": st.booleans(),
             "cell_pixels": st.integers(3, 40)}
    chosen = draw(st.lists(st.sampled_from(sorted(valid)), max_size=3, unique=True))
    return {key: draw(odd_values() if draw(st.booleans()) else valid[key]) for key in chosen}


def reset_options() -> st.SearchStrategy[Any]:
    cells = st.tuples(st.integers(-2, 25), st.integers(-2, 25)) | odd_values()
    return (st.none() | st.just({}) | st.builds(lambda c: {"cell": c}, cells)
            | st.builds(lambda s: {"state": s}, st.integers(-3, 300) | odd_values())
            | st.dictionaries(st.sampled_from(("cell", "state", "start", "Cell")), odd_values(), max_size=2)
            | odd_values())


def env_actions() -> st.SearchStrategy[Any]:
    return st.integers(-2, 5) | st.sampled_from([np.int64(2), np.int8(0), np.array(3)]) | odd_values()


def env_outcome(call: Callable[[], Any]) -> str:
    """'ok', or 'refused' when the call raises one AbsprobError of one line; anything else (a
    TypeError, a MemoryError, a message over several lines, a hang) raises AssertionError."""
    try:
        with time_bound():
            call()
    except AbsprobError as e:
        assert len(str(e).splitlines()) == 1, f"message of {len(str(e).splitlines())} lines: {e}"
        return "refused"
    except Hang as e:
        raise AssertionError(f"hang: {e}") from None
    return "ok"


# -- the contract ------------------------------------------------------------------------------


class Hang(Exception):
    """An input took longer than TIME_BOUND."""


@contextlib.contextmanager
def time_bound(seconds: int = TIME_BOUND) -> Iterator[None]:
    def alarm(signum, frame):
        raise Hang(f"no answer within {seconds} s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def outcome(read: Callable[[], Any], path: str) -> str:
    """'ok', or 'refused' when an AbsprobError names the file on every line; anything else
    (another exception, a message not naming the file, a hang) raises AssertionError."""
    try:
        with time_bound():
            read()
    except AbsprobError as e:
        lines = str(e).splitlines()
        assert lines and all(line.startswith(path) for line in lines), f"message does not name {path}: {e}"
        return "refused"
    except Hang as e:
        raise AssertionError(f"hang: {e}") from None
    return "ok"
