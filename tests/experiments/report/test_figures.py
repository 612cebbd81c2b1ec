"""The figures explain themselves: one colour and line style per method, captions that say
what the bands and bars are, maps with labelled goals."""

from __future__ import annotations

import numpy as np

from absprob.domains.navigation.map_figure import map_figure
from absprob.experiments.report.figures import (
    STYLES, curves_figure, sizes_figure, source_count_figure, source_count_targets_figure, styles,
)


def test_every_method_has_its_own_colour_and_line_style():
    methods = ["generalized", "no_transfer", "L0", "L25", "L50", "L100", "LG", "L75"]
    chosen = styles(methods)
    assert len({c for c, _ in chosen.values()}) == len(methods)
    assert len({str(s) for _, s in chosen.values()}) == len(methods)
    assert chosen["L0"] == STYLES["L0"] and chosen["L0"][0] != chosen["no_transfer"][0]


def test_figures_are_written(tmp_path):
    k = np.linspace(0.0, 0.3, 50)
    bands = {m: (k, k - 0.05, k + 0.05) for m in ("generalized", "no_transfer", "L0")}
    png = curves_figure(tmp_path / "c.png", bands, "t", executions=20, targets=4)
    points = {"L0": (np.array([0.1, 0.2]), np.array([-0.1, 0.1]), np.array([0.2, 0.3]))}
    png11 = source_count_figure(tmp_path / "s.png", [1, 5], points, 1000, "T1", executions=20)
    sizes = sizes_figure(tmp_path / "z.png", {"L0": 1.0, "L25": 4.5}, {"L0": 1, "L25": 5}, 20,
                         per_ordering={"L0": [1, 1], "L25": [4, 5]})
    maps = map_figure(tmp_path / "m.png", "fv2006", ["S1", "T1"])
    for path in (png, png11, sizes, maps):
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def _captured(monkeypatch):
    """Keep each figure a drawing function saves (it closes it right after), without writing."""
    from absprob.support import files

    figures = []
    monkeypatch.setattr(files, "save_figure", lambda fig, path, **_: figures.append(fig))
    return figures


def test_curves_and_the_learn_curve_use_a_log_episode_axis_with_plain_labels(monkeypatch, tmp_path):
    from absprob.commands.learn import _plot

    saved = _captured(monkeypatch)
    k = np.linspace(0.0, 0.3, 2000)
    curves_figure(tmp_path / "c.png", {"L0": (k, k - 0.05, k + 0.05)}, "t")
    noise = np.random.default_rng(0).uniform(0.0, 0.01, (3, len(k)))
    _plot(str(tmp_path / "l.png"), k + noise, 0.45, "t", 3, 0.95)
    for fig in saved:
        ax = fig.axes[0]
        fig.canvas.draw()
        assert ax.get_xscale() == "log" and ax.get_xlim() == (1.0, 2000.0)
        assert [t.get_text() for t in ax.get_xticklabels()] == ["1", "10", "100", "1,000", "2,000"]
        assert ax.get_xlabel() == "episode k (log scale)"


def test_fig11_draws_markers_only_and_says_why_n_1_differs(monkeypatch, tmp_path):
    saved = _captured(monkeypatch)
    mean = np.array([0.30, 0.33, 0.36])
    points = {m: (mean + d, mean + d - 0.01, mean + d + 0.01) for m, d in (("generalized", 0.0), ("L25", -0.01))}
    source_count_figure(tmp_path / "s.png", [1, 5, 20], points, 1000, "T1", executions=20, same=[1])
    source_count_figure(tmp_path / "s.png", [1, 5, 20], points, 1000, "T1", executions=20)
    (fig, _), (plain, _) = [(f, f.axes[0]) for f in saved]
    ax = fig.axes[0]
    data = [line for line in ax.lines if line.get_marker() not in ("_", "|")]  # not the error bars' caps
    assert len(data) == 2 and all(line.get_linestyle() == "None" for line in data)
    assert {line.get_marker() for line in data} == {"o", "s"}
    assert [t.get_text() for t in ax.get_xticklabels()] == ["1", "5", "20"]
    caption = " ".join(t.get_text() for t in fig.texts)
    assert "At n = 1 every method reuses the very same policy" in caption and "independent learning runs" in caption
    assert "At n = " not in " ".join(t.get_text() for t in plain.texts)


def test_fig11_on_many_targets_draws_each_target_thin_and_their_mean_with_its_band(monkeypatch, tmp_path):
    saved = _captured(monkeypatch)
    ns = [1, 2, 5, 20]
    per_target = {t: np.array([0.3, 0.32, 0.35, 0.3]) + 0.01 * i for i, t in enumerate(("T1", "T2", "T3"))}
    mean = np.mean(list(per_target.values()), axis=0)
    curves = {m: (per_target, mean, mean - 0.02, mean + 0.02) for m in ("generalized", "L25")}
    source_count_targets_figure(tmp_path / "e.png", ns, curves, 1000, "Experiment every", "the crossed bootstrap",
                                executions=100, same=[1])
    (fig,) = saved
    assert len(fig.axes) == 2 and [ax.get_title() for ax in fig.axes] == ["Generalized policy", "L25"]
    thin, thick = fig.axes[0].lines[:3], fig.axes[0].lines[3]
    assert all(line.get_linewidth() < thick.get_linewidth() for line in thin)
    np.testing.assert_allclose(thick.get_ydata(), mean)
    assert list(thick.get_xdata()) == ns and len(fig.axes[0].collections) == 1  # the band
    caption = " ".join(t.get_text() for t in fig.texts)
    assert "Thin lines: each target's mean c_1000" in caption and "the mean over the 3 targets" in caption
    assert "the crossed bootstrap" in caption and "At n = 1 every method reuses the very same policy" in caption


def test_library_sizes_have_whole_number_ticks(monkeypatch, tmp_path):
    saved = _captured(monkeypatch)
    sizes_figure(tmp_path / "z.png", {"L0": 1.0, "L25": 4.25, "L50": 10.25, "L100": 20.0},
                 {"L0": 1, "L25": 5, "L50": 11, "L100": 20}, 20,
                 per_ordering={"L0": [1, 1], "L25": [4, 5], "L50": [9, 11], "L100": [20, 20]})
    ticks = saved[0].axes[0].get_yticks()
    assert len(ticks) >= 3 and all(float(t).is_integer() for t in ticks)


def test_sensitivity_runs_are_labelled_by_name(monkeypatch, tmp_path):
    from absprob.experiments.report.figures import sensitivity_figure

    saved = _captured(monkeypatch)
    panels = {"Fig. 10": {"L0": {"base": (0.3, 0.29, 0.31), "v1": (0.2, 0.19, 0.21)}}}
    sensitivity_figure(tmp_path / "x.png", panels, ["base", "v1"], 2000,
                       names={"base": "baseline", "v1": "v1: learning.ties=first"})
    ax = saved[0].axes[0]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["baseline", "v1: learning.ties=first"]
