"""A tiny reproduction configuration shared by the experiment tests (seconds to run)."""

from __future__ import annotations

from collections import deque
from pathlib import Path

import pytest

from absprob.experiments.run.config import (
    EvaluationConfig, KnowledgeConfig, ReproductionConfig, SizesConfig, SourceCountConfig, TransferConfig,
)
from absprob.learning import LearningConfig


def tiny_config(**changes) -> ReproductionConfig:
    config = ReproductionConfig(
        scale="quick", block=3, seed=7,
        learning=LearningConfig(episodes=40),
        knowledge=KnowledgeConfig(sources=("S1", "S2", "S3"), orderings=2, max_iterations=10),
        fig10=TransferConfig(targets=("T1", "T2"), n=3, executions=6),
        fig11=SourceCountConfig(n_values=(1, 2, 3), executions=6, episodes=30),
        fig12=TransferConfig(map="newdomain", targets=("T1",), n=3, executions=6,
                             methods=("generalized", "L25", "no_transfer")),
        sizes=SizesConfig(n=3),
        evaluation=EvaluationConfig(resamples=100),  # rliable's bootstrap costs seconds per method at 2000
    )
    return config.replace(**changes) if changes else config


@pytest.fixture
def tiny() -> ReproductionConfig:
    return tiny_config()


def files_holding(folder: Path, text: str) -> list[str]:
    """The files under ``folder`` whose bytes hold ``text`` (binary ones too: a stored cell's
    header is JSON inside its .npz), relative to it."""
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file() and text.encode() in p.read_bytes())


def reachable(navmap, start) -> set:
    """The cells of ``navmap`` reachable from ``start`` (breadth first over its neighbours)."""
    seen, todo = {start}, deque([start])
    while todo:
        for _, cell in navmap.neighbours(todo.popleft()):
            if cell not in seen:
                seen.add(cell)
                todo.append(cell)
    return seen
