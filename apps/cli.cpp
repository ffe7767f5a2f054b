// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The `lara` command line: run experiment files or single trials, list the registries, show a
// registered entry's parameters or a results folder's summary.
#include "cli.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <limits>
#include <atomic>
#include <cstdarg>
#include <csignal>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "lara/lara.hpp"

namespace lara::cli {
namespace {

constexpr int kExitUsage = 2;
constexpr int kExitFailure = 1;
constexpr int kExitInterrupted = 130;

std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int) { g_interrupted = true; }

struct RunArgs {
  std::string target;  // an experiment file or a problem name
  std::string agent = "lqr";
  std::int64_t seed = -1;
  std::string preset;
  std::string integrator;
  int substeps = 0;
  std::string trajectory;
  // Experiment files only.
  int trials = 0, replications = 0, jobs = 0;
  std::string out;
  bool resume = false, quiet = false;
  std::vector<std::string> command_line;  // as given, for the hand-over to Python
};

// An integer option: the whole text an integer (no sign but '-', no spaces, no fraction) in
// [lo, hi], else one short message naming the value.
CLI::Validator integer_in(std::int64_t lo, std::int64_t hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        std::int64_t v = 0;
        const char* first = text.data();
        const char* last = first + text.size();
        const auto [end, ec] = std::from_chars(first, last, v);
        if (ec == std::errc::result_out_of_range) return "must be in " + range + ", got " + quote_for_message(text, 40);
        if (ec != std::errc() || end != last) {
          return "must be an integer in " + range + ", got '" + quote_for_message(text, 40) + "'";
        }
        if (v < lo || v > hi) return "must be in " + range + ", got " + text;
        return "";
      },
      "INT in " + range);
}

// A name or path option: given, it must not be empty ("" would mean "the default" silently).
const CLI::Validator kNotEmpty(
    [](std::string& text) -> std::string { return text.empty() ? "must not be empty" : ""; }, "TEXT");

// integer_in with the limits of ExperimentParams' field `name`.
CLI::Validator experiment_integer(const char* name) {
  const ParamLimits l = param_limits<ExperimentParams>(name);
  return integer_in(l.int_lo, l.int_hi);
}

bool is_experiment_file(const std::string& target) {
  return target.size() > 5 && target.compare(target.size() - 5, 5, ".toml") == 0;
}

std::string format_duration(double s) {
  const long t = static_cast<long>(s + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

std::string printf_line(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string printf_line(const char* format, ...) {
  char buf[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buf, sizeof buf, format, args);
  va_end(args);
  return buf;
}

void print_summary(std::ostream& out, const std::vector<SummaryRow>& rows) {
  // Long runs print the first trial, about ten evenly spaced ones and the last.
  const std::size_t n = rows.size();
  const std::size_t stride = n > 12 ? (n + 9) / 10 : 1;
  out << printf_line("%6s %4s %12s %10s %12s %10s %6s\n", "trial", "n", "steps", "+-95%", "cost", "+-95%", "term");
  for (std::size_t i = 0; i < n; ++i) {
    if (i != 0 && i + 1 != n && (i + 1) % stride != 0) continue;
    const auto& r = rows[i];
    out << printf_line("%6d %4d %12.2f %10.2f %12.4f %10.4f %6.2f\n", r.trial, r.n, r.steps_mean, r.steps_ci95,
                       r.cost_mean, r.cost_ci95, r.terminated_fraction);
  }
}

// ---- registry listings ------------------------------------------------------------------------

std::string join(const std::vector<std::string>& items, const char* separator = ", ") {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : separator) + i;
  return out;
}

// "key = default unit  range" lines, aligned on the key.
void print_params_compact(std::ostream& out, const std::vector<ParamDoc>& rows, const std::string& indent) {
  if (rows.empty()) {
    out << indent << "(no parameters)\n";
    return;
  }
  std::size_t key = 0, value = 0;
  for (const auto& r : rows) {
    key = std::max(key, r.key.size());
    value = std::max(value, r.default_value.size() + (r.unit.empty() ? 0 : r.unit.size() + 1));
  }
  for (const auto& r : rows) {
    const std::string v = r.default_value + (r.unit.empty() ? "" : " " + r.unit);
    out << indent << std::left << std::setw(static_cast<int>(key)) << r.key << " = " << std::setw(static_cast<int>(value))
        << v;
    if (!r.range.empty()) out << "  " << r.range;
    out << std::right << "\n";
    out.flags(std::ios::fmtflags{});
  }
}

// The full table: key, type, default, range, unit and doc.
void print_params_table(std::ostream& out, const std::vector<ParamDoc>& rows) {
  if (rows.empty()) {
    out << "  (no parameters)\n";
    return;
  }
  std::size_t w[5] = {3, 4, 7, 5, 4};
  for (const auto& r : rows) {
    w[0] = std::max(w[0], r.key.size());
    w[1] = std::max(w[1], r.type.size());
    w[2] = std::max(w[2], r.default_value.size());
    w[3] = std::max(w[3], r.range.size());
    w[4] = std::max(w[4], r.unit.size());
  }
  auto line = [&](const std::string& a, const std::string& b, const std::string& c, const std::string& d,
                  const std::string& e, const std::string& f) {
    out << "  " << std::left << std::setw(static_cast<int>(w[0])) << a << "  " << std::setw(static_cast<int>(w[1])) << b
        << "  " << std::setw(static_cast<int>(w[2])) << c << "  " << std::setw(static_cast<int>(w[3])) << d << "  "
        << std::setw(static_cast<int>(w[4])) << e << "  " << f << std::right << "\n";
    out.flags(std::ios::fmtflags{});
  };
  line("key", "type", "default", "range", "unit", "description");
  for (const auto& r : rows) line(r.key, r.type, r.default_value, r.range, r.unit, r.doc);
}

std::string markdown_cell(std::string s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

void print_params_markdown(std::ostream& out, const std::vector<ParamDoc>& rows) {
  if (rows.empty()) {
    out << "No parameters.\n\n";
    return;
  }
  out << "| key | type | default | range | unit | description |\n|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    out << "| `" << r.key << "` | " << markdown_cell(r.type) << " | `" << markdown_cell(r.default_value) << "` | "
        << markdown_cell(r.range) << " | " << markdown_cell(r.unit) << " | " << markdown_cell(r.doc) << " |\n";
  }
  out << "\n";
}

// The rows of a preset that differ from the default preset's.
std::vector<std::string> preset_changes(const ParamSchema& schema, std::size_t preset) {
  std::vector<std::string> changes;
  const auto base = schema.rows(0);
  const auto rows = schema.rows(preset);
  for (std::size_t i = 0; i < rows.size() && i < base.size(); ++i) {
    if (rows[i].default_value != base[i].default_value) changes.push_back(rows[i].key + " = " + rows[i].default_value);
  }
  return changes;
}

// The parameters every problem has besides its own: the sensor.
std::vector<ParamDoc> problem_rows(const ProblemEntry& p) {
  std::vector<ParamDoc> rows = p.params.rows();
  for (const auto& r : describe_params(SensorParams{}, "sensor")) rows.push_back(r);
  return rows;
}

// What a problem's default instance offers: the agents that act in it and its reference.
struct ProblemFacts {
  std::vector<std::string> agents;
  std::string reference;
};
ProblemFacts problem_facts(const ProblemEntry& p) {
  if (p.family) return {{"(depends on the member)"}, ""};  // a family has no default instance
  const Scenario s = make_problem(p.name);
  return {agent_names(s), s.reference};
}

// The problems whose default instance an agent can act in.
std::vector<std::string> problems_for(const AgentEntry& a) {
  std::vector<std::string> out;
  for (const ProblemEntry* p : problems().entries()) {
    if (p->family) continue;
    const Scenario s = make_problem(p->name);
    if (!a.requirement || a.requirement(s).empty()) out.push_back(p->name);
  }
  return out;
}

enum class Format { Text, Markdown };

std::string capitalised(std::string s) {
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

// One registry's section: a heading, then per entry its name, description, the lines `facts`
// gives (text) or its sentence (Markdown), and its parameters.
template <class Entry, class Facts>
void list_entries(std::ostream& out, Format format, const std::string& heading, const std::string& intro,
                  const std::vector<const Entry*>& entries, const Facts& facts,
                  std::vector<ParamDoc> (*rows)(const Entry&)) {
  if (format == Format::Markdown) out << "## " << heading << "\n\n";
  else out << intro << ":\n";
  for (const Entry* e : entries) {
    const std::vector<std::pair<std::string, std::string>> lines = facts(*e);
    if (format == Format::Markdown) {
      out << "### `" << e->name << "`\n\n" << capitalised(e->description) << ".";
      for (const auto& [what, value] : lines) out << " " << capitalised(what) << ": " << value << ".";
      out << "\n\n";
      print_params_markdown(out, rows(*e));
      continue;
    }
    out << "  " << e->name << ": " << e->description << "\n";
    for (const auto& [what, value] : lines) out << "    " << what << ": " << value << "\n";
    print_params_compact(out, rows(*e), "      ");
  }
}

template <class Entry>
std::vector<ParamDoc> own_rows(const Entry& e) {
  return e.params.rows();
}

std::vector<std::pair<std::string, std::string>> no_facts(const void*) { return {}; }

void list_problems(std::ostream& out, Format format) {
  list_entries<ProblemEntry>(
      out, format, "Problems", "problems ([problem] name = ...)", problems().entries(),
      [](const ProblemEntry& p) {
        const ProblemFacts facts = problem_facts(p);
        std::vector<std::pair<std::string, std::string>> lines = {
            {"agents", join(facts.agents)},
            {"reference", facts.reference.empty() ? "none" : facts.reference},
            {"metrics", p.metric_names.empty() ? "none" : join(p.metric_names)}};
        if (!p.params.presets.empty()) lines.emplace_back("presets", join(p.params.presets));
        return lines;
      },
      problem_rows);
}

void list_agents(std::ostream& out, Format format) {
  list_entries<AgentEntry>(
      out, format, "Agents", "agents ([agent] name = ...; every agent also takes perception = { kind = ... })",
      agents().entries(),
      [](const AgentEntry& a) { return std::vector<std::pair<std::string, std::string>>{{"acts in", join(problems_for(a))}}; },
      own_rows<AgentEntry>);
}

void list_approximators(std::ostream& out, Format format) {
  list_entries<ApproximatorEntry>(
      out, format, "Approximators", "approximators ([agent.approximator] kind = ...; each also takes a [skewing] table)",
      approximators().entries(), [](const ApproximatorEntry&) { return no_facts(nullptr); }, own_rows<ApproximatorEntry>);
  if (format == Format::Markdown) {
    out << "### `skewing` (every approximator)\n\n";
    print_params_markdown(out, describe_params(SkewingSpec{}));
  } else {
    out << "  skewing (every kind):\n";
    print_params_compact(out, describe_params(SkewingSpec{}), "      ");
  }
}

void list_perceptions(std::ostream& out, Format format) {
  list_entries<PerceptionEntry>(
      out, format, "Perception functions", "perception functions ([agent] perception = { kind = ... })",
      perceptions().entries(), [](const PerceptionEntry&) { return no_facts(nullptr); }, own_rows<PerceptionEntry>);
}

int list(std::ostream& out, const std::string& what, Format format) {
  const bool all = what.empty();
  if (format == Format::Markdown) {
    out << "# lara's registries\n\nGenerated by `lara list --markdown` from the registries (do not edit by hand; "
           "tests/cli/test_cli.cpp checks that this file is current).\n\n";
  }
  if (all || what == "problems") list_problems(out, format);
  if (all || what == "agents") list_agents(out, format);
  if (all || what == "approximators") list_approximators(out, format);
  if (all || what == "perceptions") list_perceptions(out, format);
  if (all && format == Format::Text) {
    namespace fs = std::filesystem;
    std::vector<std::string> files;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator("experiments", ec)) {
      if (entry.path().extension() == ".toml") files.push_back(entry.path().string());
    }
    std::sort(files.begin(), files.end());
    out << "experiment files in ./experiments:" << (files.empty() ? " (none)" : "") << "\n";
    for (const auto& f : files) out << "  " << f << "\n";
  }
  return 0;
}

// ---- show ---------------------------------------------------------------------------------------

int show_entry(std::ostream& out, const std::string& name) {
  int found = 0;
  if (const ProblemEntry* p = problems().find(name)) {
    ++found;
    const ProblemFacts facts = problem_facts(*p);
    out << "problem " << p->name << ": " << p->description << "\n";
    out << "agents: " << join(facts.agents) << "\n";
    out << "reference (default instance): " << (facts.reference.empty() ? "none" : facts.reference) << "\n";
    out << "per-trial metrics: " << (p->metric_names.empty() ? "none" : join(p->metric_names)) << "\n";
    for (std::size_t i = 1; i < p->params.presets.size(); ++i) {
      const auto changes = preset_changes(p->params, i);
      out << "preset " << p->params.presets[i] << ": " << (changes.empty() ? "(the defaults)" : join(changes)) << "\n";
    }
    out << "parameters ([problem] table):\n";
    print_params_table(out, problem_rows(*p));
  }
  if (const AgentEntry* a = agents().find(name)) {
    ++found;
    out << "agent " << a->name << ": " << a->description << "\n";
    out << "acts in: " << join(problems_for(*a)) << "\n";
    out << "parameters ([agent] table; every agent also takes perception = { kind = ... }):\n";
    print_params_table(out, a->params.rows());
  }
  if (const ApproximatorEntry* a = approximators().find(name)) {
    ++found;
    out << "approximator " << a->name << ": " << a->description << "\n";
    out << "parameters ([agent.approximator] table, kind = \"" << a->name << "\"):\n";
    print_params_table(out, a->params.rows());
    out << "skewing ([agent.approximator.skewing] table):\n";
    print_params_table(out, describe_params(SkewingSpec{}));
  }
  if (const PerceptionEntry* p = perceptions().find(name)) {
    ++found;
    out << "perception function " << p->name << ": " << p->description << "\n";
    out << "parameters (perception = { kind = \"" << p->name << "\", ... }):\n";
    print_params_table(out, p->params.rows());
  }
  return found;
}

int show(std::ostream& out, const std::string& target) {
  namespace fs = std::filesystem;
  const bool path_like = target.find('/') != std::string::npos || fs::exists(fs::path(target) / "summary.csv");
  if (!path_like && show_entry(out, target) > 0) return 0;
  const std::string shown = quote_for_message(target);
  LARA_CHECK(path_like || fs::is_directory(target), "'", shown,
             "' is neither a results folder nor a registered problem, agent, approximator or perception function "
             "(see lara list)");
  LARA_CHECK(fs::is_directory(target), "'", shown, "' is not a folder (lara show takes a results folder)");
  LARA_CHECK(fs::exists(fs::path(target) / "summary.csv"), "'", shown,
             "' is not a finished results folder (it has no summary.csv)");
  print_summary(out, read_summary(target));
  return 0;
}

// ---- run ----------------------------------------------------------------------------------------

// The greedy evaluation points of a finished run (the last ten when there are more).
void print_evaluations(std::ostream& out, const ExperimentSpec& spec) {
  const auto points = summarize_evaluations(read_evaluations(spec.output_dir + "/evaluations.csv"));
  if (points.empty()) return;
  out << "greedy evaluation (" << spec.evaluation.episodes << " episodes per point, return per replication):\n"
      << "  trial  training steps  return mean  ci95      min        max\n";
  const std::size_t first = points.size() > 10 ? points.size() - 10 : 0;
  for (std::size_t i = first; i < points.size(); ++i) {
    const auto& p = points[i];
    out << printf_line("  %5d  %14.0f  %11.3f  %-8.3f  %-9.3f  %.3f\n", p.trial, p.training_steps_mean, p.return_mean,
                       p.return_ci95, p.return_min, p.return_max);
  }
}

int run_experiment_file(const RunArgs& args, std::ostream& out, std::ostream& err) {
  ExperimentOverrides overrides;
  // The options' validators let only values >= 1 (seed >= 0) through; 0 and -1 mean unset.
  if (args.trials > 0) overrides.trials = args.trials;
  if (args.replications > 0) overrides.replications = args.replications;
  if (args.seed >= 0) overrides.seed = args.seed;
  overrides.output_dir = args.out;
  const ExperimentSpec spec = load_experiment_file(args.target, overrides);

  g_interrupted = false;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  RunOptions options;
  options.jobs = args.jobs;
  options.resume = args.resume;
  options.cancel = &g_interrupted;
  const bool show_progress = !args.quiet && &err == &std::cerr && ::isatty(STDERR_FILENO);
  bool progress_shown = false;
  if (show_progress) {
    options.on_progress = [&](const RunProgress& p) {
      if (p.elapsed_s < 2.0 && p.replications_done < p.replications_total) return;
      const double rate = p.elapsed_s > 0 ? p.trials_done / p.elapsed_s : 0.0;
      const double eta = rate > 0 ? (p.trials_total - p.trials_done) / rate : 0.0;
      err << printf_line("\r[lara] %d/%d replications, %lld/%lld trials, %.1f trials/s, ETA %s   ",
                         p.replications_done, p.replications_total, p.trials_done, p.trials_total, rate,
                         format_duration(eta).c_str())
          << std::flush;
      progress_shown = true;
    };
  }
  if (!args.quiet) {
    out << "experiment: " << spec.name << "  problem: " << spec.problem_name() << "  agent: " << spec.agent_name() << "  "
        << spec.replications << " replications x " << spec.trials << " trials  seed: " << spec.seed << "\n"
        << std::flush;
  }
  const RunSummary result = run_experiment(spec, options);
  if (progress_shown) err << "\n";
  if (!result.complete) {
    err << "lara: interrupted: " << result.replications_done << " of " << spec.replications
        << " replications are complete in " << spec.output_dir << "; finish with --resume\n";
    return kExitInterrupted;
  }
  if (!args.quiet) {
    if (result.replications_resumed > 0) {
      out << "resumed: " << result.replications_resumed << " replications kept from the earlier run\n";
    }
    const auto rows = read_summary(spec.output_dir);
    print_summary(out, rows);
    if (spec.evaluation.every > 0) print_evaluations(out, spec);
    if (auto optimum = reference_cost(make_problem(spec.problem, 0))) {
      out << printf_line("optimal cost (reference): %.4f  last-trial cost / optimum: %.3f\n", *optimum,
                         rows.back().cost_mean / *optimum);
    }
    out << "results: " << spec.output_dir << "\n";
  }
  return 0;
}

// The [problem] table of a single-trial run, from the command-line options.
std::string problem_table(const RunArgs& args) {
  std::string text;
  if (!args.preset.empty()) text += "preset = \"" + args.preset + "\"\n";
  if (!args.integrator.empty()) {
    parse_integrator(args.integrator, "--integrator");  // names the option in the message
    text += "integrator = \"" + args.integrator + "\"\n";
  }
  if (args.substeps != 0) text += "substeps = " + std::to_string(args.substeps) + "\n";
  return text;
}

// True when a run target (a problem name, or an experiment file's [problem] name) is a
// Gymnasium environment. A file that cannot be read says so later, on the usual path.
bool names_gymnasium_problem(const std::string& target) {
  std::string name = target;
  if (is_experiment_file(target)) {
    try {
      name = Config::parse_file(target).table("problem").string("name", "");
    } catch (const std::exception&) {
      return false;
    }
  }
  return name.rfind("gymnasium:", 0) == 0;
}

// Gymnasium environments are Python objects: without lara's Python module in this process (the
// compiled command line), the run goes to `python -m lara`, which runs this same command line
// inside the interpreter (lara.__main__). LARA_PYTHON names the interpreter (default python3).
int hand_to_python(const RunArgs& args, std::ostream& out, std::ostream& err) {
  const char* chosen = std::getenv("LARA_PYTHON");
  const std::string python = chosen && *chosen ? chosen : "python3";
  static const char* const kBootstrap =
      "import sys\n"
      "try:\n"
      "    import lara.__main__ as m, gymnasium\n"
      "except ImportError as e:\n"
      "    sys.exit('lara: error: Gymnasium problems run through lara\\'s Python module, and ' + sys.executable + "
      "' cannot import it (' + str(e) + '): pip install \"lara[gym]\" there, or set LARA_PYTHON to an interpreter "
      "that has it')\n"
      "sys.exit(m.main(sys.argv[1:], in_process=True))\n";
  std::vector<std::string> argv = {python, "-c", kBootstrap};
  argv.insert(argv.end(), args.command_line.begin() + 1, args.command_line.end());
  std::vector<char*> pointers;
  for (auto& a : argv) pointers.push_back(a.data());
  pointers.push_back(nullptr);
  out.flush();
  err.flush();
  std::fflush(nullptr);
  ::execvp(python.c_str(), pointers.data());
  err << "lara: error: '" << quote_for_message(args.target) << "' is a Gymnasium environment, which runs through "
      << "lara's Python module, and '" << python << "' could not be started (" << std::strerror(errno)
      << "); set LARA_PYTHON to a Python that has lara[gym]\n";
  return kExitUsage;
}

int run(const RunArgs& args, std::ostream& out, std::ostream& err) {
  if (!problems().find("gymnasium") && names_gymnasium_problem(args.target)) return hand_to_python(args, out, err);
  if (is_experiment_file(args.target)) return run_experiment_file(args, out, err);
  // A problem name: one trial, the quick way to try a problem and an agent.
  const Scenario scenario = make_problem(args.target, Config::parse_string(problem_table(args), ""));
  auto agent = make_agent(args.agent, scenario);
  const std::uint64_t seed = args.seed < 0 ? 0 : static_cast<std::uint64_t>(args.seed);
  Rng rng(seed);
  TrajectoryRecorder recorder;
  EpisodeOptions episode;
  if (!args.trajectory.empty()) episode.recorder = &recorder;
  const EpisodeResult result = run_episode(*scenario.environment, *scenario.task, *agent, rng, episode);
  if (!args.trajectory.empty()) recorder.write_csv(args.trajectory);

  out << "problem: " << scenario.problem << "  agent: " << agent->name() << "  seed: " << seed << "\n";
  out << "steps: " << result.steps << "  outcome: " << to_string(result.outcome) << "\n";
  out << printf_line("cost: %.6f\n", result.cost());
  if (auto optimum = reference_cost(scenario)) {
    out << printf_line("optimal cost (reference): %.6f  ratio: %.4f\n", *optimum, result.cost() / *optimum);
  }
  if (!args.trajectory.empty()) out << "trajectory: " << args.trajectory << "\n";
  return 0;
}

}  // namespace

int main(const std::vector<std::string>& arguments, std::ostream& out, std::ostream& err) {
  CLI::App app{"lara: learning adaptive reactive agents (version " + std::string(kVersion) + ")"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(kVersion));
  app.footer("Exit codes: 0 success, 1 a run failed, 2 bad usage or input, 130 interrupted.");

  RunArgs args;
  args.command_line = arguments;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Run an experiment file (replications x trials, results folder) or one trial of a problem");
  run_cmd->add_option("target", args.target, "An experiments/*.toml file, or a problem name (see `lara list`)")
      ->required();
  run_cmd->add_option("--seed,-s", args.seed, "Base seed (default: the file's, or 0)")
      ->check(experiment_integer("seed"));
  run_cmd->add_option("--trials", args.trials, "Override the file's trials per replication")
      ->check(experiment_integer("trials"));
  run_cmd->add_option("--replications", args.replications, "Override the file's replications")
      ->check(experiment_integer("replications"));
  run_cmd->add_option("--jobs,-j", args.jobs, "Replications run in parallel (default: the number of cores)")
      ->check(integer_in(1, kMaxJobs));
  run_cmd->add_option("--out,-o", args.out, "Results folder (default: the file's, or results/<name>)")->check(kNotEmpty);
  run_cmd->add_flag("--resume", args.resume, "Finish an interrupted run in the results folder");
  run_cmd->add_flag("--quiet,-q", args.quiet, "Print nothing but errors");
  run_cmd->add_option("--agent,-a", args.agent, "Agent name, for a problem name (see `lara list agents`)")
      ->capture_default_str()
      ->check(kNotEmpty);
  run_cmd->add_option("--preset", args.preset, "The problem's preset, for a problem name (see `lara show <problem>`)")->check(kNotEmpty);
  run_cmd->add_option("--integrator", args.integrator, "rk4, euler or semi-implicit-euler (default: the problem's)")->check(kNotEmpty);
  run_cmd->add_option("--substeps", args.substeps, "Integrator sub-steps per decision (default: the problem's)")
      ->check(integer_in(1, std::numeric_limits<int>::max()));  // the problem's own limit applies next
  run_cmd->add_option("--trajectory", args.trajectory, "Write the trial's trajectory to this CSV file")->check(kNotEmpty);

  std::string what;
  bool markdown = false;
  CLI::App* list_cmd =
      app.add_subcommand("list", "List the problems, agents, approximators and perception functions with their "
                                 "parameters, and the experiment files");
  list_cmd->add_option("what", what, "Only one registry")
      ->check(CLI::IsMember({"problems", "agents", "approximators", "perceptions"}));
  list_cmd->add_flag("--markdown", markdown, "Print the registries as Markdown (docs/registry.md)");
  std::string target;
  CLI::App* show_cmd = app.add_subcommand(
      "show", "Print a registered entry's parameters (defaults, ranges, units) or a results folder's summary");
  show_cmd->add_option("target", target, "A problem, agent, approximator or perception name, or a results folder")
      ->required();

  // Sweeps are the Python package's (lara.sweep); the console script `lara` that pip installs
  // runs them and passes every other command to this program.
  if (arguments.size() > 1 && arguments[1] == "sweep") {
    err << "lara: error: 'sweep' is a command of the Python package's `lara` (pip install 'lara[sweep]'; "
           "then `lara sweep ...` or `python -m lara sweep ...`)\n";
    return kExitUsage;
  }
  // CLI11 reads an unknown command as a stray argument; name it instead.
  const auto commands = app.get_subcommands([&](CLI::App* c) { return arguments.size() > 1 && c->check_name(arguments[1]); });
  if (arguments.size() > 1 && !arguments[1].empty() && arguments[1][0] != '-' && commands.empty()) {
    err << "lara: error: unknown command '" << quote_for_message(arguments[1], 40)
        << "'; commands: run, list, show (see lara --help)\n";
    return kExitUsage;
  }
  std::vector<std::string> reversed(arguments.rbegin(), arguments.rend() - 1);
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    // --help and --version arrive as "errors" with exit code 0.
    if (e.get_exit_code() == 0) return app.exit(e, out, err);
    err << "lara: error: " << cap_message(e.what()) << " (see lara --help)\n";
    return kExitUsage;
  }
  try {
    if (run_cmd->parsed()) return run(args, out, err);
    if (show_cmd->parsed()) return show(out, target);
    return list(out, what, markdown ? Format::Markdown : Format::Text);
  } catch (const std::invalid_argument& e) {
    err << "lara: error: " << cap_message(e.what()) << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    err << "lara: failed: " << cap_message(e.what()) << "\n";
    return kExitFailure;
  }
}

}  // namespace lara::cli
