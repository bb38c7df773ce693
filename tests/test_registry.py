"""compare.registry: the one list of parts, as the CLI and the report read it."""

from __future__ import annotations

import importlib

import pytest

from compare import cli
from compare.parts import PartResult
from compare.registry import PARTS, Part, part
from compare.report import builder


def _subcommands(parser):
    action = next(a for a in parser._actions if a.dest == "command")
    return action.choices


def test_cli_has_one_subcommand_per_registered_part_plus_report():
    subs = _subcommands(cli.build_parser())
    assert list(subs) == [p.command_name for p in PARTS] + ["report"]
    for p in PARTS:
        sub = subs[p.command_name]
        assert sub.description == p.help and p.help
        assert str(sub.parse_args([]).out) == p.out


def test_report_runs_the_registry_and_titles_come_from_it():
    assert builder.DEFAULT_PARTS is PARTS
    assert len({p.key for p in PARTS}) == len(PARTS)
    for p in PARTS:
        module = importlib.import_module(p.runner)
        assert callable(module.run)
        assert module.TITLE == p.title


def test_unknown_key_names_the_known_ones():
    with pytest.raises(KeyError, match="lens"):
        part("no-such-part")


def _boom(exc):
    def run(out_dir, *, quick, seed, progress) -> PartResult:
        raise exc
    return run


def test_cli_maps_bad_input_to_2_and_lets_bugs_raise(tmp_path, monkeypatch, capsys):
    parts = (Part("bad", "Bad", _boom(ValueError("f_number must be > 0"))),
             Part("bug", "Bug", _boom(TypeError("a bug"))))
    monkeypatch.setattr(cli, "PARTS", parts)
    assert cli.main(["bad", "--out", str(tmp_path / "a"), "--no-progress"]) == 2
    assert "f_number must be > 0" in capsys.readouterr().err
    with pytest.raises(TypeError, match="a bug"):
        cli.main(["bug", "--out", str(tmp_path / "b"), "--no-progress"])
