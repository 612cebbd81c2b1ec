"""Policy JSON files: exact round trips and every bad input named by file, field and value."""

import json

import numpy as np
import pytest

from absprob.errors import AbsprobError, PolicyFileError
from absprob.planning.absprob_pi import AbsProbPIConfig, absprob_pi
from absprob.tasks.policies import AbstractPolicy, load_library, save_library
from absprob.relational import DomainClass
from absprob.tasks.compiled import Task, compile_task


@pytest.fixture(scope="module")
def task():
    return compile_task(Task("fv2006", "S4"))


@pytest.fixture(scope="module")
def policy(task):
    return absprob_pi(task, AbsProbPIConfig(max_iterations=7)).policy


def test_save_load_round_trip_is_exact(tmp_path, task, policy):
    path = tmp_path / "p.json"
    policy.save(path)
    back = AbstractPolicy.load(path)
    assert back == policy
    assert np.array_equal(back.to_matrix(task.registry), policy.to_matrix(task.registry))
    assert back.metadata["source_tasks"] == ["fv2006:S4"] and back.metadata["iterations"] == 7


def test_library_round_trip(tmp_path, policy):
    path = tmp_path / "lib.json"
    save_library([policy, policy], path, delta=0.5)
    assert load_library(path) == [policy, policy]
    assert load_library_single(tmp_path, policy) == [policy]


def load_library_single(tmp_path, policy):
    path = tmp_path / "single.json"
    policy.save(path)
    return load_library(path)


def write(tmp_path, data, name="bad.json"):
    path = tmp_path / name
    path.write_text(data if isinstance(data, str) else json.dumps(data))
    return path


def first_entry(policy_dict):
    key = next(iter(policy_dict["policy"]))
    return key, policy_dict["policy"][key]


def test_not_json_gives_line_and_column(tmp_path):
    path = write(tmp_path, '{"format": "absprob-policy",\n  "version": 1,,}')
    with pytest.raises(PolicyFileError, match=r"bad.json:2:16: not valid JSON"):
        AbstractPolicy.load(path)


def test_unreadable_file(tmp_path):
    with pytest.raises(PolicyFileError, match="cannot read policy file"):
        AbstractPolicy.load(tmp_path / "missing.json")


@pytest.mark.parametrize("field", ["format", "version", "domain_class", "existential", "policy"])
def test_missing_fields(tmp_path, policy, field):
    data = policy.to_dict()
    del data[field]
    with pytest.raises(PolicyFileError, match=f"missing field '{field}'"):
        AbstractPolicy.load(write(tmp_path, data))


def test_negative_probability(tmp_path, policy):
    data = policy.to_dict()
    key, probs = first_entry(data)
    alpha = next(iter(probs))
    probs[alpha] = -0.25
    with pytest.raises(PolicyFileError, match=rf"probability of '{alpha}' is -0.25, it must be >= 0"):
        AbstractPolicy.load(write(tmp_path, data))


def test_sum_not_one(tmp_path, policy):
    data = policy.to_dict()
    key, probs = first_entry(data)
    for alpha in probs:
        probs[alpha] *= 0.5
    with pytest.raises(PolicyFileError, match=r"probabilities sum to 0.5, not 1"):
        AbstractPolicy.load(write(tmp_path, data))


def test_unknown_abstract_action(tmp_path, policy):
    data = policy.to_dict()
    key, probs = first_entry(data)
    probs["flyAway"] = 0.0
    with pytest.raises(PolicyFileError, match=r"'flyAway' is not an abstract action of domain class 'navigation'"):
        AbstractPolicy.load(write(tmp_path, data))


def test_unknown_domain_class(tmp_path, policy):
    data = policy.to_dict()
    data["domain_class"] = "chess"
    with pytest.raises(PolicyFileError, match=r"field 'domain_class': unknown domain class 'chess'"):
        AbstractPolicy.load(write(tmp_path, data))


def test_policy_of_another_domain_class_on_a_task(task):
    other = AbstractPolicy(DomainClass("grid", ("at",), ("go",), ("N",)))
    with pytest.raises(AbsprobError, match=r"policy of domain class 'grid' .* cannot be applied to tasks of 'navigation'"):
        other.entry_probabilities(task)


def test_unseen_abstract_state_is_uniform(task):
    matrix = AbstractPolicy(task.domain_class).to_matrix(task.registry)
    mask = task.registry.action_mask()
    k = mask.sum(axis=1)
    rows = np.flatnonzero(k)
    assert np.allclose(matrix[rows][mask[rows]], np.repeat(1.0 / k[rows], k[rows]))


def test_non_utf8_file_is_not_json(tmp_path):
    path = tmp_path / "binary.json"
    path.write_bytes(b"\xff\xfe{}")
    for load in (AbstractPolicy.load, load_library):
        with pytest.raises(PolicyFileError, match=r"binary\.json:1:1: policy file is not UTF-8 text"):
            load(path)


def test_probability_too_large_for_a_float(tmp_path, policy):
    data = policy.to_dict()
    key, probs = first_entry(data)
    alpha = next(iter(probs))
    path = write(tmp_path, json.dumps(data).replace(json.dumps({alpha: probs[alpha]})[1:-1], f'"{alpha}": 1{"0" * 400}', 1))
    # refused when read (integer literals are bounded, files.py), before it could become inf
    with pytest.raises(PolicyFileError, match=r"bad\.json:1:\d+: an integer literal of 401 digits"):
        AbstractPolicy.load(path)


def test_policy_file_naming_constants_unknown_predicates_or_a_key_twice(tmp_path) -> None:
    import json as _json

    from absprob.domains import domain_class
    from absprob.errors import PolicyFileError
    from absprob.tasks.policies import AbstractPolicy

    base = {"format": "absprob-policy", "version": 1, "domain_class": "navigation", "existential": False,
            "abstract_actions": list(domain_class("navigation").abstract_actions), "metadata": {}}
    cases = {
        "inRom(X0) & seeEmptySpace(X1) & farGoal(X1)": "inRom is not a state predicate",
        "inRoom(r1) & seeEmptySpace(X1) & farGoal(X1)": "r1 is a constant",
    }
    for state, message in cases.items():
        path = tmp_path / "p.json"
        path.write_text(_json.dumps({**base, "policy": {state: {"goToEmptyAwayGoal": 1.0}}}))
        with pytest.raises(PolicyFileError, match=message):
            AbstractPolicy.load(path)
    path.write_text('{"format": "absprob-policy", "format": "absprob-policy"}')
    with pytest.raises(PolicyFileError, match="key 'format' appears twice"):
        AbstractPolicy.load(path)


def test_unserialisable_metadata_leaves_no_file(tmp_path) -> None:
    from absprob.domains import domain_class
    from absprob.errors import AbsprobError
    from absprob.tasks.policies import AbstractPolicy

    policy = AbstractPolicy(domain_class("navigation"), metadata={"tasks": {1, 2}})
    with pytest.raises(AbsprobError, match="metadata is not JSON data"):
        policy.save(tmp_path / "p.json")
    assert list(tmp_path.iterdir()) == []


def test_keys_checked_once_still_refuse_what_is_wrong_in_a_later_file(tmp_path, policy):
    data = policy.to_dict()
    again = AbstractPolicy.from_dict(json.loads(json.dumps(data)))  # every key now known as checked
    assert again == AbstractPolicy.from_dict(data)
    key, probs = first_entry(data)
    unavailable = next(a for a in policy.domain_class.abstract_actions if a not in probs)
    probs[unavailable] = 0.5
    with pytest.raises(PolicyFileError, match=rf"'{unavailable}' is not available there"):
        AbstractPolicy.from_dict(data)
    data = policy.to_dict()
    data["policy"]["isDoor(X0) & isDoor(X0)"] = dict(probs)
    with pytest.raises(PolicyFileError, match=r"abstract state 'isDoor\(X0\) & isDoor\(X0\)'"):
        AbstractPolicy.from_dict(data)
