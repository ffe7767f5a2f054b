// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// Fixed-step integrators for the simulators ("dynamics integrators", SPEC section 6): the
/// action is held constant over a decision interval, which is split into sub-steps.
#pragma once

#include <string>
#include <string_view>

#include <Eigen/Core>

#include "lara/core/params.hpp"

namespace lara {

/// The integration schemes.
enum class IntegratorKind {
  RK4,                ///< classical fourth-order Runge–Kutta (default)
  Euler,              ///< explicit (forward) Euler, first order
  SemiImplicitEuler,  ///< symplectic Euler for x = [q; qdot]: qdot first, then q with the new qdot
};

template <>
struct EnumNames<IntegratorKind> {
  static constexpr std::array<std::pair<IntegratorKind, const char*>, 3> values{
      {{IntegratorKind::RK4, "rk4"}, {IntegratorKind::Euler, "euler"},
       {IntegratorKind::SemiImplicitEuler, "semi-implicit-euler"}}};
};

/// "rk4", "euler" or "semi-implicit-euler".
const char* to_string(IntegratorKind kind) noexcept;
/// Parses the names of to_string; throws std::invalid_argument naming `field` otherwise.
IntegratorKind parse_integrator(std::string_view name, const char* field = "integrator");

/// Advances x by `dt` seconds in `substeps` equal sub-steps of x' = f(x), where
/// `f(const Vec& x, Vec& xdot)` writes the time derivative (the action is bound into f).
/// SemiImplicitEuler requires x = [q; qdot] with q and qdot of equal length (a mechanical
/// system); it updates qdot from f at the old state, then q from the new qdot.
template <class Vec, class Deriv>
void integrate(const Deriv& f, Vec& x, double dt, int substeps, IntegratorKind kind) {
  const double h = dt / substeps;
  Vec k1 = x, k2 = x, k3 = x, k4 = x, tmp = x;
  for (int s = 0; s < substeps; ++s) {
    switch (kind) {
      case IntegratorKind::RK4:
        f(x, k1);
        tmp = x + (0.5 * h) * k1;
        f(tmp, k2);
        tmp = x + (0.5 * h) * k2;
        f(tmp, k3);
        tmp = x + h * k3;
        f(tmp, k4);
        x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        break;
      case IntegratorKind::Euler:
        f(x, k1);
        x += h * k1;
        break;
      case IntegratorKind::SemiImplicitEuler: {
        // A compile-time half for fixed-size states keeps the blocks fixed-size too.
        constexpr int kHalf = Vec::RowsAtCompileTime == Eigen::Dynamic ? Eigen::Dynamic
                                                                         : Vec::RowsAtCompileTime / 2;
        const Eigen::Index half = x.size() / 2;
        f(x, k1);
        x.template tail<kHalf>(half) += h * k1.template tail<kHalf>(half);
        x.template head<kHalf>(half) += h * x.template tail<kHalf>(half);
        break;
      }
    }
  }
}

}  // namespace lara
