"""Generated inputs of every kind a user hands absprob (maps, policy files, configurations,
``--vary`` values, cluster addresses), valid and mutated, and the contract each must meet: a
result, or one AbsprobError whose every line names where the input was given (the file, the
option) and stays short (exit status 1 on the command line); never another exception, never a
hang, never a run of implied hours. Shared by the property tests and by the longer fuzz run
(run_fuzz.py)."""

from __future__ import annotations

import contextlib
import json
import signal
from typing import Any, Callable, Iterator

from hypothesis import strategies as st

from absprob.domains.navigation.model import ACTION_PREDICATES, NAVIGATION
from absprob.errors import AbsprobError

TIME_BOUND = 10  # seconds any one input may take before it counts as a hang
MESSAGE_LINE = 1000  # characters a line of a message may have: values in messages are cut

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


ODD = ["\r\n", "\r", "\x0b", "\x0c", "\x1c", "\x85", "\u2028", "\x00", "\t", "\ufeff", "é", ";", " ", "d", ":", "#",
       "\u00a0", "\u3000", "\u200b"]

# map names: safe ones, and ones that would put a run's files elsewhere or hide them
MAP_NAMES = ["house", "fv2006-placement3", "a.b_c-1", "x" * 64, "../ESCAPED", "../../x", "/abs", "/tmp/ESCAPED", "a/b",
             "a\\b", ".hidden", "..", "-rf", "x" * 65, "ho\u200buse", "caf\u00e9", "a*b"]


@st.composite
def named_maps(draw) -> tuple[str, str]:
    """(a valid map with a ``name`` directive, that name): safe names, traversal and absolute
    paths, hidden and overlong names, invisible characters."""
    name = draw(st.sampled_from(MAP_NAMES) | st.text(min_size=1, max_size=12).filter(lambda t: t.split() == [t]))
    return f"name {name}\n" + draw(valid_maps()), name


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


COORDINATE_DIGITS = (1, 2, 9, 10, 19, 20, 4300, 4301, 5000)


@st.composite
def maps_with_long_coordinates(draw) -> str:
    """A valid map whose goal coordinates are numbers of any length, signs and zeros included."""
    lines = draw(valid_maps()).splitlines()
    goals = [i for i, line in enumerate(lines) if line.split(" ")[0] in ("source", "target", "goal")]
    i = draw(st.sampled_from(goals))
    role, name, row, col = lines[i].split(" ")
    digits = draw(st.sampled_from(COORDINATE_DIGITS))
    number = draw(st.sampled_from(("", "+", "-", "0"))) + draw(st.sampled_from("123456789")) * digits
    row, col = (number, col) if draw(st.booleans()) else (row, number)
    lines[i] = f"{role} {name} {row} {col}"
    return "\n".join(lines) + "\n"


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


METADATA_KEYS = ("planner", "source_tasks", "objective", "epsilon", "iterations", "gap", "order", "groups", "delta",
                 "map", "converged", "kind", "rule", "entered")
ODD_STRINGS = ["\ud800", "a\udfffb", "\U0001F600", "x" * 100_000, "\x1b[2J", "", ["\ud800"], {"\udc00": 1}, [1, 2], 3, None]


@st.composite
def policy_texts(draw) -> str:
    """The JSON text of a valid policy mutated at the JSON level or the text level."""
    data = json.loads(json.dumps(VALID_POLICY))
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(("state", "value", "drop", "field", "metadata", "deep", "digits", "text")))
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
        elif kind == "metadata":
            if not isinstance(data.get("metadata"), dict) or draw(st.integers(0, 5)) == 0:
                data["metadata"] = draw(json_values()) if draw(st.booleans()) else {}
                if draw(st.booleans()):
                    data.pop("metadata")
            else:
                key = draw(st.sampled_from(METADATA_KEYS) | st.text(max_size=5))
                data["metadata"][key] = draw(json_values() | st.sampled_from(ODD_STRINGS))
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

[fig11]
n_values = [1, 3]

[fig12]
n = 3

[sizes]
n = 3
"""

TOML_VALUES = ["[]", "[[]]", "-1", "0", "1e999", "nan", "\"x\"", "true", "{}", "1" * 5001, "[" * 3000 + "]" * 3000,
               "2014", "[\"S1\", \"S1\"]", "0.5", "9223372036854775808", "inf", "-inf", "1e20", "1_000_000_000_000",
               "100000000000000000000", "2_000_000_000", "1000000", "\"" + "y" * 100_000 + "\"", "[\"LG1000\"]",
               "[\"LG" + "9" * 400 + "\"]", "[\"LG2\", \"no_transfer\"]", "\"\\ud800\"", "1.5", "[1, 2]"]
CONFIG_KEYS = {"": ("seed", "block", "scale", "experiments"),
               "learning": ("episodes", "horizon", "mu", "gamma", "epsilon", "tau0", "delta_tau", "q_init", "ties"),
               "knowledge": ("orderings", "max_iterations", "own_iterations", "patience", "tolerance", "gap_tolerance",
                             "epsilon", "deltas", "sources", "group_share", "step"),
               "fig10": ("executions", "n", "methods", "targets"), "sizes": ("n",), "placement": ("seed",)}
"""Keys a mutation sets (to any of TOML_VALUES): the counts, tolerances and lists of every table."""


@st.composite
def config_texts(draw) -> str:
    lines = VALID_CONFIG.split("\n")
    for _ in range(draw(st.integers(0, 3))):
        kind = draw(st.sampled_from(("value", "key", "drop", "table", "text")))
        i = draw(st.integers(0, len(lines) - 1))
        if kind == "value" and "=" in lines[i]:
            lines[i] = lines[i].split("=")[0] + "= " + draw(st.sampled_from(TOML_VALUES))
        elif kind == "key":  # a known key of a table, inserted right below its header (or at the top)
            table = draw(st.sampled_from(sorted(CONFIG_KEYS)))
            line = f"{draw(st.sampled_from(CONFIG_KEYS[table]))} = {draw(st.sampled_from(TOML_VALUES))}"
            at = lines.index(f"[{table}]") + 1 if f"[{table}]" in lines else 0
            if table and f"[{table}]" not in lines:
                lines.append(f"[{table}]")
                at = len(lines)
            lines.insert(at, line)
        elif kind == "drop":
            del lines[i]
        elif kind == "table":
            lines.insert(i, draw(st.sampled_from(("[[fig10]]", "[nowhere]", "[fig10.x]", "experiments = []"))))
        else:
            return draw(mutated_text(st.just("\n".join(lines))))
    return "\n".join(lines)


MARKER_MODULE = "marker_module"
MARKER_SOURCE = 'from pathlib import Path\nPath(__file__).with_name("ran.marker").write_text("ran")\n'
"""A module that leaves ``ran.marker`` beside itself when it runs (put beside the configuration)."""


@st.composite
def configs_with_a_module(draw) -> str:
    """A configuration (valid or mutated) naming a module, by file, by name, or by a path out
    of the folder, at the top or among other keys."""
    module = draw(st.sampled_from([f"{MARKER_MODULE}.py", MARKER_MODULE, f"./{MARKER_MODULE}.py", "this",
                                   f"../{MARKER_MODULE}.py", f"sub/../{MARKER_MODULE}.py"]))
    return f'domain_module = "{module}"\n' + draw(config_texts())


@st.composite
def vary_items(draw) -> str:
    """``--vary KEY=V1,V2`` items: known keys (sometimes unknown ones), each value plausible,
    huge, infinite or wrongly typed; sometimes any text."""
    if draw(st.integers(0, 9)) == 0:
        return draw(st.text(max_size=12))
    table = draw(st.sampled_from(sorted(CONFIG_KEYS)))
    key = draw(st.sampled_from(CONFIG_KEYS[table])) if draw(st.integers(0, 5)) else draw(st.text(max_size=6))
    key = f"{table}.{key}" if table else key
    plausible = st.sampled_from(["2", "3", "10", "1000", "0.5", "0.01", "first", "true", "line-search", "[\"LG2\"]"])
    odd = st.sampled_from(TOML_VALUES[:-1] + ["1,2", "[1,2]", "", "LG5"]) | st.text(max_size=6)
    values = [draw(plausible if draw(st.integers(0, 2)) else odd) for _ in range(draw(st.integers(1, 3)))]
    return f"{key}={','.join(values)}"


# -- files that hold secrets, named as maps --------------------------------------------------

SECRET = "sk9QvXwZ7pLmTb3Hf"
"""A token no message may quote: not even nine characters of it in a row."""

TERRAIN_MAP = "+-+-+-+\n|d s R|\n+ + + +\n|g g r|\n+-+-+-+\n"


@st.composite
def secret_files(draw) -> str:
    """A file holding ``SECRET`` named as a map: an environment file, a password file, or a
    valid navigation or terrain map with a line of secret put in or put over one of its lines."""
    # not "goal SECRET 1 1" nor "name SECRET": a line of the map's own syntax declares a name,
    # which its errors rightly quote (cut to 60 characters)
    secret_lines = [f"API_KEY={SECRET}", f"root:{SECRET}:0:0:root:/root:/bin/bash", f"export TOKEN='{SECRET}'",
                    SECRET, f"; {SECRET}", f"{SECRET} {SECRET}", f"x{SECRET}#"]
    line = draw(st.sampled_from(secret_lines))
    base = draw(st.sampled_from(["", TERRAIN_MAP]) | valid_maps())
    lines = base.splitlines()
    at = draw(st.integers(0, len(lines)))
    if lines and at < len(lines) and draw(st.booleans()):
        lines[at] = line
    else:
        lines.insert(at, line)
    return "\n".join(lines) + "\n"


def quoted_secret(message: str) -> bool:
    """Does the message quote nine characters of SECRET in a row (or more)?"""
    return any(SECRET[i:i + 9] in message for i in range(len(SECRET) - 8))


# -- cluster addresses ------------------------------------------------------------------------

ADDRESS_PARTS = ["tcp://", "ray://", "", "x", "host", "10.0.0.1", "[::1]", "[::1", "::", ":", ":::", "0", "8786",
                 "65535", "65536", "70000", "-1", "9" * 30, "é", " ", "\x00", "/path", "?q", "#f", "@", "[", "]"]


@st.composite
def addresses(draw) -> str:
    """Host and port pieces glued together in any order, or any text."""
    if draw(st.integers(0, 4)) == 0:
        return draw(st.text(max_size=20))
    return "".join(draw(st.lists(st.sampled_from(ADDRESS_PARTS), min_size=1, max_size=5)))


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
    """'ok', or 'refused' when an AbsprobError names the file (or option) ``path`` on every
    line, each line short; anything else (another exception, a message not naming the file, a
    line of more than MESSAGE_LINE characters, a hang) raises AssertionError."""
    try:
        with time_bound():
            read()
    except AbsprobError as e:
        lines = str(e).splitlines()
        assert lines and all(line.startswith(path) for line in lines), f"message does not name {path}: {str(e)[:300]}"
        assert all(len(line) <= MESSAGE_LINE for line in lines), f"a line of {max(map(len, lines))} characters"
        return "refused"
    except Hang as e:
        raise AssertionError(f"hang: {e}") from None
    return "ok"


def counted_seconds(config) -> float:
    """The learning work of a configuration at STEP_SECONDS, summed over its enumerated cells:
    an independent count of what ``cells.implied_work`` counts without making the cells."""
    from absprob.support.checks import STEP_SECONDS
    from absprob.experiments.run.cells import all_cells

    return sum(c.executions * c.episodes for c in all_cells(config)) * config.learning.horizon * STEP_SECONDS


def run_checked(config, what: str) -> str:
    """'ok' when the run passes the checks before any work, and its learning alone then fits in
    the hour (counted cell by cell); 'refused' when the checks stop it in one line naming ``what``."""
    from absprob.support.checks import LONG_SECONDS
    from absprob.experiments.run.cells import check_run
    from absprob.errors import ParameterError

    try:
        check_run(config, what)
    except ParameterError as e:
        assert str(e).startswith(what) and "\n" not in str(e) and len(str(e)) <= MESSAGE_LINE, str(e)[:300]
        return "refused"
    assert counted_seconds(config) <= LONG_SECONDS, f"{what}: a run of {counted_seconds(config) / 3600:.1f} hours passed"
    return "ok"
