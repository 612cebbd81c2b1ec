"""Help texts a command-line user reads: every option explained, no raw reST markup."""

from __future__ import annotations

import argparse

import pytest

from absprob.cli import build_parser, main


def _parsers(parser: argparse.ArgumentParser, path: str = "absprob"):
    yield path, parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _parsers(sub, f"{path} {name}")


def test_every_option_and_argument_has_help_and_no_raw_backticks():
    for path, parser in _parsers(build_parser()):
        assert "``" not in (parser.description or ""), path
        for action in parser._actions:
            if isinstance(action, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            name = "/".join(action.option_strings) or action.dest
            assert action.help and action.help != argparse.SUPPRESS, f"{path} {name} has no help"
            assert "``" not in action.help, f"{path} {name}"


@pytest.mark.parametrize("command", [["learn"], ["plan"], ["library"], ["policy", "show"], ["reproduce"], ["map", "show"]])
def test_help_prints_and_exits_cleanly(command, capsys):
    with pytest.raises(SystemExit) as stop:
        main([*command, "--help"])
    assert stop.value.code == 0
    assert "``" not in capsys.readouterr().out
