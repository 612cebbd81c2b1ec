"""The registry of domain classes: the shipped records, refusals, and the configuration's domain field."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import pytest

import absprob

from absprob.domains import (
    DomainRecord, domain_class, domain_record, register_domain, registered_domains,
)
from absprob.domains.navigation import NAVIGATION
from absprob.domains.terrain import TERRAIN
from absprob.errors import ConfigError, ParameterError
from absprob.experiments.run.config import ReproductionConfig, config_toml, parse_config, scale_config
from absprob.relational import DomainClass
from absprob.tasks.compiled import Task, compile_task

SRC = str(Path(absprob.__file__).resolve().parents[1])
PLAIN = DomainClass("plain", ("at",), ("go",), ("go",))


def _record(name: str = "plain", dc: DomainClass = PLAIN, **changes) -> DomainRecord:
    return DomainRecord(name, dc, load=str, goals=lambda p: ("g",), ground_model=lambda p, g: None, **changes)


def test_the_shipped_classes_are_registered_first():
    assert registered_domains()[:2] == ("navigation", "terrain")
    assert domain_class("navigation") is NAVIGATION and domain_class("terrain") is TERRAIN
    assert domain_record("navigation").source("fv2006").name == "fv2006.map"


def test_unknown_class_names_the_registered_ones():
    with pytest.raises(ParameterError, match=r"^unknown domain class 'chain' \(registered: navigation, terrain"):
        domain_class("chain")


def test_records_are_checked():
    with pytest.raises(ParameterError, match="must be the same"):
        _record("other")
    with pytest.raises(ParameterError, match="must be an identifier"):
        _record("two words", DomainClass("two words", ("at",), ("go",), ("go",)))
    with pytest.raises(ParameterError, match="load must be callable"):
        DomainRecord("plain", PLAIN, load="load", goals=lambda p: (), ground_model=lambda p, g: None)  # type: ignore[arg-type]


def test_a_taken_name_is_refused_unless_replaced():
    first = register_domain(_record())
    assert register_domain(first) is not None  # the same record again: fine
    with pytest.raises(ParameterError, match="registered already"):
        register_domain(_record(draw=str))
    replaced = register_domain(_record(draw=str), replace=True)
    assert domain_record("plain") is replaced
    with pytest.raises(ParameterError, match="registered already"):
        register_domain(dataclasses.replace(domain_record("navigation"), draw=None))


def test_a_shipped_name_is_taken_before_its_first_lookup():
    code = ("import dataclasses; from absprob.domains import register_domain; from absprob.domains.navigation import NAVIGATION\n"
            "from absprob.domains.registry import DomainRecord\n"
            "try:\n    register_domain(DomainRecord('navigation', NAVIGATION, str, str, str))\n"
            "except Exception as e:\n    print(type(e).__name__, e)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                         env={"PYTHONPATH": SRC, "PATH": "/usr/bin:/bin"})
    assert out.stdout.startswith("ParameterError a domain class named 'navigation' is registered already (from absprob)")


def test_task_names_by_default_and_by_rule(tmp_path):
    record = _record()
    assert record.task_name("line3", type("P", (), {"name": "line3"})(), "g") == "line3:g"
    assert record.task_name(str(tmp_path / "a.txt"), object(), "g") == f"{tmp_path / 'a'}:g"
    # the shipped rules: a navigation map's name line, a terrain task always ":goal"
    assert compile_task(Task("fv2006", "T1")).name == "fv2006:T1"
    assert compile_task(Task("task1", "R", domain_class="terrain")).name.endswith("task1:goal")


def test_configuration_domain_field():
    quick = scale_config("quick")
    assert quick.domain == "navigation" and "domain" not in quick.to_dict()  # the paper's files unchanged
    assert "\ndomain =" not in config_toml(quick)
    with pytest.raises(ConfigError, match=r"<config>:2: domain = 'chain': unknown domain class 'chain'"):
        parse_config('scale = "quick"\ndomain = "chain"\n')
    assert parse_config('domain = "terrain"\n', base=None).domain == "terrain"
    with pytest.raises(ParameterError, match="placement.seed moves the goals of navigation maps"):
        dataclasses.replace(quick, domain="terrain", placement=dataclasses.replace(quick.placement, seed=3))
    with pytest.raises(ParameterError, match="must be the name of a registered domain class"):
        ReproductionConfig(domain=3)  # type: ignore[arg-type]


@pytest.mark.parametrize("hook, value, words", [
    ("map_figure", "draw.py", "map_figure must be callable or unset"),
    ("place_goals", 3, "place_goals must be callable or unset"),
    ("default_problem", 7, "default_problem must be a string or unset"),
    ("default_goal", ("T1",), "default_goal must be a string or unset"),
])
def test_the_optional_hooks_are_checked(hook, value, words):
    with pytest.raises(ParameterError, match=words):
        _record(**{hook: value})


def test_the_navigation_defaults_are_hooks_of_its_record(tmp_path):
    record = domain_record("navigation")
    assert (record.default_problem, record.default_goal) == ("fv2006", "T1")
    name, text = record.place_goals("fv2006", 3, "rooms")
    from absprob.domains.navigation import load_map, parse_map
    from absprob.domains.navigation.placement import place_goals

    assert name == "fv2006-placement3.map" and record.place_goals("fv2006", 3, "cells")[0] == "fv2006-placement3-cells.map"
    assert [g.cell for g in parse_map(text).goals] == [g.cell for g in place_goals(load_map("fv2006"), 3)]
    assert record.map_figure(tmp_path / "m.png", "fv2006", ["S1", "T1"]).is_file()
    plain = _record()
    assert plain.default_problem is None and plain.map_figure is None and plain.place_goals is None


def test_a_class_without_a_default_problem_or_goal_needs_them_named():
    from absprob.envs.domain import defaults_of

    assert defaults_of(domain_record("navigation"), None, None) == ("fv2006", "T1")
    assert defaults_of(domain_record("navigation"), "newdomain", None) == ("newdomain", "T1")
    with pytest.raises(ParameterError, match="map is needed: the domain class 'plain' has no default problem"):
        defaults_of(_record(), None, "g")
    with pytest.raises(ParameterError, match="goal is needed: the domain class 'plain' has no default goal"):
        defaults_of(_record(default_problem="p"), None, None)
