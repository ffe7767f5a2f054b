# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""experiments/seeds.py, the multi-seed protocol tool: its per-seed figures equal those of the
runs it makes, and --set reaches the agent."""
import csv
import os
import pathlib
import statistics
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = os.environ.get("LARA_CLI")
TOOL = ROOT / "experiments" / "seeds.py"
FILE = ROOT / "experiments" / "double-integrator-cmac-skewed.toml"
pytestmark = pytest.mark.skipif(CLI is None, reason="set LARA_CLI to the lara program")


def tool(*args, out=None):
    command = [sys.executable, str(TOOL), str(FILE), "--optimum", "1.4394", "--trials", "4",
               "--replications", "3", "--lara", CLI, *args]
    if out is not None:
        command += ["--out", str(out)]
    return subprocess.run(command, capture_output=True, text=True)


def test_rows_are_the_runs_last_trial(tmp_path):
    done = tool("--seeds", "5-6", out=tmp_path / "scratch")
    assert done.returncode == 0, done.stderr
    rows = {int(line.split()[0]): line.split() for line in done.stdout.splitlines() if line.split()[0].isdigit()}
    assert sorted(rows) == [5, 6]
    for seed in (5, 6):
        subprocess.run([CLI, "run", str(FILE), "--seed", str(seed), "--trials", "4", "--replications", "3",
                        "--out", str(tmp_path / f"direct-{seed}"), "--quiet"], check=True)
        trials = list(csv.DictReader(open(tmp_path / f"direct-{seed}" / "trials.csv")))
        last = [float(r["cost"]) for r in trials if r["trial"] == "4"]
        assert float(rows[seed][1]) == pytest.approx(statistics.mean(last), abs=5e-4)
        assert float(rows[seed][2]) == pytest.approx(statistics.mean(last) / 1.4394, abs=5e-3)
    assert done.stdout.splitlines()[-1].startswith("ratio mean ")


def test_set_reaches_the_agent(tmp_path):
    base = tool("--seeds", "5", "--brief", out=tmp_path / "a")
    changed = tool("--seeds", "5", "--brief", "--set", "agent.alpha=0.05", out=tmp_path / "b")
    assert base.returncode == 0 and changed.returncode == 0, base.stderr + changed.stderr
    assert base.stdout != changed.stdout.split("  ")[-1]
    written = (tmp_path / "b" / "experiment.toml").read_text()
    assert "alpha = 0.05" in written


def test_bad_set_is_refused(tmp_path):
    done = tool("--seeds", "5", "--set", "agent.alpha", out=tmp_path / "c")
    assert done.returncode != 0
    assert "--set: expected key=value" in done.stderr
