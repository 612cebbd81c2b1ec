"""The committed measurement from MiniGrid's start (docs/minigrid/start-success.json) agrees with
its episodes, with Wilson's interval worked out by hand, and with the table docs/minigrid.md quotes."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = json.loads((ROOT / "docs" / "minigrid" / "start-success.json").read_text(encoding="utf-8"))


def _benchmark():
    spec = importlib.util.spec_from_file_location("minigrid_start", ROOT / "benchmarks" / "minigrid_start.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    p = k / n
    centre, half = (p + z * z / (2 * n)), z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (centre - half) / (1 + z * z / n), (centre + half) / (1 + z * z / n)


def test_scipys_wilson_interval_is_the_formula():
    wilson = _benchmark().wilson
    for k, n in ((0, 50), (1, 50), (25, 50), (50, 50), (3, 7)):
        assert wilson(k, n) == pytest.approx(_wilson(k, n), abs=1e-12)
    assert wilson(0, 50)[1] == pytest.approx(1.959963984540054**2 / (50 + 1.959963984540054**2))


def test_the_table_is_its_episodes_and_the_docs_quote_it():
    doc = (ROOT / "docs" / "minigrid.md").read_text(encoding="utf-8")
    assert DATA["seeds"] == list(range(50)) and max(DATA["seeds"]) < 100
    for row in DATA["table"]:
        runs = [e for e in DATA["episodes"] if e["env"] == row["env"] and e["method"] == row["method"]]
        assert [e["seed"] for e in runs] == DATA["seeds"]
        k = sum(e["success"] for e in runs)
        assert (row["successes"], row["episodes"]) == (k, len(runs))
        low, high = _wilson(k, len(runs))
        line = (f"| {row['env']} | {row['method']} | {k}/{len(runs)} | {k / len(runs):.2f} | {low:.2f}-{high:.2f} | "
                f"{sum(e['return'] for e in runs) / len(runs):.3f} |")
        assert line in doc
    optimal = [r for r in DATA["table"] if r["method"] == "optimal"]
    assert len(optimal) == 4 and all(r["successes"] == r["episodes"] for r in optimal)


def test_the_benchmark_refuses_held_out_seeds(monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["minigrid_start.py", "--seeds", "101"])
    with pytest.raises(SystemExit):
        _benchmark().main()
    assert "held out" in capsys.readouterr().err
