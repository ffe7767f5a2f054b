// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include <catch2/catch.hpp>

#include <cmath>

#include "lara/sim/double_integrator.hpp"

using namespace lara;

namespace {

// One decision of the double integrator from x under force u, by `kind` with `substeps`.
Eigen::Vector2d advance(IntegratorKind kind, int substeps, const Eigen::Vector2d& x, double u,
                        double dt = 0.05) {
  DoubleIntegratorParams p;
  p.integrator = kind;
  p.substeps = substeps;
  p.decision_interval = dt;
  DoubleIntegrator env(p);
  Rng rng(0);
  env.reset(x, rng);
  env.step(Eigen::VectorXd::Constant(1, u));
  return env.state();
}

double error(IntegratorKind kind, int substeps) {
  const Eigen::Vector2d x(0.3, -0.7);
  const double u = 0.8, dt = 0.4;
  DoubleIntegrator exact;
  return (advance(kind, substeps, x, u, dt) - exact.exact_flow(x, u, dt)).norm();
}

}  // namespace

TEST_CASE("integrators: RK4 reproduces the analytic double-integrator flow", "[unit]") {
  DoubleIntegrator env;
  const Eigen::Vector2d x(1.0, 0.0);
  for (double u : {-1.0, -0.3, 0.0, 0.6, 1.0}) {
    const Eigen::Vector2d exact = env.exact_flow(x, u, 0.05);
    const Eigen::Vector2d rk4 = advance(IntegratorKind::RK4, 4, x, u);
    CHECK(rk4(0) == Approx(exact(0)).margin(1e-15));
    CHECK(rk4(1) == Approx(exact(1)).margin(1e-15));
    // One RK4 sub-step is already exact: the flow is quadratic in time.
    CHECK((advance(IntegratorKind::RK4, 1, x, u) - exact).norm() < 1e-15);
  }
}

TEST_CASE("integrators: the exact discretisation equals the analytic flow", "[unit]") {
  DoubleIntegrator env;
  const DiscreteLinearModel m = env.discrete_model();
  const Eigen::Vector2d x(-0.4, 0.9);
  const Eigen::Vector2d next = m.A * x + m.B * 0.7;
  CHECK((next - env.exact_flow(x, 0.7, 0.05)).norm() < 1e-15);
}

TEST_CASE("integrators: Euler and semi-implicit Euler converge at first order", "[unit]") {
  for (auto kind : {IntegratorKind::Euler, IntegratorKind::SemiImplicitEuler}) {
    const double e1 = error(kind, 4), e2 = error(kind, 8), e3 = error(kind, 16);
    INFO(to_string(kind) << ": " << e1 << " " << e2 << " " << e3);
    CHECK(e1 > 1e-4);  // not exact, unlike RK4
    CHECK(e1 / e2 == Approx(2.0).epsilon(0.05));
    CHECK(e2 / e3 == Approx(2.0).epsilon(0.05));
  }
  // Hand-computed single steps, h = 0.4, x = (0.3, -0.7), a = 0.8.
  const Eigen::Vector2d euler = advance(IntegratorKind::Euler, 1, {0.3, -0.7}, 0.8, 0.4);
  CHECK(euler(0) == Approx(0.3 + 0.4 * -0.7));
  CHECK(euler(1) == Approx(-0.7 + 0.4 * 0.8));
  const Eigen::Vector2d semi = advance(IntegratorKind::SemiImplicitEuler, 1, {0.3, -0.7}, 0.8, 0.4);
  CHECK(semi(1) == Approx(-0.7 + 0.4 * 0.8));
  CHECK(semi(0) == Approx(0.3 + 0.4 * (-0.7 + 0.4 * 0.8)));
}

TEST_CASE("integrators: names parse and bad names are rejected", "[unit]") {
  CHECK(parse_integrator("rk4") == IntegratorKind::RK4);
  CHECK(parse_integrator("semi-implicit-euler") == IntegratorKind::SemiImplicitEuler);
  CHECK(std::string(to_string(IntegratorKind::Euler)) == "euler");
  CHECK_THROWS_WITH(parse_integrator("verlet", "sim.integrator"),
                    Catch::Matchers::Contains("sim.integrator must be one of") &&
                        Catch::Matchers::Contains("'verlet'"));
}
