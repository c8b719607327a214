"""The command line: help, end-to-end fit/rollout/plot/info, one-line user errors."""

import sys

import numpy as np
import pytest

import graspds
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
    return code, out.out + out.err


@pytest.mark.parametrize("command", [[], ["demo"], ["fit"], ["rollout"], ["plot"], ["info"],
                                     ["bench"], ["bench", "lasa"], ["bench", "sim"], ["bench", "gsvm"],
                                     ["bench", "cds"], ["bench", "lasa-select"]])
def test_every_command_has_help(command, capsys, monkeypatch):
    code, text = run([*command, "--help"], capsys, monkeypatch)
    assert code == 0
    assert "Usage" in text


def test_fit_rollout_plot_info_end_to_end(tmp_path, capsys, monkeypatch):
    model = tmp_path / "angle.npz"
    code, text = run(["fit", "--method", "gmr", "--data", "lasa:Angle", "-o", str(model),
                      "--n-components", "4"], capsys, monkeypatch)
    assert code == 0, text
    assert isinstance(graspds.load(model), graspds.ds.GMRDS)

    png, csv = tmp_path / "r.png", tmp_path / "r.csv"
    code, text = run(["rollout", str(model), "--from", "-150,20", "--plot", str(png), "--csv", str(csv)],
                     capsys, monkeypatch)
    assert code == 0, text
    assert "steps" in text and png.stat().st_size > 10_000
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert table.shape[1] == 5
    np.testing.assert_allclose(table[0, 1:3], [-150.0, 20.0])

    field = tmp_path / "field.png"
    code, text = run(["plot", str(model), "--data", "lasa:Angle", "-o", str(field)], capsys, monkeypatch)
    assert code == 0, text
    assert field.stat().st_size > 10_000

    code, text = run(["info", str(model)], capsys, monkeypatch)
    assert code == 0 and "GMRDS" in text and "2-D" in text


@pytest.mark.parametrize("method, cls", [("lpvds", "LPVDS"), ("mt", "MeanTrajectoryDS")])
def test_fit_the_baselines(method, cls, tmp_path, capsys, monkeypatch):
    model = tmp_path / "m.npz"
    argv = ["fit", "--method", method, "--data", "lasa:Angle", "-o", str(model)]
    code, text = run(argv + (["--n-components", "4"] if method == "lpvds" else []), capsys, monkeypatch)
    assert code == 0, text
    assert type(graspds.load(model)).__name__ == cls


@pytest.mark.parametrize("argv, message", [
    (["fit", "--data", "lasa:NoSuchShape", "-o", "m.npz"], "NoSuchShape"),
    (["fit", "--data", "missing.npz", "-o", "m.npz"], "no such file"),
    (["fit", "--data", "demos.txt", "-o", "m.npz"], "no such file"),
    (["rollout", "missing.npz", "--from", "1,2"], "no such model file"),
    (["info", "foreign.npz"], "not a graspds model file"),
    (["bench", "lasa", "--json", "x.json", "--methods", "magic"], "unknown methods"),
    (["bench", "lasa", "--json", "x.json", "--shapes", "Multi_Models_1"], "multi-pattern"),
    (["bench", "errt", "--json", "x.json", "--kinds", "window,moon"], "moon"),
    (["bench", "errt", "--json", "x.json", "--kinds", "window", "--window-time-limit", "0"], "window_time_limit"),
    (["fit", "--method", "cds", "--data", "lasa:Angle", "-o", "m.npz"], "reach-to-grasp recordings"),
    (["fit", "--method", "cds", "--data", "foreign.npz", "-o", "m.npz"], "foreign.npz"),
])
def test_user_errors_print_one_line_and_exit_2(argv, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    np.savez(tmp_path / "foreign.npz", a=np.arange(3))
    code, text = run(argv, capsys, monkeypatch)
    assert code == 2, text
    assert message in text
    assert "Traceback" not in text
    assert len(text.strip().splitlines()) == 1


def test_fit_cds_on_reach_grasp_recordings(tmp_path, capsys, monkeypatch):
    from graspds.data import save_reach_grasp, synthetic_reach_to_grasp

    data = save_reach_grasp(synthetic_reach_to_grasp(6, random_state=0), tmp_path / "grasps.npz")
    model = tmp_path / "cds.npz"
    code, text = run(["fit", "--method", "cds", "--data", str(data), "-o", str(model), "--n-components", "2",
                      "--alpha", "2"], capsys, monkeypatch)
    assert code == 0, text
    cds = graspds.load(model)
    assert isinstance(cds, graspds.coupled.CDS) and cds.dim == 9 and cds.alpha == 2.0
    start = ",".join(f"{v:.6g}" for v in [0.2, -0.1, 0.2, -0.6, -0.6, -0.6, -0.6, -0.6, -0.6])
    code, text = run(["rollout", str(model), "--from", start, "--max-steps", "4000", "--tol", "0.01"],
                     capsys, monkeypatch)
    assert code == 0 and "converged" in text and "NOT" not in text, text


def test_rollout_rejects_wrong_dimension(tmp_path, capsys, monkeypatch):
    model = graspds.save(graspds.ds.LinearDS(x_star=[0.0, 0.0]), tmp_path / "lin.npz")
    code, text = run(["rollout", str(model), "--from", "1,2,3"], capsys, monkeypatch)
    assert code == 2 and "2-D" in text
    code, text = run(["rollout", str(model), "--from", "a,b"], capsys, monkeypatch)
    assert code == 2 and "comma-separated" in text


def test_bad_option_value_is_a_usage_error(capsys, monkeypatch):
    code, text = run(["fit", "--data", "lasa:Angle", "-o", "x.npz", "--method", "dmp"], capsys, monkeypatch)
    assert code == 2 and "Traceback" not in text


@pytest.mark.slow
@pytest.mark.parametrize("suite", ["gsvm", "sim"])
def test_quick_benches_run_from_the_cli(suite, tmp_path, capsys, monkeypatch):
    if suite == "sim":
        pytest.importorskip("mujoco")
    out = tmp_path / f"{suite}.json"
    code, text = run(["bench", suite, "--quick", "--json", str(out)], capsys, monkeypatch)
    assert code == 0, text
    assert f"{suite} summary" in text and out.exists()


@pytest.mark.parametrize("command", [["sweep"], ["report"], ["bench", "sweep"]])
def test_sweep_commands_have_help(command, capsys, monkeypatch):
    code, out = run([*command, "--help"], capsys, monkeypatch)
    assert code == 0 and "Usage" in out


def test_sweep_then_report_end_to_end(tmp_path, capsys, monkeypatch):
    path = tmp_path / "cli.toml"
    path.write_text('[sweep]\nname = "cli"\ncell = "trivial"\nmetrics = ["value"]\n[grid]\nx = [1, 2, 3]\n')
    db = tmp_path / "r.sqlite"
    code, out = run(["sweep", str(path), "--db", str(db), "--workers", "1", "--no-progress"], capsys, monkeypatch)
    assert code == 0, out
    assert "3 cells, 0 already stored; ran 3" in out and "3 ok, 0 failed, 0 timed out" in out
    code, out = run(["sweep", str(path), "--db", str(db), "--workers", "1", "--no-progress"], capsys, monkeypatch)
    assert code == 0 and "3 already stored; ran 0" in out
    code, out = run(["report", "--db", str(db), "--plots", str(tmp_path / "plots"), "-o", str(tmp_path / "r.md")],
                    capsys, monkeypatch)
    assert code == 0
    assert "| 1 | 1 |" in out and (tmp_path / "plots" / "cli_value_vs_x.png").exists()
    assert (tmp_path / "r.md").read_text().startswith("# Sweep report")


def test_a_malformed_sweep_file_is_one_error_line_and_exit_2(tmp_path, capsys, monkeypatch):
    path = tmp_path / "bad.toml"
    path.write_text('[sweep]\nname = "bad"\ncell = "trivial"\n[grid]\nx = "not a list"\n')
    db = tmp_path / "never.sqlite"
    code, out = run(["sweep", str(path), "--db", str(db)], capsys, monkeypatch)
    assert code == 2
    assert out.count("\n") == 1 and "error:" in out and "[grid] x" in out
    assert not db.exists()


def test_report_on_a_missing_database_is_one_error_line(tmp_path, capsys, monkeypatch):
    code, err = run(["report", "--db", str(tmp_path / "none.sqlite")], capsys, monkeypatch)
    assert code == 2 and "no such database" in err and err.count("\n") == 1


def test_info_describes_a_malicious_file_without_building_it(tmp_path, capsys, monkeypatch):
    import json

    import graspds.io

    good = graspds.save(graspds.ds.LinearDS(x_star=[0.0, 0.0]), tmp_path / "lin.npz")
    with np.load(good) as z:
        arrays = {k: z[k] for k in z.files}
    header = json.loads(arrays["__graspds_header__"].tobytes())
    header["created_by"] = "[red]evil[/red] \x1b[2J"
    header["model"]["params"]["stable"] = {"__dict__": {"exec": "import os"}}
    header["model"]["state"]["nested"] = {"__model__": {"class": "os.system", "params": {}, "state": {}}}
    arrays["__graspds_header__"] = np.frombuffer(json.dumps(header).encode(), dtype=np.uint8)
    bad = tmp_path / "bad.npz"
    np.savez(bad, **arrays)

    def no_building(*args, **kwargs):
        raise AssertionError("info built a model")

    monkeypatch.setattr(graspds.io._Decoder, "model", no_building)
    code, text = run(["info", str(bad)], capsys, monkeypatch)
    assert code == 0, text
    assert "model LinearDS" in text and "2-D" in text and "A_ = <array float64 (2, 2)>" in text
    assert "{'exec': 'import os'}" in text
    assert "model 'os.system' (not a graspds model class: cannot be loaded)" in text
    assert "\x1b" not in text and "'[red]evil[/red] \\x1b[2J'" in text
    with pytest.raises(graspds.ModelFileError):
        monkeypatch.undo()
        graspds.load(bad)
