// `mice bench ...`: speed measurements recorded in docs/benchmarks.md.
#include <fmt/format.h>

#include <chrono>
#include <memory>
#include <thread>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/generators.hpp"
#include "lib/error.hpp"
#include "lib/json_io.hpp"

namespace mice::app {

namespace {

using namespace mice::cmdp;

// The benchmark gridworld: N x N, a hazard band across the middle, goal bottom-right,
// a step reward of -0.01 so that every right-hand side is dense.
GridworldParams bench_grid(Index n) {
  GridworldParams p;
  p.width = p.height = n;
  p.gamma = 0.99;
  p.step_reward = -0.01;
  p.hazards.clear();
  for (Index x = n / 4; x < (3 * n) / 4; ++x) p.hazards.push_back({x, n / 2, 1.0});
  p.start = {0, 0, 0.0};
  p.goal = {n - 1, 0, 0.0};
  return p;
}

// Writes a sparse matrix in Matrix Market coordinate format (1-based), atomically.
void write_matrix_market(const SpMat& M, const std::string& path) {
  std::string text = fmt::format("%%MatrixMarket matrix coordinate real general\n{} {} {}\n",
                                 M.rows(), M.cols(), M.nonZeros());
  for (Index i = 0; i < M.outerSize(); ++i)
    for (SpMat::InnerIterator it(M, i); it; ++it)
      text += fmt::format("{} {} {:.17g}\n", i + 1, it.col() + 1, it.value());
  write_file_atomic(path, text);
}

// Writes a dense vector in Matrix Market array format, atomically.
void write_matrix_market(const Vec& b, const std::string& path) {
  std::string text = fmt::format("%%MatrixMarket matrix array real general\n{} 1\n", b.size());
  for (Index i = 0; i < b.size(); ++i) text += fmt::format("{:.17g}\n", b[i]);
  write_file_atomic(path, text);
}

void add_cmdp_eval(CLI::App& bench, Action& action) {
  auto* cmd = bench.add_subcommand(
      "cmdp-eval", "exact evaluation of the uniform policy on an N x N gridworld (gamma 0.99)");
  struct Args {
    Index grid = 100;
    SolverKind solver = SolverKind::Auto;
    std::string export_prefix;
    bool json = false;
  };
  auto a = std::make_shared<Args>();
  add_integer(cmd, "--grid", a->grid, Index{2}, Index{5'000},
              "side N of the grid (N*N states) (default " + std::to_string(a->grid) + ")");
  add_enum(cmd, "--solver", a->solver, "linear solver");
  cmd->add_option(
      "--export", a->export_prefix,
      "also write M = I - gamma P_pi and the reward right-hand side as PREFIX_M.mtx and "
      "PREFIX_b.mtx (Matrix Market), to time other solvers on the same system");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->callback([&action, a] {
    action = [a] {
      if (a->grid < 2) throw InputError("--grid", "must be >= 2");
      SolveOptions options;
      options.solver = a->solver;

      // Build the model, then time the exact evaluation (set-up and all solves).
      const auto t0 = std::chrono::steady_clock::now();
      const Cmdp m = gridworld(bench_grid(a->grid));
      const double build =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const auto t1 = std::chrono::steady_clock::now();
      const Evaluation e = evaluate(m, uniform_policy(m), options);
      const double total =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();

      if (!a->export_prefix.empty()) {
        const Policy pi = uniform_policy(m);
        SolveOptions no_factorization;
        no_factorization.solver = SolverKind::Krylov;
        const PolicySystem system(m, pi, no_factorization);
        write_matrix_market(system.matrix(), a->export_prefix + "_M.mtx");
        write_matrix_market(policy_average(pi, m.R), a->export_prefix + "_b.mtx");
      }

      Report r;
      r.add("benchmark", std::string("cmdp-eval"))
          .add("grid", a->grid)
          .add("states", m.num_states)
          .add("nonzeros_P", static_cast<Index>(m.P.nonZeros()))
          .add("solver", name_of(e.report.solver))
          .add("fell_back", e.report.fell_back)
          .add("iterations", e.report.iterations)
          .add("residual", e.report.residual)
          .add("solves", 3)
          .add("seconds", total)
          .add("seconds_linear", e.report.seconds)
          .add("seconds_build_model", build)
          .add("threads", Eigen::nbThreads())
          .add("J_R", e.J_R)
          .add("J_C", e.J_C);
      r.print(a->json);
      return 0;
    };
  });
}

void add_bench_commands(CLI::App& root, Action& action) {
  auto* bench = root.add_subcommand("bench", "benchmarks (results go in docs/benchmarks.md)");
  bench->require_subcommand(1);
  add_cmdp_eval(*bench, action);
}

}  // namespace

MICE_COMMAND(90, add_bench_commands);

}  // namespace mice::app
