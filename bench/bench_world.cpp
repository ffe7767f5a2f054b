// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
// The rover world's decision step (4 physics sub-steps, 16 range rays, 20 obstacles) against
// bare Box2D 2.4 doing the same steps and ray casts in the same run; the analytic ray caster
// against Box2D's ray cast; world generation. Prints ratios to the baselines.
//   build-world/bench/bench_world
// The bare-Box2D baseline needs Box2D's headers, which lara keeps private: this file includes
// them directly (the library is linked through lara::lara).
#include <benchmark/benchmark.h>

#include <box2d/box2d.h>

#include <cmath>
#include <memory>
#include <vector>

#include "lara/sim/ray_caster.hpp"
#include "lara/sim/rover_world.hpp"
#include "lara/sim/world.hpp"
#include "ratio_report.hpp"

namespace {

constexpr int kObstacles = 20;
constexpr int kResetEvery = 500;  // decisions between resets (the rover gets stuck otherwise)

// The benchmark world: generated at clutter 0.25 (seed 3), cut to its 20 largest obstacles.
const lara::WorldLayout& bench_layout() {
  static const lara::WorldLayout layout = [] {
    lara::WorldGeneratorParams g;
    g.clutter = 0.25;
    lara::WorldLayout w = lara::generate_world(g, 3);
    w.obstacles.resize(kObstacles);
    return w;
  }();
  return layout;
}

// The command of decision k: a slowly turning unit velocity, the same for every contender.
Eigen::Vector2d command(long k) {
  const double a = 0.02 * static_cast<double>(k % kResetEvery);
  return {std::cos(a), std::sin(a)};
}

void decision_step(benchmark::State& state, lara::RayBackend backend) {
  lara::RoverWorldParams p;
  p.rays.backend = backend;
  lara::RoverWorld env(bench_layout(), p);
  lara::Rng rng(1);
  const Eigen::VectorXd x0 = env.start_state();
  env.reset(x0, rng);
  Eigen::VectorXd z(env.observation_space().dim());
  long k = 0;
  for (auto _ : state) {
    env.step(command(k));
    env.observe(z);
    benchmark::DoNotOptimize(z.data());
    if (++k % kResetEvery == 0) {
      state.PauseTiming();
      env.reset(x0, rng);
      state.ResumeTiming();
    }
  }
}

void BM_RoverDecision_Box2DRays(benchmark::State& state) {
  decision_step(state, lara::RayBackend::Box2D);
}
BENCHMARK(BM_RoverDecision_Box2DRays);

void BM_RoverDecision_AnalyticRays(benchmark::State& state) {
  decision_step(state, lara::RayBackend::Analytic);
}
BENCHMARK(BM_RoverDecision_AnalyticRays);

// --- Bare Box2D: the same bodies, servo, sub-steps and closest-hit ray casts ------------------

class ClosestHit final : public b2RayCastCallback {
 public:
  explicit ClosestHit(const b2Fixture* ignore) : ignore_(ignore) {}
  float ReportFixture(b2Fixture* f, const b2Vec2&, const b2Vec2&, float fraction) override {
    if (f == ignore_ || f->IsSensor()) return -1.0f;
    if (fraction < best_) best_ = fraction;
    return best_;
  }
  float best() const { return best_; }

 private:
  const b2Fixture* ignore_;
  float best_ = 1.0f;
};

struct BareWorld {
  std::unique_ptr<b2World> world;
  b2Body* rover = nullptr;
  b2Fixture* rover_fixture = nullptr;

  void build(const lara::WorldLayout& w) {
    world = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
    b2BodyDef terrain_def;
    b2Body* terrain = world->CreateBody(&terrain_def);
    const b2Vec2 c[4] = {b2Vec2(float(w.lower.x()), float(w.lower.y())),
                         b2Vec2(float(w.upper.x()), float(w.lower.y())),
                         b2Vec2(float(w.upper.x()), float(w.upper.y())),
                         b2Vec2(float(w.lower.x()), float(w.upper.y()))};
    for (int i = 0; i < 4; ++i) {
      b2EdgeShape edge;
      edge.SetTwoSided(c[i], c[(i + 1) % 4]);
      terrain->CreateFixture(&edge, 0.0f)->SetFriction(0.2f);
    }
    for (const lara::Disc& o : w.obstacles) {
      b2CircleShape circle;
      circle.m_p.Set(float(o.center.x()), float(o.center.y()));
      circle.m_radius = float(o.radius);
      terrain->CreateFixture(&circle, 0.0f)->SetFriction(0.2f);
    }
    auto sensor = [&](const Eigen::Vector2d& p, double r) {
      b2CircleShape circle;
      circle.m_p.Set(float(p.x()), float(p.y()));
      circle.m_radius = float(r);
      b2FixtureDef def;
      def.shape = &circle;
      def.isSensor = true;
      terrain->CreateFixture(&def);
    };
    for (const lara::TargetSite& s : w.sites) sensor(s.center, s.radius);
    sensor(w.base.center, w.base.radius);

    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(float(w.start.x()), float(w.start.y()));
    def.fixedRotation = true;
    def.allowSleep = false;
    rover = world->CreateBody(&def);
    b2CircleShape disc;
    disc.m_radius = 0.25f;
    b2FixtureDef fixture;
    fixture.shape = &disc;
    fixture.density = float(20.0 / (3.14159265358979323846 * 0.25 * 0.25));
    fixture.friction = 0.2f;
    rover_fixture = rover->CreateFixture(&fixture);
  }

  void decision(const Eigen::Vector2d& u, float* ranges) {
    const double h = 0.1 / 4;
    for (int s = 0; s < 4; ++s) {
      const b2Vec2 v = rover->GetLinearVelocity();
      Eigen::Vector2d a = (u - Eigen::Vector2d(v.x, v.y)) / h;
      if (a.norm() > 2.0) a *= 2.0 / a.norm();
      const double m = rover->GetMass();
      rover->ApplyForceToCenter(b2Vec2(float(m * a.x()), float(m * a.y())), true);
      world->Step(float(h), 8, 3);
    }
    const b2Vec2 p = rover->GetPosition();
    for (int i = 0; i < 16; ++i) {
      const double angle = 2.0 * 3.14159265358979323846 * i / 16;
      const b2Vec2 end(p.x + 5.0f * float(std::cos(angle)), p.y + 5.0f * float(std::sin(angle)));
      ClosestHit hit(rover_fixture);
      world->RayCast(&hit, p, end);
      ranges[i] = hit.best() * 5.0f;
    }
  }
};

void BM_BareBox2D_Decision(benchmark::State& state) {
  BareWorld bare;
  bare.build(bench_layout());
  float ranges[16];
  long k = 0;
  for (auto _ : state) {
    bare.decision(command(k), ranges);
    benchmark::DoNotOptimize(ranges);
    if (++k % kResetEvery == 0) {
      state.PauseTiming();
      bare.build(bench_layout());
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_BareBox2D_Decision);

// --- Single rays: Box2D's broad phase against the analytic caster ----------------------------

struct RaySet {
  std::vector<Eigen::Vector2d> origins, directions;
};

const RaySet& ray_set() {
  static const RaySet set = [] {
    RaySet s;
    lara::Rng rng(7);
    for (int i = 0; i < 1024; ++i) {
      s.origins.emplace_back(rng.uniform(0.5, 19.5), rng.uniform(0.5, 19.5));
      const double a = rng.uniform(-3.14159, 3.14159);
      s.directions.emplace_back(std::cos(a), std::sin(a));
    }
    return s;
  }();
  return set;
}

void BM_Ray_Box2D(benchmark::State& state) {
  lara::RoverWorld env(bench_layout());
  const RaySet& s = ray_set();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(env.cast_ray(s.origins[i], s.directions[i], 5.0));
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_Ray_Box2D);

void BM_Ray_Analytic(benchmark::State& state) {
  const lara::AnalyticRayCaster caster(bench_layout());
  const RaySet& s = ray_set();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(caster.cast(s.origins[i], s.directions[i], 5.0));
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_Ray_Analytic);

// A 16-ray fan from one origin (the sensor's use), per fan.
void BM_Fan16_Analytic(benchmark::State& state) {
  const lara::AnalyticRayCaster caster(bench_layout());
  const RaySet& s = ray_set();
  Eigen::Matrix2Xd dirs(2, 16);
  for (int i = 0; i < 16; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * i / 16;
    dirs.col(i) << std::cos(a), std::sin(a);
  }
  Eigen::VectorXd out(16);
  std::size_t i = 0;
  for (auto _ : state) {
    caster.cast_fan(s.origins[i], dirs, 5.0, out);
    benchmark::DoNotOptimize(out.data());
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_Fan16_Analytic);

void BM_Fan16_Box2D(benchmark::State& state) {
  lara::RoverWorld env(bench_layout());
  const RaySet& s = ray_set();
  Eigen::Matrix2Xd dirs(2, 16);
  for (int i = 0; i < 16; ++i) {
    const double a = 2.0 * 3.14159265358979323846 * i / 16;
    dirs.col(i) << std::cos(a), std::sin(a);
  }
  std::size_t i = 0;
  for (auto _ : state) {
    for (int r = 0; r < 16; ++r)
      benchmark::DoNotOptimize(env.cast_ray(s.origins[i], dirs.col(r), 5.0));
    i = (i + 1) & 1023;
  }
}
BENCHMARK(BM_Fan16_Box2D);

// --- World generation ----------------------------------------------------------------------

void BM_GenerateWorld(benchmark::State& state) {
  lara::WorldGeneratorParams g;
  g.clutter = static_cast<double>(state.range(0)) / 100.0;
  std::uint64_t seed = 0;
  std::size_t obstacles = 0;
  for (auto _ : state) {
    const lara::WorldLayout w = lara::generate_world(g, seed++);
    obstacles += w.obstacles.size();
    benchmark::DoNotOptimize(w.obstacles.data());
  }
  state.counters["obstacles"] =
      static_cast<double>(obstacles) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_GenerateWorld)->Arg(5)->Arg(15)->Arg(25)->Arg(40);

// World construction (Box2D bodies for 20 obstacles) and a reset (which rebuilds them).
void BM_RoverWorldReset(benchmark::State& state) {
  lara::RoverWorld env(bench_layout());
  lara::Rng rng(1);
  const Eigen::VectorXd x0 = env.start_state();
  for (auto _ : state) env.reset(x0, rng);
}
BENCHMARK(BM_RoverWorldReset);

}  // namespace

int main(int argc, char** argv) {
  lara::bench::Summary summary;
  summary.ratios("decision step, ratio to bare Box2D (baseline)", "BM_BareBox2D_Decision",
                 {"BM_RoverDecision_Box2DRays", "BM_RoverDecision_AnalyticRays"});
  summary.ratios("one ray, ratio to Box2D's ray cast (baseline)", "BM_Ray_Box2D", {"BM_Ray_Analytic"});
  summary.ratios("a 16-ray fan, ratio to 16 Box2D ray casts (baseline)", "BM_Fan16_Box2D", {"BM_Fan16_Analytic"});
  return lara::bench::run(argc, argv, summary);
}
