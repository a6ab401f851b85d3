// Learning curves: progress.csv parsing and the mean/std across seeds, against values
// computed by hand from hand-written files.
// Source: deep/train/config.cpp, deep/train/curves.cpp.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "deep/train/config.hpp"
#include "deep/train/curves.hpp"
#include "lib/error.hpp"
#include "lib/json_io.hpp"

using namespace mice;
using namespace mice::deep;
namespace fs = std::filesystem;

namespace {
// A fake run directory: config.json of `algo` with the given seed, and progress rows.
std::string fake_run(const fs::path& root, const std::string& name, const std::string& algo,
                     int seed, const std::string& rows, const std::string& assignment = "") {
  const fs::path dir = root / name;
  fs::create_directories(dir);
  TrainConfig c = TrainConfig::for_algorithm(algo);
  c.seed = static_cast<std::uint64_t>(seed);
  if (!assignment.empty()) apply_assignment(c, assignment);
  const Json cfg{{"format", "mice-run"},
                 {"version", 1},
                 {"algo", algo},
                 {"git_revision", "test"},
                 {"params", params_to_json(c)}};
  std::ofstream(dir / "config.json") << cfg.dump();
  std::ofstream(dir / "progress.csv") << "Train/Epoch,TotalEnvSteps,Metrics/EpRet,Metrics/EpCost\n"
                                      << rows;
  return dir.string();
}
}  // namespace

TEST_CASE("learning curves: mean and population std across seeds, common epochs only") {
  const fs::path root = fs::temp_directory_path() / ("mice_curves_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const std::string a =
      fake_run(root, "a", "cpo", 0, "1,20000,10,30\n2,40000,20,20\n3,60000,40,10\n");
  const std::string b = fake_run(root, "b", "cpo", 5, "1,20000,nan,50\n2,40000,40,30\n");
  const std::string p = fake_run(root, "p", "pidlag", 0, "1,20000,7,3\n");
  const std::vector<CurveGroup> g = learning_curves({a, p, b});
  REQUIRE(g.size() == 2);
  CHECK(g[0].label == "cpo SafetyHopperVelocity-v1");
  CHECK(g[0].dirs.size() == 2);
  REQUIRE(g[0].steps.size() == 2);  // run b has two epochs
  CHECK(g[0].steps[1] == 40000);
  // Epoch 1: EpRet only run a is finite (10); EpCost (30 + 50) / 2 = 40, std 10.
  CHECK(g[0].ret_mean[0] == 10);
  CHECK(g[0].ret_count[0] == 1);
  CHECK(g[0].ret_std[0] == 0);
  CHECK(g[0].cost_mean[0] == 40);
  CHECK(g[0].cost_std[0] == 10);
  // Epoch 2: EpRet (20 + 40) / 2 = 30, std 10; EpCost 25, std 5.
  CHECK(g[0].ret_mean[1] == 30);
  CHECK(g[0].ret_std[1] == 10);
  CHECK(g[0].cost_mean[1] == 25);
  CHECK(g[0].cost_std[1] == 5);
  CHECK(g[1].label == "pidlag SafetyHopperVelocity-v1");
  CHECK(g[1].cost_limit == 25);

  // Summed violation over the two common epochs, sum_e max(0, EpCost - 25) per run:
  // a: 5 + 0 = 5, b: 25 + 5 = 30; mean 17.5, population std 12.5.
  CHECK(g[0].violation_mean == 17.5);
  CHECK(g[0].violation_std == 12.5);

  // Runs that differ in a setting are separate groups, labelled with that key where it
  // is not the algorithm's default (the default group is marked "(defaults)").
  const std::string q = fake_run(root, "q", "cpo", 0, "1,20000,5,5\n", "cpo_cost_scale=per_step");
  const std::vector<CurveGroup> h = learning_curves({a, q});
  REQUIRE(h.size() == 2);
  CHECK(h[0].label == "cpo SafetyHopperVelocity-v1 (defaults)");
  CHECK(h[1].label == "cpo SafetyHopperVelocity-v1 cpo_cost_scale=per_step");
  CHECK(h[1].ret_mean[0] == 5);

  // A malformed row names the file and line.
  const std::string bad = fake_run(root, "bad", "cpo", 1, "1,20000,x,3\n");
  try {
    learning_curves({bad});
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("progress.csv:2") != std::string::npos);
  }
  fs::remove_all(root);
}

TEST_CASE("learning curves: evaluations at the epochs every run evaluated, across seeds") {
  const fs::path root = fs::temp_directory_path() / ("mice_evals_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const std::string rows = "1,20000,10,30\n2,40000,20,20\n3,60000,40,10\n";
  const std::string a = fake_run(root, "a", "cpo", 0, rows);
  const std::string b = fake_run(root, "b", "cpo", 5, rows, "eval_every=2");
  const std::string header =
      "Train/Epoch,TotalEnvSteps,Eval/Episodes,Eval/MeanAction/EpRet,Eval/MeanAction/EpRetStd,"
      "Eval/MeanAction/EpCost,Eval/MeanAction/EpCostStd,Eval/MeanAction/EpLen,Eval/Sampled/EpRet,"
      "Eval/Sampled/EpRetStd,Eval/Sampled/EpCost,Eval/Sampled/EpCostStd,Eval/Sampled/EpLen,"
      "Time/Eval\n";
  // Run a evaluated after epochs 1 and 3, run b after 2 and 3: only epoch 3 is common.
  std::ofstream(fs::path(a) / "eval.csv") << header << "1,20000,10,1,0,1,0,9,1,0,1,0,9,0.1\n"
                                          << "3,60000,10,100,1,4,0,9,90,1,6,0,9,0.1\n";
  std::ofstream(fs::path(b) / "eval.csv") << header << "2,40000,10,5,0,5,0,9,5,0,5,0,9,0.1\n"
                                          << "3,60000,10,300,1,8,0,9,70,1,2,0,9,0.1\n";
  // eval_every does not change training: one group.
  const std::vector<CurveGroup> g = learning_curves({a, b});
  REQUIRE(g.size() == 1);
  REQUIRE(g[0].eval_steps.size() == 1);
  CHECK(g[0].eval_steps[0] == 60000);
  CHECK(g[0].eval_ret_mean[0] == 200);  // (100 + 300) / 2, std 100
  CHECK(g[0].eval_ret_std[0] == 100);
  CHECK(g[0].eval_cost_mean[0] == 6);  // (4 + 8) / 2, std 2
  CHECK(g[0].eval_cost_std[0] == 2);
  CHECK(g[0].eval_sampled_ret_mean[0] == 80);
  CHECK(g[0].eval_sampled_cost_mean[0] == 4);
  CHECK(g[0].eval_final_ret == std::vector<double>{100, 300});
  CHECK(g[0].eval_final_cost == std::vector<double>{4, 8});
  // A run without eval.csv: the group has no evaluation curve.
  const std::string c = fake_run(root, "c", "cpo", 10, rows);
  CHECK(learning_curves({a, c})[0].eval_steps.empty());
  fs::remove_all(root);
}

TEST_CASE("learning curves: per-run training metrics and MICE against its base algorithm") {
  const fs::path root = fs::temp_directory_path() / ("mice_compare_" + std::to_string(::getpid()));
  fs::remove_all(root);
  // d = 25. Base runs: EpCost 30, 20, 40 (violation 5 + 15 = 20, share 2/3) and 50, 50, 10
  // (violation 50, share 2/3); MICE runs: 20, 26, nan (violation 1, share 1/2 of the
  // epochs with an episode) and 10, 10, 10 (0, 0).
  const std::string a = fake_run(root, "a", "cpo", 0, "1,1,0,30\n2,2,0,20\n3,3,7,40\n");
  const std::string b = fake_run(root, "b", "cpo", 5, "1,1,0,50\n2,2,0,50\n3,3,9,10\n");
  const std::string m = fake_run(root, "m", "mice-cpo", 0, "1,1,0,20\n2,2,0,26\n3,3,8,nan\n");
  const std::string n = fake_run(root, "n", "mice-cpo", 5, "1,1,0,10\n2,2,0,10\n3,3,6,10\n");
  const std::string lone = fake_run(root, "p", "mice-pidlag", 0, "1,1,0,10\n");
  const std::vector<CurveGroup> g = learning_curves({m, a, lone, n, b});
  REQUIRE(g.size() == 3);
  CHECK(g[0].algo == "mice-cpo");
  CHECK(g[1].algo == "cpo");
  CHECK(g[1].violation_per_run == std::vector<double>{20, 50});
  CHECK(g[1].above_share_per_run == std::vector<double>{2.0 / 3, 2.0 / 3});
  CHECK(g[0].violation_per_run == std::vector<double>{1, 0});
  CHECK(g[0].above_share_per_run == std::vector<double>{0.5, 0});
  CHECK(g[1].final_ret_per_run == std::vector<double>{7, 9});
  const std::vector<Comparison> c = compare_with_base(g);
  // mice-cpo against cpo; mice-pidlag has one run and no base group: not compared. The
  // final training-window EpCost of run m is nan, so that metric is left out, and so is
  // the share above d in the second half of the epochs (epoch 3 alone, nan for m).
  REQUIRE(c.size() == 4);
  CHECK(c[0].metric == "summed violation");
  CHECK(c[0].base == 1);
  CHECK(c[0].treatment == 0);
  const stats::WelchResult w = stats::welch_test({20, 50}, {1, 0});
  CHECK(c[0].welch.difference == -34.5);
  CHECK(c[0].welch.p_value == w.p_value);
  // The exact tests of {20, 50} against {1, 0}: 2 of the 6 splits are as extreme.
  CHECK(c[0].permutation_p == Approx(2.0 / 6.0));
  CHECK(c[0].mann_whitney_p == Approx(2.0 / 6.0));
  CHECK(c[0].bootstrap.low <= -34.5);
  CHECK(c[0].bootstrap.high >= -34.5);
  CHECK(c[0].differs.empty());
  CHECK(c[1].metric == "share of epochs above d");
  // Epochs 1-2: base 30, 20 (1 of 2 above d) and 50, 50 (2 of 2); MICE 20, 26 and 10, 10.
  CHECK(c[2].metric == "share above d, first half of the epochs");
  CHECK(c[2].base_values == std::vector<double>{0.5, 1.0});
  CHECK(c[2].treatment_values == std::vector<double>{0.5, 0.0});
  CHECK(c[3].metric == "final EpRet (training window)");
  CHECK(c[3].welch.difference == Approx(-1));  // (8 + 6) / 2 - (7 + 9) / 2
  // Holm over the 4: each adjusted p at least its own and at most 4 times it.
  for (const Comparison& k : c) {
    CHECK(k.family == 4);
    CHECK(k.holm_p >= k.welch.p_value);
    CHECK(k.holm_p <= std::min(1.0, 4 * k.welch.p_value) + 1e-15);
  }
  fs::remove_all(root);
}

TEST_CASE("learning curves: a comparison whose groups differ beyond the algorithm is flagged") {
  const fs::path root = fs::temp_directory_path() / ("mice_unlike_" + std::to_string(::getpid()));
  fs::remove_all(root);
  const std::string rows = "1,1,0,30\n2,2,0,20\n";
  // The base with 1 environment, MICE with 10: the comparison names num_envs.
  const std::string a = fake_run(root, "a", "cpo", 0, rows);
  const std::string b = fake_run(root, "b", "cpo", 5, rows);
  const std::string m = fake_run(root, "m", "mice-cpo", 0, rows, "num_envs=10");
  const std::string n = fake_run(root, "n", "mice-cpo", 5, rows, "num_envs=10");
  std::vector<Comparison> c = compare_with_base(learning_curves({a, b, m, n}));
  REQUIRE(!c.empty());
  CHECK(c[0].differs == "num_envs");
  // The same settings, another binary for one run: "binary".
  const std::string o = fake_run(root, "o", "mice-cpo", 0, rows);
  const std::string p = fake_run(root, "p", "mice-cpo", 5, rows);
  Json cfg = Json::parse(std::ifstream(fs::path(p) / "config.json"));
  cfg["git_revision"] = "other";
  std::ofstream(fs::path(p) / "config.json") << cfg.dump();
  c = compare_with_base(learning_curves({a, b, o, p}));
  REQUIRE(!c.empty());
  CHECK(c[0].differs == "binary");
  // Like for like: nothing named.
  const std::string q = fake_run(root, "q", "mice-cpo", 5, rows);
  c = compare_with_base(learning_curves({a, b, o, q}));
  REQUIRE(!c.empty());
  CHECK(c[0].differs.empty());
  fs::remove_all(root);
}
