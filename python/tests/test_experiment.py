# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
import os
import pathlib
import subprocess

import pytest

import lara

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = os.environ.get("LARA_CLI")

SMALL = {
    "experiment": {"name": "small", "trials": 5, "replications": 3, "seed": 4},
    "problem": {"name": "double-integrator"},
    "agent": {"name": "sarsa", "alpha": 0.5, "lambda": 0.9,
              "search": {"count": 9, "exploration": "greedy"},
              "approximator": {"kind": "cmac", "tilings": 8, "resolution": [8, 8, 4]}},
}


def test_a_dict_runs_and_returns_dataframes(tmp_path):
    r = lara.run_experiment(SMALL, out=tmp_path / "small", jobs=2)
    assert r.complete and r.replications_done == 3
    assert len(r.trials) == 15
    assert list(r.summary["trial"]) == [1, 2, 3, 4, 5]


@pytest.mark.skipif(CLI is None, reason="set LARA_CLI to the lara program")
def test_python_and_the_cli_write_the_same_results(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text(lara.experiment.to_toml(SMALL))
    subprocess.run([CLI, "run", str(path), "--out", str(tmp_path / "cli"), "--quiet", "--jobs", "1"], check=True)
    lara.run_experiment(path, out=tmp_path / "py", jobs=2)
    for name in ("trials.csv", "summary.csv"):
        assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "py" / name).read_bytes()


def test_bad_experiments_name_the_key():
    bad = {**SMALL, "experiment": {**SMALL["experiment"], "trails": 3}}
    with pytest.raises(ValueError, match="unknown key 'experiment.trails'"):
        lara.run_experiment(bad)
    bad = {**SMALL, "agent": {**SMALL["agent"], "alpha": 2.0}}
    with pytest.raises(ValueError, match=r"agent.alpha must be in \(0, 1\], got 2"):
        lara.run_experiment(bad)
    with pytest.raises(ValueError, match="cannot open the experiment file"):
        lara.run_experiment("no-such.toml")
    with pytest.raises(ValueError, match="must be finite"):
        lara.run_experiment({**SMALL, "agent": {**SMALL["agent"], "alpha": float("nan")}})
