// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The JSON world file (format in include/lara/sim/world.hpp), through nlohmann-json.
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "lara/core/atomic_file.hpp"
#include "lara/core/check.hpp"
#include "lara/sim/world.hpp"

namespace lara {
namespace {

using nlohmann::json;

constexpr const char* kFormat = "lara-world";
constexpr int kVersion = 1;

constexpr std::size_t kShown = 60;  // characters of a value shown in an error message

// Appends value.dump()'s compact text to `out`, but stops descending once `out` is longer than
// kShown: dump() itself recurses once per nesting level, which a deeply nested document (a
// file of 100000 '[') turns into a stack overflow.
void render(const json& value, std::string& out) {
  if (out.size() > kShown) return;
  if (value.is_array()) {
    out += '[';
    for (std::size_t i = 0; i < value.size() && out.size() <= kShown; ++i) {
      if (i > 0) out += ',';
      render(value[i], out);
    }
    out += ']';
  } else if (value.is_object()) {
    out += '{';
    for (auto it = value.begin(); it != value.end() && out.size() <= kShown; ++it) {
      if (it != value.begin()) out += ',';
      out += json(it.key()).dump() + ':';
      render(it.value(), out);
    }
    out += '}';
  } else {
    out += value.dump();
  }
}

// A short rendering of a JSON value for error messages.
std::string shown(const json& value) {
  std::string text;
  render(value, text);
  if (text.size() > kShown) text = text.substr(0, kShown - 3) + "...";
  return text;
}

[[noreturn]] void malformed(const std::string& key, const std::string& problem) {
  throw std::runtime_error("world file: '" + key + "' " + problem);
}

const json& member(const json& object, const std::string& parent, const char* key) {
  const std::string path = parent.empty() ? key : parent + "." + key;
  if (!object.is_object()) malformed(parent.empty() ? "<document>" : parent,
                                     "must be an object, got " + shown(object));
  const auto it = object.find(key);
  if (it == object.end()) malformed(path, "is missing");
  return *it;
}

double number(const json& value, const std::string& key) {
  if (!value.is_number()) malformed(key, "must be a number, got " + shown(value));
  return value.get<double>();
}

Eigen::Vector2d point(const json& value, const std::string& key) {
  if (!value.is_array() || value.size() != 2)
    malformed(key, "must be an array of two numbers [x, y], got " + shown(value));
  return {number(value[0], key + "[0]"), number(value[1], key + "[1]")};
}

const json& array(const json& value, const std::string& key) {
  if (!value.is_array()) malformed(key, "must be an array, got " + shown(value));
  return value;
}

json to_json(const Eigen::Vector2d& p) { return json::array({p.x(), p.y()}); }

}  // namespace

std::string world_to_json(const WorldLayout& layout) {
  json doc;
  doc["format"] = kFormat;
  doc["version"] = kVersion;
  doc["bounds"] = {{"lower", to_json(layout.lower)}, {"upper", to_json(layout.upper)}};
  doc["start"] = to_json(layout.start);
  doc["goal"] = to_json(layout.goal);
  doc["base"] = {{"center", to_json(layout.base.center)}, {"radius", layout.base.radius}};
  json obstacles = json::array();
  for (const Disc& o : layout.obstacles)
    obstacles.push_back({{"center", to_json(o.center)}, {"radius", o.radius}});
  doc["obstacles"] = std::move(obstacles);
  json sites = json::array();
  for (const TargetSite& s : layout.sites)
    sites.push_back({{"center", to_json(s.center)}, {"radius", s.radius}, {"prior", s.prior}});
  doc["sites"] = std::move(sites);
  return doc.dump(2) + "\n";
}

WorldLayout world_from_json(const std::string& text) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("world file: not valid JSON: ") + e.what());
  }
  const json& format = member(doc, "", "format");
  if (!format.is_string() || format.get<std::string>() != kFormat)
    malformed("format", std::string("must be \"") + kFormat + "\", got " + shown(format));
  const json& version = member(doc, "", "version");
  if (!version.is_number_integer() || version.get<long long>() != kVersion)
    malformed("version", "must be " + std::to_string(kVersion) + ", got " + shown(version));

  WorldLayout w;
  const json& bounds = member(doc, "", "bounds");
  w.lower = point(member(bounds, "bounds", "lower"), "bounds.lower");
  w.upper = point(member(bounds, "bounds", "upper"), "bounds.upper");
  w.start = point(member(doc, "", "start"), "start");
  w.goal = point(member(doc, "", "goal"), "goal");
  const json& base = member(doc, "", "base");
  w.base.center = point(member(base, "base", "center"), "base.center");
  w.base.radius = number(member(base, "base", "radius"), "base.radius");

  const json& obstacles = array(member(doc, "", "obstacles"), "obstacles");
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const std::string key = "obstacles[" + std::to_string(i) + "]";
    Disc o;
    o.center = point(member(obstacles[i], key, "center"), key + ".center");
    o.radius = number(member(obstacles[i], key, "radius"), key + ".radius");
    w.obstacles.push_back(o);
  }
  const json& sites = array(member(doc, "", "sites"), "sites");
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const std::string key = "sites[" + std::to_string(i) + "]";
    TargetSite s;
    s.center = point(member(sites[i], key, "center"), key + ".center");
    s.radius = number(member(sites[i], key, "radius"), key + ".radius");
    s.prior = number(member(sites[i], key, "prior"), key + ".prior");
    w.sites.push_back(s);
  }
  w.validate(0.0);
  return w;
}

void write_world_file(const std::string& path, const WorldLayout& layout) {
  layout.validate(0.0);
  write_text_atomic(path, world_to_json(layout));
}

WorldLayout read_world_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  LARA_CHECK_IO(in.good(), "cannot open world file '", path, "' for reading");
  std::ostringstream text;
  text << in.rdbuf();
  LARA_CHECK_IO(!in.bad(), "reading world file '", path, "' failed");
  try {
    return world_from_json(text.str());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace lara
