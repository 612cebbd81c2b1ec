"""The SB3 bridge (absprob[sb3]): MaskablePPO learning through AbstractPolicyGuide takes only
the moves of the abstract policy's mask; PiGuidedDQN acts by the abstract policy while ψ says
so, ψ = ψ0·v^h at step h of every episode, and bad arguments are named. Tiny budgets: the
learning is not judged here (examples/sb3_minigrid.py does that)."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("sb3_contrib")

import torch  # noqa: E402
from sb3_contrib import MaskablePPO  # noqa: E402
from stable_baselines3.common.callbacks import BaseCallback  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

from absprob.envs import NavigationEnv  # noqa: E402
from absprob.envs.guidance import AbstractPolicyGuide  # noqa: E402
from absprob.envs.sb3 import PiGuidedDQN  # noqa: E402
from absprob.errors import ParameterError  # noqa: E402
from absprob.tasks.policies import AbstractPolicy  # noqa: E402

DATA = Path(__file__).resolve().parents[1] / "data"
torch.set_num_threads(1)


@pytest.fixture(scope="module")
def planned():
    """AbsProb-PI-multiple on fv2006's S1-S5, 15 iterations (a committed file)."""
    return AbstractPolicy.load(DATA / "plan-fv2006-S1-S5-15-iterations.json")


class Recorder(gym.Wrapper):
    """Records, before each step, the guide's distribution and mask, the env's own mask and the move."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        self.moves: list[tuple[np.ndarray, np.ndarray, np.ndarray, int]] = []

    def step(self, action):
        guide = self.env
        self.moves.append((guide.move_distribution(), guide.action_masks(), self.env.unwrapped.action_masks(),
                           int(action)))
        return self.env.step(action)


def guided_env(policy, min_probability=0.0, goal="T1", max_steps=100):
    return Recorder(AbstractPolicyGuide(NavigationEnv("fv2006", goal, max_steps=max_steps), policy, min_probability))


def test_maskable_ppo_learns_through_the_guide_and_takes_only_masked_moves(planned):
    env = guided_env(planned, min_probability=0.05)
    model = MaskablePPO("MlpPolicy", DummyVecEnv([lambda: env]), n_steps=64, batch_size=32, n_epochs=1, seed=0,
                        device="cpu")
    model.learn(192)
    assert len(env.moves) >= 192
    assert all(mask[move] for _, mask, _, move in env.moves)
    # the policy's mask is narrower than the env's in some visited state, so the check could fail
    assert any(mask.sum() < own.sum() for _, mask, own, _ in env.moves)


class PsiLog(BaseCallback):
    """ψ of the env at each step (what the step's draw used) and whether the episode ended."""

    def __init__(self):
        super().__init__()
        self.rows: list[tuple[float, bool, bool]] = []

    def _on_step(self) -> bool:
        self.rows.append((float(self.model.psi[0]), bool(self.model.guided[0]), bool(self.locals["dones"][0])))
        return True


def test_with_psi_one_every_move_of_the_first_episode_is_the_abstract_policy_s(planned):
    env = guided_env(planned, max_steps=50)
    model = PiGuidedDQN("MlpPolicy", DummyVecEnv([lambda: env]), psi0=1.0, v=1.0, learning_starts=10_000, seed=0,
                        device="cpu")
    log = PsiLog()
    model.learn(50, callback=log)
    assert all(guided for _, guided, _ in log.rows)
    assert all(p[move] > 0 for p, _, _, move in env.moves)
    # without the guide the warm-up's uniform moves leave the support (walls included): the check can fail
    plain = guided_env(planned, max_steps=50)
    PiGuidedDQN("MlpPolicy", DummyVecEnv([lambda: plain]), psi0=0.0, learning_starts=10_000, seed=0,
                device="cpu").learn(50)
    assert any(p[move] == 0 for p, _, _, move in plain.moves)


def test_psi_is_psi0_times_v_to_the_step_of_the_episode(planned):
    env = guided_env(planned, max_steps=7)  # episodes of at most 7 steps
    model = PiGuidedDQN("MlpPolicy", DummyVecEnv([lambda: env]), psi0=0.8, v=0.5, learning_starts=10_000, seed=3,
                        device="cpu")
    log = PsiLog()
    model.learn(40, callback=log)
    expected, h = [], 0
    for _, _, done in log.rows:
        expected.append(0.8 * 0.5**h)
        h = 0 if done else h + 1
    np.testing.assert_allclose([psi for psi, _, _ in log.rows], expected, rtol=1e-12)
    assert sum(done for _, _, done in log.rows) >= 4  # several episodes, so ψ was reset
    assert model.psi[0] == pytest.approx(expected[-1] * 0.5 if not log.rows[-1][2] else 0.8)


def test_save_and_load_keep_the_guide(planned, tmp_path):
    venv = DummyVecEnv([lambda: guided_env(planned, max_steps=7)])
    model = PiGuidedDQN("MlpPolicy", venv, psi0=0.7, v=0.6, learning_starts=10_000, seed=1, device="cpu").learn(12)
    model.save(tmp_path / "guided")
    back = PiGuidedDQN.load(tmp_path / "guided", env=venv, device="cpu")
    assert (back.psi0, back.v) == (0.7, 0.6)
    np.testing.assert_array_equal(back.psi, model.psi)
    log = PsiLog()
    back.learn(5, callback=log, reset_num_timesteps=False)  # a loaded model resets its envs: new episodes
    assert [round(psi, 12) for psi, _, _ in log.rows[:3]] == [0.7, 0.42, 0.252]


def test_bad_arguments_are_named(planned):
    venv = DummyVecEnv([lambda: guided_env(planned)])
    for kwargs, name in (({"psi0": 1.5}, "psi0"), ({"psi0": -0.1}, "psi0"), ({"v": 2.0}, "v ="), ({"v": "x"}, "v =")):
        with pytest.raises(ParameterError, match=name):
            PiGuidedDQN("MlpPolicy", venv, device="cpu", **kwargs)
    with pytest.raises(ParameterError, match="move_distribution"):
        PiGuidedDQN("MlpPolicy", DummyVecEnv([lambda: NavigationEnv("fv2006", "T1")]), device="cpu")


def _example():
    import importlib.util
    import sys

    path = Path(__file__).resolve().parents[2] / "examples" / "sb3_minigrid.py"
    spec = importlib.util.spec_from_file_location("sb3_minigrid", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("method", ["DQN π-guided", "MaskablePPO abstract mask"])
def test_the_example_s_run_evaluates_on_schedule_and_trains_on_its_layouts(planned, method):
    pytest.importorskip("minigrid")
    example = _example()
    config = example.Config(steps=256, eval_every=128, seeds=(0,), eval_layouts=(80, 81), train_layouts=(3, 7),
                            ppo_envs=1, ppo={"n_steps": 64, "batch_size": 32, "n_epochs": 1},
                            dqn={"learning_starts": 64, "buffer_size": 256})
    made = example.make_envs("MiniGrid-MultiRoom-N2-S4-v0", 1)
    points = example.run("MiniGrid-MultiRoom-N2-S4-v0", method, 0, planned, config, made)
    assert [p["step"] for p in points] == [0, 128, 256]
    assert all(p["success"] in (0.0, 0.5, 1.0) for p in points)  # one episode on each of the 2 layouts
    assert points[0]["training_episodes"] == 0 and sum(p["training_episodes"] for p in points) > 0
    trained, evaluated = made
    assert trained[0].layout.seed in (3, 7) and evaluated.layout.seed in (80, 81)
