// Sweeps: a grid of training runs (algorithms x tasks x seeds x key lists) run as child
// processes, resumable, split over the ranks of mpirun or SLURM by index.
//
// GRID.json:
//
//   {
//     "out": "runs/hopper",                         run directories go to out/<name>
//     "algos": ["cpo", "pidlag"],
//     "tasks": ["SafetyHopperVelocity-v1"],
//     "seeds": [0, 5, 10],
//     "steps": 1000000,                             optional: total_steps of every run
//     "keys": {"cost_limit": [25, 10]},             optional: one run per combination
//     "common": {"threads": 1}                      optional: keys of every run
//   }
//
// A run's name is <algo>_<task>_s<seed>, then _<key>=<value> for each entry of "keys".
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "deep/train/config.hpp"
#include "lib/json_io.hpp"
#include "lib/params.hpp"

namespace mice::deep {

/// One run of a sweep: its name (the folder under the sweep's out) and configuration.
struct SweepRun {
  std::string name;
  TrainConfig config;
};

/// A parsed and validated grid.
struct SweepGrid {
  std::string out;
  std::vector<SweepRun> runs;
};

/// Most runs one grid may hold (algorithms x tasks x seeds x key combinations); a grid
/// beyond it is refused before its runs are built.
inline constexpr std::size_t kMaxSweepRuns = 100'000;

/// Builds every run of the grid and validates each configuration before anything runs;
/// throws InputError naming the field ("GRID.json: keys.cost_limit[1]") on an unknown
/// field, algorithm, task or key, a value of the wrong type or out of range, an empty
/// list, two runs with the same name, or more than kMaxSweepRuns runs.
SweepGrid parse_sweep(const Json& j, const std::string& where);

/// Where a run stands on disk.
enum class RunState {
  kNew,       ///< no run directory (or an empty one, or one killed before its first epoch)
  kPartial,   ///< a checkpoint before the last epoch: resume it
  kFinished,  ///< a checkpoint of the last epoch
};
/// Names of RunState's values (lib/params.hpp).
constexpr std::array<EnumName<RunState>, 3> enum_names(RunState) {
  return {{
      {RunState::kNew, "new"},
      {RunState::kPartial, "partial"},
      {RunState::kFinished, "finished"},
  }};
}

/// The state of `dir` for `config`. Throws InputError when the directory holds a run
/// of another configuration (a changed grid must not reuse or overwrite it).
RunState run_state(const std::string& dir, const TrainConfig& config);

/// How a sweep is run.
struct SweepOptions {
  int jobs = 1;          ///< runs at the same time on this machine
  int rank = 0;          ///< this process's rank: it takes the runs with index % ranks == rank
  int ranks = 1;         ///< number of ranks
  bool dry_run = false;  ///< only report what would run
  bool progress = true;  ///< print a line per started and finished run
};

/// Rank and size from the launcher's environment: OMPI_COMM_WORLD_RANK/SIZE (Open MPI's
/// mpirun), PMI_RANK/PMI_SIZE (MPICH, Intel MPI), SLURM_PROCID/SLURM_NTASKS (srun);
/// 0 of 1 when none is set.
void rank_from_environment(SweepOptions& options);

/// What happened to one run of this rank.
struct SweepOutcome {
  std::string name, dir;
  RunState before = RunState::kNew;
  int exit_status = 0;   ///< of the child (0 also for a run that was already finished)
  double seconds = 0.0;  ///< wall time of the child
};

/// Runs this rank's share of the grid, at most options.jobs child processes at once,
/// each a fork of this process that starts or resumes its run directory (stdout and
/// stderr to out/logs/<name>.log). A finished run is not run again. Children die with
/// the sweep (PR_SET_PDEATHSIG), so a killed sweep leaves no run being written.
/// Writes out/sweep_rank<r>.json (atomically) after every finished child.
std::vector<SweepOutcome> run_sweep(const SweepGrid& grid, const SweepOptions& options);

}  // namespace mice::deep
