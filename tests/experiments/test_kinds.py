"""Experiments as named records of registered kinds: a user's own experiment beside the paper's."""

from __future__ import annotations

import json

import numpy as np
import pytest

from absprob.errors import ConfigError, ParameterError
from absprob.experiments.run.cells import all_cells, experiment_cells
from absprob.experiments.run.config import (
    Declared, ReproductionConfig, TransferConfig, config_toml, parse_config, scale_config,
)
from absprob.experiments.kinds import KINDS, stem
from absprob.experiments.run.placement import apply_placement
from absprob.experiments.report.document import write_report
from absprob.experiments.run.runner import reproduce

from .conftest import tiny_config

CORRIDOR = Declared("corridor", "transfer", TransferConfig(map="newdomain", targets=("T2",), n=3, executions=4,
                                                           methods=("generalized", "L25", "no_transfer")))


def test_the_paper_experiments_are_named_instances_of_the_kinds():
    config = ReproductionConfig()
    named = {e.name: (e.kind.name, e.key, e.title, e.stem) for e in config.named()}
    assert named == {"10": ("transfer", "fig10", "Fig. 10", "fig10"), "11": ("source-count", "fig11", "Fig. 11", "fig11"),
                     "12": ("transfer", "fig12", "Fig. 12", "fig12"), "sizes": ("sizes", "sizes", "sizes", "sizes")}
    assert config.experiment_named("12").record is config.fig12
    assert list(KINDS) == ["transfer", "source-count", "source-count-targets", "sizes"]


def test_a_configuration_without_own_experiments_keeps_its_fingerprint_keys():
    for scale in ("quick", "paper"):
        data = scale_config(scale).fingerprint()
        assert "experiment" not in data
        assert set(data) == {"seed", "block", "knowledge", "learning", "fig10", "fig11", "fig12", "sizes", "placement"}


def test_a_table_of_a_user_experiment_round_trips_and_enters_the_fingerprint():
    text = ('experiments = ["10", "corridor"]\n[experiment.corridor]\nkind = "transfer"\nmap = "newdomain"\n'
            'targets = ["T1", "T2"]\nexecutions = 4\n')
    config = parse_config(text)
    assert config.experiments == ("10", "corridor")
    (declared,) = config.experiment
    assert (declared.kind, declared.record.map, declared.record.targets, declared.record.executions) == \
        ("transfer", "newdomain", ("T1", "T2"), 4)
    assert declared.record.n == TransferConfig().n  # a key left out keeps the kind's default
    assert parse_config(config_toml(config)) == config
    assert config.fingerprint()["experiment"]["corridor"]["kind"] == "transfer"
    assert [e.name for e in config.named()] == ["10", "corridor"]


def test_the_cells_of_a_user_experiment_have_their_own_identity():
    config = tiny_config(experiment=(CORRIDOR,), experiments=("12", "corridor"))
    cells = experiment_cells(config, "corridor")
    assert {c.experiment for c in cells} == {"corridor"}
    assert len(cells) == 3 * 1 * 1 * 2  # methods x n x targets x (4 executions over 2 orderings, blocks of 3)
    assert cells[0].identity.startswith("corridor/generalized/n3/")
    assert stem("12") == "fig12" and stem("corridor") == "corridor"
    assert [c for c in all_cells(config) if c.experiment == "12"] == experiment_cells(config, "12")


@pytest.mark.parametrize("text, where, message", [
    ('[experiment.corridor]\nmap = "newdomain"\n', 1, "experiment.corridor has no kind"),
    ('[experiment.corridor]\nkind = "curves"\n', 2, "'curves' is not an experiment kind"),
    ('[experiment.Fig10]\nkind = "transfer"\n', 1, "cannot name an experiment"),
    ('[experiment.fig13]\nkind = "transfer"\n', 1, "cannot name an experiment"),
    ('[experiment.corridor]\nkind = "transfer"\nepisodes = 3\n', 3, "unknown key 'experiment.corridor.episodes'"),
    ('[experiment.corridor]\nkind = "transfer"\nexecutions = 1\n', 3, "experiment.corridor.executions = 1"),
    ('experiments = ["10"]\n[fig11]\nexecutions = 1\n', 3, "fig11.executions = 1"),
    ('experiments = ["10", "hall"]\n', 1, "unknown experiment 'hall'"),
])
def test_a_malformed_experiment_table_is_one_error_naming_its_line(text, where, message):
    with pytest.raises(ConfigError) as e:
        parse_config(text, "run.toml")
    assert message in str(e.value)
    assert f"run.toml:{where}" in str(e.value)


def test_an_experiment_not_run_is_not_checked_against_the_knowledge_or_its_map():
    config = tiny_config(experiments=("10",), fig11=tiny_config().fig11.__class__(n_values=(1, 30), target="T99"),
                         experiment=(Declared("far", "transfer", TransferConfig(targets=("nowhere",), n=50)),))
    config.check_goals()  # neither fig11's target nor "far"'s are looked up
    with pytest.raises(ParameterError, match=r"fig11: n = 30 exceeds the 3 source tasks"):
        config.replace(experiments=("10", "11"))
    with pytest.raises(ParameterError, match=r"experiment.far: n = 50 exceeds"):
        config.replace(experiments=("far",))
    with pytest.raises(ParameterError, match=r"fig11.target: .*T99"):
        tiny_config(experiments=("11",), fig11=config.fig11.__class__(n_values=(1, 2), target="T99")).check_goals()


def test_a_placement_moves_the_goals_of_a_user_experiment_too(tmp_path):
    config = tiny_config(experiment=(CORRIDOR,), experiments=("corridor",))
    placed = apply_placement(config.replace(placement=config.placement.__class__(seed=3)), tmp_path)
    (declared,) = placed.experiment
    assert declared.record.map == placed.fig12.map  # the same map placed once
    assert declared.record.map.endswith("newdomain-placement3.map")


def test_a_second_transfer_experiment_runs_and_has_its_own_section_figure_and_claims(tmp_path):
    config = tiny_config(experiment=(CORRIDOR,), experiments=("12", "corridor"))
    run = reproduce(config, tmp_path / "run", progress=False)
    assert {c.experiment for c in run.results} == {"12", "corridor"}
    assert (tmp_path / "run" / "cells" / "corridor").is_dir()
    write_report(run, tmp_path / "run")
    report = (tmp_path / "run" / "REPORT.md").read_text(encoding="utf-8")
    assert "## Experiment corridor analogue" in report
    for name in ("corridor", "corridor_iqm", "corridor_profile", "corridor_improvement"):
        assert f"figures/{name}.png" in report and (tmp_path / "run" / "figures" / f"{name}.png").is_file()
    summary = json.loads((tmp_path / "run" / "summary.json").read_text(encoding="utf-8"))
    assert set(summary["corridor"]) == set(summary["corridor_rliable"]["iqm"]) == {"generalized", "L25", "no_transfer"}
    own = [c for c in summary["claims"] if c["figure"] == "Experiment corridor"]
    # the claims common to the paper's transfer experiments, on both readings
    assert [c["text"] for c in own[::2]] == [
        "Experiment corridor: every transfer method beats no transfer early (c_10)",
        "Experiment corridor: every transfer method beats no transfer on average (c_40)",
        "Experiment corridor: the generalized policy is best on average (c_40)",
    ]
    assert all(c["text"].startswith("Experiment corridor: ") for c in own) and len(own) == 6
    # the paper's experiment beside it is the run of the paper's experiment alone, bit for bit
    alone = reproduce(config.replace(experiments=("12",), experiment=()), tmp_path / "alone", progress=False)
    for cell, result in alone.results.items():
        assert (run.results[cell].mean == result.mean).all() and (run.results[cell].final == result.final).all()
    corridor = {c.target: r for c, r in run.results.items() if c.experiment == "corridor"}
    assert set(corridor) == {"T2"}


def test_the_command_line_chooses_among_the_paper_and_the_files_experiments(tmp_path, capsys):
    from absprob.cli import main

    path = tmp_path / "c.toml"
    path.write_text('[experiment.hall]\nkind = "transfer"\nmap = "newdomain"\ntargets = ["T1"]\n', encoding="utf-8")
    assert main(["reproduce", "--config", str(path), "--experiments", "10,hal", "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert "--experiments: unknown experiment 'hal' (choose from 10, 11, 12, sizes, hall)" in err
    assert not (tmp_path / "o").exists()


def test_user_experiments_of_the_other_kinds_have_their_sections_and_claims(tmp_path):
    from absprob.experiments.run.config import SizesConfig, SourceCountConfig

    config = tiny_config(experiments=("ncount", "sz"), experiment=(
        Declared("ncount", "source-count", SourceCountConfig(target="T2", n_values=(1, 3), executions=4, episodes=20,
                                                             methods=("generalized", "L25"))),
        Declared("sz", "sizes", SizesConfig(n=2))))
    run = reproduce(config, tmp_path, progress=False)
    assert {(c.experiment, c.target, c.episodes) for c in run.results} == {("ncount", "T2", 20)}
    write_report(run, tmp_path, rliable=False)
    summary = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
    assert summary["ncount"]["generalized"]["n"] == [1, 3]
    assert set(summary["sz"]) == {"L0", "L25", "L50", "L100"}
    figures = {c["figure"] for c in summary["claims"]}
    assert figures == {"Experiment ncount", "Experiment sz"}
    report = (tmp_path / "REPORT.md").read_text(encoding="utf-8")
    assert "## Experiment ncount analogue" in report and "## Experiment sz: library sizes" in report
    assert (tmp_path / "figures" / "ncount.png").is_file() and (tmp_path / "figures" / "sz.png").is_file()


def test_experiments_built_in_python_are_checked_too():
    with pytest.raises(ParameterError, match=r"experiment.hall.kind = 'curves' is not an experiment kind"):
        tiny_config(experiment=(Declared("hall", "curves", TransferConfig()),))
    with pytest.raises(ParameterError, match=r"experiment.hall: a transfer experiment holds a TransferConfig, got int"):
        tiny_config(experiment=(Declared("hall", "transfer", 3),))
    with pytest.raises(ParameterError, match=r"names an experiment twice"):
        tiny_config(experiment=(CORRIDOR, CORRIDOR))
    with pytest.raises(ParameterError, match=r"cannot name an experiment"):
        tiny_config(experiment=(Declared("sizes", "sizes", TransferConfig()),))


EVERY_TARGET = """experiments = ["every"]
[evaluation]
rise_n = [1, 3]
decline_n = [2, 3]
[experiment.every]
kind = "source-count-targets"
targets = ["T1", "T2", "T3"]
n_values = [1, 2, 3]
executions = 4
episodes = 20
methods = ["generalized", "L25", "L100"]
"""


def test_a_source_count_experiment_over_three_targets_runs_with_its_figure_numbers_and_claims(tmp_path):
    config = parse_config(EVERY_TARGET, base=tiny_config())
    (declared,) = config.experiment
    assert declared.kind == "source-count-targets" and declared.record.targets == ("T1", "T2", "T3")
    assert parse_config(config_toml(config), base=tiny_config()) == config
    assert (config.evaluation.trend, config.evaluation.rise_n) == ("difference", (1, 3))
    run = reproduce(config, tmp_path, progress=False)
    assert {(c.experiment, c.target) for c in run.results} == {("every", t) for t in ("T1", "T2", "T3")}
    assert len(run.results) == 3 * 3 * 3 * 2  # methods x n x targets x (4 executions over 2 orderings, blocks of 3)
    assert (tmp_path / "cells" / "every").is_dir()
    write_report(run, tmp_path, rliable=False)
    summary = json.loads((tmp_path / "summary.json").read_text(encoding="utf-8"))
    curve = summary["every"]["generalized"]
    assert curve["n"] == [1, 2, 3] and set(curve["per_target"]) == {"T1", "T2", "T3"}
    per_target = np.array(list(curve["per_target"].values()))
    assert np.allclose(per_target.mean(axis=0), curve["mean"])  # the pooled curve is the mean over targets
    assert all(lo <= m <= hi for lo, m, hi in zip(curve["low"], curve["mean"], curve["high"]))
    claims = [c for c in summary["claims"] if c["figure"] == "Experiment every"]
    assert [c["text"] for c in claims[::2]] == [f"Experiment every: {t}" for t in (
        "generalized best for every n", "every method rises with n to a maximum",
        "L25 and L50 flat where they stop adding policies", "L100 declines for large n")]
    assert all(c["verdict"] in ("holds", "does not hold", "unclear", "identical by construction") for c in claims)
    assert "mean at n in {3} minus mean at n in {1}" in claims[2]["measured"]
    report = (tmp_path / "REPORT.md").read_text(encoding="utf-8")
    assert "## Experiment every analogue" in report and "| Experiment every: L100 declines for large n |" in report
    assert "**An experiment over many targets** (kind `source-count-targets`)" in report  # its rules, in words
    assert (tmp_path / "figures" / "every.png").is_file()


def test_the_design_on_every_target_is_the_paper_scale_on_all_25_targets_and_is_weighed_before_any_work():
    from pathlib import Path

    from absprob.experiments.run.cells import implied_work, work_line
    from absprob.experiments.run.config import load_config

    config = load_config(Path(__file__).parents[2] / "examples" / "fig11-every-target.toml")
    config.check_goals()
    assert config.scale == "paper" and config.knowledge.orderings == 20 and config.experiments == (
        "every-fv2006", "every-newdomain")
    maps = {e.name: (e.kind.name, e.record.map, e.record.targets, e.record.n_values, e.record.executions,
                     e.record.episodes) for e in config.named()}
    assert maps == {
        "every-fv2006": ("source-count-targets", "fv2006", tuple(f"T{i}" for i in range(1, 16)), tuple(range(1, 21)),
                         100, 1000),
        "every-newdomain": ("source-count-targets", "newdomain", tuple(f"T{i}" for i in range(1, 11)),
                            tuple(range(1, 21)), 100, 1000)}
    assert (config.evaluation.trend, config.evaluation.rise_n, config.evaluation.decline_n) == \
        ("difference", (1, 5), (12, 20))
    # the numbers docs/experiments.md quotes of it
    assert work_line(config).endswith("40,000 cells, 200,000 learning executions, 200,000,000 episodes in all")
    assert implied_work(config)[:2] == (20_000_000_000, 844_000)
