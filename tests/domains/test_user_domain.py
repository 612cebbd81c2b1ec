"""A domain class defined in a file outside the package, registered through the public seam,
works wherever the shipped ones do: plan, save, load, learn, an experiment, the Gymnasium env,
and a fresh process (what an experiment's worker is) that imports it again from its file."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import absprob  # noqa: F401  (registers the ids)
from absprob.domains import domain_record, domain_source, registered_domains
from absprob.envs import AbstractStateObservation, PolicyGuidedQAgent, run_episode
from absprob.errors import ParameterError, PolicyFileError
from absprob.experiments.run.config import (
    KnowledgeConfig, ReproductionConfig, SizesConfig, SourceCountConfig, TransferConfig, parse_config,
)
from absprob.experiments.report.document import write_report
from absprob.experiments.run.runner import reproduce
from absprob.learning import LearningConfig, run_learning
from absprob.planning import AbsProbPIConfig, absprob_pi, evaluate
from absprob.tasks.policies import AbstractPolicy
from absprob.tasks.compiled import Task, compile_task

SRC = str(Path(absprob.__file__).resolve().parents[1])

# A line of stations s0..s{n-1}; the problem reference "line<n>" is built in code (no file).
# At a station the train either heads toward the goal ("ahead") or away; moves succeed w.p. 0.8.
MODULE = '''
from absprob.domains import DomainRecord, GroundModel, register_domain
from absprob.relational import ActionsDeclared, Atom, DomainClass, Precondition

SHUTTLE = DomainClass("shuttle", ("ahead", "behind", "arrived"), ("go", "back"), ("up", "down"),
                      background=(ActionsDeclared(("go", "back")), Precondition.parse("go(X) <- ahead(X)"),
                                  Precondition.parse("back(X) <- behind(X)")),
                      arities=(1, 1, 1))


class Line:
    def __init__(self, n):
        self.name, self.n = f"line{n}", n


def load(ref):
    if not (ref.startswith("line") and ref[4:].isdigit() and int(ref[4:]) >= 2):
        raise ValueError(f"not a line: {ref}")
    return Line(int(ref[4:]))


def goals(line):
    return tuple(f"s{i}" for i in range(line.n))


def model(line, goal):
    g = int(goal[1:])
    states, actions, outcomes = [], [], []
    for i in range(line.n):
        if i == g:
            states.append(frozenset({Atom("arrived", (f"s{i}",))}))
            actions.append(())
            outcomes.append(((), ()))
            continue
        atoms, acts, moves = set(), [], [(), ()]
        for m, j in ((0, i + 1), (1, i - 1)):  # up, down
            if 0 <= j < line.n:
                kind = "ahead" if abs(j - g) < abs(i - g) else "behind"
                atoms.add(Atom(kind, (f"s{j}",)))
                acts.append((Atom("go" if kind == "ahead" else "back", (f"s{j}",)), m))
                moves[m] = ((j, 0.8), (i, 0.2))
        states.append(frozenset(atoms))
        actions.append(tuple(acts))
        outcomes.append(tuple(moves))
    return GroundModel(SHUTTLE, f"{line.name}:{goal}", tuple(range(line.n)), tuple(states), tuple(actions),
                       tuple(outcomes), (g,))


RECORD = register_domain(DomainRecord("shuttle", SHUTTLE, load, goals, model,
                                      draw=lambda line: "-".join(f"s{i}" for i in range(line.n))))
'''


@pytest.fixture(scope="module")
def shuttle(tmp_path_factory):
    path = tmp_path_factory.mktemp("user") / "shuttle_domain.py"
    path.write_text(MODULE)
    spec = importlib.util.spec_from_file_location("shuttle_domain", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["shuttle_domain"] = module
    spec.loader.exec_module(module)
    yield module
    del sys.modules["shuttle_domain"]


def test_registered_with_the_file_it_came_from(shuttle):
    assert "shuttle" in registered_domains() and domain_record("shuttle") is shuttle.RECORD
    assert domain_source("shuttle") == ("shuttle", str(Path(shuttle.__file__)))
    assert domain_source("navigation") == ("navigation", None)


def test_plan_save_load_and_learn(shuttle, tmp_path):
    task = compile_task(Task("line4", "s3", gamma=0.9, domain_class="shuttle"))
    assert task.name == "line4:s3" and task.n_states == 4
    result = absprob_pi(task, AbsProbPIConfig(max_iterations=20))
    # always "go": from s_i the goal s3 is 3 - i successes away, each taking 1/0.8 steps on
    # average: W = Σ_i b0_i E[γ^T_i] (eq. 3, R = 1 on arrival) with E[γ^T_i] = (0.8γ/(1 - 0.2γ))^(3-i),
    # T_i the steps taken from s_i (a sum of geometric waits), b0 uniform over s0..s2
    step = 0.8 * 0.9 / (1 - 0.2 * 0.9)
    go = np.zeros((len(task.registry), 2))
    go[:, 0] = 1.0
    by_hand = sum(step ** k for k in (3, 2, 1)) / 3
    assert evaluate(task, go).W == pytest.approx(by_hand, rel=1e-12)
    assert result.objective == pytest.approx(evaluate(task, result.policy.to_matrix(task.registry)).W)
    assert result.objective > 0.97 * by_hand  # ε-greedy keeps 5 % on "back"
    result.policy.save(tmp_path / "shuttle.json")
    loaded = AbstractPolicy.load(tmp_path / "shuttle.json")
    assert loaded == result.policy and loaded.domain_class is shuttle.SHUTTLE
    target = compile_task(Task("line9", "s0", gamma=0.9, domain_class="shuttle"))  # longer, goal at the other end
    config = LearningConfig(episodes=30, gamma=0.9)
    reused = run_learning(target, [loaded], config, executions=8, seed=3)
    scratch = run_learning(target, None, config, executions=8, seed=3)
    assert reused.gains.mean() > scratch.gains.mean()


def test_unknown_goal_and_unknown_class_are_one_line_errors(shuttle, tmp_path):
    with pytest.raises(ParameterError, match=r"unknown goal 's9' on map line4; its goals are s0, s1, s2, s3"):
        compile_task(Task("line4", "s9", domain_class="shuttle"))
    with pytest.raises(ParameterError, match=r"^domain class 'shuttle' cannot read the problem loop4: not a line: loop4$"):
        compile_task(Task("loop4", "s0", domain_class="shuttle"))
    data = compile_task(Task("line3", "s0", domain_class="shuttle")).registry
    policy = AbstractPolicy.from_matrix(data, np.full((len(data), 2), 0.5))
    text = json.dumps({**policy.to_dict(), "domain_class": "tram"})
    (tmp_path / "tram.json").write_text(text)
    with pytest.raises(PolicyFileError) as e:
        AbstractPolicy.load(tmp_path / "tram.json")
    assert "\n" not in str(e.value)
    assert "unknown domain class 'tram' (registered: navigation, terrain" in str(e.value) and "shuttle" in str(e.value)


def test_a_small_experiment(shuttle, tmp_path):
    config = ReproductionConfig(
        scale="quick", domain="shuttle", experiments=("10",), block=3, seed=5,
        learning=LearningConfig(episodes=20),
        knowledge=KnowledgeConfig(map="line5", sources=("s0", "s4"), orderings=1, deltas=(0.0,), max_iterations=10),
        fig10=TransferConfig(map="line7", targets=("s6",), n=2, executions=3, methods=("generalized", "L0", "no_transfer")),
        fig11=SourceCountConfig(map="line7", target="s6", n_values=(2,), methods=("generalized", "L0")),
        fig12=TransferConfig(map="line7", targets=("s6",), n=2, methods=("generalized",)),
        sizes=SizesConfig(n=2),
    )
    run = reproduce(config, tmp_path / "run", jobs=1, progress=False)
    assert sorted(c.method for c in run.results) == ["L0", "generalized", "no_transfer"]
    assert all(r.final.shape == (3,) and np.all((r.final >= 0) & (r.final <= 1)) for r in run.results.values())
    again = reproduce(config, tmp_path / "run", jobs=1, progress=False)  # keyed with the domain: all reused
    assert again.reused == 3 and again.computed == 0
    saved = (tmp_path / "run" / "config.toml").read_text()
    assert 'domain = "shuttle"' in saved
    assert parse_config(saved).domain == "shuttle"
    write_report(run, tmp_path / "run")
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    # one target, one cell per method: the report's c_K is the mean of the cell's executions
    assert summary["fig10"]["no_transfer"]["mean"] == pytest.approx(
        np.mean([r.final for c, r in run.results.items() if c.method == "no_transfer"]))
    assert "fig8_map" not in (tmp_path / "run" / "REPORT.md").read_text()  # no picture of a navigation map


def test_the_gymnasium_env(shuttle):
    env = gym.make("absprob/Domain-v0", domain="shuttle", map="line6", goal="s2", render_mode="ansi")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any gymnasium checker warning fails the test
        check_env(env.unwrapped)
    obs, info = env.reset(options={"state": 5})
    assert obs == 5 and info["abstract_state"] == "ahead(X0)" and info["label"] == "5"
    assert info["action_mask"].tolist() == [0, 1]  # s5 is the last station: only down
    assert env.render().startswith("s0-s1-s2-s3-s4-s5\nstate 5: ahead(s4)")
    for _ in range(50):  # "down" only: the goal s2 is reached
        obs, reward, terminated, truncated, _ = env.step(1)
        if terminated:
            break
    assert terminated and obs == 2 and reward == 1.0


def test_the_wrapper_and_the_agent_on_the_env(shuttle):
    env = gym.make("absprob/Domain-v0", domain="shuttle", map="line6", goal="s2", max_steps=60)
    task = env.unwrapped.task
    wrapped = AbstractStateObservation(env)
    sid, info = wrapped.reset(seed=1)
    assert sid == task.sigma[info["state"]] and wrapped.observation_space.n == len(task.registry)
    go = np.zeros((len(task.registry), 2))
    go[:, 0] = 1.0  # always toward the goal
    agent = PolicyGuidedQAgent(task, [AbstractPolicy.from_matrix(task.registry, go)], seed=2)
    gains = [run_episode(env, agent, seed=k) for k in range(5)]
    assert agent.U.sum() == 5 and all(0 < g <= 1 for g in gains)  # (seeded) each of these episodes reaches the goal


def test_a_fresh_process_imports_the_class_from_its_file(shuttle):
    # what a worker of reproduce(jobs > 1) does with the domain it is handed
    code = ("import sys; from absprob.domains import require_domain; from absprob.tasks import Task, compile_task\n"
            f"record = require_domain({domain_source('shuttle')!r})\n"
            "print(record.name, compile_task(Task('line5', 's1', domain_class='shuttle')).n_states)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                         env={"PYTHONPATH": SRC, "PATH": "/usr/bin:/bin"})
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "shuttle 5"
