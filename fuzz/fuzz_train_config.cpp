// Fuzz target: the training configuration parsers (deep/train/config.hpp, docs/deep.md):
// a JSON config file or run config.json (apply_json), a sweep grid (parse_sweep), and
// key=value lines as the command line gives them (apply_assignment). Every input is
// accepted or refused with InputError; an accepted config survives params_to_json.
#include <sstream>

#include "deep/train/config.hpp"
#include "deep/train/sweep.hpp"
#include "fuzz/fuzz_target.hpp"
#include "lib/error.hpp"

namespace {

using namespace mice;
using namespace mice::deep;

// The config's keys written and read back give the same keys.
void check_round_trip(const TrainConfig& c) {
  const Json written = params_to_json(c);
  TrainConfig again = TrainConfig::for_algorithm(c.algo);
  apply_json(again, written, "round trip");
  validate(again);
  fuzz::require(params_to_json(again) == written, "config params round trip");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = fuzz::text_of(data, size);

  // JSON: a run config.json for the algorithm it names, a config file (as for mice-cpo,
  // the algorithm with the most keys), and a grid.
  try {
    const Json j = parse_json(text, "input");
    try {
      const auto algo = j.is_object() && j.contains("algo") && j.at("algo").is_string()
                            ? j.at("algo").get<std::string>()
                            : std::string("mice-cpo");
      TrainConfig c = TrainConfig::for_algorithm(algo);
      apply_json(c, j, "input");
      validate(c);
      check_round_trip(c);
      ++fuzz::accepted;
    } catch (const InputError&) {
    }
    try {
      const SweepGrid grid = parse_sweep(j, "input");
      for (const SweepRun& run : grid.runs) check_round_trip(run.config);
      ++fuzz::accepted;
    } catch (const InputError&) {
    }
  } catch (const InputError&) {
  }

  // key=value lines, the first naming the algorithm ("algo=mice-pidlag") or not.
  try {
    std::istringstream lines(text);
    std::string line;
    TrainConfig c = TrainConfig::for_algorithm("mice-cpo");
    bool first = true;
    while (std::getline(lines, line)) {
      if (first && line.rfind("algo=", 0) == 0)
        c = TrainConfig::for_algorithm(line.substr(5));
      else
        apply_assignment(c, line);
      first = false;
    }
    validate(c);
    check_round_trip(c);
    ++fuzz::accepted;
  } catch (const InputError&) {
  }
  return 0;
}
