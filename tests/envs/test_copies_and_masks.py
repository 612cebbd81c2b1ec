"""Every registered environment pickles and deep-copies into an env that steps the same, and
action_masks() (MaskablePPO's hook) says which moves the compiled task allows."""

from __future__ import annotations

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

import absprob  # noqa: F401  (registers the ids)
from absprob.envs import AbstractStateObservation
from absprob.registration import ENV_IDS


def _same(a, b) -> None:
    obs_a, *rest_a, info_a = a
    obs_b, *rest_b, info_b = b
    assert obs_a == obs_b and rest_a == rest_b
    assert info_a.keys() == info_b.keys()
    for key in info_a:
        np.testing.assert_array_equal(info_a[key], info_b[key])


@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_pickle_and_deepcopy_step_like_the_original(env_id):
    env = gym.make(env_id)
    env.reset(seed=5)
    for a in (0, 1, 2):
        env.step(a)
    original = env.unwrapped
    copies = [pickle.loads(pickle.dumps(original)), copy.deepcopy(original)]
    for c in copies:
        assert c is not original and type(c) is type(original)
        assert c.s == original.s and c.steps == original.steps
        assert c.task.registry is not original.task.registry and len(c.task.registry) == len(original.task.registry)
        np.testing.assert_array_equal(c.task.registry.action_mask(), original.task.registry.action_mask())
    moves = np.random.default_rng(1).integers(0, original.action_space.n, size=60)
    for k, a in enumerate(moves):
        results = [e.step(int(a)) for e in (original, *copies)]
        for r in results[1:]:
            _same(results[0], r)
        if results[0][2] or results[0][3]:
            results = [e.reset(seed=k) for e in (original, *copies)]
            for r in results[1:]:
                _same(results[0], r)
    # the copies' registries still take new states under their own, re-created lock
    for c in copies:
        state = c.task.registry.state(0)
        assert c.task.registry.add(state, c.task.registry.actions(0)) == 0


@pytest.mark.parametrize("env_id", sorted(ENV_IDS))
def test_wrapped_envs_pickle_and_deepcopy(env_id):
    for env in (gym.make(env_id), AbstractStateObservation(gym.make(env_id))):
        env.reset(seed=2)
        clone, twin = pickle.loads(pickle.dumps(env)), copy.deepcopy(env)
        for a in (1, 2, 3, 0):
            first = env.step(a)
            _same(first, clone.step(a))
            _same(first, twin.step(a))


def test_action_masks_are_the_available_moves_of_every_state():
    env = gym.make("absprob/FV2006-v0")
    u = env.unwrapped
    start = u.task.labels.index((13, 6))
    _, info = env.reset(options={"state": start})
    mask = u.action_masks()
    assert mask.dtype == np.bool_ and mask.shape == (4,)
    assert mask.tolist() == [True, False, True, True]  # E from (13, 6) runs into a wall
    assert env.get_wrapper_attr("action_masks")().tolist() == mask.tolist()  # how MaskablePPO reaches it
    for s in range(u.task.n_states):
        u.s = s
        mask = u.action_masks()
        np.testing.assert_array_equal(mask, u._info()["action_mask"].astype(bool))
        assert mask.any()
        for a in range(4):
            stays = u.P[s][a] == [(1.0, s, 0.0, bool(u.task.terminal[s]))]
            if not u.task.terminal[s]:
                assert stays == (not mask[a])  # a masked move is exactly a move that cannot leave the cell
    mask[:] = False
    assert u.action_masks().any()  # a copy: changing it changes nothing


def test_terrain_moves_are_all_available():
    env = gym.make("absprob/Terrain-v0")
    env.reset(seed=0)
    u = env.unwrapped
    for s in range(u.task.n_states):
        u.s = s
        assert u.action_masks().tolist() == [True] * 4
