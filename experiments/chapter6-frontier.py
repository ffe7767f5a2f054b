#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The light/heavy trade-off of the non-learning planners of the two-hypothesis problem.

    python3 experiments/chapter6-frontier.py [--seeds 100-109] [--priors 0.8,0.85,0.9,0.95]
        [--replications R] [--out DIR]

The Bayes-optimal agent (experiments/unknown-mass-bayes.toml) plans from a belief that starts
at the problem's P(light). Started from a larger P(light) it weighs the light car more: its light
trials get cheaper and its heavy trials dearer. Its solved program over (p, v, P(light)) does
not depend on the prior, so the problem's prior_light sets where the belief starts and nothing
else. Each prior runs twice per seed, once with every trial's mass fixed light (true_mass 0.5)
and once heavy (2), so the two costs come from all trials of each run, not from the fifth of
them that a drawn heavy mass gives; the agents keep nothing between trials, so every trial
counts (window 1-50). Box-aware certainty equivalence (assume = "most-likely", prior 0.8) is the
baseline: each row gives the mean cost per trial over the seeds on light and heavy trials with
its 95% Student-t interval, the prior-weighted mean 0.8 light + 0.2 heavy, and the paired
differences to the baseline over the same seeds (same seed: same gusts trial by trial).
Stdlib only; runs go to --out (default a temporary folder).
"""
import argparse
import os
import pathlib
import re
import statistics
import sys
import tempfile

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from chapter6 import interval, run_file  # noqa: E402
from seeds import parse_range  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
PRIOR = 0.8  # the experiment files' P(light), the weight of the light trials in the mean
MASSES = {"light": 0.5, "heavy": 2.0}
EVERY_TRIAL = (1, 10**9)  # the window of chapter6.run_file that keeps every trial


def set_key(text: str, section: str, key: str, value: str) -> str:
    """`text` with `key = value` in its [section], replacing the key's line if it has one."""
    head = f"[{section}]\n"
    start = text.index(head) + len(head)
    end = text.find("\n[", start)
    end = len(text) if end < 0 else end + 1
    line = f"{key} = {value}\n"
    body, n = re.subn(rf"(?m)^{re.escape(key)}\s*=.*\n", line, text[start:end])
    return text[:start] + (body if n else line + body) + text[end:]


def variant(text: str, prior_light: float, true_mass: float, assume: str | None = None) -> str:
    """The Bayes file's text with the problem's prior_light and true_mass (and the agent's
    `assume`) set."""
    text = set_key(text, "problem", "prior_light", repr(prior_light))
    text = set_key(text, "problem", "true_mass", repr(true_mass))
    if assume:
        text = set_key(text, "agent", "assume", f'"{assume}"')
    return text


def row(name: str, light: list[float], heavy: list[float], base: tuple[list[float], list[float]]) -> str:
    cells = [name]
    for values in (light, heavy):
        m, h = interval(values)
        cells.append(f"{m:.3f} ± {h:.3f}")
    cells.append(f"{PRIOR * statistics.mean(light) + (1 - PRIOR) * statistics.mean(heavy):.3f}")
    dl = [a - b for a, b in zip(light, base[0])]
    dh = [a - b for a, b in zip(heavy, base[1])]
    m, h = interval(dl)
    cells.append(f"{m:+.3f} ± {h:.3f} ({m / statistics.mean(base[0]):+.1%})")
    m, h = interval(dh)
    cells.append(f"{m:+.2f} ± {h:.2f}")
    m, h = interval([PRIOR * a + (1 - PRIOR) * b for a, b in zip(dl, dh)])
    cells.append(f"{m:+.3f} ± {h:.3f}")
    return "| " + " | ".join(cells) + " |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="100-109")
    parser.add_argument("--priors", default="0.8,0.85,0.9,0.95")
    parser.add_argument("--replications", type=int)
    parser.add_argument("--out", type=pathlib.Path)
    parser.add_argument("--lara", default=os.environ.get("LARA_CLI", "build/release/apps/lara"))
    args = parser.parse_args()
    seeds = parse_range(args.seeds)
    priors = [float(p) for p in args.priors.split(",")]
    for p in priors:
        if not 0.0 < p < 1.0:
            sys.exit(f"--priors: {p} is not in (0, 1)")
    scratch = args.out or pathlib.Path(tempfile.mkdtemp(prefix="lara-frontier-"))
    scratch.mkdir(parents=True, exist_ok=True)
    text = (HERE / "unknown-mass-bayes.toml").read_text()

    def costs(name: str, prior: float, assume: str | None = None) -> tuple[list[float], ...]:
        out = []
        for kind, mass in MASSES.items():
            config = scratch / f"{name}-{kind}.toml"
            config.write_text(variant(text, prior, mass, assume))
            per_seed = run_file(config, seeds, EVERY_TRIAL, scratch, args.lara, args.replications)
            out.append([per_seed[s]["all"] for s in seeds])
        return tuple(out)

    base = costs("most-likely", PRIOR, "most-likely")
    print(f"all 50 trials, seeds {args.seeds}, the mass fixed per run (mean over seeds, 95% CI)")
    print("| agent | light | heavy | 0.8 light + 0.2 heavy | light - CE | heavy - CE | weighted - CE |")
    print("|---|---|---|---|---|---|---|")
    print(row("certainty equivalence (most likely)", *base, base))
    for p in priors:
        print(row(f"Bayes-optimal program, belief from {p:g}", *costs(f"bayes-{p:g}", p), base), flush=True)


if __name__ == "__main__":
    main()
