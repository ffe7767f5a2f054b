# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""experiments/chapter6.py, the chapter-6 table: its figures equal those computed directly from
the runs' trials.csv, split by the drawn mass, and the paired difference to a baseline; and the
belief functions the figures use agree with the agents' beliefs."""
import csv
import os
import pathlib
import statistics
import subprocess
import sys

import pytest

import lara

ROOT = pathlib.Path(__file__).resolve().parents[2]
CLI = os.environ.get("LARA_CLI")
TOOL = ROOT / "experiments" / "chapter6.py"

SMALL = """[experiment]
trials = 4
replications = 6
seed = 1

[problem]
name = "double-integrator-unknown-mass"
prior_light = 0.6

[agent]
name = "{agent}"
"""


def direct(folder: pathlib.Path, window=(2, 4)):
    rows = [r for r in csv.DictReader(open(folder / "trials.csv")) if window[0] <= int(r["trial"]) <= window[1]]
    cost = lambda keep: statistics.mean(float(r["cost"]) for r in rows if keep(r))
    return cost(lambda r: True), cost(lambda r: float(r["mass"]) < 1.25), cost(lambda r: float(r["mass"]) > 1.25)


@pytest.mark.skipif(CLI is None, reason="set LARA_CLI to the lara program")
def test_table_is_the_runs(tmp_path):
    files = {}
    for agent in ("certainty-equivalence", "cautious"):
        files[agent] = tmp_path / f"{agent}.toml"
        files[agent].write_text(SMALL.format(agent=agent))
    done = subprocess.run([sys.executable, str(TOOL), str(files["cautious"]), "--seeds", "3-4", "--window", "2-4",
                           "--baseline", str(files["certainty-equivalence"]), "--out", str(tmp_path / "runs"),
                           "--lara", CLI], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    row = next(line for line in done.stdout.splitlines() if line.startswith("| cautious |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    per_seed = {s: direct(tmp_path / "runs" / "cautious" / f"seed-{s}") for s in (3, 4)}
    base = {s: direct(tmp_path / "runs" / "certainty-equivalence" / f"seed-{s}") for s in (3, 4)}
    for column, k in ((1, 0), (2, 1), (3, 2)):
        mean = float(cells[column].split(" ± ")[0])
        assert mean == pytest.approx(statistics.mean(v[k] for v in per_seed.values()), abs=5e-4)
        low, high = cells[column].split("[")[1].rstrip("]").split(", ")
        assert float(low) == pytest.approx(min(v[k] for v in per_seed.values()), abs=5e-4)
        assert float(high) == pytest.approx(max(v[k] for v in per_seed.values()), abs=5e-4)
    paired = float(cells[5].split(" ± ")[0])
    assert paired == pytest.approx(statistics.mean(per_seed[s][0] - base[s][0] for s in (3, 4)), abs=5e-4)
    # The seeds' own runs: the same seed gives the same masses whichever agent runs.
    masses = lambda f: [r["mass"] for r in csv.DictReader(open(f / "trials.csv"))]
    assert masses(tmp_path / "runs" / "cautious" / "seed-3") == masses(tmp_path / "runs" / "certainty-equivalence" / "seed-3")


@pytest.mark.skipif(CLI is None, reason="set LARA_CLI to the lara program")
def test_replications_override_the_files_count(tmp_path):
    path = tmp_path / "cautious.toml"
    path.write_text(SMALL.format(agent="cautious"))
    done = subprocess.run([sys.executable, str(TOOL), str(path), "--seeds", "3", "--window", "2-4", "--replications",
                           "2", "--out", str(tmp_path / "runs"), "--lara", CLI], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    folder = tmp_path / "runs" / "cautious" / "seed-3-r2"
    assert {r["replication"] for r in csv.DictReader(open(folder / "trials.csv"))} == {"0", "1"}
    row = next(line for line in done.stdout.splitlines() if line.startswith("| cautious |"))
    assert float(row.strip("|").split("|")[1].split(" ± ")[0]) == pytest.approx(direct(folder)[0], abs=5e-4)


def test_belief_functions_match_the_exact_updates():
    # Two hypotheses: the odds multiply by the likelihood ratio.
    h, dv, noise = 0.05, 0.06, 0.1
    b = lara.posterior_light(0.3, h, dv, 0.5, 2.0, noise)
    import math
    like = lambda theta: math.exp(-0.5 * ((dv - h * theta) / noise) ** 2)
    assert b == pytest.approx(0.3 * like(2.0) / (0.3 * like(2.0) + 0.7 * like(0.5)), rel=1e-12)
    # Gaussian: precisions add.
    mean, std = lara.posterior_inverse_mass(1.25, 0.3, h, dv, noise)
    assert 1 / std**2 == pytest.approx(1 / 0.3**2 + h**2 / noise**2, rel=1e-12)
    assert mean == pytest.approx(std**2 * (1.25 / 0.3**2 + h * dv / noise**2), rel=1e-12)
    m, sd = lara.mass_moments(1.25, 0.01, 0.05, 2.45)
    assert m == pytest.approx(1 / 1.25, rel=1e-3) and sd == pytest.approx(0.01 / 1.25**2, rel=1e-2)
    nodes, weights = lara.gauss_hermite(5)
    assert sum(weights) == pytest.approx(1.0) and sum(w * x * x for w, x in zip(weights, nodes)) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="noise must be positive"):
        lara.posterior_light(0.5, h, dv, 0.5, 2.0, 0.0)
    with pytest.raises(ValueError, match="prior_light must be in"):
        lara.posterior_light(1.5, h, dv, 0.5, 2.0, noise)
    with pytest.raises(ValueError, match="h and dv must be finite"):
        lara.posterior_inverse_mass(1.0, 0.1, float("nan"), dv, noise)


def test_agents_and_problem_from_python():
    params = {"preset": "unknown-parameter"}
    first = lara.run_trial("double-integrator-unknown-mass", "dual", seed=5, problem_params=params)
    again = lara.run_trial("double-integrator-unknown-mass", "dual", seed=5, problem_params=params)
    assert first.cost == again.cost and first.steps == 60
    # The same trial from the command line gives the same number.
    if CLI is not None:
        out = subprocess.run([CLI, "run", "double-integrator-unknown-mass", "--agent", "dual", "--seed", "5",
                              "--preset", "unknown-parameter"], capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        assert f"cost: {first.cost:.6f}" in out.stdout
    assert "belief-value-iteration" not in lara.agent_names("double-integrator") and \
        {"dual", "cautious", "certainty-equivalence", "belief-value-iteration"} <= set(
            lara.agent_names("double-integrator-unknown-mass"))


def test_the_frontier_tool_sets_the_belief_start_and_the_mass_and_keeps_the_rest():
    import importlib.util
    import tomllib
    spec = importlib.util.spec_from_file_location("chapter6_frontier", ROOT / "experiments" / "chapter6-frontier.py")
    tool = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(ROOT / "experiments"))
    spec.loader.exec_module(tool)
    text = (ROOT / "experiments" / "unknown-mass-bayes.toml").read_text()
    original = tomllib.loads(text)
    for prior, mass, assume in ((0.9, 0.5, None), (0.8, 2.0, "most-likely")):
        changed = tomllib.loads(tool.variant(text, prior, mass, assume))
        assert changed["problem"]["prior_light"] == prior and changed["problem"]["true_mass"] == mass
        assert changed["agent"].get("assume") == assume
        for section in original:
            for key, value in original[section].items():
                if key not in ("prior_light", "true_mass"):
                    assert changed[section][key] == value, (section, key)
    # Setting a key twice replaces it rather than adding a second line.
    twice = tool.variant(tool.variant(text, 0.9, 0.5), 0.95, 2.0)
    assert twice.count("prior_light =") == 1 and tomllib.loads(twice)["problem"]["prior_light"] == 0.95
