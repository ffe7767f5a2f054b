// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
/// \file
/// The reactive agent of thesis table 2: internal state s = z and a fixed policy u = pi(z).
#pragma once

#include <functional>
#include <string>
#include <utility>

#include "lara/core/agent.hpp"

namespace lara {

/// Applies a fixed policy to each sensation; it neither learns nor remembers.
class ReactiveAgent final : public Agent {
 public:
  /// `policy(z, u)` writes the action for sensation z.
  using Policy = std::function<void(const ConstVectorRef& z, VectorRef u)>;
  ReactiveAgent(std::string name, Policy policy) : name_(std::move(name)), policy_(std::move(policy)) {}
  /// The agent that always applies the action 0 ("do nothing").
  static ReactiveAgent zero() {
    return ReactiveAgent("zero", [](const ConstVectorRef&, VectorRef u) { u.setZero(); });
  }
  void start(const ConstVectorRef& z, VectorRef u) override { policy_(z, u); }
  void step(double, const ConstVectorRef& z, VectorRef u) override { policy_(z, u); }
  void end(double, const ConstVectorRef&, Outcome) override {}
  std::string name() const override { return name_; }

 private:
  std::string name_;
  Policy policy_;
};

}  // namespace lara
