#include "deep/train/run.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "lib/error.hpp"
#include "lib/file_writer.hpp"
#include "lib/progress.hpp"
#include "lib/version.hpp"

namespace mice::deep {

namespace fs = std::filesystem;

namespace {

std::string config_path(const std::string& dir) { return (fs::path(dir) / "config.json").string(); }
std::string progress_path(const std::string& dir) {
  return (fs::path(dir) / "progress.csv").string();
}
std::string profile_path(const std::string& dir) {
  return (fs::path(dir) / "intrinsic_by_step.csv").string();
}
std::string eval_csv_path(const std::string& dir) { return (fs::path(dir) / "eval.csv").string(); }
std::string eval_json_path(const std::string& dir) {
  return (fs::path(dir) / "eval.json").string();
}
std::string checkpoint_dir(const std::string& dir) {
  return (fs::path(dir) / "checkpoints").string();
}
std::string latest_path(const std::string& dir) {
  return (fs::path(checkpoint_dir(dir)) / "latest.json").string();
}

// One CSV number: shortest text that reads back to the same double; nan as "nan".
std::string csv_number(double v) { return fmt::format("{}", v); }

// The columns of a row, each turned into text by `cell`, comma-separated, one line.
template <typename Cell>
std::string join(const LogRow& row, Cell cell) {
  std::string line;
  for (const auto& [name, v] : row.columns()) {
    if (!line.empty()) line.push_back(',');
    line.append(cell(name, v));
  }
  line.push_back('\n');
  return line;
}

}  // namespace

DirLock::DirLock(const std::string& dir, const std::string& name, const std::string& held) {
  const std::string path = (fs::path(dir) / name).string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw InputError(dir,
                     fmt::format("cannot create the lock file {}: {}", path, std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    char pid[32] = {0};
    const ssize_t n = ::pread(fd_, pid, sizeof pid - 1, 0);
    ::close(fd_);
    fd_ = -1;
    throw InputError(dir, fmt::format("{} (pid {}); wait for it or stop it", held,
                                      n > 0 ? std::string(pid, static_cast<std::size_t>(n)) : "?"));
  }
  const std::string mine = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, mine.data(), mine.size(), 0) < 0) {
    // the pid is only informative
  }
}

DirLock::~DirLock() {
  if (fd_ >= 0) ::close(fd_);
}

namespace {

// The lock of a run directory, DIR/.lock, for as long as this process writes the run.
class RunLock : public DirLock {
 public:
  explicit RunLock(const std::string& dir)
      : DirLock(dir, ".lock", "is being written by another mice process") {}
};

// The name of a temporary file of an atomic write (".NAME.tmp.PID").
bool is_temporary(const std::string& name) {
  return name.size() > 1 && name[0] == '.' && name.find(".tmp.") != std::string::npos;
}

// Temporary files of atomic writes that a killed process left in the run directory or
// its checkpoints; only called while holding the run's lock, so no live process is
// writing them.
void remove_stale_temporaries(const std::string& dir) {
  std::error_code ec;
  for (const fs::path& folder : {fs::path(dir), fs::path(checkpoint_dir(dir))}) {
    if (!fs::is_directory(folder, ec)) continue;
    for (const auto& entry : fs::directory_iterator(folder, ec))
      if (is_temporary(entry.path().filename().string())) fs::remove(entry.path(), ec);
  }
}

// Runs `step` on rank 0 (taking the run's lock there) and tells every rank whether it
// worked, so that a refusal on rank 0 stops all ranks instead of leaving them waiting.
std::unique_ptr<RunLock> lock_on_rank0(Comm& comm, const std::string& dir,
                                       const std::function<void()>& step) {
  std::unique_ptr<RunLock> lock;
  double ok = 1.0;
  std::string error;
  if (comm.rank() == 0) {
    try {
      step();
      lock = std::make_unique<RunLock>(dir);
      remove_stale_temporaries(dir);
    } catch (const InputError& e) {
      ok = 0.0;
      error = e.what();
    }
  }
  comm.broadcast(&ok, 1, 0);
  // Rank 0's message already names the directory.
  if (ok == 0.0)
    throw InputError(comm.rank() == 0 ? "" : dir, comm.rank() == 0 ? error : "refused on rank 0");
  return lock;
}

// progress.csv kept in memory and rewritten atomically after every epoch.
class ProgressCsv {
 public:
  void add(const LogRow& row) {
    const std::string header = join(row, [](const std::string& name, double) { return name; });
    if (header_.empty()) header_ = header;
    // A file read back must have this run's columns (a renamed or edited header would be
    // carried forward under the wrong names).
    if (header != header_)
      throw InputError(path_.empty() ? "progress file" : path_,
                       "its header is not this run's columns (edited or renamed?): " +
                           first_difference(header_, header));
    rows_.push_back(join(row, [](const std::string&, double v) { return csv_number(v); }));
  }
  std::string text() const {
    std::string text = header_;
    for (const std::string& r : rows_) text += r;
    return text;
  }
  void write(const std::string& path) const { write_file_atomic(path, text()); }
  // Widens a file read back to the columns of `like` when its header is a prefix of
  // theirs (eval.csv of a build before the per-episode columns): the missing cells of the
  // rows kept are nan.
  void widen(const LogRow& like) {
    const std::string header = join(like, [](const std::string& name, double) { return name; });
    if (header == header_ || header_.empty()) return;
    const std::string old = header_.substr(0, header_.size() - 1) + ",";
    if (header.rfind(old, 0) != 0) return;  // not a prefix: left as it is
    const auto missing =
        std::count(header.begin() + static_cast<std::ptrdiff_t>(old.size()), header.end(), ',') + 1;
    std::string pad;
    for (std::ptrdiff_t k = 0; k < missing; ++k) pad += ",nan";
    for (std::string& r : rows_) r.insert(r.size() - 1, pad);
    header_ = header;
  }
  // Reads the header and the first `rows` rows of an existing file, checking each: as
  // many cells as the header, every cell a number, Train/Epoch counting 1, 2, ...
  // Rows after them (an epoch whose checkpoint was not written, perhaps torn) are dropped.
  // A cell may be nan only in the columns that are nan by design: the window means
  // before the first episode (Metrics/*), the estimation error between its epochs
  // (Estimate/*), the empty bins of intrinsic_by_step.csv (Step/*), and MICE/Beta and
  // MICE/GeneratorLoss where a variant has none.
  void load(const std::string& path, std::int64_t rows) {
    path_ = path;
    std::int64_t k = 0;
    std::vector<std::string> names;
    read(path, rows > 0, rows, [&](const std::vector<double>& values, const std::string& at) {
      if (values.front() != static_cast<double>(k + 1))
        throw InputError(at, fmt::format("Train/Epoch is {}, expected {} (corrupt progress.csv)",
                                         values.front(), k + 1));
      if (names.empty()) names = header_names();
      for (std::size_t c = 0; c < values.size(); ++c)
        if (!std::isfinite(values[c]) && !may_be_nan(names[c]))
          throw InputError(at, fmt::format("column {} ({}) is {}; it is finite in every epoch "
                                           "of a run (corrupt progress.csv)",
                                           c + 1, names[c], values[c]));
      ++k;
      return true;
    });
    if (k < rows)
      throw InputError(path, fmt::format("has {} rows, the checkpoint is at epoch {}", k, rows));
  }

  // Reads the rows of eval.csv up to epoch `last` (later ones belong to epochs whose
  // checkpoint was not written and are dropped), checking that epochs increase; returns
  // the header's names and the last row kept (empty when none).
  std::vector<double> load_eval(const std::string& path, std::int64_t last,
                                std::vector<std::string>& names) {
    std::vector<double> kept;
    double previous = 0;
    read(path, false, -1, [&](const std::vector<double>& values, const std::string& at) {
      if (values.front() > static_cast<double>(last)) return false;
      if (!(values.front() > previous))
        throw InputError(at, fmt::format("Train/Epoch is {} after {} (corrupt eval.csv)",
                                         values.front(), previous));
      previous = values.front();
      kept = values;
      return true;
    });
    names = header_names();
    return kept;
  }

 private:
  // The column names of the header read or written.
  std::vector<std::string> header_names() const {
    std::vector<std::string> names;
    std::string header = header_.substr(0, header_.size() - (header_.empty() ? 0 : 1));
    for (std::size_t begin = 0; !header.empty() && begin <= header.size();) {
      const std::size_t end = std::min(header.find(',', begin), header.size());
      names.push_back(header.substr(begin, end - begin));
      begin = end + 1;
    }
    return names;
  }
  static bool may_be_nan(const std::string& name) {
    return name.rfind("Metrics/", 0) == 0 || name.rfind("Estimate/", 0) == 0 ||
           name.rfind("Step/", 0) == 0 || name == "MICE/Beta" || name == "MICE/GeneratorLoss";
  }
  // "column k is 'A' in the file, 'B' in this run" for the first column that differs.
  static std::string first_difference(const std::string& file, const std::string& run) {
    std::size_t col = 1, i = 0;
    while (i < file.size() && i < run.size() && file[i] == run[i])
      if (file[i++] == ',') ++col;
    const auto cell = [](const std::string& h, std::size_t at) {
      const std::size_t b = h.rfind(',', at == 0 ? 0 : at - 1);
      const std::size_t start = (b == std::string::npos || at == 0) ? 0 : b + 1;
      const std::size_t e = h.find_first_of(",\n", start);
      return h.substr(start, e == std::string::npos ? std::string::npos : e - start);
    };
    return fmt::format("column {} is '{}' in the file, '{}' in this run", col, cell(file, i),
                       cell(run, i));
  }

  // Reads the header (required when `need_header`) and then at most `limit` rows (all
  // when negative; the rest are not parsed) while `keep` returns true, checking each row
  // first: as many cells as the header, every cell a number.
  template <typename Keep>
  void read(const std::string& path, bool need_header, std::int64_t limit, Keep keep) {
    std::ifstream in(path);
    if (!in)
      throw InputError(path, "missing: not a run directory, or the run never finished an epoch");
    std::string line;
    if (!std::getline(in, line)) {
      if (need_header) throw InputError(path, "empty");
      return;
    }
    header_ = line + '\n';
    const std::size_t cells =
        static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
    const std::string name = fs::path(path).filename().string();
    for (std::int64_t number = 2; (limit < 0 || number - 2 < limit) && std::getline(in, line);
         ++number) {
      const std::string at = fmt::format("{}:{}", path, number);
      std::vector<double> values;
      std::size_t begin = 0;
      while (begin <= line.size()) {
        const std::size_t end = std::min(line.find(',', begin), line.size());
        const std::string cell = line.substr(begin, end - begin);
        char* stop = nullptr;
        const double v = std::strtod(cell.c_str(), &stop);
        if (cell.empty() || *stop != '\0')
          throw InputError(at, fmt::format("cell {} is '{}', not a number (corrupt {}; "
                                           "restore it or start the run again)",
                                           values.size() + 1, cell, name));
        values.push_back(v);
        begin = end + 1;
      }
      if (values.size() != cells)
        throw InputError(at, fmt::format("has {} cells, the header {} (corrupt {})", values.size(),
                                         cells, name));
      if (!keep(values, at)) break;
      rows_.push_back(line + '\n');
    }
  }

  std::string header_;
  std::vector<std::string> rows_;
  std::string path_;  // the file read back (for messages), empty for a new one
};

// eval.csv (every evaluation of the protocol) and eval.json (the last one), kept in
// memory and rewritten atomically after each evaluation.
class EvalLog {
 public:
  void add(const EvalPoint& p) {
    csv_.add(eval_row(p));
    last_ = eval_json(p);
  }
  void write(const std::string& dir) const {
    csv_.write(eval_csv_path(dir));
    write_file_atomic(eval_json_path(dir), last_.dump(2) + "\n");
  }
  // The same through the run's background writer.
  void write(const std::string& dir, FileWriter& files) const {
    files.write(eval_csv_path(dir), csv_.text());
    files.write(eval_json_path(dir), last_.dump(2) + "\n");
  }
  // On resume: the rows up to the checkpoint's epoch, and eval.json rewritten from the
  // last one kept (both removed when none is), so the files describe saved policies only.
  void load(const std::string& dir, const TrainConfig& config, std::int64_t epoch) {
    std::error_code ec;
    const std::string path = eval_csv_path(dir);
    std::vector<double> last;
    std::vector<std::string> names;
    if (fs::exists(path, ec)) last = csv_.load_eval(path, epoch, names);
    if (last.empty()) {
      fs::remove(path, ec);
      fs::remove(eval_json_path(dir), ec);
      return;
    }
    last_ = eval_json(eval_point(names, last, config, path));
    // A file of a build before the per-episode columns: its rows get nan there.
    EvalPoint like;
    like.mean_action.rets = like.mean_action.costs = like.mean_action.lens =
        std::vector<double>(static_cast<std::size_t>(config.eval_episodes), 0.0);
    like.sampled = like.mean_action;
    csv_.widen(eval_row(like));
    write(dir);
  }

 private:
  ProgressCsv csv_;
  Json last_;
};

// The epoch loop shared by start and resume.
RunSummary drive(Trainer& trainer, const std::string& dir, ProgressCsv& csv, ProgressCsv& profile,
                 EvalLog& evals, const RunOptions& options) {
  const TrainConfig& c = trainer.config();
  RunSummary s;
  s.dir = dir;
  s.epochs = c.epochs();
  const std::int64_t first = trainer.epoch();
  const std::int64_t last =
      options.stop_after > 0 ? std::min(c.epochs(), first + options.stop_after) : c.epochs();
  // Only rank 0 writes; every rank takes part in the checkpoint (a collective).
  const bool writer = trainer.comm().rank() == 0;
  ProgressBar bar(c.algo + " " + c.env, (last - first) * c.steps_per_epoch, "steps");
  const auto t0 = std::chrono::steady_clock::now();
  // Rank 0's files go through one background writer in order (progress.csv, the MICE
  // profile, the evaluation files, then the checkpoint), while the next epoch runs.
  std::optional<FileWriter> files;
  if (writer) {
    fs::create_directories(checkpoint_dir(dir));
    files.emplace(4);
  }
  while (trainer.epoch() < last) {
    LogRow row;
    try {
      trainer.run_epoch(row);
    } catch (const NumericalError& e) {
      // Nothing of the failed epoch is written: the last checkpoint stays good (and is
      // on disk once the writer has finished).
      if (files) files->finish();
      const std::int64_t good = trainer.epoch();
      throw NumericalError(
          good > 0 ? fmt::format("{}; stopped, {} holds the last good state (epoch {}): `mice "
                                 "eval {}` and `mice train --resume {}` use it",
                                 e.what(), latest_path(dir), good, dir, dir)
                   : fmt::format("{}; stopped before any checkpoint was written", e.what()));
    }
    Json checkpoint = trainer.checkpoint();
    s.last = row;
    if (!writer) continue;
    // progress.csv first, then the checkpoint: a stop between the two leaves one row
    // more than the checkpoint has, which resume drops.
    csv.add(row);
    files->write(progress_path(dir), csv.text());
    if (trainer.has_intrinsic()) {
      // MICE: the epoch's c^I by step index within the episode, one row per epoch.
      LogRow by_step;
      trainer.intrinsic_profile(by_step);
      profile.add(by_step);
      files->write(profile_path(dir), profile.text());
    }
    if (eval_due(c, trainer.epoch())) {
      // The evaluation protocol: fresh environments, frozen normalizer, own seeds.
      s.eval = evaluate_protocol(trainer);
      evals.add(*s.eval);
      evals.write(dir, *files);
    }
    // The checkpoint is serialized on the writer's thread too (10 MB with MICE's memory).
    const std::string every =
        c.checkpoint_every > 0 && trainer.epoch() % c.checkpoint_every == 0
            ? (fs::path(checkpoint_dir(dir)) / fmt::format("epoch_{:06d}.json", trainer.epoch()))
                  .string()
            : std::string();
    files->queue([checkpoint = std::move(checkpoint), latest = latest_path(dir), every]() mutable {
      // With its checksum (verified on resume and eval, docs/reliability.md).
      const std::string state = dump_with_checksum(checkpoint);
      write_file_atomic(latest, state);
      if (!every.empty()) write_file_atomic(every, state);
    });
    if (options.progress)
      bar.update((trainer.epoch() - first) * c.steps_per_epoch,
                 fmt::format("epoch {}/{} EpRet {:.1f} EpCost {:.1f}", trainer.epoch(), c.epochs(),
                             row.get("Metrics/EpRet"), row.get("Metrics/EpCost")));
  }
  if (files) files->finish();
  if (options.progress) bar.finish();
  s.epochs_done = trainer.epoch();
  s.steps = (trainer.epoch() - first) * c.steps_per_epoch;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

// Ranks other than 0: the same epochs and collectives, nothing written or drawn.
RunSummary drive_quiet(Trainer& trainer, const std::string& dir, const RunOptions& options) {
  ProgressCsv unused;
  RunOptions quiet = options;
  quiet.progress = false;
  ProgressCsv unused_profile;
  EvalLog unused_evals;
  return drive(trainer, dir, unused, unused_profile, unused_evals, quiet);
}

}  // namespace

bool unstarted_run_dir(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) return true;
  if (!fs::is_directory(dir, ec)) return false;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name != ".lock" && !is_temporary(name)) return false;
  }
  return true;
}

std::string default_run_dir(const TrainConfig& config) {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &tm);
  return fmt::format("runs/{}_{}_{}_s{}", stamp, config.algo, config.env, config.seed);
}

RunSummary start_run(const TrainConfig& config, const std::string& dir, const RunOptions& options,
                     Comm& comm) {
  validate(config);
  validate_ranks(config, comm.size());
  auto refuse_nonempty = [&] {
    if (!unstarted_run_dir(dir))
      throw InputError(dir,
                       "already exists and is not empty; choose another --out or use --resume");
  };
  refuse_nonempty();
  Trainer trainer(config, comm);
  // Rank 0 creates the directory and takes its lock; then it checks again (another
  // process may have started the same directory meanwhile).
  const auto lock = lock_on_rank0(comm, dir, [&] {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw InputError(dir, "cannot create the run directory: " + ec.message());
  });
  if (comm.rank() != 0) return drive_quiet(trainer, dir, options);
  refuse_nonempty();
  Json cfg{{"format", "mice-run"},
           {"version", 1},
           {"algo", config.algo},
           {"git_revision", git_revision()},
           {"params", params_to_json(config)}};
  if (!config.preset.empty()) cfg["preset"] = config.preset;
  write_file_atomic(config_path(dir), cfg.dump(2) + "\n");
  ProgressCsv csv, profile;
  EvalLog evals;
  return drive(trainer, dir, csv, profile, evals, options);
}

TrainConfig load_run_config(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir, "not a directory");
  const std::string path = config_path(dir);
  if (!fs::exists(path, ec)) throw InputError(dir, "not a run directory (no config.json)");
  const Json j = read_json_file(path);
  if (!j.is_object() || j.value("format", "") != "mice-run")
    throw InputError(path, "not a mice run configuration (field 'format' is not \"mice-run\")");
  TrainConfig c = TrainConfig::for_algorithm(json_get<std::string>(j, "algo", path));
  if (!j.contains("params")) throw InputError(path, "missing field 'params'");
  // Runs of builds before the precision key computed in double: they continue so.
  if (j.at("params").is_object() && !j.at("params").contains("precision"))
    c.precision = nn::Precision::kDouble;
  apply_json(c, j, path);
  if (j.contains("preset")) c.preset = json_get<std::string>(j, "preset", path);
  validate(c);
  return c;
}

std::unique_ptr<Trainer> load_trainer(const std::string& dir, Comm& comm) {
  auto trainer = std::make_unique<Trainer>(load_run_config(dir), comm);
  const std::string path = latest_path(dir);
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(dir, "has no checkpoints/latest.json to resume from");
  trainer->restore(read_json_file(path), path);
  return trainer;
}

RunSummary resume_run(const std::string& dir, const RunOptions& options, Comm& comm) {
  // The leftovers of a start stopped while writing config.json: say what they are.
  std::error_code ec_dir;
  bool leftovers = false;
  if (fs::is_directory(dir, ec_dir) && unstarted_run_dir(dir))
    for (const auto& entry : fs::directory_iterator(dir, ec_dir))
      leftovers = leftovers || is_temporary(entry.path().filename().string());
  if (leftovers)
    throw InputError(dir,
                     "holds no run yet (a start was stopped before its config.json was "
                     "written); start it anew with --out " +
                         dir);
  const TrainConfig config = load_run_config(dir);
  const auto lock = lock_on_rank0(comm, dir, [] {});
  // A run stopped before its first checkpoint starts again from epoch 0.
  std::error_code ec;
  std::unique_ptr<Trainer> trainer;
  if (fs::exists(latest_path(dir), ec)) {
    trainer = load_trainer(dir, comm);
  } else {
    trainer = std::make_unique<Trainer>(config, comm);
    if (comm.rank() == 0)
      std::cerr << "mice train: " << dir << " has no checkpoint yet; starting it from epoch 0\n";
  }
  ProgressCsv csv, profile;
  if (trainer->epoch() > 0) csv.load(progress_path(dir), trainer->epoch());
  if (trainer->epoch() > 0 && trainer->has_intrinsic())
    profile.load(profile_path(dir), trainer->epoch());
  if (comm.rank() != 0) return drive_quiet(*trainer, dir, options);
  EvalLog evals;
  evals.load(dir, config, trainer->epoch());
  return drive(*trainer, dir, csv, profile, evals, options);
}

}  // namespace mice::deep
