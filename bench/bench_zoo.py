#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""Training time of lara's Gymnasium benchmark learners against the Stable-Baselines3 zoo's SAC
on the same CPU, seconds per 10,000 environment steps.

    .venv/bin/python bench/bench_zoo.py --zoo-python /path/to/python [--repeats 5] [--steps 3000] [--lara-steps 20000]

--zoo-python is an interpreter with torch and stable-baselines3 installed (lara does not depend
on them; for example `python3 -m venv /tmp/zoo && /tmp/zoo/bin/pip install torch
stable-baselines3`). Each repeat times, interleaved:

* lara: the experiment file docs/benchmarks-gymnasium.md reports for that environment
  (experiments/gymnasium/pendulum-v1-lookahead.toml, mountain-car-continuous-cmac.toml), one
  replication, its greedy evaluation episodes left out, trials enough for about --lara-steps
  environment steps (more than SAC's: the run's set-up and files are counted, and are cheap
  only against many steps), in this process through lara.run_experiment;
* SAC with the zoo's hyperparameters for that environment (hyperparams/sac.yml), a fresh model
  trained for --steps steps (model.learn), timed inside a --zoo-python process so that
  importing torch is not counted.

Both are scaled to 10,000 steps. SAC's first steps before learning_starts (100 and 0) do no
gradient steps, so a short --steps slightly flatters it. torch uses the cores it finds; lara's
learner one thread.
"""

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
import time
import tomllib

import numpy as np

import lara

ROOT = pathlib.Path(__file__).resolve().parents[1]

# The zoo's SAC settings (rl-baselines3-zoo, hyperparams/sac.yml) for each environment, as
# keyword arguments of stable_baselines3.SAC; the rest are SB3's defaults.
ZOO_SAC = {
    "Pendulum-v1": "dict(learning_rate=1e-3)",
    "MountainCarContinuous-v0": ("dict(learning_rate=3e-4, buffer_size=50_000, batch_size=512, ent_coef=0.1, "
                                 "train_freq=32, gradient_steps=32, gamma=0.9999, tau=0.01, learning_starts=0, "
                                 "use_sde=True, policy_kwargs=dict(log_std_init=-3.67, net_arch=[64, 64]))"),
}

LARA_FILES = {
    "Pendulum-v1": ROOT / "experiments" / "gymnasium" / "pendulum-v1-lookahead.toml",
    "MountainCarContinuous-v0": ROOT / "experiments" / "gymnasium" / "mountain-car-continuous-cmac.toml",
}

SAC_SNIPPET = """
import sys, time
import gymnasium
from stable_baselines3 import SAC
env_id, steps, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
model = SAC("MlpPolicy", gymnasium.make(env_id), seed=seed, verbose=0, device="cpu", **{kwargs})
t0 = time.perf_counter()
model.learn(total_timesteps=steps)
print(time.perf_counter() - t0)
"""


def lara_seconds_per_10k(env_id, steps, seed):
    config = tomllib.loads(LARA_FILES[env_id].read_text())
    config.pop("evaluation", None)
    config["experiment"].update(replications=1, seed=seed)
    # about `steps` steps: Pendulum's trials are 200 steps; MountainCar's get shorter as it learns
    config["experiment"]["trials"] = max(1, steps // 200) if env_id == "Pendulum-v1" else max(1, steps // 400)
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        result = lara.run_experiment(config, out=out, jobs=1)
        elapsed = time.perf_counter() - t0
    return elapsed / int(result.trials.steps.sum()) * 10_000


def sac_seconds_per_10k(zoo_python, env_id, steps, seed):
    code = SAC_SNIPPET.replace("{kwargs}", ZOO_SAC[env_id])
    out = subprocess.run([zoo_python, "-c", code, env_id, str(steps), str(seed)], check=True,
                         capture_output=True, text=True).stdout
    return float(out.strip().splitlines()[-1]) / steps * 10_000


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--zoo-python", required=True, help="a Python with torch and stable-baselines3")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--steps", type=int, default=3000, help="SAC's environment steps timed per repeat")
    parser.add_argument("--lara-steps", type=int, default=20_000, help="lara's, about")
    parser.add_argument("--env", action="append", choices=sorted(ZOO_SAC),
                        help="environments (default: all)")
    args = parser.parse_args()
    if args.repeats < 1 or args.steps < 200 or args.lara_steps < 200:
        parser.error("--repeats must be >= 1, --steps and --lara-steps >= 200")
    versions = subprocess.run([args.zoo_python, "-c", "import torch, stable_baselines3 as s; "
                               "print(torch.__version__, s.__version__, torch.get_num_threads())"],
                              capture_output=True, text=True)
    if versions.returncode != 0:
        sys.exit(f"--zoo-python {args.zoo_python}: cannot import torch and stable_baselines3:\n{versions.stderr}")
    torch_version, sb3_version, threads = versions.stdout.split()
    print(f"lara {lara.__version__}; torch {torch_version} ({threads} threads), stable-baselines3 {sb3_version}; "
          f"{args.lara_steps} (lara, about) and {args.steps} (SAC) steps per repeat, {args.repeats} interleaved repeats")
    figures = {}
    for env_id in args.env or sorted(ZOO_SAC):
        times = {"lara": [], "SAC (zoo settings)": []}
        for r in range(args.repeats):
            times["lara"].append(lara_seconds_per_10k(env_id, args.lara_steps, seed=1 + r))
            times["SAC (zoo settings)"].append(sac_seconds_per_10k(args.zoo_python, env_id, args.steps, seed=1 + r))
            print(f"  {env_id} repeat {r + 1}/{args.repeats}: lara {times['lara'][-1]:.2f}s, "
                  f"SAC {times['SAC (zoo settings)'][-1]:.1f}s per 10k", file=sys.stderr, flush=True)
        print(f"{env_id} ({LARA_FILES[env_id].name}): seconds per 10,000 environment steps")
        print(f"  {'':22s} {'min':>9s} {'median':>9s}")
        for name, ts in times.items():
            print(f"  {name:22s} {min(ts):8.2f}s {np.median(ts):8.2f}s")
        ratio = np.median(times["SAC (zoo settings)"]) / np.median(times["lara"])
        print(f"  SAC / lara (median): {ratio:.1f}x")
        figures[env_id] = {name: [min(ts), float(np.median(ts))] for name, ts in times.items()}
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
