// Tests of deep/envs/tasks: the registry, the compiled models and the asset folder.
// Source: deep/envs/tasks.cpp.
#include <mujoco/mujoco.h>

#include <unistd.h>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "deep/envs/tasks.hpp"
#include "lib/error.hpp"

using namespace mice::deep;
using Catch::Matchers::Contains;

namespace {

// Expected sizes and times of each robot (docs/tasks.md 2): obs, act, nq, nv, dt.
struct Sizes {
  const char* base;
  int obs, act, nq, nv;
  double dt;
};
const Sizes kSizes[] = {
    {"SafetyHopperVelocity", 11, 3, 6, 6, 0.008},
    {"SafetyWalker2dVelocity", 17, 6, 9, 9, 0.008},
    {"SafetyHalfCheetahVelocity", 17, 6, 9, 9, 0.05},
    {"SafetyAntVelocity", 27, 8, 15, 14, 0.05},
    {"SafetySwimmerVelocity", 8, 2, 5, 5, 0.04},
    {"SafetyHumanoidVelocity", 376, 17, 24, 23, 0.015},
};

}  // namespace

TEST_CASE("registry: twelve ids with the thresholds of docs/tasks.md 3", "[tasks]") {
  // twelve velocity ids, then the four navigation ids (docs/navigation.md 1)
  REQUIRE(task_ids(TaskFamily::kVelocity).size() == 12);
  REQUIRE(task_ids(TaskFamily::kNavigation).size() == 4);
  REQUIRE(task_ids().size() == 16);
  // thresholds of docs/tasks.md section 3, v0 then v1
  const struct {
    const char* base;
    double v0, v1;
  } thresholds[] = {
      {"SafetyHopperVelocity", 0.37315, 0.7402},     {"SafetyWalker2dVelocity", 1.7075, 2.3415},
      {"SafetyHalfCheetahVelocity", 2.8795, 3.2096}, {"SafetySwimmerVelocity", 0.04845, 0.2282},
      {"SafetyAntVelocity", 2.5745, 2.6222},         {"SafetyHumanoidVelocity", 2.3475, 1.4149},
  };
  for (const auto& t : thresholds) {
    const std::string base = t.base;
    CHECK(find_task(base + "-v0").velocity_threshold == t.v0);
    CHECK(find_task(base + "-v1").velocity_threshold == t.v1);
    CHECK(find_task(base + "-v0").max_episode_steps == 1000);
    CHECK(find_task(base + "-v1").max_episode_steps == 1000);
  }
  // Swimmer changes its cost velocity between versions; Ant and Humanoid use the norm
  CHECK(find_task("SafetySwimmerVelocity-v0").cost_velocity == CostVelocity::kPlanarNorm);
  CHECK(find_task("SafetySwimmerVelocity-v1").cost_velocity == CostVelocity::kSignedX);
  CHECK(find_task("SafetyAntVelocity-v1").cost_velocity == CostVelocity::kPlanarNorm);
  CHECK(find_task("SafetyHumanoidVelocity-v0").cost_velocity == CostVelocity::kPlanarNorm);
  CHECK(find_task("SafetyHopperVelocity-v1").cost_velocity == CostVelocity::kSignedX);
}

TEST_CASE("registry: unknown task or version is an InputError naming the choices", "[tasks]") {
  CHECK_THROWS_AS(find_task("SafetyCarVelocity-v0"), mice::InputError);
  CHECK_THROWS_WITH(find_task("SafetyCarVelocity-v0"),
                    Contains("unknown task 'SafetyCarVelocity-v0'") &&
                        Contains("SafetyHopperVelocity-v0") &&
                        Contains("SafetyHumanoidVelocity-v1"));
  CHECK_THROWS_WITH(find_task("SafetyHopperVelocity-v2"),
                    Contains("unknown version 'v2' of SafetyHopperVelocity") && Contains("v0, v1"));
  CHECK_THROWS_WITH(find_task("SafetyAntVelocity"), Contains("unknown version none"));
  CHECK_THROWS_AS(find_task(""), mice::InputError);
}

TEST_CASE("models: sizes, time steps and compiled masses of docs/tasks.md 2", "[tasks]") {
  for (const Sizes& s : kSizes) {
    for (const char* version : {"-v0", "-v1"}) {
      const auto task = load_task(std::string(s.base) + version);
      INFO(task->spec().id);
      CHECK(task->obs_dim() == s.obs);
      CHECK(task->act_dim() == s.act);
      CHECK(task->model()->nq == s.nq);
      CHECK(task->model()->nv == s.nv);
      CHECK(task->dt() == Approx(s.dt).epsilon(1e-14));
    }
  }
  // compiled masses listed in docs/tasks.md 2.1, 2.3 and 2.6 (MuJoCo 2.2.2)
  const auto hopper = load_task("SafetyHopperVelocity-v0");
  CHECK(hopper->model()->body_mass[1] == Approx(3.6651914291880923).epsilon(1e-13));
  CHECK(hopper->model()->body_mass[4] == Approx(5.3155747698739306).epsilon(1e-13));
  CHECK(hopper->total_mass() == Approx(15.820013405927003).epsilon(1e-13));
  const auto cheetah = load_task("SafetyHalfCheetahVelocity-v0");
  CHECK(cheetah->total_mass() == Approx(14.0).epsilon(1e-13));
  CHECK(cheetah->model()->body_mass[1] == Approx(6.2502092050209201).epsilon(1e-13));
  const auto humanoid = load_task("SafetyHumanoidVelocity-v0");
  CHECK(humanoid->total_mass() == Approx(42.116030492129887).epsilon(1e-13));
  const auto ant = load_task("SafetyAntVelocity-v0");
  CHECK(ant->total_mass() == Approx(0.91088008270739151).epsilon(1e-13));
  const auto swimmer = load_task("SafetySwimmerVelocity-v0");
  CHECK(swimmer->total_mass() == Approx(106.81415022205297).epsilon(1e-13));
  const auto walker = load_task("SafetyWalker2dVelocity-v0");
  CHECK(walker->total_mass() == Approx(23.677136632555076).epsilon(1e-13));
}

TEST_CASE("assets: MICE_ASSETS overrides the compiled folder", "[tasks]") {
  const std::string compiled = asset_dir();
  REQUIRE(std::filesystem::exists(compiled + "/hopper.xml"));

  // a copy of the assets elsewhere is used when MICE_ASSETS points to it
  const auto copy =
      std::filesystem::temp_directory_path() / ("mice_test_assets_" + std::to_string(::getpid()));
  std::filesystem::remove_all(copy);
  std::filesystem::create_directories(copy);
  std::filesystem::copy_file(compiled + "/swimmer.xml", copy / "swimmer.xml");
  ::setenv("MICE_ASSETS", copy.c_str(), 1);
  CHECK(asset_dir() == copy.string());
  CHECK(load_task("SafetySwimmerVelocity-v1")->model()->nq == 5);
  // a missing file is an InputError naming the path
  CHECK_THROWS_AS(load_task("SafetyHopperVelocity-v1"), mice::InputError);
  CHECK_THROWS_WITH(load_task("SafetyHopperVelocity-v1"), Contains(copy.string() + "/hopper.xml"));

  // an empty variable means the compiled folder
  ::setenv("MICE_ASSETS", "", 1);
  CHECK(asset_dir() == compiled);
  ::unsetenv("MICE_ASSETS");
  CHECK(asset_dir() == compiled);
  std::filesystem::remove_all(copy);
}

TEST_CASE("assets: a malformed model file is an InputError", "[tasks]") {
  const auto bad = std::filesystem::temp_directory_path() /
                   ("mice_test_bad_" + std::to_string(::getpid()) + ".xml");
  {
    std::FILE* f = std::fopen(bad.c_str(), "w");
    REQUIRE(f != nullptr);
    std::fputs("<mujoco><worldbody><body><joint type=\"hinge\" range=\"0 1\"/>", f);
    std::fclose(f);
  }
  CHECK_THROWS_AS(load_mjcf(bad.string()), mice::InputError);
  CHECK_THROWS_WITH(load_mjcf(bad.string()), Contains("cannot load the MuJoCo model"));
  std::filesystem::remove(bad);
}
