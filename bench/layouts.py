#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: lara contributors
"""bench_learn's headline ratios (lara's CMAC step / the hand-fused loop) over several code layouts.

Two builds of the same source can time the hand-fused loops a quarter apart, because their speed
depends on where the linker puts them (code alignment; docs/benchmarks.md). So a ratio from one
build says little at the 1.2x level. This script builds bench_learn in four layouts of the same
checkout, into build/layouts/<name>:

* plain          -- the release flags;
* plain-sorted   -- the same, every function in its own section, sorted by name at link time
                    (another placement of the same code);
* aligned        -- every function and loop start aligned to 64 bytes (-falign-functions=64
                    -falign-loops=64), so neither loop's speed hangs on where it lands;
* aligned-sorted -- aligned, and placed as in plain-sorted.

Then it runs the four binaries in turn, `--rounds` times, `--repetitions` interleaved repetitions
per run, and prints each run's medians and ratios, and per layout the median ratio over its runs.
A layout-independent figure is one on which both aligned layouts agree.

    python3 bench/layouts.py --rounds 3      # ~10 min of builds the first time, then ~5 min of runs
"""
import argparse
import statistics
import subprocess
import sys
from pathlib import Path

from compare_builds import ROOT, figures, run

LAYOUTS = {
    "plain": ("", ""),
    "plain-sorted": ("-ffunction-sections", "-Wl,--sort-section=name"),
    "aligned": ("-falign-functions=64 -falign-loops=64", ""),
    "aligned-sorted": ("-falign-functions=64 -falign-loops=64 -ffunction-sections", "-Wl,--sort-section=name"),
}
PAIRS = (("double integrator", "full_step/cmac", "full_step/fused"),
         ("pendulum", "full_step/pendulum_cmac", "full_step/pendulum_fused"))
FILTER = "full_step/(cmac|fused|pendulum_cmac|pendulum_fused)$"


def build(name, cxx_flags, link_flags):
    where = ROOT / "build" / "layouts" / name
    print(f"building bench_learn, layout {name}", flush=True)
    run(["cmake", "-S", str(ROOT), "-B", str(where), "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
         f"-DCMAKE_CXX_FLAGS={cxx_flags}", f"-DCMAKE_EXE_LINKER_FLAGS={link_flags}", "-DLARA_BUILD_BENCH=ON",
         "-DLARA_BUILD_TESTS=OFF", "-DLARA_BUILD_APPS=OFF", "-DLARA_BUILD_PYTHON=OFF", "-DLARA_INSTALL=OFF"])
    run(["cmake", "--build", str(where), "--target", "bench_learn", "-j", "2"])
    return where / "bench" / "bench_learn"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=3, help="runs of each layout, in turn (default 3)")
    ap.add_argument("--repetitions", type=int, default=5, help="interleaved repetitions per run (default 5)")
    args = ap.parse_args()
    if args.rounds < 1 or args.repetitions < 5:
        sys.exit("layouts: --rounds must be >= 1 and --repetitions >= 5")
    binaries = {name: build(name, *flags) for name, flags in LAYOUTS.items()}
    ratios = {name: {label: [] for label, _, _ in PAIRS} for name in LAYOUTS}
    for r in range(args.rounds):
        for name, binary in binaries.items():
            found = figures(binary, FILTER, args.repetitions)
            parts = []
            for label, lara, fused in PAIRS:
                ratio = found[lara][1] / found[fused][1]
                ratios[name][label].append(ratio)
                parts.append(f"{label} {found[lara][1]:.0f} / {found[fused][1]:.0f} ns = {ratio:.2f}x")
            print(f"round {r + 1}/{args.rounds} {name:15s} " + "; ".join(parts), flush=True)
    print(f"\nmedian over {args.rounds} runs of the med/med ratio (lara / fused), per layout "
          f"[the runs' range]:")
    for name in LAYOUTS:
        cells = [f"{label} {statistics.median(v):.2f}x [{min(v):.2f}-{max(v):.2f}]"
                 for label, v in ratios[name].items()]
        print(f"  {name:15s} " + "; ".join(cells))


if __name__ == "__main__":
    main()
