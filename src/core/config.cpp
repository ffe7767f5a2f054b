// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
// Header-only use of toml++, so the static library carries no link dependency on it.
#define TOML_HEADER_ONLY 1
#include <toml++/toml.h>

#include "lara/core/check.hpp"
#include "lara/core/rng.hpp"

namespace lara {

struct Config::Document {
  toml::table root;
  std::string source;
  std::vector<std::pair<std::string, nlohmann::json>> read;  // in the order first read
  std::set<std::string> read_keys;
  std::set<std::string> tables;  // tables asked for
  void record(const std::string& key, nlohmann::json value) {
    if (read_keys.insert(key).second) read.emplace_back(key, std::move(value));
  }
  void replace(const std::string& key, nlohmann::json value) {
    for (auto& [k, v] : read) {
      if (k == key) {
        v = std::move(value);
        return;
      }
    }
    record(key, std::move(value));
  }
};

namespace {

const toml::table& as_table(const void* p) { return *static_cast<const toml::table*>(p); }

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a number";
    case toml::node_type::boolean: return "a boolean";
    default: return "a date/time";
  }
}

std::string show(double v) {
  std::ostringstream s;
  s.precision(15);  // enough to tell values apart in a message, without binary noise
  s << v;
  return s.str();
}

std::string list(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items) out += (out.empty() ? "" : ", ") + i;
  return out;
}

// "<source>:<line>: ", or nothing for text without a source (command line, Python).
std::string where(const std::string& source, std::size_t line) {
  return source.empty() ? std::string() : source + ":" + std::to_string(line ? line : 1) + ": ";
}

// toml++ 3.3 reaches __builtin_unreachable (undefined behaviour) when it asks whether some
// non-ASCII characters are whitespace (upstream issue marzer/tomlplusplus#295): it asks about a
// character outside strings and comments, about the character after a backslash in a basic
// string, and about the first character after a line-ending backslash in a multi-line one.
// TOML allows non-ASCII only inside strings and comments and has no non-ASCII escapes, so the
// first two are errors anyway and are reported here, before toml++ sees the text; the third is
// refused as unsupported. A scan of strings and comments, nothing more.
void check_non_ascii(const std::string& text, const std::string& source) {
  enum class In { code, comment, basic, literal, multi_basic, multi_literal } in = In::code;
  enum class Token { none, key, value } token = Token::none;  // the bare token being read, if any
  bool value = false;     // after '=' (or in an array): a bare token is a value, not a key
  std::vector<char> open;  // the brackets open: '[' a table header, 'a' an array, '{' a table
  std::size_t line = 1;
  const std::size_t n = text.size();
  const auto at = [&](std::size_t i, const char* s) { return text.compare(i, std::strlen(s), s) == 0; };
  const auto fail = [&](const char* what) { throw ConfigError(where(source, line) + what); };
  const auto one_of = [](char c, const char* set) { return c != '\0' && std::strchr(set, c) != nullptr; };
  std::size_t i = at(0, "\xEF\xBB\xBF") ? 3 : 0;  // a byte-order mark
  for (; i < n; ++i) {
    const char c = text[i];
    if (c == '\n') ++line;
    switch (in) {
      case In::code: {
        // toml++ reads a bare value (a number, a date, or junk like 12x"...) by looking ahead
        // to a value terminator, through quotes and brackets; a bare key ends at = . [ or a
        // quote too. Only outside such tokens does a quote open a string.
        const bool terminator = one_of(c, " \t\r\n],}#");
        if (token == Token::value && !terminator) {
          if (static_cast<unsigned char>(c) >= 0x80) fail("a non-ASCII character outside a string or comment");
          break;
        }
        if (token == Token::key && !terminator && !one_of(c, "=.[{\"'")) {
          if (static_cast<unsigned char>(c) >= 0x80) fail("a non-ASCII character outside a string or comment");
          break;
        }
        token = Token::none;
        if (c == '#') in = In::comment;
        else if (at(i, "\"\"\"")) in = In::multi_basic, i += 2;
        else if (c == '"') in = In::basic;
        else if (at(i, "'''")) in = In::multi_literal, i += 2;
        else if (c == '\'') in = In::literal;
        else if (c == '=') value = true;
        else if (c == '[' || c == '{') open.push_back(c == '[' && value ? 'a' : c), value = value && c == '[';
        else if ((c == ']' || c == '}') && !open.empty()) open.pop_back();
        else if (c == ',') value = open.empty() || open.back() != '{';
        else if (c == '\n' && open.empty()) value = false;
        else if (static_cast<unsigned char>(c) >= 0x80) fail("a non-ASCII character outside a string or comment");
        else if (!one_of(c, " \t\r\n.]}")) token = value ? Token::value : Token::key;
        break;
      }
      case In::comment:
        if (c == '\n') in = In::code, value = value && !open.empty();
        break;
      case In::basic:
        if (c == '\\' && i + 1 < n) {
          // toml++ asks whether the escaped character is whitespace; no escape is non-ASCII.
          if (static_cast<unsigned char>(text[i + 1]) >= 0x80) fail("a non-ASCII character after a backslash");
          if (text[i + 1] != '\n') ++i;
        } else if (c == '"' || c == '\n') {
          in = In::code;
        }
        break;
      case In::literal:
        if (c == '\'' || c == '\n') in = In::code;
        break;
      case In::multi_basic:
        if (c == '\\') {
          if (i + 1 < n && static_cast<unsigned char>(text[i + 1]) >= 0x80) {
            fail("a non-ASCII character after a backslash");
          }
          std::size_t j = i + 1;
          while (j < n && (text[j] == ' ' || text[j] == '\t' || text[j] == '\r')) ++j;
          if (j < n && text[j] == '\n') {  // a line-ending backslash: toml++ skips the whitespace after it
            while (j < n && one_of(text[j], " \t\r\n")) line += text[j++] == '\n' ? 1 : 0;
            if (j < n && static_cast<unsigned char>(text[j]) >= 0x80) {
              fail("a non-ASCII character right after a line-ending backslash is not supported");
            }
            i = j - 1;
          } else {
            ++i;  // an escaped character
          }
        } else if (at(i, "\"\"\"")) {
          in = In::code, i += 2;
          while (i + 1 < n && text[i + 1] == '"') ++i;  // up to two quotes may end the content
        }
        break;
      case In::multi_literal:
        if (at(i, "'''")) {
          in = In::code, i += 2;
          while (i + 1 < n && text[i + 1] == '\'') ++i;
        }
        break;
    }
  }
}

}  // namespace

Config::Config(std::shared_ptr<Document> doc, const void* table, std::string path)
    : doc_(std::move(doc)), table_(table), path_(std::move(path)) {}

Config::Config() : Config(parse_string("", "")) {}

Config Config::parse_string(const std::string& text, const std::string& source) {
  auto doc = std::make_shared<Document>();
  doc->source = source;
  check_non_ascii(text, source);
  try {
    doc->root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw ConfigError(where(source, e.source().begin.line) + std::string(e.description()));
  }
  const void* root = &doc->root;
  return Config(std::move(doc), root, "");
}

Config Config::parse_file(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string shown = quote_for_message(path);
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw ConfigError(shown + ": no such experiment file");
  if (!fs::is_regular_file(status)) throw ConfigError(shown + ": is not a regular file (an experiment file is TOML)");
  // Experiment files are a few KB; a larger one is not an experiment file, and is not read whole.
  constexpr std::uintmax_t kMaxBytes = 16u << 20;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!ec && size > kMaxBytes) {
    throw ConfigError(shown + ": " + std::to_string(size) + " bytes is too large for an experiment file (at most " +
                      std::to_string(kMaxBytes) + ")");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(shown + ": cannot open the experiment file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_string(text.str(), path);
}

const std::string& Config::source() const { return doc_->source; }

std::string Config::full(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

const void* Config::node(const std::string& key) const { return as_table(table_).get(key); }

bool Config::has(const std::string& key) const { return node(key) != nullptr; }

bool Config::is_array(const std::string& key) const {
  const toml::node* n = as_table(table_).get(key);
  return n && n->is_array();
}

void Config::fail(const std::string& key, const std::string& message) const {
  const toml::table& t = as_table(table_);
  std::size_t line = t.source().begin.line;
  if (const toml::node* n = t.get(key)) line = n->source().begin.line;
  throw ConfigError(where(doc_->source, line) + full(key) + " " + message);
}

void Config::fail_table(const std::string& message) const {
  const std::size_t line = as_table(table_).source().begin.line;
  throw ConfigError(where(doc_->source, line) + (path_.empty() ? "" : "[" + path_ + "] ") + message);
}

Config Config::table(const std::string& key) const {
  doc_->tables.insert(full(key));
  const toml::node* n = as_table(table_).get(key);
  if (!n) {
    // A missing table reads as empty: keep one alive in the document so views stay valid.
    static const toml::table kEmpty;
    return Config(doc_, &kEmpty, full(key));
  }
  if (!n->is_table()) fail(key, "must be a table, got " + type_name(*n));
  return Config(doc_, n->as_table(), full(key));
}

std::int64_t Config::integer(const std::string& key, std::int64_t fallback, std::int64_t lo,
                             std::int64_t hi) const {
  std::int64_t v = fallback;
  if (const toml::node* n = as_table(table_).get(key)) {
    if (!n->is_integer()) fail(key, "must be an integer, got " + type_name(*n));
    v = n->as_integer()->get();
    if (v < lo || v > hi) {
      fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
    }
  }
  doc_->record(full(key), v);
  return v;
}

std::int64_t Config::integer(const std::string& key, std::int64_t fallback) const {
  return integer(key, fallback, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
}

std::int64_t Config::required_integer(const std::string& key, std::int64_t lo, std::int64_t hi) const {
  if (!has(key)) fail(key, "is required (an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "])");
  return integer(key, 0, lo, hi);
}

double Config::number(const std::string& key, double fallback, double lo, double hi) const {
  double v = fallback;
  if (const toml::node* n = as_table(table_).get(key)) {
    if (n->is_integer()) {
      v = static_cast<double>(n->as_integer()->get());
    } else if (n->is_floating_point()) {
      v = n->as_floating_point()->get();
    } else {
      fail(key, "must be a number, got " + type_name(*n));
    }
    if (!std::isfinite(v)) fail(key, "must be finite, got " + show(v));
    if (v < lo || v > hi) fail(key, "must be in [" + show(lo) + ", " + show(hi) + "], got " + show(v));
  }
  doc_->record(full(key), v);
  return v;
}

double Config::number(const std::string& key, double fallback) const {
  return number(key, fallback, -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
}

bool Config::boolean(const std::string& key, bool fallback) const {
  bool v = fallback;
  if (const toml::node* n = as_table(table_).get(key)) {
    if (!n->is_boolean()) fail(key, "must be true or false, got " + type_name(*n));
    v = n->as_boolean()->get();
  }
  doc_->record(full(key), v);
  return v;
}

std::string Config::string(const std::string& key, const std::string& fallback,
                           const std::vector<std::string>& allowed) const {
  std::string v = fallback;
  if (const toml::node* n = as_table(table_).get(key)) {
    if (!n->is_string()) fail(key, "must be a string, got " + type_name(*n));
    v = n->as_string()->get();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
      fail(key, "must be one of " + list(allowed) + "; got '" + quote_for_message(v) + "'");
    }
  }
  doc_->record(full(key), v);
  return v;
}

namespace {

// A TOML value as JSON. `key` is its dotted key; the keys of the values and tables inside go to
// `leaves` and `tables` (entries of arrays are not keys). A date/time has no JSON form: its key
// goes to `date`.
nlohmann::json to_json(const toml::node& n, const std::string& key, std::vector<std::string>& leaves,
                       std::vector<std::string>& tables, std::string& date) {
  if (const toml::table* t = n.as_table()) {
    tables.push_back(key);
    nlohmann::json out = nlohmann::json::object();
    for (const auto& [k, v] : *t) out[std::string(k.str())] = to_json(v, key + "." + std::string(k.str()), leaves, tables, date);
    return out;
  }
  leaves.push_back(key);
  if (const toml::array* a = n.as_array()) {
    nlohmann::json out = nlohmann::json::array();
    std::vector<std::string> inner_leaves, inner_tables;
    for (const auto& v : *a) out.push_back(to_json(v, key, inner_leaves, inner_tables, date));
    return out;
  }
  if (const auto* v = n.as_string()) return v->get();
  if (const auto* v = n.as_integer()) return v->get();
  if (const auto* v = n.as_floating_point()) return v->get();
  if (const auto* v = n.as_boolean()) return v->get();
  if (date.empty()) date = key;
  return nullptr;
}

}  // namespace

std::string Config::json_table(const std::string& key) const {
  const toml::node* n = as_table(table_).get(key);
  if (n && !n->is_table()) fail(key, "must be a table, got " + type_name(*n));
  if (!n) {
    doc_->record(full(key), nlohmann::json::object());
    return "{}";
  }
  std::vector<std::string> leaves, tables;
  std::string date;
  nlohmann::json value = to_json(*n, full(key), leaves, tables, date);
  if (!date.empty()) {
    throw ConfigError(where(doc_->source, n->source().begin.line) + date + " is a date/time, which has no JSON form");
  }
  doc_->record(full(key), value);
  for (const auto& k : leaves) doc_->read_keys.insert(k);
  for (const auto& k : tables) doc_->tables.insert(k);
  return value.dump();
}

std::string Config::required_string(const std::string& key, const std::vector<std::string>& allowed) const {
  if (!has(key)) fail(key, "is required" + (allowed.empty() ? std::string() : " (one of " + list(allowed) + ")"));
  return string(key, "", allowed);
}

namespace {

// The entries of an array node, or the node itself when it is a single value.
std::vector<const toml::node*> entries_of(const toml::node& n) {
  std::vector<const toml::node*> out;
  if (const toml::array* a = n.as_array()) {
    for (const toml::node& e : *a) out.push_back(&e);
  } else {
    out.push_back(&n);
  }
  return out;
}

}  // namespace

std::vector<std::int64_t> Config::integers(const std::string& key, const std::vector<std::int64_t>& fallback,
                                           std::int64_t lo, std::int64_t hi) const {
  std::vector<std::int64_t> v = fallback;
  if (const toml::node* n = as_table(table_).get(key)) {
    if (!n->is_array() && !n->is_integer()) fail(key, "must be an integer or an array of integers, got " + type_name(*n));
    v.clear();
    for (const toml::node* e : entries_of(*n)) {
      if (!e->is_integer()) fail(key, "must hold integers only, found " + type_name(*e));
      const std::int64_t x = e->as_integer()->get();
      if (x < lo || x > hi) {
        fail(key, "entries must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(x));
      }
      v.push_back(x);
    }
  }
  doc_->record(full(key), v);
  return v;
}

std::vector<std::int64_t> Config::integers(const std::string& key, const std::vector<std::int64_t>& fallback) const {
  return integers(key, fallback, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
}

std::vector<double> Config::numbers(const std::string& key, const std::vector<double>& fallback, double lo,
                                    double hi) const {
  std::vector<double> v = fallback;
  if (const toml::node* n = as_table(table_).get(key)) {
    if (!n->is_array() && !n->is_number()) fail(key, "must be a number or an array of numbers, got " + type_name(*n));
    v.clear();
    for (const toml::node* e : entries_of(*n)) {
      double x = 0.0;
      if (e->is_integer()) x = static_cast<double>(e->as_integer()->get());
      else if (e->is_floating_point()) x = e->as_floating_point()->get();
      else fail(key, "must hold numbers only, found " + type_name(*e));
      if (!std::isfinite(x)) fail(key, "entries must be finite, got " + show(x));
      if (x < lo || x > hi) fail(key, "entries must be in [" + show(lo) + ", " + show(hi) + "], got " + show(x));
      v.push_back(x);
    }
  }
  doc_->record(full(key), v);
  return v;
}

std::vector<double> Config::numbers(const std::string& key, const std::vector<double>& fallback) const {
  return numbers(key, fallback, -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
}

std::vector<std::vector<double>> Config::matrix(const std::string& key,
                                                const std::vector<std::vector<double>>& fallback) const {
  std::vector<std::vector<double>> v = fallback;
  if (const toml::node* n = as_table(table_).get(key)) {
    if (!n->is_array()) fail(key, "must be an array of rows (arrays of numbers), got " + type_name(*n));
    v.clear();
    for (const toml::node& row : *n->as_array()) {
      if (!row.is_array()) fail(key, "must hold rows (arrays of numbers) only, found " + type_name(row));
      v.emplace_back();
      for (const toml::node& e : *row.as_array()) {
        double x = 0.0;
        if (e.is_integer()) x = static_cast<double>(e.as_integer()->get());
        else if (e.is_floating_point()) x = e.as_floating_point()->get();
        else fail(key, "rows must hold numbers only, found " + type_name(e));
        if (!std::isfinite(x)) fail(key, "entries must be finite, got " + show(x));
        v.back().push_back(x);
      }
    }
  }
  doc_->record(full(key), v);
  return v;
}

void Config::finish() const {
  // Walk the whole document in file order; the first entry nobody read is unknown.
  struct Walker {
    const Document& doc;
    void walk(const toml::table& t, const std::string& prefix) const {
      // toml::table iterates in key order; sort entries by line so the first in the file is named.
      std::vector<std::pair<std::size_t, std::pair<std::string, const toml::node*>>> entries;
      for (const auto& [k, v] : t) {
        entries.push_back({v.source().begin.line, {std::string(k.str()), &v}});
      }
      std::sort(entries.begin(), entries.end(),
                [](const auto& a, const auto& b) { return a.first < b.first; });
      for (const auto& [line, entry] : entries) {
        const std::string key = prefix.empty() ? entry.first : prefix + "." + entry.first;
        if (entry.second->is_table()) {
          if (!doc.tables.count(key)) {
            throw ConfigError(where(doc.source, line) + "unknown table [" + quote_for_message(key) + "]");
          }
          walk(*entry.second->as_table(), key);
        } else if (!doc.read_keys.count(key)) {
          throw ConfigError(where(doc.source, line) + "unknown key '" + quote_for_message(key) + "'");
        }
      }
    }
  };
  Walker{*doc_}.walk(doc_->root, "");
}

void Config::resolve(const std::string& dotted_key, std::int64_t value) const {
  doc_->replace(dotted_key, value);
}

void Config::resolve(const std::string& dotted_key, const std::string& value) const {
  doc_->replace(dotted_key, value);
}

std::string Config::resolved_json() const {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const auto& [key, value] : doc_->read) {
    nlohmann::ordered_json* at = &out;
    std::size_t start = 0;
    for (std::size_t dot; (dot = key.find('.', start)) != std::string::npos; start = dot + 1) {
      at = &(*at)[key.substr(start, dot - start)];
    }
    (*at)[key.substr(start)] = value;
  }
  return out.dump(2);
}

std::uint64_t Config::resolved_hash() const {
  std::uint64_t h = 0;
  for (char c : resolved_json()) h = mix64(h ^ static_cast<unsigned char>(c));
  return h;
}

}  // namespace lara
