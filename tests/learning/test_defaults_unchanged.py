"""At the defaults of the learning switches (ties, reuse_score, q_init) the results are bit for
bit the numbers recorded with every switch as the paper has it."""

import hashlib

import numpy as np
import pytest

from absprob.learning import LearningConfig, run_learning
from absprob.planning.absprob_pi import absprob_pi, absprob_pi_multiple
from absprob.tasks.compiled import Task, compile_task

# Obtained at the defaults (every switch as the paper has it), by running
#   target = compile_task(Task("fv2006", "T1")); sources = S1, S2, S3 of fv2006
#   generalized = absprob_pi_multiple(sources).policy; library = [absprob_pi(t).policy for t in sources]
#   r = run_learning(target, policies, LearningConfig(episodes=30), executions=2, seed=7, record=("W",))
# and printing repr(r.gains.sum()), r.steps.sum(), bincount(r.chosen), repr(r.Q.sum()) and the
# sha256 of the bytes of gains, steps, reached, chosen, Q, W, U, W_trace in that order.
EXPECTED = {
    "none": (1.5567976564868609, 5685, [60], 0.29866962578125,
             "6cad6d6332250a297e5316c0839e363df3e4b074a27b330835b536b88970e621"),
    "generalized": (3.905464541870748, 5115, [28, 32], 0.646207699953125,
                    "b4f8ff4bc3ba5c1b33491b1debdab0e203c8d465dcc2a020c9c6b657c4282025"),
    "library": (3.824098207210059, 5179, [20, 15, 10, 15], 0.6106643860705079,
                "9102fd80e0afbb479ebcf6a8773d6128743d3899c1af14a7383d1d0f776bb4d8"),
}


@pytest.fixture(scope="module")
def knowledge():
    target = compile_task(Task("fv2006", "T1"))
    sources = [compile_task(Task("fv2006", f"S{i}")) for i in (1, 2, 3)]
    return target, {
        "none": None,
        "generalized": [absprob_pi_multiple(sources).policy],
        "library": [absprob_pi(t).policy for t in sources],
    }


@pytest.mark.parametrize("name", sorted(EXPECTED))
@pytest.mark.parametrize("config", [LearningConfig(episodes=30),
                                    LearningConfig(episodes=30, ties="random", reuse_score="discounted", q_init=0.0)])
def test_defaults_give_the_results_of_the_code_before_the_switches(knowledge, name, config):
    target, policies = knowledge
    r = run_learning(target, policies[name], config, executions=2, seed=7, record=("W",))
    digest = hashlib.sha256()
    for a in (r.gains, r.steps, r.reached, r.chosen, r.Q, r.W, r.U, r.W_trace):
        digest.update(np.ascontiguousarray(a).tobytes())
    got = (float(r.gains.sum()), int(r.steps.sum()), np.bincount(r.chosen.ravel()).tolist(), float(r.Q.sum()),
           digest.hexdigest())
    assert got == EXPECTED[name]
