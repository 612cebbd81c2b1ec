"""PolicyGuidedQAgent in a plain env.step loop learns like the kernels, in distribution.

The agent draws its own random numbers (and the environment draws s0 and the outcomes), so
no trajectory matches the kernels'; what must match is the distribution of the learning
curve. The check: on terrain task 4 (moves succeed with 0.9) with the library {π1, π2} of
the tutorial, per-execution cumulative averages c_1, c_5 and c_20 of 150 agent executions
against 600 kernel executions, Welch's test at each k, none below 0.001 (Bonferroni over
the three at family level 0.003). The bound is meaningful: at the same sizes the kernels'
c_20 with the library and without transfer differ with p < 1e-6, so a wrong π-guidance or
PRQ choice in the agent would be caught. The same check runs with the learning switches
(ties="first", reuse_score="average", q_init=0.1) and with each selector beside the softmax.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from scipy import stats

import absprob  # noqa: F401  (registers the ids)
from absprob.envs import AbstractStateObservation, PolicyGuidedQAgent, run_episode
from absprob.errors import ParameterError
from absprob.experiments.stats.statistics import cumulative_average
from absprob.learning import LearningConfig, run_learning
from absprob.planning.absprob_pi import absprob_pi
from absprob.tasks.compiled import Task, compile_task

CONFIG = LearningConfig(episodes=20, horizon=30)
CHECKPOINTS = (1, 5, 20)


@pytest.fixture(scope="module")
def library():
    sources = [compile_task(Task(f"task{i}", "goal", domain_class="terrain")) for i in (1, 2)]
    return [absprob_pi(t).policy for t in sources]


def _agent_curves(env, policies, executions: int, config: LearningConfig) -> np.ndarray:
    gains = np.zeros((executions, config.episodes))
    for i in range(executions):
        agent = PolicyGuidedQAgent(env.unwrapped.task, policies, config, seed=1000 + i)
        env.reset(seed=i)
        gains[i] = [run_episode(env, agent) for _ in range(config.episodes)]
    return cumulative_average(gains)


@pytest.mark.parametrize("config", [CONFIG, CONFIG.replace(ties="first", reuse_score="average", q_init=0.1),
                                    CONFIG.replace(selector="ucb"), CONFIG.replace(selector="thompson")],
                         ids=["defaults", "switches", "ucb", "thompson"])
def test_agent_learning_curve_matches_the_kernels_in_distribution(library, config):
    env = gym.make("absprob/Terrain-v0", map="task4", success=0.9, max_steps=config.horizon)
    task = env.unwrapped.task
    agent = _agent_curves(env, library, 150, config)
    kernel = cumulative_average(run_learning(task, library, config, executions=600, seed=7).gains)
    for k in CHECKPOINTS:
        p = stats.ttest_ind(agent[:, k - 1], kernel[:, k - 1], equal_var=False).pvalue
        assert p > 1e-3, f"c_{k}: agent {agent[:, k - 1].mean():.4f} vs kernels {kernel[:, k - 1].mean():.4f}, p = {p:.2g}"
    alone = cumulative_average(run_learning(task, None, config, executions=150, seed=8).gains)
    assert stats.ttest_ind(alone[:, -1], kernel[:, -1], equal_var=False).pvalue < 1e-6


def test_agent_without_policies_is_q_learning_and_keeps_prq_state(library):
    env = gym.make("absprob/Terrain-v0", map="task1", max_steps=30)
    agent = PolicyGuidedQAgent(env.unwrapped.task, library, CONFIG, seed=0)
    gains = [run_episode(env, agent, seed=0)] + [run_episode(env, agent) for _ in range(9)]
    assert agent.U.sum() == 10 and agent.tau == pytest.approx(10 * CONFIG.delta_tau)
    assert all(0.0 <= g <= 1.0 for g in gains) and agent.W.shape == (3,)
    plain = PolicyGuidedQAgent(env.unwrapped.task, (), CONFIG, seed=0)
    run_episode(env, plain, seed=0)
    assert plain.m == 0 and plain.U.tolist() == [1]
    with pytest.raises(ParameterError, match="end_episode called outside an episode"):
        plain.end_episode()
    with pytest.raises(ParameterError, match="gamma = 0.9 of the learning config differs"):
        PolicyGuidedQAgent(env.unwrapped.task, (), CONFIG.replace(gamma=0.9))


def test_abstract_state_observation_exposes_id_and_string():
    env = AbstractStateObservation(gym.make("absprob/Navigation-v0", map="fv2006", goal="S1"))
    obs, info = env.reset(seed=0)
    task = env.unwrapped.task
    assert obs == task.sigma[info["state"]] == info["abstract_state_id"]
    assert info["abstract_state"] == str(task.registry.state(obs))
    assert env.observation_space.contains(obs)
    obs, _, _, _, info = env.step(int(np.flatnonzero(info["action_mask"])[0]))
    assert obs == task.sigma[info["state"]] and str(task.abstract_state(info["state"])) == info["abstract_state"]
    with pytest.raises(ParameterError, match="needs an absprob environment"):
        AbstractStateObservation(gym.make("CartPole-v1"))
