import re

import pytest

from absprob.errors import ParameterError
from absprob.learning import LearningConfig
from absprob.support.checks import VALUE_LIMITS


def test_paper_defaults():
    c = LearningConfig()
    assert (c.episodes, c.horizon, c.mu, c.gamma, c.epsilon) == (2000, 100, 0.05, 0.95, 0.05)
    assert (c.psi0, c.v, c.tau0, c.delta_tau) == (1.0, 0.95, 0.0, 0.005)


@pytest.mark.parametrize(
    "field, value",
    [("mu", 1.5), ("mu", -0.1), ("epsilon", 2.0), ("psi0", -1.0), ("v", 1.01), ("gamma", 0.0), ("gamma", 1.0),
     ("delta_tau", -0.5), ("mu", float("nan"))],
)
def test_out_of_range_names_field_and_value(field, value):
    with pytest.raises(ParameterError, match=rf"{field} = {value!r}"):
        LearningConfig(**{field: value})


@pytest.mark.parametrize("field, value", [("episodes", 0), ("horizon", -3), ("episodes", 2.5), ("horizon", True)])
def test_counts_must_be_positive_integers(field, value):
    with pytest.raises(ParameterError, match=rf"{field} = {value!r}"):
        LearningConfig(**{field: value})


def test_replace_validates_and_rejects_unknown_fields():
    assert LearningConfig().replace(mu=0.1).mu == 0.1
    with pytest.raises(ParameterError, match="mu = 3"):
        LearningConfig().replace(mu=3)
    with pytest.raises(ParameterError, match="unknown learning parameter.*alpha"):
        LearningConfig().replace(alpha=0.1)


def test_frozen():
    with pytest.raises(AttributeError):
        LearningConfig().mu = 0.2  # type: ignore[misc]


def test_switch_defaults_are_todays_behaviour():
    c = LearningConfig()
    assert (c.ties, c.reuse_score, c.q_init) == ("random", "discounted", 0.0)


@pytest.mark.parametrize(
    "field, value, message",
    [("ties", "last", "ties = 'last' is not one of 'random', 'first'"),
     ("ties", 1, "ties = 1 is not one of 'random', 'first'"),
     ("reuse_score", "mean", "reuse_score = 'mean' is not one of 'discounted', 'average', 'undiscounted'"),
     ("reuse_score", None, "reuse_score = None is not one of"),
     ("q_init", float("inf"), "q_init = inf must be a finite number"),
     ("q_init", float("nan"), "q_init = nan must be a finite number"),
     ("q_init", "0", "q_init = '0' must be a number"),
     ("tau0", float("-inf"), "tau0 = -inf"), ("delta_tau", float("inf"), "delta_tau = inf"),
     ("tau0", "1", "tau0 = '1' must be a number"), ("psi0", 1.5, "psi0 = 1.5 is out of range"),
     ("v", -0.1, "v = -0.1 is out of range"), ("epsilon", None, "epsilon = None must be a number")],
)
def test_every_field_is_checked_by_name(field, value, message):
    with pytest.raises(ParameterError, match=re.escape(message)):
        LearningConfig(**{field: value})


def test_to_dict_carries_the_switches():
    c = LearningConfig(ties="first", reuse_score="average", q_init=-0.5)
    d = c.to_dict()
    assert (d["ties"], d["reuse_score"], d["q_init"]) == ("first", "average", -0.5)
    assert LearningConfig(**d) == c


def test_experiments_toml_carries_the_switches():
    from absprob.experiments.run.config import config_toml, parse_config, scale_config

    config = scale_config("quick")
    config = config.replace(learning=config.learning.replace(ties="first", reuse_score="undiscounted", q_init=0.25))
    again = parse_config(config_toml(config))
    assert again == config
    assert (again.learning.ties, again.learning.reuse_score, again.learning.q_init) == ("first", "undiscounted", 0.25)
    loaded = parse_config('scale = "quick"\n[learning]\nties = "first"\nq_init = 1\n')
    assert (loaded.learning.ties, loaded.learning.reuse_score, loaded.learning.q_init) == ("first", "discounted", 1.0)
    assert parse_config('scale = "quick"\n').learning.ties == "random"


@pytest.mark.parametrize(
    "toml, message",
    [('[learning]\nmu = 0.1\nties = "last"\n',
      "a.toml:3: learning: ties = 'last' is not one of 'random', 'first'"),
     ('[learning]\nreuse_score = "mean"\n',
      "a.toml:2: learning: reuse_score = 'mean' is not one of 'discounted', 'average', 'undiscounted'"),
     ("[learning]\nties = 0\n", "a.toml:2: learning.ties must be a string, got an integer 0"),
     ('[learning]\nq_init = inf\n', "a.toml:2: learning: q_init = inf must be a finite number")],
)
def test_experiments_toml_refuses_a_bad_switch_naming_the_key(toml, message):
    from absprob.errors import ConfigError
    from absprob.experiments.run.config import parse_config

    with pytest.raises(ConfigError) as info:
        parse_config(toml, "a.toml")
    assert str(info.value) == message


@pytest.mark.parametrize("name, value, interval", [
    ("tau0", -1.0, "[0.0, 1000000.0]"), ("q_init", 1e308, "[-1000000.0, 1000000.0]"),
    ("count_bonus", 1e308, "[0.0, 1000000.0]"), ("delta_tau", 2e6, "[0.0, 1000000.0]"),
])
def test_the_learning_values_that_are_no_probability_have_a_range(name, value, interval):
    with pytest.raises(ParameterError, match=rf"^{name} = .* is out of range: it must lie in {re.escape(interval)}$"):
        LearningConfig(**{name: value})
    LearningConfig(**{name: VALUE_LIMITS[name][1]})  # the bound itself is allowed


def test_a_count_bonus_whose_starting_q_passes_the_bound_is_refused_by_name():
    from absprob.experiments.run.config import BaselinesConfig, ReproductionConfig

    with pytest.raises(ParameterError, match=r"baselines.count_beta = 100000.0 is too large for learning.gamma = 0.95"):
        ReproductionConfig(baselines=BaselinesConfig(count_beta=1e5))
