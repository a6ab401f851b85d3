// The pictures of the tabular experiments.
// Source: finite_cmdp/generators.cpp, finite_cmdp/learning/pictures.cpp.
#include <unistd.h>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "finite_cmdp/generators.hpp"
#include "finite_cmdp/learning/pictures.hpp"
#include "lib/error.hpp"
#include "tests/lib/plot/png_check.hpp"

namespace fs = std::filesystem;
using namespace mice;
using namespace mice::cmdp;

namespace {
fs::path scratch(const std::string& name) {
  return testing::scratch_dir("mice-test-pictures", name);
}
using testing::entries;
using testing::is_png;
}  // namespace

TEST_CASE("c^I by state: h/2 with an empty memory, lower near none with a full one", "[pictures]") {
  const Cmdp m = gridworld({});
  const Policy pi = uniform_policy(m);
  IntrinsicMapParams p;
  p.episodes = 100;
  p.cost.store_fraction = 1e9;  // nothing is stored: l2 = 0, so c^I = h / 2 everywhere
  p.cost.empty_memory = cost::EmptyMemory::Half;  // (as eq. 3 reads literally)
  Index stored = -1;
  const Vec empty = intrinsic_by_state(m, pi, p, &stored);
  CHECK(stored == 0);
  for (Index s = 0; s < m.num_states; ++s)
    if (empty[s] != 0.0) CHECK(empty[s] == Approx(p.cost.h / 2));
  p.cost.store_fraction = 1.0;
  const Vec full = intrinsic_by_state(m, pi, p, &stored);
  CHECK(stored > 0);
  CHECK(full.maxCoeff() <= p.cost.h / 2 + 1e-15);
  CHECK(full.minCoeff() >= 0.0);
  CHECK(full.sum() < empty.sum());
}

TEST_CASE("the experiment pictures are drawn from results", "[pictures]") {
  REQUIRE_GNUPLOT();
  const fs::path dir = scratch("experiments");
  ConvergeResult c;
  c.decaying.t = c.control_to_qc.t = c.control_to_qei.t = {10, 100, 1000};
  c.decaying.error = {1.0, 0.1, 0.01};
  c.control_to_qc.error = {1.0, 0.5, 0.4};
  c.control_to_qei.error = {1.0, 0.2, 0.05};
  plot_convergence(c, "converge", (dir / "c.png").string());
  UnderestimationResult u;
  u.plain_final = {{}, -0.4, -0.5, -0.3};
  u.ei_final = {{}, -0.1, -0.2, 0.0};
  u.plain_during = {{}, -0.3, -0.35, -0.25};
  u.ei_during = {{}, 0.05, -0.05, 0.15};
  plot_underestimation(u, 0.95, "under", (dir / "u.png").string());
  SafeTrainingParams p;
  p.iterations = 3;
  const SafeTrainingTrace t = train_safe(gridworld({}), p);
  plot_training({t, t}, "train", (dir / "t.png").string());
  for (const char* f : {"c.png", "u.png", "t.png"}) CHECK(is_png(dir / f, 2000));
  CHECK(entries(dir) == 6);  // each PNG with its CSV
  // A zero error cannot go on the log axes.
  c.decaying.error[2] = 0.0;
  CHECK_THROWS_AS(plot_convergence(c, "bad", (dir / "bad.png").string()), InputError);
  CHECK(entries(dir) == 6);
  fs::remove_all(dir);
}

TEST_CASE("grid_marks finds the teaching layout's hazards, start and goal", "[pictures]") {
  const GridworldParams p;
  const Cmdp m = gridworld(p);
  const plot::GridMarks marks = grid_marks(m, grid_layout(m, "teaching"));
  std::vector<Index> hazards;
  for (const Cell& h : p.hazards) hazards.push_back(h.y * p.width + h.x);
  std::sort(hazards.begin(), hazards.end());
  CHECK(marks.hazards == hazards);
  CHECK(marks.starts == std::vector<Index>{p.start.y * p.width + p.start.x});
  CHECK(marks.goals == std::vector<Index>{p.goal.y * p.width + p.goal.x});
}
