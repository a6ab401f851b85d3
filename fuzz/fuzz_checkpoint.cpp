// Fuzz target: the checkpoint loader (Trainer::restore, deep/train/trainer.hpp), as
// `mice train --resume` and `mice eval` use it. The input is a checkpoint for the run
// fuzz::checkpoint_config(algo) of the algorithm it names; it is restored or refused with
// InputError, and a restored trainer's checkpoint is complete and finite.
#include <cmath>
#include <map>
#include <memory>

#include "deep/algos/registry.hpp"
#include "deep/train/trainer.hpp"
#include "fuzz/checkpoint_config.hpp"
#include "fuzz/fuzz_target.hpp"
#include "lib/error.hpp"

namespace {

using namespace mice;
using namespace mice::deep;

// One trainer per algorithm and MICE variant, built on first use and restored into again
// and again (a refused checkpoint may leave it half restored; the next one restores it
// anew).
Trainer& trainer_for(const std::string& algo, const std::string& variant) {
  static std::map<std::string, std::unique_ptr<Trainer>> trainers;
  auto& t = trainers[algo + "/" + variant];
  if (!t) t = std::make_unique<Trainer>(fuzz::checkpoint_config(algo, variant));
  return *t;
}

// Whether every number in j is finite (a checkpoint never holds null for a number).
bool all_finite(const Json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_null()) return false;
  if (j.is_structured())
    for (const Json& e : j)
      if (!all_finite(e)) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const Json j = parse_json(fuzz::text_of(data, size), "input");
    // The algorithm it names when that is one of the registry's, else cpo (restore
    // then refuses it).
    std::string algo = "cpo", variant;
    if (j.is_object() && j.contains("algo") && j.at("algo").is_string())
      for (const AlgorithmInfo& info : algorithms())
        if (info.name == j.at("algo").get<std::string>()) algo = info.name;
    // Its MICE variant when it names a known one.
    if (find_algorithm(algo, "algo").mice()) {
      variant = "paper";
      const auto p = j.find("params");
      if (p != j.end() && p->is_object() && p->value("mice.variant", Json()) == "release")
        variant = "release";
    }
    Trainer& trainer = trainer_for(algo, variant);
    trainer.restore(j, "input");
    fuzz::require(all_finite(trainer.checkpoint()), "restored checkpoint is finite");
    ++fuzz::accepted;
  } catch (const InputError&) {
  }
  return 0;
}
