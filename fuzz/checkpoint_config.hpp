// The small run whose checkpoints the checkpoint fuzz target restores, shared with the
// program that writes its seed corpus (fuzz/make_checkpoint_seeds.cpp).
#pragma once

#include <string>

#include "deep/train/config.hpp"

namespace mice::fuzz {

/// Swimmer (8 observations, 2 actions), one environment, 1,000-step epochs: a checkpoint
/// of every algorithm in tens of kilobytes, with a finished episode in its window and,
/// for MICE, in its memory. `variant` ("paper" or "release") is the MICE cost model's
/// (mice.variant); empty for the others.
inline deep::TrainConfig checkpoint_config(const std::string& algo, const std::string& variant) {
  deep::TrainConfig c = deep::TrainConfig::for_algorithm(algo);
  if (!variant.empty()) deep::set_key(c, "mice.variant", variant, "checkpoint_config");
  c.env = "SafetySwimmerVelocity-v1";
  c.steps_per_epoch = 1000;
  c.total_steps = 2000;
  c.seed = 3;
  deep::validate(c);
  return c;
}

}  // namespace mice::fuzz
