// SPDX-License-Identifier: MIT
// SPDX-FileCopyrightText: lara contributors
#include "lara/core/episode.hpp"

namespace lara {

const char* to_string(Outcome outcome) noexcept {
  return outcome == Outcome::Terminated ? "terminated" : "truncated";
}

template EpisodeResult run_episode<Environment, Task, Agent>(Environment&, const Task&, Agent&,
                                                             Rng&, const EpisodeOptions&);

}  // namespace lara
