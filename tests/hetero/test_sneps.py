"""Real SNePS 2.8 as the higher brain: avoid.snepslog unchanged, the paper's Lisp PMLa."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import pytest
from hetero.foreign import EXAMPLES

from snarpy import sneps
from snarpy.errors import SnarpyError


def test_sneps_performs_the_paper_s_avoid_exactly_as_the_python_kl(
        sneps_command, two_process, python_agent):
    command = sneps_command(EXAMPLES / "avoid" / "avoid.snepslog", "avoid")
    run = two_process(command, seed=3, duration=20)
    assert run.wait(timeout=300) == (0, 0), run.higher_said()
    summary = run.summary()
    assert summary["collisions"] == 0 and summary["directives"]["SLEEP"] == 80
    assert (run.out / "trajectory.csv").read_text() == python_agent("avoid")


def test_building_never_changes_the_users_sneps_tree(sneps_command):
    mode3 = Path(os.environ["SNEPS_HOME"]) / "snepslog" / "mode3.lisp"
    before = hashlib.sha256(mode3.read_bytes()).hexdigest()
    sneps.build(force=True, say=lambda line: None)
    assert hashlib.sha256(mode3.read_bytes()).hexdigest() == before
    assert "(intern (string (read str)) :snepslog)" not in mode3.read_text(encoding="latin-1")


def test_an_agent_without_sneps_files_is_one_clear_line():
    with pytest.raises(SnarpyError, match=r"chacha.snepslog cannot run under SNePS 2.8: "
                                          r"it has no SNePS prologue"):
        sneps.agent_files(EXAMPLES / "chacha" / "chacha.snepslog")


def test_sneps_home_missing_or_wrong_is_one_clear_line(monkeypatch, tmp_path):
    monkeypatch.delenv("SNEPS_HOME", raising=False)
    with pytest.raises(SnarpyError, match="SNEPS_HOME is not set"):
        sneps.sneps_home()
    monkeypatch.setenv("SNEPS_HOME", str(tmp_path))
    with pytest.raises(SnarpyError, match="is not an unpacked SNePS 2.8"):
        sneps.sneps_home()


def test_a_statement_sneps_could_not_finish_is_caught_before_sneps_starts(tmp_path):
    agent = tmp_path / "stuck.snepslog"
    agent.write_text("ActPlan(stuck, snsequence(.\n")
    (tmp_path / "stuck.prologue.snepslog").write_text("set-mode-3\n")
    (tmp_path / "stuck.sneps.lisp").write_text("")
    with pytest.raises(SnarpyError, match=r"stuck.snepslog:1:\d+: expected"):
        sneps.higher_command(agent, "stuck")


def test_snarpy_sneps_build_says_where_the_cached_core_is(sneps_command, capsys):
    from snarpy import cli

    assert cli.main(["sneps-build"]) == 0  # built already (the fixture): only found
    assert capsys.readouterr().out == f"SNePS 2.8 core: {sneps.core_path()}\n"
    assert sneps.core_path().is_file()


def test_snarpy_sneps_build_without_sneps_home_is_one_line(capsys, monkeypatch):
    from snarpy import cli

    monkeypatch.delenv("SNEPS_HOME", raising=False)
    assert cli.main(["sneps-build"]) == 2
    assert capsys.readouterr().err.startswith("snarpy: error: SNEPS_HOME is not set: unpack")
