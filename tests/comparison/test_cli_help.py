"""``kresling --help`` and ``kresling COMMAND --help`` print their help for every subcommand.

An unescaped ``%`` in one option's help text (``"1.1 %,"``) made ``kresling snap --help``
exit 2 with "unsupported format character"; every help text is formatted here.
"""

from __future__ import annotations

import argparse

import pytest

from comparison.cli import COMMANDS, build_parser, main


def _help(argv: list[str], capsys) -> str:
    with pytest.raises(SystemExit) as info:
        main(argv)
    assert info.value.code == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    return captured.out


def test_top_level_help_lists_every_command(capsys):
    out = _help(["--help"], capsys)
    for name in COMMANDS:
        assert name in out


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _option_strings(parser: argparse.ArgumentParser) -> list[str]:
    return [a.option_strings[-1] for a in parser._actions if a.option_strings]


@pytest.mark.parametrize("flag", ["--help", "-h"])
@pytest.mark.parametrize("command", COMMANDS)
def test_every_command_prints_its_help(command, flag, capsys):
    out = _help([command, flag], capsys)
    assert out.startswith(f"usage: kresling {command}")
    for option in _option_strings(_subparsers()[command]):
        assert option in out


@pytest.mark.parametrize("command", COMMANDS)
def test_help_after_other_options(command, capsys):
    """``--help`` wins over the other options, valid or not, wherever it stands."""
    out = _help([command, "--json", "--N", "8", "--help"], capsys)
    assert out.startswith(f"usage: kresling {command}")


def test_every_option_help_formats():
    """Each action's help is expanded (``%(default)s``, a stray ``%``) one at a time."""
    for command, parser in _subparsers().items():
        formatter = parser._get_formatter()
        for action in parser._actions:
            if action.help:
                text = formatter._expand_help(action)
                assert text, (command, action.option_strings)
