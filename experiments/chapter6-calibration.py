#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""The value of information of the two-hypothesis unknown-mass problem over a set of settings.

    python3 experiments/chapter6-calibration.py [--nodes 41] [--forces 21] [--quadrature 7]

For each setting (noise, force bound, start position, decisions; masses 0.5 and 2) it solves the
belief MDP exactly (lara.HypothesesValueIteration) and prints the optimal costs from the start
at rest with the mass known (P(light) = 0 and 1), the Bayes-optimal cost at the priors 0.5 and
0.8, and the value of information: how much the Bayes-optimal cost exceeds the prior-weighted
mean of the known-mass optima. These are the grid MDP's values (docs/results-chapter6.md
reports how they converge with the grid). The first row is the problem's default.
"""
import argparse

import lara

SETTINGS = [  # velocity_noise, force_bound, start p, time_limit
    (0.1, 2.0, 0.5, 60), (0.02, 1.0, 1.0, 200), (0.02, 1.0, 0.5, 200), (0.05, 1.0, 0.5, 200),
    (0.1, 1.0, 0.5, 200), (0.05, 2.0, 0.5, 200), (0.1, 2.0, 0.5, 200), (0.2, 2.0, 0.5, 200),
    (0.05, 1.0, 0.5, 60), (0.1, 1.0, 0.5, 60), (0.05, 2.0, 0.5, 60), (0.1, 4.0, 0.5, 60),
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--nodes", type=int, default=41)
    parser.add_argument("--forces", type=int, default=21)
    parser.add_argument("--quadrature", type=int, default=7)
    args = parser.parse_args()
    grid = lara.BeliefDpParams(position_nodes=args.nodes, velocity_nodes=args.nodes, belief_nodes=args.nodes,
                               actions=args.forces, quadrature=args.quadrature)
    print(f"grid {args.nodes}^3, {args.forces} forces, {args.quadrature}-node rule; masses 0.5 and 2")
    print("| noise | force bound | start | decisions | heavy known | light known | Bayes, P(light) 0.5 | VOI | "
          "Bayes, P(light) 0.8 | VOI |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for noise, force, start, steps in SETTINGS:
        scenario = lara.make_problem("double-integrator-unknown-mass", velocity_noise=noise, force_bound=force,
                                     start=[start, 0.0], time_limit=steps)
        vi = lara.HypothesesValueIteration(scenario, grid)
        cost = lambda light: -vi.value(start, 0.0, light)
        heavy, light = cost(0.0), cost(1.0)
        row = f"| {noise:g} | {force:g} | {start:g} | {steps} | {heavy:.3f} | {light:.3f} |"
        for prior in (0.5, 0.8):
            bayes, mixed = cost(prior), prior * light + (1 - prior) * heavy
            row += f" {bayes:.3f} | {100 * (bayes / mixed - 1):+.1f}% |"
        print(row, flush=True)


if __name__ == "__main__":
    main()
