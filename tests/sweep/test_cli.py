"""``graspds sweep`` and ``graspds report`` on the command line: runs, resumes, one-line errors."""

import sys

import pytest

from graspds.cli import main


def run(argv, capsys, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["graspds", *argv])
    monkeypatch.setenv("COLUMNS", "200")
    code = 0
    try:
        main()
    except SystemExit as exc:
        code = exc.code or 0
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("command", [["sweep"], ["report"], ["bench", "sweep"]])
def test_sweep_commands_have_help(command, capsys, monkeypatch):
    code, out, _ = run([*command, "--help"], capsys, monkeypatch)
    assert code == 0 and "Usage" in out


def test_sweep_then_report_end_to_end(write_sweep, tmp_path, capsys, monkeypatch):
    path = write_sweep("""
        [sweep]
        name = "cli"
        cell = "trivial"
        metrics = ["value"]
        [grid]
        x = [1, 2, 3]
    """)
    db = tmp_path / "r.sqlite"
    code, out, err = run(["sweep", str(path), "--db", str(db), "--workers", "1", "--no-progress"], capsys, monkeypatch)
    assert code == 0, err
    assert "3 cells, 0 already stored; ran 3" in out and "3 ok, 0 failed, 0 timed out" in out
    code, out, _ = run(["sweep", str(path), "--db", str(db), "--workers", "1", "--no-progress"], capsys, monkeypatch)
    assert code == 0 and "3 already stored; ran 0" in out
    code, out, _ = run(["report", "--db", str(db), "--plots", str(tmp_path / "plots"), "-o", str(tmp_path / "r.md")],
                       capsys, monkeypatch)
    assert code == 0
    assert "| 1 | 1 |" in out and (tmp_path / "plots" / "cli_value_vs_x.png").exists()
    assert (tmp_path / "r.md").read_text().startswith("# Sweep report")


def test_a_malformed_sweep_file_is_one_error_line_and_exit_2(write_sweep, tmp_path, capsys, monkeypatch):
    path = write_sweep('[sweep]\nname = "bad"\ncell = "trivial"\n[grid]\nx = "not a list"\n')
    db = tmp_path / "never.sqlite"
    code, out, err = run(["sweep", str(path), "--db", str(db)], capsys, monkeypatch)
    assert code == 2
    assert err.count("\n") == 1 and "error:" in err and "[grid] x" in err
    assert not db.exists()


def test_report_on_a_missing_database_is_one_error_line(tmp_path, capsys, monkeypatch):
    code, _, err = run(["report", "--db", str(tmp_path / "none.sqlite")], capsys, monkeypatch)
    assert code == 2 and "no such database" in err and err.count("\n") == 1
