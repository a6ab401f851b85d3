// `mice sweep GRID.json`: a resumable grid of training runs on this machine's cores and
// over the ranks of mpirun or srun (deep/train/sweep.hpp has the grid format).
#include <memory>
#include <string>

#include <fmt/format.h>

#include "apps/commands.hpp"
#include "apps/options.hpp"
#include "apps/report.hpp"
#include "deep/train/sweep.hpp"
#include "lib/error.hpp"
#include "lib/table.hpp"

namespace mice::app {

namespace {

using namespace mice::deep;

}  // namespace

void add_sweep_command(CLI::App& root, Action& action) {
  auto* cmd = root.add_subcommand(
      "sweep",
      "run a grid of trainings (algos x tasks x seeds x key lists), resumable; under mpirun "
      "or srun each rank takes every N-th run");
  struct Args {
    std::string grid, out;
    int jobs = 1;
    bool dry_run = false, json = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("grid", a->grid, "the grid file (JSON)")->required();
  cmd->add_option("--out", a->out, "folder of the run directories (overrides the grid's out)");
  add_integer(cmd, "--jobs,-j", a->jobs, 1, 4096,
              "runs at the same time on this machine (default 1)");
  cmd->add_flag("--dry-run", a->dry_run, "list the runs and their state, run nothing");
  cmd->add_flag("--json", a->json, "print the outcome as JSON");
  cmd->callback([&action, a] {
    action = [a] {
      SweepGrid grid = parse_sweep(read_json_file(a->grid), a->grid);
      if (!a->out.empty()) grid.out = a->out;
      SweepOptions o;
      o.jobs = a->jobs;
      o.dry_run = a->dry_run;
      rank_from_environment(o);
      const std::vector<SweepOutcome> outcomes = run_sweep(grid, o);

      // One line per run of this rank; exit 1 when a run failed.
      int failed = 0;
      Json runs = Json::array();
      TextTable t({"run", "state before", "exit", "seconds"});
      for (const SweepOutcome& r : outcomes) {
        failed += r.exit_status != 0;
        runs.push_back({{"name", r.name},
                        {"dir", r.dir},
                        {"state_before", name_of(r.before)},
                        {"exit_status", r.exit_status},
                        {"seconds", r.seconds}});
        t.add_row({r.name, name_of(r.before), std::to_string(r.exit_status),
                   fmt::format("{:.1f}", r.seconds)});
      }
      if (a->json) {
        std::cout << Json{{"out", grid.out},      {"rank", o.rank},   {"ranks", o.ranks},
                          {"dry_run", o.dry_run}, {"failed", failed}, {"runs", runs}}
                         .dump(2)
                  << "\n";
      } else {
        t.print(std::cout);
        std::cout << fmt::format(
            "sweep: rank {} of {}: {} runs, {} failed; run directories in {}\n", o.rank, o.ranks,
            outcomes.size(), failed, grid.out);
      }
      return failed > 0 ? 1 : 0;
    };
  });
}

}  // namespace mice::app
