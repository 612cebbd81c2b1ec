"""Generated environment arguments, reset options and actions (tests/fuzz/inputs.py): each
call gives a result or one ParameterError of one line, never another exception."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from absprob.envs import NavigationEnv
from tests.fuzz.inputs import env_actions, env_kwargs, env_outcome, reset_options

FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def env() -> NavigationEnv:
    return NavigationEnv(map="fv2006", goal="S1")


def _is_whole(x) -> bool:
    """An integer as the env takes it: int, numpy integer or 0-d integer array, not a bool."""
    if isinstance(x, np.ndarray):
        return x.shape == () and np.issubdtype(x.dtype, np.integer)
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


@settings(max_examples=12, deadline=None)
@given(kwargs=env_kwargs())
def test_any_keyword_arguments_build_an_env_or_are_refused_in_one_line(kwargs):
    outcome = env_outcome(lambda: NavigationEnv(map="fv2006", **kwargs))
    existential = kwargs.get("existential", False)
    pixels = kwargs.get("cell_pixels", 8)
    if not isinstance(existential, (bool, np.bool_)) or not (_is_whole(pixels) and 3 <= pixels <= 1000):
        assert outcome == "refused"


@FAST
@given(options=reset_options(), actions=st.lists(env_actions(), max_size=4))
def test_any_reset_options_and_actions_step_or_are_refused_in_one_line(env, options, actions):
    if env_outcome(lambda: env.reset(seed=0, options=options)) == "refused":
        return
    for action in actions:
        outcome = env_outcome(lambda: env.step(action))
        assert outcome == ("ok" if _is_whole(action) and 0 <= action <= 3 else "refused")
