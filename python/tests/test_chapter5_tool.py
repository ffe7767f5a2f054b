# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""experiments/chapter5.py, the chapter-5 table and Study 1: the figures it prints are those
computed directly from the runs' trials.csv (test worlds only, world by world), and the
experiment files it writes cross the world sequence it says."""
import csv
import json
import os
import pathlib
import statistics
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = os.environ.get("LARA_CLI")
TOOL = ROOT / "experiments" / "chapter5.py"
sys.path.insert(0, str(ROOT / "experiments"))
import chapter5  # noqa: E402

pytestmark = pytest.mark.skipif(CLI is None, reason="set LARA_CLI to the lara program")

FIXED = {"goal_gain": 1.0, "obstacle_gain": 0.3, "sphere_of_influence": 1.5, "noise_gain": 0.6,
         "noise_persistence": 40}


def tool(*args, out):
    env = dict(os.environ, LARA_CLI=CLI)
    done = subprocess.run([sys.executable, str(TOOL), *args, "--out", str(out)], capture_output=True, text=True,
                          env=env)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_experiment_text_crosses_the_sequence(tmp_path):
    text = chapter5.experiment_text("sins", {"learning_trials": 2, "cases": {"window": 2}}, {"clutter": 0.05},
                                    [(0, 2), (5000, 1)], 3, 1)
    assert "world_sequence = [[0, 2], [5000, 1]]" in text and "[agent.cases]" in text
    rows = chapter5.run(tmp_path / "run", text)
    assert [int(r["trial"]) for r in rows] == [1, 2, 3]
    worlds = chapter5.per_world(rows, 3, 1)
    assert worlds[0]["solved"] == [float(rows[2]["reached_goal"])]


def test_table_is_the_runs(tmp_path):
    tuned = tmp_path / "tuned.json"
    tuned.write_text(json.dumps({"overall": {"set": FIXED}, "per_level": {"0.1": {"set": FIXED}}}))
    stdout = tool("table", "--levels", "0.1", "--seeds", "7-8", "--train-worlds", "2", "--test-worlds", "3",
                  "--passes", "1", "--tuned", str(tuned), out=tmp_path)
    table, paired = stdout.split("\n\n")
    cells = [{line.split("|")[1].strip(): line.split("|")[2].strip() for line in part.splitlines()
              if line.startswith("| ") and not line.startswith("| agent")} for part in (table, paired)]
    rows = cells[0]
    assert set(rows) == {"fixed-default", "fixed-best-overall", "fixed-tuned-per-level", "hand-cases",
                         "learning-momentum", "sins-frozen", "sins-learning", "sins-centred-frozen",
                         "sins-centred-learning", "sins-levelling-frozen", "sins-levelling-learning"}
    assert set(cells[1]) == set(rows) - {"fixed-best-overall"}
    shares_per_world = {}
    for name, cell in rows.items():
        trials = {seed: list(csv.DictReader(open(tmp_path / "table" / "0.1" / name / f"seed-{seed}" / "results" /
                                                 "trials.csv"))) for seed in (7, 8)}
        first = 3 if name.startswith("sins") else 1  # SINS crosses the two training worlds first
        by_seed = {seed: [r for r in rows if int(r["trial"]) >= first] for seed, rows in trials.items()}
        test = by_seed[7] + by_seed[8]
        assert len(test) == 2 * 3
        per_world = [statistics.mean(float(r["reached_goal"]) for r in test if int(r["trial"]) == first + k)
                     for k in range(3)]
        assert cell.startswith(f"{100 * statistics.mean(per_world):.0f} ± ")
        shares_per_world[name] = per_world
        shares = sorted(statistics.mean(float(r["reached_goal"]) for r in rows) for rows in by_seed.values())
        assert f"[{100 * shares[0]:.0f}–{100 * shares[1]:.0f}]" in cell
        collisions = statistics.mean(
            statistics.mean(float(r["collisions"]) for r in test if int(r["trial"]) == first + k) for k in range(3))
        assert f"({collisions:.2f} coll.)" in cell
    # The paired table: each agent minus the best fixed set, world by world.
    for name, cell in cells[1].items():
        d = [a - b for a, b in zip(shares_per_world[name], shares_per_world["fixed-best-overall"])]
        assert cell.startswith(f"{100 * statistics.mean(d):+.1f} ± ")
    text = (tmp_path / "table" / "0.1" / "sins-frozen" / "seed-8" / "experiment.toml").read_text()
    assert "world_sequence = [[0, 2], [5000, 3]]" in text and "learning_trials = 2" in text and "seed = 8" in text
    text = (tmp_path / "table" / "0.1" / "sins-levelling-frozen" / "seed-8" / "experiment.toml").read_text()
    assert "[agent.cases]\nadaptation_half_life = 2.0\nmax_cases = 200\n" in text


def test_study1_writes_one_row_per_world(tmp_path):
    stdout = tool("study1", "--levels", "0.05", "--seeds", "7", "--train-worlds", "2", "--test-worlds", "2",
                  "--passes", "2", out=tmp_path)
    assert "| history |" in stdout
    rows = list(csv.DictReader(open(tmp_path / "study1.csv")))
    # 9 cells x 1 replication x (2 learning + 2 maturity) worlds; the second training pass is left out.
    assert len(rows) == 9 * 4
    cell = [r for r in rows if r["inputs"] == "current" and r["selection"] == "greedy"]
    assert [(r["phase"], r["world_seed"]) for r in cell] == [("learning", "0"), ("learning", "1"),
                                                             ("maturity", "5000"), ("maturity", "5001")]
    assert {r["seed"] for r in rows} == {"7"}
    trials = list(csv.DictReader(open(tmp_path / "study1" / "0.05" / "current-greedy" / "seed-7" / "results" /
                                      "trials.csv")))
    assert [r["solved"] for r in cell] == [str(int(float(t["reached_goal"]))) for t in trials if t["trial"] in {"1", "2", "5", "6"}]


def test_trap_configuration_and_its_candidate_sets():
    keys = chapter5.file_sins_keys(chapter5.TRAP_SINS_FILE)
    assert "name" not in keys and "learning_trials" not in keys
    sets = chapter5.candidate_sets(keys)
    levels = [keys[k] for k in ("goal_levels", "obstacle_levels", "sphere_levels", "noise_levels")]
    assert len(sets) == len(levels[0]) * len(levels[1]) * len(levels[2]) * len(levels[3])
    # Goal varies slowest and noise fastest (the order sins_candidates documents).
    assert [s["noise_gain"] for s in sets[:len(levels[3])]] == levels[3]
    assert all(s["goal_gain"] == levels[0][0] for s in sets[:len(sets) // len(levels[0])])
    assert {s["noise_persistence"] for s in sets} == {keys["noise_persistence"]}
    with pytest.raises(SystemExit, match="noise_levels"):
        chapter5.candidate_sets({k: v for k, v in keys.items() if k != "noise_levels"})


def test_headroom_is_the_runs(tmp_path):
    stdout = tool("headroom", "--levels", "0.1", "--seeds", "3-4", "--test-worlds", "2", out=tmp_path)
    folder = tmp_path / "headroom" / "0.1"

    def outcomes(seed, name):
        rows = list(csv.DictReader(open(folder / f"seed-{seed}" / name / "results" / "trials.csv")))
        return [float(r["reached_goal"]) for r in sorted(rows, key=lambda r: int(r["trial"]))]

    names = [chapter5.set_name(p) for p in chapter5.fixed_sets()]
    for seed in (3, 4):
        runs = {n: outcomes(seed, n) for n in names}
        assert all(len(r) == 2 for r in runs.values())
        best = max(runs, key=lambda n: sum(runs[n]))  # the first of the best, as the tool's max
        assert f"clutter 0.1 seed {seed}: best single set {best} solves {statistics.mean(runs[best]):.2f}" in stdout
        every = [max(r[w] for r in runs.values()) for w in range(2)]
        assert f"all {len(names)} sets together: {statistics.mean(every):.2f}" in stdout
    lines = [line for line in stdout.splitlines() if "noise draws" in line]
    assert len(lines) == 5
    best = max(names, key=lambda n: sum(outcomes(3, n)))
    union = [max(outcomes(s, best)[w] for s in range(3, 8)) for w in range(2)]
    assert lines[-1].endswith(f": {statistics.mean(union):.2f}")
