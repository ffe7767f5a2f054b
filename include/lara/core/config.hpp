// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Validated configuration read from TOML (experiment files, SPEC section 11; also the
/// parameters given to `make_problem`/`make_agent` from the command line and Python).
///
/// A `Config` is a view of one table of a parsed file. Components read the keys they
/// understand through the typed getters, each with its default and its range; every read is
/// recorded, with the value used (given or default), so that
///  * `finish()` can reject every key nobody read (an unknown key, a typo) before any run
///    starts, and
///  * `resolved_json()` returns the fully resolved configuration for the results manifest.
/// Every error is a `ConfigError` whose message starts with "<file>:<line>:" and names the
/// dotted key, e.g. `experiments/di.toml:7: agent.alpha must be in (0, 1], got 3`. Text parsed
/// with an empty source name (parameters from the command line or Python) has no location:
/// `agent.alpha must be in (0, 1], got 3`.
///
/// A Config is not thread-safe: reading records what was read. Read it once, into typed
/// parameters (params.hpp), and share those.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace lara {

/// A malformed, mistyped, out-of-range or unknown configuration entry.
class ConfigError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A view of one table of a parsed TOML document (cheap to copy; views share the document and
/// the record of what was read).
class Config {
 public:
  /// An empty document.
  Config();
  /// Parses a file; a syntax error is a ConfigError with the file and line.
  static Config parse_file(const std::string& path);
  /// Parses text; `source` names it in messages.
  static Config parse_string(const std::string& text, const std::string& source = "<string>");

  /// The dotted path of this table ("" for the root).
  const std::string& path() const noexcept { return path_; }
  /// The name of the parsed file or source.
  const std::string& source() const;
  /// True when the key is present (reading it is still required for finish()).
  bool has(const std::string& key) const;
  /// True when the key is present and holds an array.
  bool is_array(const std::string& key) const;

  /// A sub-table; a missing one is an empty table (its getters give defaults).
  Config table(const std::string& key) const;

  /// An integer in [lo, hi].
  std::int64_t integer(const std::string& key, std::int64_t fallback, std::int64_t lo,
                       std::int64_t hi) const;
  /// Any integer.
  std::int64_t integer(const std::string& key, std::int64_t fallback) const;
  /// A required integer in [lo, hi].
  std::int64_t required_integer(const std::string& key, std::int64_t lo, std::int64_t hi) const;
  /// A finite number in [lo, hi] (integers are accepted as numbers).
  double number(const std::string& key, double fallback, double lo, double hi) const;
  /// Any finite number.
  double number(const std::string& key, double fallback) const;
  bool boolean(const std::string& key, bool fallback) const;
  /// A string; when `allowed` is not empty, one of its entries.
  std::string string(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed = {}) const;
  std::string required_string(const std::string& key, const std::vector<std::string>& allowed = {}) const;
  /// An array of integers, each in [lo, hi]; a single integer reads as an array of one.
  std::vector<std::int64_t> integers(const std::string& key, const std::vector<std::int64_t>& fallback,
                                     std::int64_t lo, std::int64_t hi) const;
  /// An array of any integers (or a single one).
  std::vector<std::int64_t> integers(const std::string& key, const std::vector<std::int64_t>& fallback) const;
  /// An array of finite numbers, each in [lo, hi]; a single number reads as an array of one.
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback, double lo,
                              double hi) const;
  /// An array of any finite numbers (or a single one).
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback) const;
  /// An array of rows, each an array of finite numbers (rows may differ in length; the caller
  /// checks the shape).
  std::vector<std::vector<double>> matrix(const std::string& key,
                                          const std::vector<std::vector<double>>& fallback) const;

  /// The table at `key` as JSON object text ("{}" when absent), every entry in it recorded as
  /// read: free-form settings lara passes on without reading them itself (a Gymnasium
  /// environment's keyword arguments). A value that is not a table, or a date/time inside it,
  /// is a ConfigError.
  std::string json_table(const std::string& key) const;

  /// Records `value` as the value used for the dotted key (a command-line override), replacing
  /// what the getter recorded.
  void resolve(const std::string& dotted_key, std::int64_t value) const;
  void resolve(const std::string& dotted_key, const std::string& value) const;

  /// Throws a ConfigError naming the first key of the whole document (in file order) that no
  /// getter read.
  void finish() const;
  /// The resolved configuration (every key read, with the value used) as a JSON object text.
  std::string resolved_json() const;
  /// A stable hash of the resolved configuration (for checking that a resumed run is the same
  /// experiment).
  std::uint64_t resolved_hash() const;

  /// Throws ConfigError "<source>:<line of key>: <full key> <message>".
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  /// Throws ConfigError "<source>:<line of the table>: [<table>] <message>" (a rule over
  /// several keys of this table).
  [[noreturn]] void fail_table(const std::string& message) const;

  struct Document;

 private:
  Config(std::shared_ptr<Document> doc, const void* table, std::string path);
  std::string full(const std::string& key) const;
  const void* node(const std::string& key) const;
  std::shared_ptr<Document> doc_;
  const void* table_;  // const toml::table*, owned by doc_
  std::string path_;
};

}  // namespace lara
