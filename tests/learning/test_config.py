import pytest

from absprob.errors import ParameterError
from absprob.learning import LearningConfig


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
