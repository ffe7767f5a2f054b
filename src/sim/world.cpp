// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "lara/core/check.hpp"
#include "lara/core/rng.hpp"

namespace lara {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string indexed(const char* list, std::size_t i) {
  return std::string("world.") + list + "[" + std::to_string(i) + "]";
}

// A disc lies inside the bounds when its centre is at least its radius from every wall.
bool disc_inside(const WorldLayout& w, const Eigen::Vector2d& c, double r) {
  return c.x() - r >= w.lower.x() && c.x() + r <= w.upper.x() && c.y() - r >= w.lower.y() &&
         c.y() + r <= w.upper.y();
}

void check_disc(const WorldLayout& w, const std::string& field, const Eigen::Vector2d& c,
                double r) {
  LARA_CHECK(c.allFinite(), field, ".center must be finite, got ", format_vector(c));
  LARA_CHECK(std::isfinite(r) && r > 0, field, ".radius must be positive, got ", r);
  LARA_CHECK(disc_inside(w, c, r), field, " (center ", format_vector(c), ", radius ", r,
             ") lies outside the bounds ", format_vector(w.lower), " - ", format_vector(w.upper));
}

void check_free_point(const WorldLayout& w, const char* field, const Eigen::Vector2d& p,
                      double free_radius) {
  LARA_CHECK(p.allFinite(), "world.", field, " must be finite, got ", format_vector(p));
  LARA_CHECK(disc_inside(w, p, free_radius), "world.", field, " ", format_vector(p),
             " must lie inside the bounds ", format_vector(w.lower), " - ",
             format_vector(w.upper), " by at least ", free_radius, " m");
  for (std::size_t i = 0; i < w.obstacles.size(); ++i) {
    const Disc& o = w.obstacles[i];
    LARA_CHECK((p - o.center).norm() >= o.radius + free_radius, "world.", field, " ",
               format_vector(p), " overlaps ", indexed("obstacles", i), " (center ",
               format_vector(o.center), ", radius ", o.radius, ") with free radius ",
               free_radius, " m");
  }
}

}  // namespace

void WorldLayout::validate(double free_radius) const {
  LARA_CHECK(std::isfinite(free_radius) && free_radius >= 0,
             "free_radius must be non-negative, got ", free_radius);
  LARA_CHECK(lower.allFinite() && upper.allFinite(), "world.bounds must be finite, got lower ",
             format_vector(lower), ", upper ", format_vector(upper));
  LARA_CHECK(lower.x() < upper.x() && lower.y() < upper.y(),
             "world.bounds.lower must be below world.bounds.upper, got lower ",
             format_vector(lower), ", upper ", format_vector(upper));
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    check_disc(*this, indexed("obstacles", i), obstacles[i].center, obstacles[i].radius);
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const TargetSite& s = sites[i];
    check_disc(*this, indexed("sites", i), s.center, s.radius);
    LARA_CHECK(std::isfinite(s.prior) && s.prior >= 0, indexed("sites", i),
               ".prior must be non-negative, got ", s.prior);
    for (std::size_t j = 0; j < obstacles.size(); ++j) {
      LARA_CHECK((s.center - obstacles[j].center).norm() > obstacles[j].radius,
                 indexed("sites", i), ".center ", format_vector(s.center), " lies inside ",
                 indexed("obstacles", j));
    }
  }
  check_disc(*this, "world.base", base.center, base.radius);
  check_free_point(*this, "start", start, free_radius);
  check_free_point(*this, "goal", goal, free_radius);
}

double WorldLayout::obstacle_density() const {
  double sum = 0.0;
  for (const Disc& o : obstacles) sum += kPi * o.radius * o.radius;
  return sum / area();
}

bool operator==(const WorldLayout& a, const WorldLayout& b) {
  return a.lower == b.lower && a.upper == b.upper && a.obstacles == b.obstacles &&
         a.sites == b.sites && a.base == b.base && a.start == b.start && a.goal == b.goal;
}

void WorldGeneratorParams::validate() const { validate_params(*this); }

void ParamTraits<WorldGeneratorParams>::check(const WorldGeneratorParams& p) {
  LARA_CHECK(p.max_obstacle_radius >= p.min_obstacle_radius,
             "world_generator.max_obstacle_radius must be at least min_obstacle_radius (", p.min_obstacle_radius,
             "), got ", p.max_obstacle_radius);
  LARA_CHECK(2 * p.free_radius < p.size.minCoeff() && 2 * p.base_radius <= p.size.minCoeff() &&
                 2 * p.max_obstacle_radius <= p.size.minCoeff(),
             "world_generator.size ", format_vector(p.size),
             " is too small for free_radius, base_radius and max_obstacle_radius");
}

namespace {

// Uniform point with every coordinate at least `margin` inside [lower, upper].
Eigen::Vector2d uniform_point(Rng& rng, const Eigen::Vector2d& lower, const Eigen::Vector2d& upper,
                              double margin) {
  const double x = rng.uniform(lower.x() + margin, upper.x() - margin);
  const double y = rng.uniform(lower.y() + margin, upper.y() - margin);
  return {x, y};
}

[[noreturn]] void give_up(const WorldGeneratorParams& p, const char* what) {
  throw std::runtime_error(detail::concat("world generator: could not place ", what, " in ",
                                          p.max_attempts, " attempts (clutter ", p.clutter,
                                          ", size ", format_vector(p.size),
                                          ", start_goal_separation ", p.start_goal_separation,
                                          ")"));
}

// The sites of a generated world: each uniform, free_radius (or its radius) from the walls, at
// least 2 free radii from start, goal and the sites before it, and where `allowed(centre)`;
// priors uniform in [0.2, 1] ("satellite images"), normalised.
template <class Allowed>
void place_sites(WorldLayout& w, const WorldGeneratorParams& params, Rng& rng, const Allowed& allowed) {
  const double fr = params.free_radius;
  double prior_sum = 0.0;
  for (int k = 0; k < params.sites; ++k) {
    TargetSite site;
    site.radius = params.site_radius;
    bool placed = false;
    const double margin = std::max(fr, params.site_radius);
    for (int attempt = 0; attempt < params.max_attempts && !placed; ++attempt) {
      site.center = uniform_point(rng, w.lower, w.upper, margin);
      placed = (site.center - w.start).norm() >= 2 * fr && (site.center - w.goal).norm() >= 2 * fr &&
               allowed(site.center);
      for (const TargetSite& other : w.sites) placed = placed && (site.center - other.center).norm() >= 2 * fr;
    }
    if (!placed) give_up(params, "a target site");
    site.prior = rng.uniform(0.2, 1.0);
    prior_sum += site.prior;
    w.sites.push_back(site);
  }
  for (TargetSite& site : w.sites) site.prior /= prior_sum;
}

// Radii first (uniform, until their area reaches the clutter target), then placement from the
// largest down: small discs fill the gaps that large ones leave, which makes dense worlds
// (clutter 0.4 and more) feasible for rejection sampling without changing the radius law. Each
// centre is uniform wholly inside the bounds, r + free_radius from start, goal and sites,
// r_i + r_j + gap from the obstacles placed after the first `fixed` of w.obstacles, and where
// `allowed(centre, r)`.
template <class Allowed>
void place_obstacles(WorldLayout& w, const WorldGeneratorParams& params, Rng& rng, std::size_t fixed,
                     const Allowed& allowed) {
  const double fr = params.free_radius;
  const double target_area = params.clutter * w.area();
  std::vector<double> radii;
  for (double area = 0.0; area < target_area;) {
    radii.push_back(rng.uniform(params.min_obstacle_radius, params.max_obstacle_radius));
    area += kPi * radii.back() * radii.back();
  }
  std::sort(radii.begin(), radii.end(), [](double a, double b) { return a > b; });
  for (const double r : radii) {
    bool placed = false;
    Disc o{Eigen::Vector2d::Zero(), r};
    for (int attempt = 0; attempt < params.max_attempts && !placed; ++attempt) {
      o.center = uniform_point(rng, w.lower, w.upper, r);
      placed = (o.center - w.start).norm() >= r + fr && (o.center - w.goal).norm() >= r + fr && allowed(o.center, r);
      for (std::size_t k = 0; placed && k < w.sites.size(); ++k) placed = (o.center - w.sites[k].center).norm() >= r + fr;
      for (std::size_t j = fixed; placed && j < w.obstacles.size(); ++j) {
        const Disc& other = w.obstacles[j];
        placed = (o.center - other.center).norm() >= r + other.radius + params.obstacle_gap;
      }
    }
    if (!placed) give_up(params, "an obstacle");
    w.obstacles.push_back(o);
  }
}

}  // namespace

WorldLayout generate_world(const WorldGeneratorParams& params, std::uint64_t seed) {
  params.validate();
  Rng rng(seed, stream_id("world-generator"));
  WorldLayout w;
  w.lower = Eigen::Vector2d::Zero();
  w.upper = params.size;
  const double fr = params.free_radius;

  // The base must fit around the start as well as the start's free disc.
  // Start and goal are drawn as a pair, so a start near the centre cannot make a long
  // separation impossible.
  const double start_margin = std::max(fr, params.base_radius);
  bool placed = false;
  for (int attempt = 0; attempt < params.max_attempts && !placed; ++attempt) {
    w.start = uniform_point(rng, w.lower, w.upper, start_margin);
    w.goal = uniform_point(rng, w.lower, w.upper, fr);
    placed = (w.goal - w.start).norm() >= params.start_goal_separation;
  }
  if (!placed) give_up(params, "the start and goal");
  w.base = Disc{w.start, params.base_radius};

  place_sites(w, params, rng, [](const Eigen::Vector2d&) { return true; });

  place_obstacles(w, params, rng, 0, [](const Eigen::Vector2d&, double) { return true; });
  w.validate(fr);
  return w;
}

namespace {

constexpr double kTrapDiscRadius = 0.35;
constexpr double kTrapDiscSpacing = 0.6;

// Discs along the segment a-b, centres at most kTrapDiscSpacing apart, both ends included.
void add_disc_wall(std::vector<Disc>& out, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / kTrapDiscSpacing)));
  for (int i = 0; i <= n; ++i) out.push_back(Disc{a + (b - a) * (static_cast<double>(i) / n), kTrapDiscRadius});
}

// True when p is within `clearance` of the surface of any disc of `discs` (or inside one).
bool near_discs(const std::vector<Disc>& discs, const Eigen::Vector2d& p, double clearance) {
  for (const Disc& d : discs) {
    if ((p - d.center).norm() < d.radius + clearance) return true;
  }
  return false;
}

}  // namespace

WorldLayout generate_trap_world(TrapKind kind, const WorldGeneratorParams& params, std::uint64_t seed) {
  params.validate();
  LARA_CHECK(params.size.x() >= 12.0 && params.size.y() >= 12.0,
             "world generator: a trap world needs size at least [12, 12] m, got ", format_vector(params.size));
  Rng rng(seed, stream_id(kind == TrapKind::BoxCanyon ? "box-canyon" : "narrow-gap"));
  WorldLayout w;
  w.lower = Eigen::Vector2d::Zero();
  w.upper = params.size;
  const double fr = params.free_radius;
  const double width = params.size.x(), height = params.size.y();
  const double start_x = std::max(2.0, std::max(fr, params.base_radius));
  w.start = {start_x, height / 2 + rng.uniform(-2.0, 2.0)};
  w.goal = {width - std::max(2.0, fr), height / 2 + rng.uniform(-2.0, 2.0)};
  w.base = Disc{w.start, params.base_radius};

  std::vector<Disc> trap;
  // Inside of the canyon (where no background obstacle goes): a rectangle in the frame of the
  // start-goal direction.
  Eigen::Vector2d along = (w.goal - w.start).normalized(), across(-along.y(), along.x());
  double back = 0.0, half_width = 0.0, depth = 0.0;
  if (kind == TrapKind::BoxCanyon) {
    back = rng.uniform(0.45, 0.6) * (w.goal - w.start).norm();
    half_width = rng.uniform(1.5, 2.5);
    depth = rng.uniform(2.0, 3.5);
    const Eigen::Vector2d c = w.start + back * along;
    add_disc_wall(trap, c - half_width * across, c + half_width * across);
    add_disc_wall(trap, c - half_width * across - depth * along, c - half_width * across);
    add_disc_wall(trap, c + half_width * across - depth * along, c + half_width * across);
  } else {
    const double gap_center = rng.uniform(5.0, height - 5.0);
    const double gap = rng.uniform(0.8, 1.2) + 2 * kTrapDiscRadius;  // centre to centre
    const double x = width / 2;
    add_disc_wall(trap, {x, kTrapDiscRadius}, {x, gap_center - gap / 2});
    add_disc_wall(trap, {x, gap_center + gap / 2}, {x, height - kTrapDiscRadius});
  }
  const auto inside_canyon = [&](const Eigen::Vector2d& p, double margin) {
    if (kind != TrapKind::BoxCanyon) return false;
    const Eigen::Vector2d d = p - w.start;
    const double a = d.dot(along), b = d.dot(across);
    return a > back - depth - margin && a < back + margin && std::abs(b) < half_width + margin;
  };

  place_sites(w, params, rng, [&](const Eigen::Vector2d& c) {
    return !near_discs(trap, c, fr) && !inside_canyon(c, 0.0);
  });
  w.obstacles = trap;
  place_obstacles(w, params, rng, trap.size(), [&](const Eigen::Vector2d& c, double r) {
    return !near_discs(trap, c, r + fr) && !inside_canyon(c, r);
  });
  w.validate(fr);
  return w;
}

bool goal_reachable(const WorldLayout& layout, double clearance, double cell) {
  LARA_CHECK(std::isfinite(clearance) && clearance >= 0, "goal_reachable: clearance must be finite and >= 0, got ",
             clearance);
  LARA_CHECK(std::isfinite(cell) && cell > 0, "goal_reachable: cell must be positive and finite, got ", cell);
  const Eigen::Vector2d extent = layout.upper - layout.lower;
  const auto nx = static_cast<long long>(std::ceil(extent.x() / cell));
  const auto ny = static_cast<long long>(std::ceil(extent.y() / cell));
  LARA_CHECK(nx * ny <= 100000000LL, "goal_reachable: ", nx, " x ", ny, " cells are too many; use a larger cell");
  const auto centre = [&](long long ix, long long iy) {
    return Eigen::Vector2d(layout.lower.x() + (static_cast<double>(ix) + 0.5) * cell,
                           layout.lower.y() + (static_cast<double>(iy) + 0.5) * cell);
  };
  const auto free = [&](const Eigen::Vector2d& p) {
    if ((p - layout.lower).minCoeff() <= clearance || (layout.upper - p).minCoeff() <= clearance) return false;
    for (const Disc& o : layout.obstacles) {
      if ((p - o.center).norm() <= o.radius + clearance) return false;
    }
    return true;
  };
  const auto cell_of = [&](const Eigen::Vector2d& p) {
    const auto ix = std::clamp(static_cast<long long>((p.x() - layout.lower.x()) / cell), 0LL, nx - 1);
    const auto iy = std::clamp(static_cast<long long>((p.y() - layout.lower.y()) / cell), 0LL, ny - 1);
    return iy * nx + ix;
  };
  if (!free(layout.start) || !free(layout.goal)) return false;
  std::vector<char> seen(static_cast<std::size_t>(nx * ny), 0);
  const long long from = cell_of(layout.start), to = cell_of(layout.goal);
  std::vector<long long> stack{from};
  seen[static_cast<std::size_t>(from)] = 1;
  while (!stack.empty()) {
    const long long k = stack.back();
    stack.pop_back();
    if (k == to) return true;
    const long long ix = k % nx, iy = k / nx;
    const long long steps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
    for (const auto& d : steps) {
      const long long jx = ix + d[0], jy = iy + d[1];
      if (jx < 0 || jy < 0 || jx >= nx || jy >= ny) continue;
      const long long j = jy * nx + jx;
      if (seen[static_cast<std::size_t>(j)]) continue;
      seen[static_cast<std::size_t>(j)] = 1;
      // The goal's and the start's own cells count as free (their centres may be off the point).
      if (j == to || free(centre(jx, jy))) stack.push_back(j);
    }
  }
  return false;
}

}  // namespace lara
