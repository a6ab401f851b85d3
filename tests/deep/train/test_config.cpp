// Tests of deep/train/config.cpp: the one key table of a training run (lib/params.hpp)
// round-trips every key of every algorithm, --list-keys lists exactly those keys with
// their live defaults, keys of other algorithms are refused, and the deep module's
// enumerations have distinct names that parse back.
// Source: deep/algos/registry.cpp, deep/train/config.cpp, deep/train/sweep.cpp.
#include <catch2/catch.hpp>

#include <set>
#include <sstream>
#include <string>

#include "deep/algos/registry.hpp"
#include "deep/train/config.hpp"
#include "deep/train/sweep.hpp"
#include "lib/error.hpp"
#include "tests/enum_names_check.hpp"

using namespace mice;
using namespace mice::deep;

TEST_CASE("every key of every algorithm round-trips through JSON and key=value text", "[config]") {
  for (const AlgorithmInfo& info : algorithms()) {
    INFO(info.name);
    const TrainConfig defaults = TrainConfig::for_algorithm(info.name);
    const Json j = params_to_json(defaults);
    REQUIRE(j.size() > 30);
    // Each value written back as text (enumerations and strings bare) gives the same JSON.
    TrainConfig c = TrainConfig::for_algorithm(info.name);
    for (const auto& [key, value] : j.items())
      set_key(c, key, value.is_string() ? value.get<std::string>() : value.dump(), "test");
    CHECK(params_to_json(c) == j);
    // Changed values survive a JSON round trip into a fresh config.
    TrainConfig changed = TrainConfig::for_algorithm(info.name);
    apply_assignment(changed, "seed=17");
    apply_assignment(changed, "gamma=0.9");
    apply_assignment(changed, "precision=double");
    apply_assignment(changed, "obs_normalize=false");
    if (info.mice()) {
      apply_assignment(changed, "mice.h=0.25");
      apply_assignment(changed, "mice.eviction=fifo");
    }
    const Json cj = params_to_json(changed);
    TrainConfig back = TrainConfig::for_algorithm(info.name);
    apply_json(back, cj, "config.json");
    CHECK(params_to_json(back) == cj);
    CHECK(back.seed == 17);
    CHECK(back.gae.gamma == 0.9);
    CHECK(back.precision == nn::Precision::kDouble);
    CHECK(!back.obs_normalize);
    if (info.mice()) {
      CHECK(back.mice.model.h == 0.25);
      CHECK(back.mice.model.eviction == cost::Eviction::Fifo);
    }
  }
}

TEST_CASE("the key listing of --list-keys holds exactly the keys with their live defaults",
          "[config]") {
  for (const AlgorithmInfo& info : algorithms()) {
    INFO(info.name);
    const Json j = params_to_json(TrainConfig::for_algorithm(info.name));
    std::istringstream lines(describe_keys(info.name));
    std::set<std::string> listed;
    for (std::string line; std::getline(lines, line);) {
      std::istringstream words(line);
      std::string key, type, value;
      words >> key >> type >> value;
      INFO(line);
      REQUIRE(j.contains(key));
      CHECK(listed.insert(key).second);
      CHECK(value == j.at(key).dump());
    }
    CHECK(listed.size() == j.size());
  }
}

TEST_CASE("keys of another algorithm are refused with the known keys listed", "[config]") {
  TrainConfig cpo = TrainConfig::for_algorithm("cpo");
  CHECK_THROWS_WITH(apply_assignment(cpo, "clip=0.2"),
                    Catch::Contains("unknown key 'clip' for cpo (known: env, seed"));
  CHECK_THROWS_WITH(apply_assignment(cpo, "mice.h=0.5"), Catch::Contains("unknown key 'mice.h'"));
  TrainConfig pid = TrainConfig::for_algorithm("pidlag");
  apply_assignment(pid, "clip=0.1");
  CHECK(pid.ppo.clip == 0.1);
  // Shared names reach each family's own field.
  apply_assignment(pid, "batch_size=32");
  apply_assignment(cpo, "batch_size=256");
  CHECK(pid.ppo.batch_size == 32);
  CHECK(cpo.cpo.critic_batch == 256);
  CHECK_THROWS_WITH(apply_assignment(cpo, "cg_iters=abc"),
                    Catch::Contains("key cg_iters: expected an integer, got 'abc'"));
  // Beyond an int, and beyond the key's range: the range, which names the key, comes first.
  CHECK_THROWS_WITH(apply_assignment(cpo, "cg_iters=3000000000"),
                    Catch::Contains("key cg_iters: must be in [1, 1000], got 3000000000"));
  CHECK_THROWS_WITH(apply_assignment(pid, "update_iters=0"),
                    Catch::Contains("key update_iters: must be in [1, 10000], got 0"));
}

TEST_CASE("the deep module's enumerations have distinct names that parse back", "[config]") {
  test::check_enum_names<nn::Activation>();
  test::check_enum_names<nn::Precision>();
  test::check_enum_names<KlReduction>();
  test::check_enum_names<CpoProjection>();
  test::check_enum_names<CpoDualForm>();
  test::check_enum_names<CpoCostScale>();
  test::check_enum_names<ConstraintOffset>();
  test::check_enum_names<RunState>();
}
