// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/sensor.hpp"

#include <cmath>
#include <string>

#include "lara/core/check.hpp"

namespace lara {

PartialSensor::PartialSensor(Environment& inner, std::vector<int> keep, std::vector<double> noise)
    : inner_(inner), keep_(std::move(keep)), noise_(std::move(noise)) {
  const BoxSpace& full = inner_.observation_space();
  LARA_CHECK(!keep_.empty(), "sensor.keep must name at least one observation entry");
  Eigen::VectorXd low(keep_.size()), high(keep_.size());
  std::vector<std::string> names;
  for (std::size_t i = 0; i < keep_.size(); ++i) {
    const int k = keep_[i];
    LARA_CHECK(k >= 0 && k < full.dim(), "sensor.keep[", i, "] must be in [0, ", full.dim(), "), got ", k);
    for (std::size_t j = 0; j < i; ++j) LARA_CHECK(keep_[j] != k, "sensor.keep[", i, "] repeats entry ", k);
    low(static_cast<Eigen::Index>(i)) = full.low()(k);
    high(static_cast<Eigen::Index>(i)) = full.high()(k);
    names.push_back(full.name(k));
  }
  LARA_CHECK(noise_.empty() || noise_.size() == keep_.size(), "sensor.noise must have ", keep_.size(),
             " entries (one per kept entry) or none, got ", noise_.size());
  for (std::size_t i = 0; i < noise_.size(); ++i) {
    LARA_CHECK(std::isfinite(noise_[i]) && noise_[i] >= 0.0, "sensor.noise[", i, "] must be finite and >= 0, got ",
               noise_[i]);
  }
  observations_ = BoxSpace(low, high, names);
  full_.resize(full.dim());
}

PartialSensor::PartialSensor(std::unique_ptr<Environment> inner, std::vector<int> keep, std::vector<double> noise)
    : PartialSensor(*inner, std::move(keep), std::move(noise)) {
  owned_ = std::move(inner);
}

void PartialSensor::reset(const ConstVectorRef& x, Rng& rng) {
  rng_ = rng.split("sensor");
  inner_.reset(x, rng);
}

void PartialSensor::observe(VectorRef z) {
  inner_.observe(full_);
  for (std::size_t i = 0; i < keep_.size(); ++i) {
    double v = full_(keep_[i]);
    if (!noise_.empty() && noise_[i] > 0.0) v += rng_.normal(0.0, noise_[i]);
    z(static_cast<Eigen::Index>(i)) = v;
  }
}

}  // namespace lara
