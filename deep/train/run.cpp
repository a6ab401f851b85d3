#include "deep/train/run.hpp"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "lib/error.hpp"
#include "lib/progress.hpp"
#include "lib/version.hpp"

namespace mice::deep {

namespace fs = std::filesystem;

namespace {

std::string config_path(const std::string& dir) { return (fs::path(dir) / "config.json").string(); }
std::string progress_path(const std::string& dir) {
  return (fs::path(dir) / "progress.csv").string();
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

// progress.csv kept in memory and rewritten atomically after every epoch.
class ProgressCsv {
 public:
  void add(const LogRow& row) {
    if (header_.empty()) header_ = join(row, [](const std::string& name, double) { return name; });
    rows_.push_back(join(row, [](const std::string&, double v) { return csv_number(v); }));
  }
  void write(const std::string& path) const {
    std::string text = header_;
    for (const std::string& r : rows_) text += r;
    write_file_atomic(path, text);
  }
  // Reads the header and the first `rows` rows of an existing file.
  void load(const std::string& path, std::int64_t rows) {
    std::ifstream in(path);
    if (!in)
      throw InputError(path, "missing: not a run directory, or the run never finished an epoch");
    std::string line;
    if (rows > 0 && !std::getline(in, line)) throw InputError(path, "empty");
    if (rows > 0) header_ = line + '\n';
    for (std::int64_t k = 0; k < rows; ++k) {
      if (!std::getline(in, line))
        throw InputError(path, fmt::format("has {} rows, the checkpoint is at epoch {}", k, rows));
      rows_.push_back(line + '\n');
    }
  }

 private:
  std::string header_;
  std::vector<std::string> rows_;
};

// The epoch loop shared by start and resume.
RunSummary drive(Trainer& trainer, const std::string& dir, ProgressCsv& csv,
                 const RunOptions& options) {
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
  if (writer) fs::create_directories(checkpoint_dir(dir));
  while (trainer.epoch() < last) {
    LogRow row;
    trainer.run_epoch(row);
    const Json checkpoint = trainer.checkpoint();
    s.last = row;
    if (!writer) continue;
    // progress.csv first, then the checkpoint: a stop between the two leaves one row
    // more than the checkpoint has, which resume drops.
    csv.add(row);
    csv.write(progress_path(dir));
    const std::string state = checkpoint.dump();
    write_file_atomic(latest_path(dir), state);
    if (c.checkpoint_every > 0 && trainer.epoch() % c.checkpoint_every == 0)
      write_file_atomic(
          (fs::path(checkpoint_dir(dir)) / fmt::format("epoch_{:06d}.json", trainer.epoch()))
              .string(),
          state);
    if (options.progress)
      bar.update((trainer.epoch() - first) * c.steps_per_epoch,
                 fmt::format("epoch {}/{} EpRet {:.1f} EpCost {:.1f}", trainer.epoch(), c.epochs(),
                             row.get("Metrics/EpRet"), row.get("Metrics/EpCost")));
  }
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
  return drive(trainer, dir, unused, quiet);
}

}  // namespace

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
  std::error_code ec;
  if (fs::exists(dir, ec) && !(fs::is_directory(dir, ec) && fs::is_empty(dir, ec)))
    throw InputError(dir, "already exists and is not empty; choose another --out or use --resume");
  Trainer trainer(config, comm);
  comm.sum(0.0);  // every rank has checked the directory before rank 0 creates it
  if (comm.rank() != 0) return drive_quiet(trainer, dir, options);
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, "cannot create the run directory: " + ec.message());
  const Json cfg{{"format", "mice-run"},
                 {"version", 1},
                 {"algo", config.algo},
                 {"git_revision", git_revision()},
                 {"params", params_to_json(config)}};
  write_file_atomic(config_path(dir), cfg.dump(2) + "\n");
  ProgressCsv csv;
  return drive(trainer, dir, csv, options);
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
  apply_json(c, j, path);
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
  const std::unique_ptr<Trainer> trainer = load_trainer(dir, comm);
  ProgressCsv csv;
  csv.load(progress_path(dir), trainer->epoch());
  return drive(*trainer, dir, csv, options);
}

}  // namespace mice::deep
