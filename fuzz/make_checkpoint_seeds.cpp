// Writes the checkpoint fuzz target's seed corpus: checkpoints after one epoch of
// fuzz::checkpoint_config.
//   fuzz_make_checkpoint_seeds fuzz/corpus/checkpoint
#include <cstdio>
#include <exception>
#include <string>
#include <utility>

#include <fmt/format.h>
#include "deep/algos/registry.hpp"
#include "deep/train/trainer.hpp"
#include "fuzz/checkpoint_config.hpp"

#include "lib/json_io.hpp"

namespace {

using mice::Json;

// The seeds: both families, both MICE variants, and a checkpoint without MICE state.
const std::pair<const char*, const char*> kSeeds[] = {
    {"cpo", ""}, {"mice-cpo", "paper"}, {"mice-pidlag", "release"}};

// Rounds every number of the networks' weights and optimizer moments (the agent's and
// MICE's generator) to 4 significant digits (a third of the size; the loader checks shapes and
// finiteness, not values).
void shorten(Json& j) {
  if (j.is_number_float()) {
    j = std::stod(fmt::format("{:.4g}", j.get<double>()));
  } else if (j.is_structured()) {
    for (Json& e : j) shorten(e);
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mice;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FOLDER\n", argv[0]);
    return 2;
  }
  try {
    for (const auto& [algo, variant] : kSeeds) {
      deep::Trainer trainer(fuzz::checkpoint_config(algo, variant));
      deep::LogRow row;
      trainer.run_epoch(row);
      Json j = trainer.checkpoint();
      shorten(j.at("agent"));
      if (j.contains("mice") && j.at("mice").contains("generator"))
        shorten(j.at("mice").at("generator"));
      const std::string path = std::string(argv[1]) + "/seed_" + algo +
                               (*variant ? std::string("_") + variant : std::string()) + ".json";
      write_file_atomic(path, j.dump() + "\n");
      std::printf("wrote %s\n", path.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
