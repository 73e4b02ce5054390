"""The command table behind ``lh-bench --help`` agrees with what each command module registers."""

from __future__ import annotations

import argparse

from lh_bench import cli


def _registered(parser: argparse.ArgumentParser) -> dict[str, str]:
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return {a.dest: a.help for a in sub._choices_actions}


def test_table_matches_the_modules():
    assert _registered(cli.build_parser()) == {name: text for name, (_, text) in cli.COMMAND_TABLE.items()}


def test_one_command_parser_has_the_same_top_level_choices_and_parses():
    for name in cli.COMMAND_TABLE:
        assert _registered(cli.build_parser(only=name)).keys() == cli.COMMAND_TABLE.keys()
    args = cli.build_parser(only="pool").parse_args(["pool", "cp", "--games", "3"])
    assert args.games == 3 and callable(args.func)
    assert cli._command_in(["--debug", "pool", "list"]) == "pool"
    assert cli._command_in(["--help"]) == "" and cli._command_in(["nope"]) == ""
