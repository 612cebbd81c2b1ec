"""The policy picture explains its colours: a legend of the cell kinds, the goals and the
frames of --mark-unseen."""

from __future__ import annotations

import numpy as np

from absprob.support import files
from absprob.domains.navigation import load_map
from absprob.domains.navigation.pictures import policy_png
from absprob.planning.evaluation import move_probabilities
from absprob.tasks.policies import AbstractPolicy
from absprob.tasks.compiled import Task, compile_task


def test_policy_png_has_a_legend_of_kinds_goals_and_unseen_frames(monkeypatch, tmp_path):
    saved = []
    monkeypatch.setattr(files, "save_figure", lambda fig, path, **_: saved.append(fig))
    task = compile_task(Task("fv2006", "T1"))
    policy = AbstractPolicy(task.domain_class, {}, False)  # sees nothing: every state acts uniformly
    P = move_probabilities(task, policy.entry_probabilities(task))
    unseen = ~task.terminal
    policy_png(task, load_map("fv2006"), P, tmp_path / "p.png", unseen=unseen)
    policy_png(task, load_map("fv2006"), P, tmp_path / "p.png")
    with_frames, without = ([t.get_text() for t in fig.axes[0].get_legend().get_texts()] for fig in saved)
    assert with_frames == ["wall", "room", "corridor", "door", "T1: the task's goal (red)",
                           "other goals of the map (names in navy)",
                           f"abstract state the policy never saw ({int(np.count_nonzero(unseen))} cells)"]
    assert without == with_frames[:-1]
