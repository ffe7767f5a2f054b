// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/sim/integrator.hpp"

#include "lara/core/check.hpp"

namespace lara {

const char* to_string(IntegratorKind kind) noexcept { return enum_name(kind); }

IntegratorKind parse_integrator(std::string_view name, const char* field) {
  return parse_enum<IntegratorKind>(name, field);
}

}  // namespace lara
