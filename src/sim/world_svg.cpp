// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/world_svg.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "lara/core/atomic_file.hpp"
#include "lara/core/check.hpp"

namespace lara {
namespace {

// World -> SVG pixel coordinates (y flipped so that world y points up).
class Frame {
 public:
  Frame(const WorldLayout& w, const SvgOptions& o)
      : x0_(w.lower.x()), y1_(w.upper.y()), s_(o.pixels_per_metre), m_(o.margin) {}
  double x(double wx) const { return m_ + (wx - x0_) * s_; }
  double y(double wy) const { return m_ + (y1_ - wy) * s_; }
  double len(double metres) const { return metres * s_; }

 private:
  double x0_, y1_, s_, m_;
};

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

void circle(std::ostringstream& out, const Frame& f, const Eigen::Vector2d& c, double r,
            const char* style) {
  out << "  <circle cx=\"" << num(f.x(c.x())) << "\" cy=\"" << num(f.y(c.y())) << "\" r=\""
      << num(f.len(r)) << "\" " << style << "/>\n";
}

void polyline(std::ostringstream& out, const Frame& f, const std::vector<Eigen::Vector2d>& pts,
              const char* style) {
  if (pts.size() < 2) return;
  out << "  <polyline points=\"";
  for (std::size_t i = 0; i < pts.size(); ++i)
    out << (i ? " " : "") << num(f.x(pts[i].x())) << "," << num(f.y(pts[i].y()));
  out << "\" fill=\"none\" " << style << "/>\n";
}

void line(std::ostringstream& out, const Frame& f, const Eigen::Vector2d& a,
          const Eigen::Vector2d& b, const char* style) {
  out << "  <line x1=\"" << num(f.x(a.x())) << "\" y1=\"" << num(f.y(a.y())) << "\" x2=\""
      << num(f.x(b.x())) << "\" y2=\"" << num(f.y(b.y())) << "\" " << style << "/>\n";
}

}  // namespace

std::string world_svg(const WorldLayout& layout, const WorldScene& scene,
                      const SvgOptions& options) {
  validate_params(options);
  layout.validate(0.0);
  const Frame f(layout, options);
  const Eigen::Vector2d extent = layout.upper - layout.lower;
  const double width = f.len(extent.x()) + 2 * options.margin;
  const double height = f.len(extent.y()) + 2 * options.margin;

  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "\" height=\""
      << num(height) << "\" viewBox=\"0 0 " << num(width) << " " << num(height) << "\">\n";
  if (!options.title.empty()) out << "  <title>" << escape(options.title) << "</title>\n";
  out << "  <rect x=\"" << num(f.x(layout.lower.x())) << "\" y=\"" << num(f.y(layout.upper.y()))
      << "\" width=\"" << num(f.len(extent.x())) << "\" height=\"" << num(f.len(extent.y()))
      << "\" fill=\"#f7f3ea\" stroke=\"#333\" stroke-width=\"2\" class=\"bounds\"/>\n";

  out << "  <g class=\"base\">\n";
  circle(out, f, layout.base.center, layout.base.radius,
         "fill=\"#cfe3f7\" stroke=\"#3a78b5\" stroke-width=\"1.5\"");
  out << "  </g>\n  <g class=\"sites\">\n";
  for (std::size_t k = 0; k < layout.sites.size(); ++k) {
    const bool rock = static_cast<int>(k) == scene.rock_site;
    circle(out, f, layout.sites[k].center, layout.sites[k].radius,
           rock ? "fill=\"#f2c14e\" stroke=\"#a66f00\" stroke-width=\"1.5\""
                : "fill=\"none\" stroke=\"#a66f00\" stroke-width=\"1.5\" stroke-dasharray=\"4 3\"");
  }
  out << "  </g>\n  <g class=\"obstacles\">\n";
  for (const Disc& o : layout.obstacles) circle(out, f, o.center, o.radius, "fill=\"#777\"");
  out << "  </g>\n";

  if (!scene.rays.empty()) {
    out << "  <g class=\"rays\">\n";
    for (const RaySegment& r : scene.rays) {
      line(out, f, r.from, r.to, "stroke=\"#d9534f\" stroke-width=\"0.8\" stroke-opacity=\"0.7\"");
      if (r.hit) circle(out, f, r.to, 2.0 / options.pixels_per_metre, "fill=\"#d9534f\"");
    }
    out << "  </g>\n";
  }
  if (scene.trajectory.size() >= 2) {
    out << "  <g class=\"trajectory\">\n";
    polyline(out, f, scene.trajectory, "stroke=\"#2a7a2a\" stroke-width=\"1.5\"");
    out << "  </g>\n";
  }
  if (scene.estimate.size() >= 2) {
    out << "  <g class=\"estimate\">\n";
    polyline(out, f, scene.estimate,
             "stroke=\"#6a3d9a\" stroke-width=\"1\" stroke-dasharray=\"3 2\"");
    out << "  </g>\n";
  }
  if (!scene.collisions.empty()) {
    out << "  <g class=\"collisions\">\n";
    const double d = 4.0 / options.pixels_per_metre;
    for (const Eigen::Vector2d& c : scene.collisions) {
      line(out, f, c - Eigen::Vector2d(d, d), c + Eigen::Vector2d(d, d),
           "stroke=\"#c00\" stroke-width=\"1.5\"");
      line(out, f, c + Eigen::Vector2d(-d, d), c + Eigen::Vector2d(d, -d),
           "stroke=\"#c00\" stroke-width=\"1.5\"");
    }
    out << "  </g>\n";
  }

  out << "  <g class=\"start-goal\">\n";
  circle(out, f, layout.start, 4.0 / options.pixels_per_metre, "fill=\"#2a7a2a\"");
  const double g = 6.0 / options.pixels_per_metre;
  line(out, f, layout.goal - Eigen::Vector2d(g, 0), layout.goal + Eigen::Vector2d(g, 0),
       "stroke=\"#000\" stroke-width=\"2\"");
  line(out, f, layout.goal - Eigen::Vector2d(0, g), layout.goal + Eigen::Vector2d(0, g),
       "stroke=\"#000\" stroke-width=\"2\"");
  out << "  </g>\n";
  if (scene.rover) {
    out << "  <g class=\"rover\">\n";
    circle(out, f, *scene.rover, scene.rover_radius,
           "fill=\"#3a78b5\" fill-opacity=\"0.8\" stroke=\"#123\" stroke-width=\"1\"");
    out << "  </g>\n";
  }
  out << "</svg>\n";
  return out.str();
}

void write_world_svg(const std::string& path, const WorldLayout& layout, const WorldScene& scene,
                     const SvgOptions& options) {
  write_text_atomic(path, world_svg(layout, scene, options));
}

std::vector<Eigen::Vector2d> trajectory_points(const TrajectoryRecorder& recorder,
                                               Eigen::Index x_index, Eigen::Index y_index) {
  std::vector<Eigen::Vector2d> points;
  const Eigen::MatrixXd states = recorder.states();
  if (states.rows() == 0) return points;
  LARA_CHECK(x_index >= 0 && x_index < states.cols() && y_index >= 0 && y_index < states.cols(),
             "trajectory_points: state columns (", x_index, ", ", y_index,
             ") out of range for a state of dimension ", states.cols());
  points.reserve(static_cast<std::size_t>(states.rows()));
  for (Eigen::Index t = 0; t < states.rows(); ++t)
    points.emplace_back(states(t, x_index), states(t, y_index));
  return points;
}

WorldScene current_scene(const RoverWorld& world) {
  WorldScene scene;
  const Eigen::VectorXd& x = world.state();
  scene.rover = Eigen::Vector2d(x(RoverStateIndex::x), x(RoverStateIndex::y));
  scene.rover_radius = world.params().rover.radius;
  scene.rays = world.ray_segments();
  for (const CollisionEvent& e : world.collisions()) scene.collisions.push_back(e.point);
  if (x(RoverStateIndex::rock_state) == static_cast<double>(RockState::OnSite))
    scene.rock_site = static_cast<int>(x(RoverStateIndex::rock_site));
  return scene;
}

}  // namespace lara
