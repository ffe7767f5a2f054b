// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/stepper.hpp"

#include <stdexcept>

#include "lara/core/check.hpp"

namespace lara {

Stepper::Stepper(Environment& env, const Task& task)
    : env_(env), task_(task), x_(env.state_space().dim()), x_prev_(env.state_space().dim()),
      u_(env.action_space().dim()) {}

void Stepper::reset(std::uint64_t start_seed, std::uint64_t noise_seed, VectorRef z) {
  Rng start(start_seed);
  task_.initial_state(start, x_);
  reset_to(x_, noise_seed, z);
}

void Stepper::reset_to(const ConstVectorRef& x, std::uint64_t noise_seed, VectorRef z) {
  Rng noise(noise_seed);
  env_.reset(x, noise);
  env_.observe(z);
  steps_ = 0;
  started_ = true;
}

void Stepper::set_max_steps(int n) {
  LARA_CHECK(n >= 0, "max_steps must be >= 0, got ", n);
  max_steps_ = n;
}

StepResult Stepper::step(const ConstVectorRef& u, VectorRef z) {
  if (!started_) throw std::logic_error("step() before the first reset()");
  const BoxSpace& actions = env_.action_space();
  actions.validate(u, "action");
  u_ = u;
  actions.clamp(u_);
  x_prev_ = env_.state();
  env_.step(u_);
  StepResult r;
  r.reward = task_.reward(x_prev_, u_, env_.state());
  env_.observe(z);
  ++steps_;
  r.terminated = task_.is_terminal(env_.state());
  r.truncated = !r.terminated && (steps_ >= (max_steps_ > 0 ? max_steps_ : task_.time_limit()) ||
                                  task_.is_truncated(env_.state()));
  return r;
}

}  // namespace lara
