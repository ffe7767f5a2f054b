// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// Soak: SARSA(lambda) over an instance-based memory on the double integrator (random starts)
// for a set number of agent steps (default 10^8), its memory at the case budget after the first
// few trials. The resident set size is sampled every --every steps; the program prints the
// samples and fails (exit 1) when, after the budget is reached, the RSS grows by more than
// --slack-mb: a leak or a structure that outgrows the budget. Figures: docs/reliability.md.
//
//   build/release/bench/soak [--steps N] [--max-cases N] [--every N] [--slack-mb X] [--seed S]
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "lara/lara.hpp"

namespace {

double rss_mb() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  statm >> pages_total >> pages_resident;
  return static_cast<double>(pages_resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

// The value of option `name`, or `fallback` when absent; a value that is not a whole
// non-negative integer ends the program with a message naming the option.
long long arg(int argc, char** argv, const char* name, long long fallback) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) != name) continue;
    long long v = -1;
    const char* text = i + 1 < argc ? argv[i + 1] : "";
    const char* end = text + std::strlen(text);
    const auto [stop, ec] = std::from_chars(text, end, v);
    if (ec != std::errc() || stop != end || *text == '\0' || v < 0) {
      std::fprintf(stderr, "soak: %s must be a non-negative integer, got '%s'\n", name, text);
      std::exit(2);
    }
    return v;
  }
  return fallback;
}

}  // namespace

int main(int argc, char** argv) {
  const long long steps = arg(argc, argv, "--steps", 100'000'000);
  const long long max_cases = arg(argc, argv, "--max-cases", 2000);
  const long long every = arg(argc, argv, "--every", 5'000'000);
  const double slack_mb = static_cast<double>(arg(argc, argv, "--slack-mb", 8));
  const auto seed = static_cast<std::uint64_t>(arg(argc, argv, "--seed", 1));

  // Random starts over the whole box, so that the memory keeps meeting new states and replacing
  // cases for the whole run.
  const lara::Scenario scenario =
      lara::make_problem("double-integrator", lara::Config::parse_string("random_start = true\n", "<soak>"));
  const std::string agent_toml = "alpha = 0.3\nlambda = 0.9\n[search]\ncount = 9\nexploration = \"epsilon-greedy\"\n"
                                 "epsilon = 0.1\n[approximator]\nkind = \"instance-based\"\nk = 4\nmax_cases = " +
                                 std::to_string(max_cases) + "\n";
  auto agent = lara::make_agent("sarsa", scenario, lara::Config::parse_string(agent_toml, "<soak>"), seed);

  std::printf("soak: sarsa + instance-based (max_cases %lld) on the double integrator, %lld steps, seed %llu\n",
              max_cases, steps, static_cast<unsigned long long>(seed));
  std::printf("%14s %10s %8s %10s %10s\n", "steps", "trials", "cases", "rss_mb", "s");
  const auto t0 = std::chrono::steady_clock::now();
  long long done = 0, trials = 0, next_sample = 0;
  double rss_at_budget = -1.0, rss_max_after = 0.0;
  while (done < steps) {
    lara::Rng rng(seed, static_cast<std::uint64_t>(trials));
    const lara::EpisodeResult r = lara::run_episode(*scenario.environment, *scenario.task, *agent, rng);
    done += r.steps;
    ++trials;
    const auto cases = static_cast<long long>(agent->memory_size());
    if (cases >= max_cases && trials % 64 == 0) {
      const double rss = rss_mb();
      if (rss_at_budget < 0) rss_at_budget = rss;
      rss_max_after = std::max(rss_max_after, rss);
    }
    if (done >= next_sample || done >= steps) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%14lld %10lld %8lld %10.2f %10.1f\n", done, trials, cases, rss_mb(), s);
      std::fflush(stdout);
      next_sample += every;
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%.0f ns per step; rss when the budget was reached %.2f MB, largest after %.2f MB (growth %.2f MB)\n",
              1e9 * s / static_cast<double>(done), rss_at_budget, rss_max_after, rss_max_after - rss_at_budget);
  if (rss_at_budget < 0) {
    std::printf("FAIL: the memory never reached its budget of %lld cases\n", max_cases);
    return 1;
  }
  if (rss_max_after - rss_at_budget > slack_mb) {
    std::printf("FAIL: the resident set grew by more than %.0f MB after the budget was reached\n", slack_mb);
    return 1;
  }
  std::printf("OK: bounded\n");
  return 0;
}
