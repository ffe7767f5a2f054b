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


def test_plot_rejects_a_folder_without_summary(tmp_path):
    with pytest.raises(ValueError, match="no summary"):
        lara.plot.read_summary(tmp_path)
    assert lara.plot.main([str(tmp_path), "--out", str(tmp_path / "x.png")]) == 2
    with pytest.raises(ValueError, match="must end in .png or .svg"):
        lara.plot.plot_learning_curves([tmp_path], tmp_path / "x.pdf")
