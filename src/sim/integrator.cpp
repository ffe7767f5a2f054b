// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/integrator.hpp"

#include "lara/core/check.hpp"

namespace lara {

const char* to_string(IntegratorKind kind) noexcept {
  switch (kind) {
    case IntegratorKind::RK4: return "rk4";
    case IntegratorKind::Euler: return "euler";
    case IntegratorKind::SemiImplicitEuler: return "semi-implicit-euler";
  }
  return "unknown";
}

IntegratorKind parse_integrator(std::string_view name, const char* field) {
  for (auto kind : {IntegratorKind::RK4, IntegratorKind::Euler, IntegratorKind::SemiImplicitEuler}) {
    if (name == to_string(kind)) return kind;
  }
  LARA_CHECK(false, field, " must be one of rk4, euler, semi-implicit-euler; got '", name, "'");
  return IntegratorKind::RK4;
}

}  // namespace lara
