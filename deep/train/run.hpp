// A training run on disk: the run directory, its config.json, progress.csv and
// checkpoints, written atomically after every epoch, and resumable after any stop
// (Ctrl-C, kill -9) from the last finished epoch.
//
//   DIR/config.json              algorithm, resolved parameters, git revision
//   DIR/progress.csv             one row per epoch, namespaced columns
//   DIR/eval.csv, eval.json      the evaluation protocol (eval_every, eval_episodes)
//   DIR/checkpoints/latest.json  the complete state after the last epoch
//   DIR/checkpoints/epoch_N.json kept every checkpoint_every epochs
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "deep/train/config.hpp"
#include "deep/train/evaluate.hpp"
#include "deep/train/trainer.hpp"

namespace mice::deep {

/// How a run is driven.
struct RunOptions {
  std::int64_t stop_after =
      0;                 ///< stop after this many epochs of this invocation (0: run to the end)
  bool progress = true;  ///< draw the progress bar (when stderr is a terminal)
};

/// What a run did.
struct RunSummary {
  std::string dir;                ///< the run directory
  std::int64_t epochs_done = 0;   ///< epochs finished in total
  std::int64_t epochs = 0;        ///< epochs of the whole run
  double seconds = 0.0;           ///< wall time of this invocation
  std::int64_t steps = 0;         ///< environment steps of this invocation
  LogRow last;                    ///< the last epoch's row (empty when none ran)
  std::optional<EvalPoint> eval;  ///< the last evaluation of this invocation, if any
};

/// An exclusive advisory lock (flock) on the file DIR/NAME for the object's lifetime;
/// the kernel drops it when the process dies, so a killed process never leaves it held.
/// Throws InputError naming DIR, `held` and the holder's pid when another process holds
/// it. Runs lock DIR/.lock; a sweep locks OUT/.sweep_rankR.lock.
class DirLock {
 public:
  DirLock(const std::string& dir, const std::string& name, const std::string& held);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

/// runs/<UTC date and time>_<algo>_<env>_s<seed>
std::string default_run_dir(const TrainConfig& config);

/// Whether `dir` holds no run yet: it does not exist, or holds nothing but the lock file
/// and temporary files (".NAME.tmp.PID") of a start killed before its config.json was
/// in place. Such a folder counts as new (its leftovers are removed under the lock).
bool unstarted_run_dir(const std::string& dir);

/// Starts a new run in `dir`, which must be unstarted (nothing is overwritten).
/// With several ranks in `comm`, every rank trains its share and rank 0 writes.
RunSummary start_run(const TrainConfig& config, const std::string& dir, const RunOptions& options,
                     Comm& comm = serial_comm());

/// Continues the run in `dir` from checkpoints/latest.json (with as many ranks as the
/// run was started with).
RunSummary resume_run(const std::string& dir, const RunOptions& options,
                      Comm& comm = serial_comm());

/// The configuration stored in DIR/config.json; throws InputError when DIR is not a run
/// directory or the file is malformed.
TrainConfig load_run_config(const std::string& dir);

/// A trainer holding the state of DIR/checkpoints/latest.json.
std::unique_ptr<Trainer> load_trainer(const std::string& dir, Comm& comm = serial_comm());

}  // namespace mice::deep
