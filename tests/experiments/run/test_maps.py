"""A run's maps by content, not by path: the keys and the fingerprint of a map file, and run
folders copied elsewhere (their placed maps inside them) or run on a moved map file, resumed
with the documented command: nothing computed again, nothing naming the old folder; a map
file whose text changed is another configuration, and its cells are new."""

from __future__ import annotations

import dataclasses
import hashlib
import json
import shutil
from pathlib import Path

from absprob.cli import main
from absprob.domains.navigation import load_map
from absprob.domains.navigation.mapfile import shipped_maps
from absprob.domains.navigation.placement import placed_map_text
from absprob.experiments.report import document
from absprob.experiments.run.config import PlacementConfig, load_config, save_config
from absprob.experiments.run.maps import map_identity, map_key, map_label, shown_map
from absprob.experiments.run.runner import reproduce

from ..conftest import files_holding, tiny_config

CELLS = 28
"""The cells of the tiny configuration's Fig. 10 (7 methods x 2 targets x 2 orderings)."""


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_text(encoding="utf-8").encode("utf-8")).hexdigest()


def _on_map(config, path: Path):
    """``config`` with the knowledge and Fig. 10 on the map file ``path``."""
    return config.replace(knowledge=dataclasses.replace(config.knowledge, map=str(path)),
                          fig10=dataclasses.replace(config.fig10, map=str(path)))


def _resume(out: Path, capsys) -> str:
    """``absprob reproduce --config OUT/config.toml --out OUT``, the resume command the runner
    names; its last printed line."""
    assert main(["reproduce", "--config", str(out / "config.toml"), "--out", str(out), "--no-progress"]) == 0
    return capsys.readouterr().out.strip().splitlines()[-1]


def test_a_shipped_map_is_its_name_and_a_map_file_its_stem_and_text(tmp_path):
    shipped = shipped_maps()["fv2006"]
    assert map_label("fv2006") == "fv2006" and map_identity("fv2006") == "fv2006"
    assert map_key("fv2006") == {"map": "fv2006", "map_sha256": _sha256(shipped)}  # the keys of the paper's records
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        shutil.copy(shipped, tmp_path / folder / "mine.map")
    a, b = str(tmp_path / "a" / "mine.map"), str(tmp_path / "b" / "mine.map")
    assert map_key(a) == map_key(b) == {"map": "mine", "map_sha256": _sha256(shipped)}
    assert map_identity(a) == map_identity(b) == {"name": "mine", "sha256": _sha256(shipped)}
    assert shown_map(a, tmp_path / "a") == "mine.map" and shown_map(a, tmp_path / "b" / "run") == "../../a/mine.map"
    assert shown_map("fv2006", tmp_path) == "fv2006"
    (tmp_path / "b" / "mine.map").write_text(placed_map_text(load_map("fv2006"), 5), encoding="utf-8")
    assert map_key(b)["map_sha256"] != map_key(a)["map_sha256"]  # read again: the file changed


def test_the_fingerprint_holds_a_map_files_content_not_its_path(tmp_path):
    shipped = shipped_maps()["fv2006"]
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        shutil.copy(shipped, tmp_path / folder / "mine.map")
    a, b = (_on_map(tiny_config(), tmp_path / folder / "mine.map").fingerprint() for folder in ("a", "b"))
    assert a == b and str(tmp_path) not in json.dumps(a)
    assert a["knowledge"]["map"] == a["fig10"]["map"] == {"name": "mine", "sha256": _sha256(shipped)}
    assert a["fig12"]["map"] == "newdomain"
    assert tiny_config().replace(placement=PlacementConfig(seed=2)).fingerprint()["knowledge"]["map"] == "fv2006"


def test_a_copied_run_with_placed_maps_resumes_with_nothing_computed(tmp_path, capsys, monkeypatch):
    titles = []
    drawn = document.curves_figure
    monkeypatch.setattr(document, "curves_figure", lambda path, bands, title, **kw: titles.append(title) or
                        drawn(path, bands, title, **kw))
    save_config(tiny_config(experiments=("10",), placement=PlacementConfig(seed=2)), tmp_path / "c.toml")
    first, second = tmp_path / "first", tmp_path / "second"
    assert main(["reproduce", "--config", str(tmp_path / "c.toml"), "--out", str(first), "--no-progress"]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1].startswith(f"{CELLS} cells computed, 0 reused")
    summary = (first / "summary.json").read_text(encoding="utf-8")
    shutil.copytree(first, second)
    shutil.rmtree(first)
    assert _resume(second, capsys).startswith(f"0 cells computed, {CELLS} reused")
    assert (second / "summary.json").read_text(encoding="utf-8") == summary
    assert files_holding(second, str(first)) == []  # no key, record, report or figure names the old folder
    assert files_holding(second, str(second)) == []  # nor the new one: the placed maps are found inside it
    assert titles[0] == titles[1] == "Fig. 10 analogue: fv2006-placement2, n = 3, mean over 2 targets"
    report = (second / "REPORT.md").read_text(encoding="utf-8")
    assert 'map = "fv2006"' in report and "[placement]\nseed = 2" in report  # the configuration as given


def test_a_moved_map_file_is_the_same_map_and_an_edited_one_is_not(tmp_path, capsys):
    # a map without a name line: its tasks are named by the file's path, its keys are not
    text = shipped_maps()["fv2006"].read_text(encoding="utf-8").replace("name fv2006\n", "")
    (tmp_path / "maps").mkdir()
    (tmp_path / "maps" / "mine.map").write_text(text, encoding="utf-8")
    save_config(_on_map(tiny_config(experiments=("10",)), tmp_path / "maps" / "mine.map"), tmp_path / "c.toml")
    first, second = tmp_path / "first", tmp_path / "second"
    assert main(["reproduce", "--config", str(tmp_path / "c.toml"), "--out", str(first), "--no-progress"]) == 0
    summary = (first / "summary.json").read_text(encoding="utf-8")
    # the map and the run folder moved; the configuration points at the map's new place
    (tmp_path / "moved").mkdir()
    shutil.move(tmp_path / "maps" / "mine.map", tmp_path / "moved" / "mine.map")
    shutil.copytree(first, second)
    shutil.rmtree(first)
    save_config(_on_map(load_config(second / "config.toml"), tmp_path / "moved" / "mine.map"), second / "config.toml")
    capsys.readouterr()
    assert _resume(second, capsys).startswith(f"0 cells computed, {CELLS} reused")
    assert (second / "summary.json").read_text(encoding="utf-8") == summary
    assert files_holding(second, str(first)) == []
    assert 'map = "../moved/mine.map"' in (second / "REPORT.md").read_text(encoding="utf-8")
    # another text under the same name: refused in that folder, and its cells are new
    (tmp_path / "moved" / "mine.map").write_text(placed_map_text(load_map("fv2006"), 5), encoding="utf-8")
    assert main(["reproduce", "--config", str(second / "config.toml"), "--out", str(second), "--no-progress"]) == 1
    assert "holds results of another configuration (fig10.map.sha256: " in capsys.readouterr().err
    run = reproduce(load_config(second / "config.toml"), tmp_path / "third", progress=False, records=second)
    assert (run.computed, run.reused) == (CELLS, 0)
