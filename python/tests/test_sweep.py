# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""lara.sweep: sweep files, designs, run keys, the SQLite store (resume, retries, kill -9),
the local backend against direct runs, export and the command line."""
import json
import math
import os
import pathlib
import random
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

pd = pytest.importorskip("pandas")
pytest.importorskip("pyDOE3")

import lara
from lara import sweep

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXPERIMENTS = ROOT / "experiments"


def write_sweep(tmp_path, body, name="t", base="double-integrator-cmac.toml", head=""):
    path = tmp_path / f"{name}.toml"
    path.write_text(f'[sweep]\nname = "{name}"\nbase = "{EXPERIMENTS / base}"\n{head}\n{body}')
    return path


SMALL = """
[[factor]]
name = "alpha"
key = "agent.alpha"
levels = [0.1, 0.3]

[[factor]]
name = "start"
role = "environment"
[factor.levels.fixed]
"problem.random_start" = false
[factor.levels.random]
"problem.random_start" = true

[[response]]
name = "early"
metric = "cost"
trials = [1, 3]

[[response]]
name = "late"
metric = "cost"
trials = [4, 6]
statistic = "median"

[[response]]
name = "exits"
metric = "terminated"
statistic = "sum"
"""


def small(tmp_path, replications=3, **kw):
    return write_sweep(tmp_path, SMALL, head=f"trials = 6\nreplications = {replications}\nfirst_seed = 100", **kw)


# --- the file -----------------------------------------------------------------------------------

def test_points_and_experiments(tmp_path):
    s = sweep.load_sweep(small(tmp_path))
    assert [dict(p) for p in s.points()] == [
        {"alpha": "0.1", "start": "fixed"}, {"alpha": "0.3", "start": "fixed"},
        {"alpha": "0.1", "start": "random"}, {"alpha": "0.3", "start": "random"}]
    runs = s.runs()
    assert len(runs) == 12 and len({r.key for r in runs}) == 12
    assert [r.seed for r in runs[:3]] == [100, 101, 102]
    config = runs[11].config
    assert config["agent"]["alpha"] == 0.3 and config["problem"]["random_start"] is True
    assert config["experiment"] == {"trials": 6, "replications": 1}
    assert "output" not in config  # the base's [output] is dropped


def test_key_is_that_of_the_resolved_configuration(tmp_path):
    s = sweep.load_sweep(small(tmp_path))
    run = s.runs()[0]
    assert sweep.load_sweep(small(tmp_path)).runs()[0].key == run.key  # stable
    explicit = json.loads(json.dumps(run.config))
    explicit["problem"]["mass"] = 1.0  # the default, spelt out
    explicit["agent"]["gamma"] = 1.0
    assert sweep.run_key(explicit, run.seed) == run.key
    explicit["problem"]["mass"] = 2.0
    assert sweep.run_key(explicit, run.seed) != run.key
    assert sweep.run_key(run.config, run.seed + 1) != run.key


def test_rules_apply_after_the_levels(tmp_path):
    path = write_sweep(tmp_path, SMALL + """
[[rule]]
when = { alpha = "0.3", start = "random" }
set = { "agent.lambda" = 0.5 }
""", head="trials = 6")
    s = sweep.load_sweep(path)
    lambdas = [s.experiment(p)["agent"]["lambda"] for p in s.points()]
    assert lambdas == [0.98, 0.98, 0.98, 0.5]


def test_fractional_and_gsd_designs(tmp_path):
    factors = "".join(f'[[factor]]\nname = "f{i}"\nkey = "agent.alpha"\nlevels = [0.1, 0.2]\n' for i in range(4))
    body = factors + '[[response]]\nname = "y"\nmetric = "cost"\n'
    s = sweep.load_sweep(write_sweep(tmp_path, body, head='design = "fractional"\ngenerators = "a b c abc"'))
    points = [dict(p) for p in s.points()]
    assert len(points) == 8
    for i in range(4):  # balanced: each level in half the points
        assert sum(p[f"f{i}"] == "0.1" for p in points) == 4
    for p in points:  # the defining relation d = abc
        signs = [1 if p[f"f{i}"] == "0.2" else -1 for i in range(4)]
        assert signs[3] == signs[0] * signs[1] * signs[2]
    three = body.replace("levels = [0.1, 0.2]", "levels = [0.1, 0.2, 0.3]", 1)
    g = sweep.load_sweep(write_sweep(tmp_path, three, name="g", head='design = "gsd"\nreduction = 2'))
    assert 0 < len(g.points()) < 3 * 2 * 2 * 2


@pytest.mark.parametrize("body, head, mention", [
    ("", "", "at least one [[factor]]"),
    ('[[factor]]\nname = "a"\nkey = "agent.alpha"\nlevels = [0.1]\n', "", "factor 'a'.levels: a factor needs at least 2"),
    ('[[factor]]\nname = "a"\nlevels = [0.1, 0.2]\n', "", "factor 'a'.key"),
    ('[[factor]]\nname = "a b"\nkey = "agent.alpha"\nlevels = [0.1, 0.2]\n', "", "factor[0].name"),
    ('[[factor]]\nname = "a"\nkey = "agent.alpha"\nlevels = [0.1, 0.2]\nrole = "noise"\n', "", "factor 'a'.role"),
    ('[[factor]]\nname = "a"\nkey = "agent.alpha"\nlevels = [0.1, 0.2]\n[[response]]\nname = "y"\nmetric = "cost"\n'
     'trials = [1, 99]\n', "trials = 6", "response[0].trials"),
    ('[[factor]]\nname = "a"\nkey = "agent.alpha"\nlevels = [0.1, 0.2]\n[[response]]\nname = "y"\nmetric = "cost"\n'
     'statistic = "mode"\n', "", "response[0].statistic"),
    ('[[factor]]\nname = "a"\nkey = "agent.alpha"\nlevels = [0.1, 0.2]\n[[response]]\nname = "y"\nmetric = "cost"\n'
     '[[rule]]\nwhen = { a = "0.5" }\nset = { "agent.lambda" = 0.5 }\n', "", "rule[0].when.a: '0.5' is not a level"),
    ('[[factor]]\nname = "a"\nkey = "agent.alpha"\nlevels = [0.1, 0.2]\n[[response]]\nname = "y"\nmetric = "cost"\n',
     "replications = 0", "sweep.replications"),
    ('[[factor]]\nname = "a"\nkey = "agent.alpha"\nlevels = [0.1, 0.2]\n[[response]]\nname = "y"\nmetric = "cost"\n',
     'design = "latin"', "sweep.design"),
    ('[[factor]]\nname = "a"\nkey = "agent.alpha"\nlevels = [0.1, 0.2]\n[[response]]\nname = "y"\nmetric = "cost"\n',
     'colour = "red"', "unknown key 'colour'"),
])
def test_bad_sweep_files_name_the_field(tmp_path, body, head, mention):
    with pytest.raises(sweep.SweepError) as err:
        sweep.load_sweep(write_sweep(tmp_path, body, head=head))
    assert mention in str(err.value)


def test_a_level_the_runner_refuses_is_named_before_anything_runs(tmp_path):
    path = write_sweep(tmp_path, '[[factor]]\nname = "a"\nkey = "agent.alpha"\nlevels = [0.1, -3.0]\n'
                                 '[[response]]\nname = "y"\nmetric = "cost"\n')
    with pytest.raises(sweep.SweepError) as err:
        sweep.run(path, store=tmp_path / "s.sqlite", jobs=1, quiet=True)
    assert "a=-3.0" in str(err.value) and "alpha" in str(err.value)
    assert not sweep.Store(tmp_path / "s.sqlite").statuses()


def test_not_toml_and_missing_base(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[sweep\n")
    with pytest.raises(sweep.SweepError, match="not valid TOML"):
        sweep.load_sweep(bad)
    with pytest.raises(sweep.SweepError, match="sweep.base: cannot read"):
        sweep.load_sweep(write_sweep(tmp_path, SMALL, base="no-such.toml"))


# --- running and the store ----------------------------------------------------------------------

def test_runs_equal_direct_runs_and_resume_skips_them(tmp_path):
    path = small(tmp_path)
    store = tmp_path / "s.sqlite"
    result = sweep.run(path, store=store, jobs=2, quiet=True)
    assert (result.total, result.done, result.failed) == (12, 12, 0)
    frame = sweep.runs_frame(path, store)
    # the oracle: the same experiment run directly, its trials.csv reduced by hand
    s = sweep.load_sweep(path)
    for run in (s.runs()[0], s.runs()[10]):
        direct = lara.run_experiment(run.config, seed=run.seed, out=tmp_path / f"direct-{run.point}-{run.seed}")
        cost = direct.trials["cost"].tolist()
        row = frame[frame.key == run.key].iloc[0]
        assert row["early"] == pytest.approx(sum(cost[:3]) / 3, rel=1e-12)
        assert row["late"] == pytest.approx(sorted(cost[3:6])[1], rel=1e-12)
        assert row["exits"] == (direct.trials["outcome"] == "terminated").sum()
    # a log response is the log of the same statistic; a non-positive one is named
    logged = write_sweep(tmp_path, SMALL + '[[response]]\nname = "log_early"\nmetric = "cost"\ntrials = [1, 3]\n'
                         'transform = "log"\n[[response]]\nname = "log_exits"\nmetric = "terminated"\n'
                         'transform = "log"\nstatistic = "min"\n', name="logged", head="trials = 6\nreplications = 3")
    assert sweep.load_sweep(logged).runs()[0].key == s.runs()[0].key  # responses are not part of the key
    with pytest.raises(sweep.SweepError, match="response 'log_exits': transform = \"log\" needs a positive"):
        sweep.runs_frame(logged, store)
    logged_frame = sweep.runs_frame(write_sweep(tmp_path, SMALL + '[[response]]\nname = "log_early"\n'
                                                'metric = "cost"\ntrials = [1, 3]\ntransform = "log"\n',
                                                name="logged2", head="trials = 6\nreplications = 3"), store)
    assert logged_frame["log_early"].tolist() == pytest.approx([math.log(v) for v in frame["early"]], rel=1e-12)
    before = sqlite3.connect(store).execute("SELECT key, trials FROM runs ORDER BY key").fetchall()
    again = sweep.run(path, store=store, jobs=2, quiet=True)
    assert again.done == 12
    assert sqlite3.connect(store).execute("SELECT key, trials FROM runs ORDER BY key").fetchall() == before
    # more replications: only the new ones run
    more = small(tmp_path, replications=4)
    stream = _Lines()
    sweep.run(more, store=store, jobs=1, stream=stream)
    assert "12/16" not in stream.text and stream.text.strip().endswith("ETA 0:00")
    assert sqlite3.connect(store).execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 16
    fewer = sweep.status(small(tmp_path, replications=2), store)  # a smaller sweep keeps the rest
    assert (fewer.total, fewer.done, fewer.other) == (8, 8, 8)
    assert "the store also keeps 8 rows" in str(fewer)


class _Lines:
    def __init__(self):
        self.text = ""

    def write(self, s):
        self.text += s

    def flush(self):
        pass


def test_failures_are_retried_then_recorded(tmp_path, monkeypatch):
    markers = tmp_path / "markers"
    markers.mkdir()
    monkeypatch.setenv("LARA_TEST_MARKERS", str(markers))
    monkeypatch.syspath_prepend(str(pathlib.Path(__file__).parent))
    import sweep_faults

    path = write_sweep(tmp_path, SMALL, head="trials = 6\nreplications = 5\nfirst_seed = 100\nretries = 2")
    store = tmp_path / "s.sqlite"
    result = sweep.run(path, store=store, jobs=2, quiet=True, runner=sweep_faults.faulty)
    assert (result.done, result.failed) == (16, 4)  # seed 102 at each of the 4 points
    assert all("seed 102" in where and "every attempt" in error for where, error in result.errors)
    rows = sweep.runs_frame(path, store)
    by_seed = {seed: group for seed, group in rows.groupby("seed")}
    assert (by_seed[102].status == "failed").all() and (by_seed[102].attempts == 3).all()
    assert by_seed[102].late.isna().all()
    # seed 101 always fails its first attempt, so "done" means it was tried again; the count is 2
    # unless that first failure was lost with a dying worker (then it is not charged)
    assert (by_seed[101].status == "done").all() and by_seed[101].attempts.isin([1, 2]).all()
    # a dying worker takes the runs beside it along: those are tried again one at a time, and
    # only a run that kills its worker on its own is charged the attempt (seed 103 once at
    # most: when it died alone); the runs beside it never are
    assert (by_seed[103].status == "done").all() and by_seed[103].attempts.isin([1, 2]).all()
    assert (rows[rows.seed.isin([100, 104])].attempts == 1).all()
    # a resumed sweep leaves recorded failures alone unless asked
    assert sweep.run(path, store=store, jobs=1, quiet=True).failed == 4
    healed = sweep.run(path, store=store, jobs=1, quiet=True, retry_failed=True)
    assert (healed.done, healed.failed) == (20, 0)
    with pytest.raises(sweep.SweepError, match="not in the store"):
        sweep.analyze(small(tmp_path, replications=6), store)


def test_a_run_that_fails_once_is_charged_two_attempts(tmp_path, monkeypatch):
    # no worker dies in this sweep, so every attempt's result arrives and is counted
    markers = tmp_path / "markers"
    markers.mkdir()
    monkeypatch.setenv("LARA_TEST_MARKERS", str(markers))
    monkeypatch.syspath_prepend(str(pathlib.Path(__file__).parent))
    import sweep_faults

    path = write_sweep(tmp_path, SMALL, head="trials = 6\nreplications = 2\nfirst_seed = 100\nretries = 2")
    store = tmp_path / "s.sqlite"
    result = sweep.run(path, store=store, jobs=2, quiet=True, runner=sweep_faults.faulty)
    assert (result.done, result.failed) == (8, 0)
    rows = sweep.runs_frame(path, store)
    assert (rows.status == "done").all()
    assert rows.set_index("seed").attempts.groupby(level=0).unique().map(list).to_dict() == {100: [1], 101: [2]}


def _sweep_cli(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "lara", "sweep", *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, **kw)


def _rows(store):
    if not store.exists():
        return 0
    db = sqlite3.connect(store, timeout=30)
    try:
        return db.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    except sqlite3.OperationalError:  # the table is not there yet
        return 0
    finally:
        db.close()


def test_kill_9_then_resume_loses_and_duplicates_nothing(tmp_path):
    path = write_sweep(tmp_path, SMALL.replace("levels = [0.1, 0.3]", "levels = [0.1, 0.2, 0.3]"),
                       head="trials = 80\nreplications = 12\nfirst_seed = 100")
    total = 3 * 2 * 12
    reference = tmp_path / "reference.sqlite"
    assert sweep.run(path, store=reference, jobs=2, quiet=True).done == total
    store = tmp_path / "killed.sqlite"
    rng = random.Random(7)
    counts = []
    for kill in range(6):
        proc = _sweep_cli("run", str(path), "--store", str(store), "--jobs", "2", "--quiet", start_new_session=True)
        if kill == 0:  # while it starts
            time.sleep(rng.uniform(0.1, 0.8))
        else:  # a few runs in, and at a random moment of the next one
            target = _rows(store) + rng.randint(2, 7)
            deadline = time.monotonic() + 120
            while _rows(store) < target and proc.poll() is None and time.monotonic() < deadline:
                time.sleep(0.01)
            time.sleep(rng.uniform(0.0, 0.1))
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its workers, at once
        proc.wait()
        counts.append(_rows(store))
    interrupted = [c for c in counts[1:] if 0 < c < total]
    assert len(interrupted) == 5, counts  # the kills landed while runs were going on
    assert counts == sorted(counts)  # nothing finished was lost
    done = _sweep_cli("run", str(path), "--store", str(store), "--jobs", "2", "--quiet")
    assert done.wait(timeout=300) == 0, done.stderr.read()
    db = sqlite3.connect(store)
    assert db.execute("SELECT COUNT(*), COUNT(DISTINCT key) FROM runs").fetchone() == (total, total)
    assert db.execute("SELECT COUNT(*) FROM runs WHERE status != 'done'").fetchone()[0] == 0
    keys = {r.key for r in sweep.load_sweep(path).runs()}
    assert {k for (k,) in db.execute("SELECT key FROM runs")} == keys
    columns = "key, point, replication, seed, levels, config, trials"
    assert (db.execute(f"SELECT {columns} FROM runs ORDER BY key").fetchall()
            == sqlite3.connect(reference).execute(f"SELECT {columns} FROM runs ORDER BY key").fetchall())
    pytest.importorskip("statsmodels")
    a = sweep.analyze(path, store, out=tmp_path / "report-killed")
    b = sweep.analyze(path, reference, out=tmp_path / "report-reference")
    files_a = sorted(p.name for p in a.parent.iterdir())
    assert files_a == sorted(p.name for p in b.parent.iterdir()) and "report.md" in files_a
    for name in files_a:
        assert (a.parent / name).read_bytes() == (b.parent / name).read_bytes(), name


def test_a_file_that_is_not_a_store_is_refused(tmp_path):
    bad = tmp_path / "bad.sqlite"
    bad.write_bytes(b"this is not a database" * 100)
    with pytest.raises(sweep.SweepError, match="not a lara sweep store"):
        sweep.Store(bad)
    newer = tmp_path / "newer.sqlite"
    sweep.Store(newer).close()
    sqlite3.connect(newer, isolation_level=None).execute("UPDATE meta SET value = '99' WHERE name = 'schema'")
    with pytest.raises(sweep.SweepError, match="store schema 99, this lara reads 1"):
        sweep.Store(newer)
    # a damaged row is named when it is read
    path = small(tmp_path, replications=1)
    store = tmp_path / "s.sqlite"
    sweep.run(path, store=store, jobs=1, quiet=True)
    key = sweep.load_sweep(path).runs()[2].key
    sqlite3.connect(store, isolation_level=None).execute("UPDATE runs SET trials = '{\"cost\": [1,' WHERE key = ?",
                                                         (key,))
    with pytest.raises(sweep.SweepError, match=f"run {key[:12]}: its trials are not JSON"):
        sweep.runs_frame(path, store)


# --- export and the command line -----------------------------------------------------------------

def test_export_csv_and_parquet(tmp_path):
    path = small(tmp_path, replications=2)
    store = tmp_path / "s.sqlite"
    sweep.run(path, store=store, jobs=1, quiet=True)
    frame = sweep.runs_frame(path, store)
    csv_file = sweep.export(path, tmp_path / "out" / "runs.csv", store)
    back = pd.read_csv(csv_file)
    assert back["late"].tolist() == pytest.approx(frame["late"].tolist(), rel=1e-12)
    assert back["alpha"].astype(str).tolist() == frame["alpha"].tolist()
    pytest.importorskip("pyarrow")
    trials = sweep.export(path, tmp_path / "trials.parquet", store, trials=True)
    t = pd.read_parquet(trials)
    assert len(t) == 8 * 6 and t["trial"].tolist()[:6] == [1, 2, 3, 4, 5, 6]
    assert t.groupby("point").size().tolist() == [12, 12, 12, 12]
    with pytest.raises(sweep.SweepError, match="writes .csv or .parquet"):
        sweep.export(path, tmp_path / "runs.xlsx", store)
    assert sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(".")) == []  # no temporaries left


def test_command_line(tmp_path):
    path = small(tmp_path, replications=1)
    store = tmp_path / "s.sqlite"

    def cli(*args):
        return subprocess.run([sys.executable, "-m", "lara", "sweep", *args], capture_output=True, text=True)

    status = cli("status", str(path), "--store", str(store))
    assert status.returncode == 0 and "4 runs, 0 done, 0 failed, 4 to run" in status.stdout
    done = cli("run", str(path), "--store", str(store), "--jobs", "1")
    assert done.returncode == 0, done.stderr
    assert "4 runs, 4 done" in done.stdout and "ETA" in done.stderr
    bad = cli("run", str(tmp_path / "missing.toml"))
    assert bad.returncode == 2 and "cannot read the sweep file" in bad.stderr
    wrong = cli("run", str(path), "--store", str(store), "--address", "127.0.0.1:6379")
    assert wrong.returncode == 2 and "address" in wrong.stderr


def test_a_run_that_always_kills_its_worker_is_recorded_as_failed(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(pathlib.Path(__file__).parent))
    import sweep_faults

    path = write_sweep(tmp_path, SMALL, head="trials = 6\nreplications = 3\nfirst_seed = 100\nretries = 1")
    result = sweep.run(path, store=tmp_path / "s.sqlite", jobs=2, quiet=True, runner=sweep_faults.crasher)
    assert (result.done, result.failed) == (8, 4)
    assert all("seed 100" in where and "worker process died" in error for where, error in result.errors)
    rows = sweep.runs_frame(path, tmp_path / "s.sqlite")
    assert (rows[rows.seed == 100].attempts == 2).all() and (rows[rows.seed != 100].attempts == 1).all()
