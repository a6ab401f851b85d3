// Fuzz target: the CMDP model and policy parsers (finite_cmdp/io.hpp, docs/cmdp_format.md).
// Every input either parses or is refused with InputError (any other exception, a crash
// or a sanitizer report is a bug); a model that parses comes back unchanged from its
// JSON form (the format promises a bit-exact round trip).
#include "finite_cmdp/io.hpp"
#include "fuzz/fuzz_target.hpp"
#include "lib/error.hpp"

namespace {

using namespace mice;

// The model policies are read against: 2 states, 2 actions (the seed corpus's policies
// are for it).
const cmdp::Cmdp& policy_model() {
  static const cmdp::Cmdp m = cmdp::model_from_json(
      parse_json(R"({"format": "mice-cmdp", "version": 1, "states": 2, "actions": 2,
        "gamma": 0.9, "threshold": 1.0, "reward": [[1, 0], [0, 1]], "cost": [[0, 1], [1, 0]],
        "initial": [1, 0], "transitions": [[0, 0, 1, 1], [0, 1, 0, 1], [1, 0, 0, 1],
        [1, 1, 1, 1]]})",
                 "policy model"),
      "policy model");
  return m;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Json j;
  try {
    j = parse_json(fuzz::text_of(data, size), "input");
  } catch (const InputError&) {
    return 0;
  }

  // The model parser, and the round trip of what it accepts.
  try {
    const cmdp::Cmdp m = cmdp::model_from_json(j, "input");
    const Json written = cmdp::model_to_json(m);
    const cmdp::Cmdp again = cmdp::model_from_json(written, "round trip");
    fuzz::require(cmdp::model_to_json(again) == written, "model JSON round trip");
    ++fuzz::accepted;
  } catch (const InputError&) {
  }

  // The policy parser against the fixed model, and its round trip.
  try {
    const cmdp::Policy pi = cmdp::policy_from_json(policy_model(), j, "input");
    const cmdp::Policy again =
        cmdp::policy_from_json(policy_model(), cmdp::policy_to_json(pi), "round trip");
    fuzz::require(again == pi, "policy JSON round trip");
    ++fuzz::accepted;
  } catch (const InputError&) {
  }
  return 0;
}
