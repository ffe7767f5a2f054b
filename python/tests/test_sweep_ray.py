# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""lara.sweep on Ray: a local Ray instance gives the same result table as the local backend,
and a run that kills its Ray worker is recorded as failed with its error."""
import pathlib
import sqlite3

import pytest

pytest.importorskip("pandas")
pytest.importorskip("pyDOE3")
pytest.importorskip("ray")

from lara import sweep

ROOT = pathlib.Path(__file__).resolve().parents[2]

SWEEP = f"""
[sweep]
name = "ray"
base = "{ROOT / 'experiments' / 'double-integrator-case.toml'}"
trials = 8
replications = 3
first_seed = 100
retries = 1

[[factor]]
name = "alpha"
key = "agent.alpha"
levels = [0.1, 0.3]

[[factor]]
name = "cases"
key = "agent.approximator.cases"
levels = [100, 300]

[[factor]]
name = "start"
role = "environment"
key = "problem.random_start"
levels = [false, true]

[[response]]
name = "late"
metric = "cost"
trials = [5, 8]
"""

COLUMNS = "key, point, replication, seed, levels, config, status, attempts, error, trials"


def table(store):
    return sqlite3.connect(store).execute(f"SELECT {COLUMNS} FROM runs ORDER BY key").fetchall()


def test_ray_and_local_backends_give_the_same_table(tmp_path, monkeypatch):
    here = str(pathlib.Path(__file__).parent)
    monkeypatch.syspath_prepend(here)
    monkeypatch.setenv("PYTHONPATH", here)  # for the Ray workers, which import the faulty runner by name
    import sweep_faults

    path = tmp_path / "ray.toml"
    path.write_text(SWEEP)
    local = sweep.run(path, store=tmp_path / "local.sqlite", jobs=2, quiet=True)
    on_ray = sweep.run(path, store=tmp_path / "ray.sqlite", jobs=2, backend="ray", quiet=True)
    assert (local.done, on_ray.done) == (24, 24)
    assert table(tmp_path / "ray.sqlite") == table(tmp_path / "local.sqlite")
    backends = sqlite3.connect(tmp_path / "ray.sqlite").execute("SELECT DISTINCT backend FROM runs").fetchall()
    assert backends == [("ray",)]
    # a run that kills its worker: Ray reports it for that run alone
    crashed = sweep.run(path, store=tmp_path / "crash.sqlite", jobs=2, backend="ray", quiet=True,
                        runner=sweep_faults.crasher)
    assert (crashed.done, crashed.failed) == (16, 8), crashed.errors[:1]
    assert all("seed 100" in where and "Ray" in error for where, error in crashed.errors)
