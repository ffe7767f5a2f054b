// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The main and the ratio summary shared by the Google Benchmark executables (docs/benchmarks.md).
// A benchmark file ends with
//
//   int main(int argc, char** argv) {
//     lara::bench::Summary summary;
//     summary.ratios("ratio to the exact discrete step", "BM_ExactDiscreteStep", {"BM_DoubleIntegratorStep"});
//     return lara::bench::run(argc, argv, summary);
//   }
//
// run() repeats every benchmark 5 times in a random interleaved order (--benchmark_repetitions=5
// --benchmark_enable_random_interleaving=true, unless these are given on the command line or in
// the environment): machines are shared and noisy, so a contender and its baseline must suffer
// the same load. After Google Benchmark's usual table it prints, per group, the min and median
// CPU time of the baseline and of each contender over the repetitions, and the ratios of their
// minima and of their medians. Quote the ratio of the medians.
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#if defined(_WIN32)
#include <io.h>
#else
#include <unistd.h>
#endif

namespace lara::bench {

/// At least this many repetitions for figures to quote (the project's rule for benchmarks).
constexpr int kRepetitions = 5;

/// printf into a std::string.
#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
inline std::string format(const char* fmt, ...) {
  va_list args, again;
  va_start(args, fmt);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, args);
  va_end(args);
  std::string s(n > 0 ? static_cast<std::size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(s.data(), s.size() + 1, fmt, again);
  va_end(again);
  return s;
}

/// `v` with three significant digits for v in [1, 1000), two decimals below 1 ("0.58", "38.7", "223").
inline std::string three_digits(double v) { return format(v < 10.0 ? "%.2f" : v < 100.0 ? "%.1f" : "%.0f", v); }

/// A time given in ns, in ns, us, ms or s ("38.7 ns", "1.51 us"); "-" for NaN.
inline std::string duration(double ns) {
  if (std::isnan(ns)) return "-";
  if (ns < 1e3) return three_digits(ns) + " ns";
  if (ns < 1e6) return three_digits(ns * 1e-3) + " us";
  if (ns < 1e9) return three_digits(ns * 1e-6) + " ms";
  return three_digits(ns * 1e-9) + " s";
}

/// A ratio, "0.034x", "1.03x" or "38.7x"; "-" for NaN.
inline std::string ratio(double r) {
  if (std::isnan(r)) return "-";
  return (r < 0.1 ? format("%.3f", r) : three_digits(r)) + "x";
}

/// A run's CPU time per iteration, ns, whatever the benchmark's time unit.
inline double cpu_ns(const benchmark::BenchmarkReporter::Run& run) {
  return run.GetAdjustedCPUTime() * 1e9 / benchmark::GetTimeUnitMultiplier(run.time_unit);
}

/// The figure of every repetition of every benchmark that ran, by the name in the table's first
/// column (e.g. "BM_RawTraceLoop/100"); ns unless a Summary::measure says otherwise.
class Times {
 public:
  void add(const std::string& name, double ns) { ns_[name].push_back(ns); }
  bool has(const std::string& name) const { return ns_.count(name) != 0; }
  bool empty() const { return ns_.empty(); }

  /// The least over the repetitions; NaN if `name` did not run.
  double min(const std::string& name) const {
    const auto it = ns_.find(name);
    if (it == ns_.end()) return std::numeric_limits<double>::quiet_NaN();
    return *std::min_element(it->second.begin(), it->second.end());
  }

  /// The median over the repetitions (the mean of the middle two of an even count); NaN if `name`
  /// did not run.
  double median(const std::string& name) const {
    const auto it = ns_.find(name);
    if (it == ns_.end()) return std::numeric_limits<double>::quiet_NaN();
    std::vector<double> v = it->second;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }

  /// The fewest repetitions of any benchmark that ran; 0 if none did.
  std::size_t repetitions() const {
    std::size_t fewest = 0;
    for (const auto& [name, v] : ns_) fewest = fewest == 0 ? v.size() : std::min(fewest, v.size());
    return fewest;
  }

 private:
  std::map<std::string, std::vector<double>> ns_;
};

/// What a benchmark prints after the table: groups of contenders, each against its baseline, then
/// lines of its own computed from the same times.
class Summary {
 public:
  using Run = benchmark::BenchmarkReporter::Run;
  using Measure = std::function<double(const Run&)>;
  using Lines = std::function<void(const Times&, std::ostream&)>;

  /// A group headed `title`: `baseline`'s and each contender's min and median, and the ratios of
  /// the contenders' to the baseline's. Times are printed divided by `per` (e.g. the live traces
  /// of an update, for a time per trace); the ratios are not affected. Benchmarks that did not
  /// run (--benchmark_filter) are left out.
  void ratios(std::string title, std::string baseline, std::vector<std::string> contenders, double per = 1.0) {
    groups_.push_back({std::move(title), std::move(baseline), std::move(contenders), per});
  }

  /// Lines printed after the groups, e.g. a breakdown of one benchmark into others.
  void lines(Lines print) { lines_.push_back(std::move(print)); }

  /// The figure taken from each repetition, and its description for the summary's header; by
  /// default cpu_ns, "CPU time per iteration".
  void measure(Measure m, std::string what) {
    measure_ = std::move(m);
    what_ = std::move(what);
  }

  /// The figure of one repetition.
  double figure(const Run& run) const { return measure_(run); }

  /// Prints the header, the groups and the lines.
  void print(const Times& t, bool interleaved, std::ostream& out) const {
    const std::size_t reps = t.repetitions();
    out << format("\nSummary: %s, %zu repetition%s%s.\n", what_.c_str(), reps, reps == 1 ? "" : "s",
                  interleaved ? ", interleaved at random" : ", not interleaved");
    out << "min, median: over the repetitions. min/min, med/med: the ratios of the minima and of the\n"
           "medians to the baseline's (quote med/med).\n";
    if (reps < static_cast<std::size_t>(kRepetitions)) {
      out << format("(fewer than %d repetitions: not figures to quote)\n", kRepetitions);
    }
    for (const Group& g : groups_) print_group(g, t, out);
    for (const Lines& print_lines : lines_) print_lines(t, out);
  }

 private:
  struct Group {
    std::string title, baseline;
    std::vector<std::string> contenders;
    double per;
  };

  static void print_group(const Group& g, const Times& t, std::ostream& out) {
    std::vector<std::string> shown;
    if (t.has(g.baseline)) shown.push_back(g.baseline);
    for (const std::string& c : g.contenders)
      if (t.has(c)) shown.push_back(c);
    if (shown.empty()) return;
    int width = 9;
    for (const std::string& name : shown) width = std::max(width, static_cast<int>(name.size()));
    out << "\n" << g.title << ":\n";
    out << format("  %-*s %10s %10s %8s %8s\n", width, "benchmark", "min", "median", "min/min", "med/med");
    const double base_min = t.min(g.baseline), base_median = t.median(g.baseline);
    if (!t.has(g.baseline)) out << format("  (the baseline %s did not run: no ratios)\n", g.baseline.c_str());
    for (const std::string& name : shown) {
      const double lo = t.min(name), mid = t.median(name);
      out << format("  %-*s %10s %10s %8s %8s%s\n", width, name.c_str(), duration(lo / g.per).c_str(),
                    duration(mid / g.per).c_str(), ratio(lo / base_min).c_str(), ratio(mid / base_median).c_str(),
                    name == g.baseline ? "  (baseline)" : "");
    }
  }

  std::vector<Group> groups_;
  std::vector<Lines> lines_;
  Measure measure_ = cpu_ns;
  std::string what_ = "CPU time per iteration";
};

namespace detail {

// Google Benchmark's reading of a boolean flag's value (IsTruthyFlagValue): "" is true, and so
// is anything but 0, f, n, false, no, off and a single non-alphanumeric character.
inline bool truthy(const std::string& value) {
  if (value.empty()) return true;
  std::string v;
  for (char c : value) v += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (v.size() == 1) return std::isalnum(static_cast<unsigned char>(v[0])) && v != "0" && v != "f" && v != "n";
  return !(v == "false" || v == "no" || v == "off");
}

// The value of the last --name=value in argv ("" for a bare --name), or of the environment
// variable Google Benchmark reads for it (BENCHMARK_NAME); nullopt if neither is given.
inline std::optional<std::string> flag(int argc, char** argv, const std::string& name) {
  const std::string bare = "--" + name, with_value = bare + "=";
  std::optional<std::string> value;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == bare) value = "";
    if (arg.compare(0, with_value.size(), with_value) == 0) value = arg.substr(with_value.size());
  }
  if (value) return value;
  std::string env;
  for (char c : name) env += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (const char* e = std::getenv(env.c_str())) return std::string(e);
  return std::nullopt;
}

inline bool stdout_is_terminal() {
#if defined(_WIN32)
  return _isatty(_fileno(stdout)) != 0;
#else
  return isatty(fileno(stdout)) != 0;
#endif
}

// The usual console table, with every repetition collected for the summary.
class Reporter final : public benchmark::ConsoleReporter {
 public:
  Reporter(OutputOptions options, const Summary& summary, bool interleaved, bool aggregates_only)
      : ConsoleReporter(options), summary_(summary), interleaved_(interleaved), aggregates_only_(aggregates_only) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    bool repetitions_only = true;
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Iteration) {
        if (!run.error_occurred) times_.add(run.benchmark_name(), summary_.figure(run));
      } else {
        repetitions_only = false;
        hidden_ = hidden_ || !times_.has(run.run_name.str());
      }
    }
    // --benchmark_display_aggregates_only, applied here rather than by the library so that the
    // summary still sees the repetitions the table leaves out.
    if (aggregates_only_ && repetitions_only && !runs.empty() && runs.front().repetitions > 1) return;
    ConsoleReporter::ReportRuns(runs);
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    std::ostream& out = GetOutputStream();
    if (hidden_) {
      out << "\nNo summary: the repetitions were not reported (--benchmark_report_aggregates_only or a\n"
             "BENCHMARK_*_AGGREGATES_ONLY variable); --benchmark_display_aggregates_only shortens the table instead.\n";
    } else if (!times_.empty()) {
      summary_.print(times_, interleaved_, out);
    }
    out.flush();
  }

 private:
  const Summary& summary_;
  bool interleaved_, aggregates_only_;
  Times times_;
  bool hidden_ = false;
};

}  // namespace detail

/// Runs the benchmarks selected by the command line and prints the table and `summary`.
/// Defaults, unless given on the command line or in the environment: --benchmark_repetitions=5
/// and --benchmark_enable_random_interleaving=true. Returns main's exit status.
inline int run(int argc, char** argv, const Summary& summary) {
  std::vector<std::string> defaults;
  if (!detail::flag(argc, argv, "benchmark_repetitions")) {
    defaults.push_back(format("--benchmark_repetitions=%d", kRepetitions));
  }
  const std::optional<std::string> interleave = detail::flag(argc, argv, "benchmark_enable_random_interleaving");
  if (!interleave) defaults.emplace_back("--benchmark_enable_random_interleaving=true");
  const std::optional<std::string> aggregates_only = detail::flag(argc, argv, "benchmark_display_aggregates_only");
  const std::optional<std::string> color = detail::flag(argc, argv, "benchmark_color");

  // The defaults go first: Google Benchmark keeps the last value of a flag, so the user's win.
  // --benchmark_display_aggregates_only is left out, for the reporter to apply (see Reporter).
  std::vector<char*> args{argv[0]};
  for (std::string& d : defaults) args.push_back(d.data());
  const std::string display_flag = "--benchmark_display_aggregates_only";
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg != display_flag && arg.compare(0, display_flag.size() + 1, display_flag + "=") != 0) args.push_back(argv[i]);
  }
  int n = static_cast<int>(args.size());
  args.push_back(nullptr);
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;

  const bool use_color = !color || *color == "auto" ? detail::stdout_is_terminal() : detail::truthy(*color);
  const auto options = static_cast<benchmark::ConsoleReporter::OutputOptions>(
      benchmark::ConsoleReporter::OO_Tabular | (use_color ? benchmark::ConsoleReporter::OO_Color : 0));
  detail::Reporter reporter(options, summary, !interleave || detail::truthy(*interleave),
                            aggregates_only && detail::truthy(*aggregates_only));
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

}  // namespace lara::bench
