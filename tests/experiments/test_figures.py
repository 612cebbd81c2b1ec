"""The figures explain themselves: one colour and line style per method, captions that say
what the bands and bars are, maps with labelled goals."""

from __future__ import annotations

import numpy as np

from absprob.experiments.figures import STYLES, curves_figure, map_figure, sizes_figure, source_count_figure, styles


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
