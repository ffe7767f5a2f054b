// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Registries: every problem, agent, approximator and perception function of lara is one entry,
/// registered next to its own code, and every front end (`lara list`, experiment files,
/// `lara.make_problem`/`make_agent` in Python, the Gymnasium registrations, the docs' tables)
/// reads the registries; nothing keeps a second list.
///
/// **Registering a built-in.** A source file of the library registers its entries in a
/// function written with the macro, at the start of a line:
///
///     LARA_REGISTRATION(double_integrator) {
///       register_problem(ProblemEntry::of<DoubleIntegratorProblem>("double-integrator", "...", build));
///     }
///
/// The build scans the library's sources for these lines and generates the one function that
/// calls them all (`detail::register_builtins`), so the linker keeps every registering object file of
/// the static library (a self-registering static object would be dropped). The registries'
/// accessors call it once before answering. Code outside the library (a test, an application)
/// registers its own entries with the same `register_*` calls, before it runs anything.
///
/// Entries carry a `ParamSchema`: the description of their parameters (params.hpp) and a reader
/// that turns a configuration table into validated, typed parameters held in a `std::any`.
/// Reading happens once (with file:line in every message); building from the typed parameters
/// is then free of configuration and safe on any thread.
#pragma once

#include <any>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "lara/core/check.hpp"
#include "lara/core/config.hpp"
#include "lara/core/params.hpp"

namespace lara {

/// The parameters of a registry entry: their description, and the reader of a table.
struct ParamSchema {
  /// Named variants of the defaults ("preset" key); empty when there are none. The first is
  /// the default.
  std::vector<std::string> presets;
  /// The rows of the description (with the first preset's defaults); `preset` picks another
  /// preset's defaults (an index into `presets`). Computed when asked, so that descriptions
  /// that name other registries' entries see them all.
  std::vector<ParamDoc> rows(std::size_t preset = 0) const { return describe ? describe(preset) : std::vector<ParamDoc>{}; }
  std::function<std::vector<ParamDoc>(std::size_t preset)> describe;
  /// Reads a table into validated parameters (ConfigError with file:line otherwise).
  std::function<std::any(const Config&)> read;
  /// The same, starting from `base` (parameters of this schema) instead of the defaults: the
  /// keys the table gives replace base's.
  std::function<std::any(const Config&, const std::any& base)> read_onto;
  /// A canonical text of parameters read by `read` (cache keys, reports).
  std::function<std::string(const std::any&)> format;

  /// The schema of a parameter struct P (with ParamTraits<P>).
  template <class P>
  static ParamSchema of() {
    ParamSchema s;
    s.describe = [](std::size_t) { return describe_params(P{}); };
    s.read = [](const Config& table) {
      P p{};
      read_params(table, p);
      return std::any(p);
    };
    s.read_onto = [](const Config& table, const std::any& base) {
      P p = std::any_cast<const P&>(base);
      read_params(table, p);
      return std::any(p);
    };
    s.format = [](const std::any& a) { return format_params(std::any_cast<const P&>(a)); };
    return s;
  }

  /// The schema of P with named presets: the key "preset" (one of the names, default the first)
  /// picks the values the other keys start from.
  template <class P>
  static ParamSchema of(std::vector<std::pair<std::string, P>> presets) {
    if (presets.empty()) throw std::invalid_argument("ParamSchema: a preset list must not be empty");
    ParamSchema s = of<P>();
    for (const auto& entry : presets) s.presets.push_back(entry.first);
    s.describe = [presets](std::size_t i) {
      const auto& chosen = presets.at(i);
      std::vector<ParamDoc> rows = describe_params(chosen.second);
      std::string names;
      for (const auto& entry : presets) names += (names.empty() ? "" : " | ") + entry.first;
      rows.insert(rows.begin(), ParamDoc{"preset", "choice", "\"" + presets.front().first + "\"", names, "",
                                         "named defaults the other keys start from"});
      return rows;
    };
    s.read = [presets = std::move(presets), names = s.presets](const Config& table) {
      const std::string name = table.string("preset", names.front(), names);
      for (const auto& [n, values] : presets) {
        if (n == name) {
          P p = values;
          read_params(table, p);
          return std::any(p);
        }
      }
      return std::any();  // not reached: string() checked the name
    };
    return s;
  }
};

/// A set of named entries. Entries have stable addresses once added. Thread-safe; register
/// everything before running experiments.
template <class Entry>
class Registry {
 public:
  /// `what` names the kind of entry in messages ("problem", "agent", ...).
  explicit Registry(std::string what) : what_(std::move(what)) {}

  /// Adds an entry; a name already taken throws std::invalid_argument.
  const Entry& add(Entry entry) {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string name = entry.name;
    if (name.empty()) throw std::invalid_argument(what_ + " registry: an entry needs a name");
    if (entries_.count(name)) throw std::invalid_argument(what_ + " '" + name + "' is registered twice");
    auto [it, inserted] = entries_.emplace(name, std::make_unique<Entry>(std::move(entry)));
    return *it->second;
  }
  /// The entry called `name`, or nullptr.
  const Entry* find(std::string_view name) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = entries_.find(std::string(name));
    return it == entries_.end() ? nullptr : it->second.get();
  }
  /// The entry called `name`; std::invalid_argument "unknown <what> 'name'; known <what>s: ..."
  /// otherwise.
  const Entry& get(std::string_view name) const {
    if (const Entry* e = find(name)) return *e;
    std::string known;
    for (const auto& n : names()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown " + what_ + " '" + quote_for_message(name) + "'; known " + what_ + "s: " + known);
  }
  /// Every name, sorted.
  std::vector<std::string> names() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<std::string> out;
    for (const auto& entry : entries_) out.push_back(entry.first);
    return out;
  }
  /// Every entry, sorted by name.
  std::vector<const Entry*> entries() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<const Entry*> out;
    for (const auto& entry : entries_) out.push_back(entry.second.get());
    return out;
  }

 private:
  std::string what_;
  mutable std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Entry>> entries_;
};

namespace detail {
/// Calls every LARA_REGISTRATION function of the library (generated by the build); run it
/// through ensure_builtins().
void register_builtins();
/// Runs register_builtins() once per process, thread-safely; the registries' accessors call
/// it (a call from inside a registration returns at once).
void ensure_builtins();
}  // namespace detail

}  // namespace lara

/// Defines the registration function `id` of a source file (see the file comment); write it at
/// the start of a line at namespace scope (outside any namespace), followed by the body.
#define LARA_REGISTRATION(id)        \
  namespace lara::registrations {     \
  void id();                          \
  }                                   \
  void lara::registrations::id()
