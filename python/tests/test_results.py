# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The command-line runner's results folder: CSVs load in pandas, plots are written."""
import os
import pathlib
import subprocess
import sys

import pytest

import lara.plot

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = os.environ.get("LARA_CLI")
needs_cli = pytest.mark.skipif(CLI is None, reason="set LARA_CLI to the lara program")


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    if CLI is None:
        pytest.skip("set LARA_CLI to the lara program")
    out = tmp_path_factory.mktemp("results") / "zero"
    subprocess.run([CLI, "run", str(ROOT / "experiments" / "double-integrator-lqr.toml"), "--out", str(out),
                    "--replications", "3", "--trials", "4", "--quiet"], check=True)
    return out


@needs_cli
def test_csvs_load_in_pandas_with_the_documented_columns(results):
    pd = pytest.importorskip("pandas")
    trials = pd.read_csv(results / "trials.csv")
    assert list(trials.columns) == ["replication", "trial", "steps", "outcome", "total_reward", "cost",
                                    "criterion", "memory"]
    assert len(trials) == 12
    assert set(trials["outcome"]) == {"truncated"}
    summary = pd.read_csv(results / "summary.csv")
    assert list(summary.columns) == lara.plot.SUMMARY_COLUMNS
    assert (summary["n"] == 3).all()
    assert summary["cost_mean"].iloc[-1] == pytest.approx(lara.reference_cost("double-integrator"), rel=1e-9)


@needs_cli
def test_plot_command_writes_png_and_svg(results, tmp_path):
    png = tmp_path / "curves.png"
    subprocess.run([sys.executable, "-m", "lara.plot", str(results), str(results), "--label", "a", "--label", "b",
                    "--out", str(png), "--optimum", "1.4394"], check=True)
    data = png.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    svg = lara.plot.plot_learning_curves([results], tmp_path / "curves.svg")
    assert svg.read_text().lstrip().startswith("<?xml")


@needs_cli
def test_pendulum_metric_columns_and_trajectory_plots(results, tmp_path):
    out = tmp_path / "vi"
    subprocess.run([CLI, "run", str(ROOT / "experiments" / "pendulum-value-iteration.toml"), "--out", str(out),
                    "--quiet"], check=True)
    s = lara.plot.read_summary(out)
    assert s["first_upright_n"] == [1.0] and 20 < s["first_upright_mean"][0] < 200
    assert s["upright_steps_mean"][0] > 200  # the optimal policy balances for most of the trial
    png = lara.plot.plot_learning_curves([out], tmp_path / "upright.png", left="upright_steps")
    assert png.read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(ValueError, match="no upright_steps_mean"):
        lara.plot.plot_learning_curves([results], tmp_path / "x.png", left="upright_steps")
    traj = out / "trajectories" / "rep-0000-trial-0001.csv"
    columns, states, actions = lara.plot.read_trajectory(traj)
    assert states == ["theta", "theta_dot"] and actions == ["tau"] and len(columns["t"]) == 401
    assert lara.plot.main(["--trajectories", str(traj), str(traj), "--label", "a", "--label", "b",
                           "--out", str(tmp_path / "traj.png")]) == 0
    assert (tmp_path / "traj.png").stat().st_size > 5000
    with pytest.raises(ValueError, match="not a lara trajectory"):
        lara.plot.read_trajectory(out / "trials.csv")


@needs_cli
def test_value_maps_are_written_and_drawn(results, tmp_path):
    # experiments/double-integrator-lqr.toml sets value_map = [41, 41]: minus the LQR cost to go.
    vm = results / "values" / "rep-0000-trial-0001.csv"
    names, p, v, values = lara.plot.read_value_map(vm)
    assert names == ["p", "v"] and len(p) == 41 and len(v) == 41
    assert values[40][20] == pytest.approx(-lara.reference_cost("double-integrator"), rel=1e-9)  # (1, 0)
    assert lara.plot.main(["--values", str(vm), str(vm), "--out", str(tmp_path / "v.png")]) == 0
    assert (tmp_path / "v.png").stat().st_size > 5000
    with pytest.raises(ValueError, match="not a lara value map"):
        lara.plot.read_value_map(results / "summary.csv")


def test_plot_rejects_a_folder_without_summary(tmp_path):
    with pytest.raises(ValueError, match="no summary"):
        lara.plot.read_summary(tmp_path)
    assert lara.plot.main([str(tmp_path), "--out", str(tmp_path / "x.png")]) == 2
    with pytest.raises(ValueError, match="must end in .png or .svg"):
        lara.plot.plot_learning_curves([tmp_path], tmp_path / "x.pdf")


@needs_cli
def test_a_killed_run_resumes_to_the_same_bytes(tmp_path):
    # A run long enough to be caught midway: SIGKILL it once a replication file exists, then
    # --resume, and compare with an uninterrupted run of the same file.
    import signal
    import time
    exp = ROOT / "experiments" / "double-integrator-case.toml"
    args = ["--replications", "24", "--jobs", "1", "--quiet"]
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    subprocess.run([CLI, "run", str(exp), "--out", str(whole), *args], check=True)
    proc = subprocess.Popen([CLI, "run", str(exp), "--out", str(cut), *args])
    deadline = time.monotonic() + 60
    while not list((cut / "replications").glob("rep-*.csv")) and time.monotonic() < deadline:
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = len(list((cut / "replications").glob("rep-*.csv")))
    assert 1 <= done < 24, "the run was not caught midway"
    assert not (cut / "trials.csv").exists()
    subprocess.run([CLI, "run", str(exp), "--out", str(cut), *args, "--resume"], check=True)
    for name in ("trials.csv", "summary.csv"):
        assert (cut / name).read_bytes() == (whole / name).read_bytes()
    assert not list((cut / "replications").glob("*.tmp.*"))  # the killed writer's leftovers are swept


@needs_cli
def test_evaluation_plot_reads_evaluations_csv(tmp_path):
    exp = tmp_path / "e.toml"
    exp.write_text((ROOT / "experiments" / "double-integrator-cmac.toml").read_text()
                   + "\n[evaluation]\nevery = 2\nepisodes = 3\n")
    out = tmp_path / "e"
    subprocess.run([CLI, "run", str(exp), "--out", str(out), "--replications", "2", "--trials", "6", "--quiet"],
                   check=True)
    reps = lara.plot.read_evaluations(out)
    assert sorted(reps) == [0, 1] and [len(p) for p in reps.values()] == [3, 3]
    assert all(a[0] < b[0] for p in reps.values() for a, b in zip(p, p[1:]))  # training steps grow
    png = tmp_path / "eval.png"
    subprocess.run([sys.executable, "-m", "lara.plot", "--evaluations", str(out), "--reference", "LQR=-1.4394",
                    "--out", str(png)], check=True)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    bad = subprocess.run([sys.executable, "-m", "lara.plot", "--evaluations", str(out), "--reference", "oops"],
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "--reference must be NAME=RETURN" in bad.stderr
    none = subprocess.run([sys.executable, "-m", "lara.plot", "--evaluations", str(tmp_path)],
                          capture_output=True, text=True)
    assert none.returncode == 2 and "no evaluations.csv" in none.stderr
