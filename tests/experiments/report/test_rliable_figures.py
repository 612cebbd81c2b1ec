"""The rliable figures: written as PNG through files.save_figure, one marker or line per method
in its own colour, and a caption that says what the intervals are."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.support import files
from absprob.experiments.report.figures import STYLES
from absprob.experiments.stats.inference import Resampling
from absprob.experiments.report.rliable_figures import improvement_figure, iqm_figure, profile_figure

R = Resampling(resamples=500, seed=7)
INTERVALS = {"generalized": (0.62, 0.58, 0.66), "L0": (0.55, 0.50, 0.61), "no_transfer": (0.31, 0.28, 0.35)}


def _captured(monkeypatch):
    figures = []
    monkeypatch.setattr(files, "save_figure", lambda fig, path, **_: figures.append(fig))
    return figures


def _caption(fig) -> str:
    return " ".join(t.get_text() for t in fig.texts)


def test_figures_are_png(tmp_path):
    tau = np.linspace(0, 1, 5)
    profiles = {"generalized": (1 - tau, 0.9 - tau, 1.1 - tau)}
    paths = [iqm_figure(tmp_path / "iqm.png", INTERVALS, R, runs=100, tasks=15),
             profile_figure(tmp_path / "profile.png", profiles, tau, R, runs=100, tasks=15),
             improvement_figure(tmp_path / "poi.png", {"L0": (0.6, 0.55, 0.65)}, "generalized", R, runs=100, tasks=15)]
    for path in paths:
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_iqm_figure_draws_each_interval_in_its_methods_colour(monkeypatch, tmp_path):
    saved = _captured(monkeypatch)
    iqm_figure(tmp_path / "iqm.png", INTERVALS, R, runs=100, tasks=15)
    ax = saved[0].axes[0]
    lines = [line for line in ax.lines if line.get_marker() == "o"]  # the markers (caps are lines too)
    assert [float(line.get_xdata()[0]) for line in lines] == [0.62, 0.55, 0.31]
    assert [line.get_color() for line in lines] == [STYLES[m][0] for m in INTERVALS]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["Generalized policy", "L0", "No transfer"]
    caption = _caption(saved[0])
    assert "95 % percentile intervals of rliable's stratified bootstrap" in caption
    assert "500 resamples, seed 7) over 100 runs x 15 tasks" in caption


def test_profile_figure_draws_each_profile_against_the_thresholds(monkeypatch, tmp_path):
    saved = _captured(monkeypatch)
    tau = np.linspace(0, 1, 11)
    profiles = {m: (np.clip(v - tau, 0, 1), np.clip(v - tau - 0.05, 0, 1), np.clip(v - tau + 0.05, 0, 1))
                for m, (v, _, _) in INTERVALS.items()}
    profile_figure(tmp_path / "p.png", profiles, tau, R, runs=100, tasks=15)
    ax = saved[0].axes[0]
    assert len(ax.lines) == 3 and len(ax.collections) == 3  # a line and a band per method
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), profiles["generalized"][0])
    assert "score > τ" in ax.get_ylabel()


def test_improvement_figure_names_each_comparison(monkeypatch, tmp_path):
    saved = _captured(monkeypatch)
    improvement_figure(tmp_path / "i.png", {"L0": (0.6, 0.55, 0.65), "no_transfer": (0.9, 0.85, 0.95)},
                       "generalized", R, runs=100, tasks=15)
    ax = saved[0].axes[0]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["Generalized policy > L0", "Generalized policy > No transfer"]
    assert "resampled apart within each task" in _caption(saved[0])


def test_a_folder_in_the_way_is_not_replaced(tmp_path):
    (tmp_path / "iqm.png").mkdir()
    with pytest.raises(files.WriteError):
        iqm_figure(tmp_path / "iqm.png", INTERVALS, R, runs=100, tasks=15)
    assert (tmp_path / "iqm.png").is_dir()
