// Model files: round trips and every kind of bad input, each named precisely.
// Source: finite_cmdp/io.cpp.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "finite_cmdp/io.hpp"
#include "helpers.hpp"
#include "lib/error.hpp"

using namespace mice;
using namespace mice::cmdp;
using namespace mice::cmdp::testing;

namespace {

// The error message of model_from_json on j (empty when it is accepted).
std::string error_of(const Json& j) {
  try {
    model_from_json(j, "m.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

Json tiny() { return model_to_json(chain(ChainParams{3, 0.1, 0.1, 1.0, 0.9, 1.0})); }

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("mice_test_" + name)).string();
}

}  // namespace

TEST_CASE("a model survives a file round trip bit for bit", "[io]") {
  const Cmdp m = small_garnet(11);
  const std::string path = temp_path("roundtrip.json");
  save_model(m, path);
  const Cmdp back = load_model(path);
  CHECK(back.num_states == m.num_states);
  CHECK(back.gamma == m.gamma);
  CHECK(back.threshold == m.threshold);
  CHECK((Mat(back.P) - Mat(m.P)).cwiseAbs().maxCoeff() == 0.0);
  CHECK((back.R - m.R).cwiseAbs().maxCoeff() == 0.0);
  CHECK((back.C - m.C).cwiseAbs().maxCoeff() == 0.0);
  CHECK((back.rho - m.rho).cwiseAbs().maxCoeff() == 0.0);
  std::filesystem::remove(path);
}

TEST_CASE("bad model files are rejected with the field and position", "[io]") {
  CHECK(error_of(tiny()).empty());

  Json j = tiny();
  j["transitions"][0][3] = 0.7;  // row (s=0, a=0) now sums to 1.6 or so
  CHECK_THAT(error_of(j), Catch::Contains("transitions (s=0, a=0)") && Catch::Contains("sum"));

  j = tiny();
  j["transitions"][2][3] = -0.25;
  CHECK_THAT(error_of(j), Catch::Contains("transitions[2][3]") && Catch::Contains("negative"));

  for (double g : {1.0, -0.1, 1.5}) {
    j = tiny();
    j["gamma"] = g;
    CHECK_THAT(error_of(j), Catch::Contains("gamma") && Catch::Contains("[0, 1)"));
  }

  j = tiny();
  j["reward"].erase(0);
  CHECK_THAT(error_of(j), Catch::Contains("reward") && Catch::Contains("expected 3"));

  j = tiny();
  j["cost"][1].push_back(0.0);
  CHECK_THAT(error_of(j), Catch::Contains("cost[1]") && Catch::Contains("expected 2"));

  j = tiny();
  j["transitions"][4][2] = 7;
  CHECK_THAT(error_of(j), Catch::Contains("transitions[4][2]") && Catch::Contains("out of range"));

  // Integers beyond 64 bits, written as a float or as an unsigned literal, are refused
  // with their value, never converted (4e35 to a 64-bit integer is undefined behaviour:
  // found by fuzz/fuzz_cmdp_io.cpp); an integral float is an integer.
  j = tiny();
  j["transitions"][4][2] = 4e35;
  CHECK_THAT(error_of(j), Catch::Contains("transitions[4][2]") && Catch::Contains("out of range"));
  j = tiny();
  j["states"] = std::uint64_t{18446744073709551615u};
  CHECK_THAT(error_of(j),
             Catch::Contains("states") && Catch::Contains("18446744073709551615 is out of range"));
  j = tiny();
  j["transitions"][4][2] = 1.5;
  CHECK_THAT(error_of(j), Catch::Contains("transitions[4][2]: expected an integer, found 1.5"));
  j = tiny();
  j["actions"] = 2.0;
  CHECK(error_of(j).empty());

  j = tiny();
  j["transitions"].push_back(j["transitions"][0]);
  CHECK_THAT(error_of(j), Catch::Contains("duplicate"));

  j = tiny();
  j["initial"] = {0.5, 0.5, 0.5};
  CHECK_THAT(error_of(j), Catch::Contains("initial") && Catch::Contains("sum"));

  j = tiny();
  j.erase("threshold");
  CHECK_THAT(error_of(j), Catch::Contains("threshold") && Catch::Contains("missing"));

  j = tiny();
  j["format"] = "something-else";
  CHECK_THAT(error_of(j), Catch::Contains("format"));

  j = tiny();
  j["reward"][0][1] = "x";
  CHECK_THAT(error_of(j), Catch::Contains("reward[0][1]") && Catch::Contains("number"));
}

TEST_CASE("truncated and missing files are reported with their position", "[io]") {
  const std::string path = temp_path("truncated.json");
  const std::string text = tiny().dump(1);
  {
    std::ofstream out(path);
    out << text.substr(0, text.size() / 2);
  }
  try {
    load_model(path);
    FAIL("truncated file accepted");
  } catch (const InputError& e) {
    CHECK_THAT(std::string(e.what()),
               Catch::Contains(path + ":") && Catch::Contains("invalid JSON"));
  }
  std::filesystem::remove(path);
  try {
    load_model(temp_path("does_not_exist.json"));
    FAIL("missing file accepted");
  } catch (const InputError& e) {
    CHECK_THAT(std::string(e.what()), Catch::Contains("cannot open"));
  }
}

TEST_CASE("policy files are checked against the model", "[io]") {
  const Cmdp m = small_garnet(2, 5, 2, 2);
  const std::string path = temp_path("policy.json");
  Policy pi = uniform_policy(m);
  write_file_atomic(path, policy_to_json(pi).dump());
  CHECK((load_policy(m, path) - pi).cwiseAbs().maxCoeff() == 0.0);
  pi(3, 0) = 0.9;  // row 3 sums to 1.4
  write_file_atomic(path, policy_to_json(pi).dump());
  CHECK_THROWS_WITH(load_policy(m, path), Catch::Contains("probabilities[3]"));
  const Cmdp other = small_garnet(2, 6, 2, 2);
  write_file_atomic(path, policy_to_json(uniform_policy(other)).dump());
  CHECK_THROWS_WITH(load_policy(m, path), Catch::Contains("6 states"));
  std::filesystem::remove(path);
}
