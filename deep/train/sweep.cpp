#include "deep/train/sweep.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

#include <fmt/format.h>

#include "deep/train/preset.hpp"
#include "deep/train/run.hpp"
#include "lib/error.hpp"

namespace mice::deep {

namespace fs = std::filesystem;

namespace {

// The array field `key` of the grid: present, an array, not empty.
const Json& nonempty_array(const Json& j, const std::string& key, const std::string& where) {
  if (!j.contains(key)) throw InputError(where, "missing field '" + key + "'");
  const Json& a = j.at(key);
  if (!a.is_array() || a.empty())
    throw InputError(where + ": " + key, "expected a non-empty array");
  return a;
}

// A value as it appears in a run name: strings as they are, numbers as JSON writes them.
std::string name_text(const Json& v) {
  std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  std::replace(s.begin(), s.end(), '/', '-');
  return s;
}

// Every combination of the key lists, in order (the last key varies fastest).
std::vector<std::vector<std::pair<std::string, Json>>> combinations(const Json& keys,
                                                                    const std::string& where) {
  std::vector<std::vector<std::pair<std::string, Json>>> out(1);
  for (const auto& [key, values] : keys.items()) {
    if (!values.is_array() || values.empty())
      throw InputError(where + ": keys." + key, "expected a non-empty array of values");
    if (out.size() * values.size() > kMaxSweepRuns)
      throw InputError(where + ": keys." + key,
                       fmt::format("makes more than {} combinations", kMaxSweepRuns));
    std::vector<std::vector<std::pair<std::string, Json>>> next;
    for (const auto& prefix : out)
      for (const Json& v : values) {
        auto c = prefix;
        c.emplace_back(key, v);
        next.push_back(std::move(c));
      }
    out = std::move(next);
  }
  return out;
}

std::string latest_checkpoint(const std::string& dir) {
  return (fs::path(dir) / "checkpoints" / "latest.json").string();
}

// The sweep's record of this rank, rewritten after every finished run.
void write_record(const SweepGrid& grid, const SweepOptions& o,
                  const std::vector<SweepOutcome>& outcomes) {
  Json runs = Json::array();
  for (const SweepOutcome& r : outcomes)
    runs.push_back({{"name", r.name},
                    {"dir", r.dir},
                    {"state_before", name_of(r.before)},
                    {"exit_status", r.exit_status},
                    {"seconds", r.seconds}});
  const Json j{{"format", "mice-sweep"}, {"rank", o.rank}, {"ranks", o.ranks}, {"runs", runs}};
  write_file_atomic((fs::path(grid.out) / fmt::format("sweep_rank{}.json", o.rank)).string(),
                    j.dump(2) + "\n");
}

// The child: start or resume one run with its output in `log`; never returns.
[[noreturn]] void child(const SweepRun& run, const std::string& dir, RunState state,
                        const std::string& log, pid_t parent) {
  // Die with the sweep; the parent may already be gone when the signal is armed.
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != parent) _exit(1);
  const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd >= 0) {
    dup2(fd, STDOUT_FILENO);
    dup2(fd, STDERR_FILENO);
    close(fd);
  }
  int status = 0;
  try {
    RunOptions options;
    options.progress = false;
    std::cout << fmt::format("mice sweep: {} {} in {}\n",
                             state == RunState::kPartial ? "resuming" : "starting", run.name, dir);
    std::cout.flush();
    RunSummary s;
    // A directory with config.json is resumed (from epoch 0 when it has no checkpoint).
    std::error_code ec;
    if (fs::exists(fs::path(dir) / "config.json", ec))
      s = resume_run(dir, options);
    else
      s = start_run(run.config, dir, options);
    std::cout << fmt::format(
        "mice sweep: {} at epoch {}/{}, {} steps in {:.1f} s, EpRet {}, "
        "EpCost {}\n",
        run.name, s.epochs_done, s.epochs, s.steps, s.seconds, s.last.get("Metrics/EpRet"),
        s.last.get("Metrics/EpCost"));
  } catch (const InputError& e) {
    std::cerr << "mice: error: " << e.what() << "\n";
    status = 2;
  } catch (const std::exception& e) {
    std::cerr << "mice: error: " << e.what() << "\n";
    status = 1;
  }
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  _exit(status);
}

}  // namespace

SweepGrid parse_sweep(const Json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected a JSON object");
  static const std::set<std::string> fields = {"out",   "algos", "tasks",  "seeds",
                                               "steps", "keys",  "common", "preset"};
  for (const auto& [key, value] : j.items())
    if (!fields.count(key))
      throw InputError(where + ": " + key,
                       "unknown field (known: out, algos, tasks, seeds, "
                       "steps, keys, common, preset)");
  // The preset every run starts from (before "common" and "keys").
  const Preset* preset = nullptr;
  if (j.contains("preset"))
    preset = &find_preset(json_get<std::string>(j, "preset", where), where + ": preset");

  SweepGrid grid;
  grid.out = j.contains("out") ? json_get<std::string>(j, "out", where) : "";
  const Json& algos = nonempty_array(j, "algos", where);
  const Json& tasks = nonempty_array(j, "tasks", where);
  const Json& seeds = nonempty_array(j, "seeds", where);
  const Json common = j.contains("common") ? j.at("common") : Json::object();
  const Json keys = j.contains("keys") ? j.at("keys") : Json::object();
  if (!common.is_object()) throw InputError(where + ": common", "expected an object of keys");
  if (!keys.is_object()) throw InputError(where + ": keys", "expected an object of key lists");
  std::int64_t steps = 0;
  if (j.contains("steps")) {
    const Json& s = j.at("steps");
    if (!s.is_number_integer() || s.get<std::int64_t>() < 1)
      throw InputError(where + ": steps", "expected an integer >= 1");
    steps = s.get<std::int64_t>();
  }
  // The axes are the grid's own fields: a key list or a common entry may not set them
  // (it would train another task or seed than the run's name says, or be ignored), nor
  // may a key list repeat a common entry (which it would override).
  for (const auto& [key, values] : keys.items()) {
    if (key == "env" || key == "seed" || key == "total_steps")
      throw InputError(where + ": keys." + key,
                       "is an axis of the grid; list its values in 'tasks', 'seeds' or 'steps'");
    if (common.contains(key))
      throw InputError(where + ": keys." + key,
                       "is also in 'common', whose value it would override");
  }
  for (const char* axis : {"env", "seed"})
    if (common.contains(axis))
      throw InputError(where + ": common." + axis,
                       std::string("is an axis of the grid; give it in '") +
                           (std::string(axis) == "env" ? "tasks" : "seeds") + "'");
  if (common.contains("total_steps") && j.contains("steps"))
    throw InputError(where + ": common.total_steps", "contradicts the grid's 'steps'");
  const auto combos = combinations(keys, where);
  // The product in floating point: four sizes of a large file could overflow 64 bits.
  if (static_cast<double>(algos.size()) * static_cast<double>(tasks.size()) *
          static_cast<double>(seeds.size()) * static_cast<double>(combos.size()) >
      static_cast<double>(kMaxSweepRuns))
    throw InputError(
        where, fmt::format("has {} x {} x {} x {} runs, more than the limit of {}", algos.size(),
                           tasks.size(), seeds.size(), combos.size(), kMaxSweepRuns));

  // Every run's configuration, validated, before anything starts; no two alike (a key
  // list [25, 25.0] names two folders for one configuration).
  std::set<std::string> names;
  std::map<std::string, std::string> configs;  // algo and keys -> the run's name
  for (std::size_t a = 0; a < algos.size(); ++a) {
    const std::string at = fmt::format("{}: algos[{}]", where, a);
    if (!algos[a].is_string()) throw InputError(at, "expected an algorithm name");
    const std::string algo = algos[a].get<std::string>();
    find_algorithm(algo, at);
    for (std::size_t t = 0; t < tasks.size(); ++t) {
      const std::string tt = fmt::format("{}: tasks[{}]", where, t);
      if (!tasks[t].is_string()) throw InputError(tt, "expected a task id");
      for (std::size_t s = 0; s < seeds.size(); ++s) {
        const std::string st = fmt::format("{}: seeds[{}]", where, s);
        if (!seeds[s].is_number_integer() || seeds[s].get<std::int64_t>() < 0)
          throw InputError(st, "expected an integer >= 0");
        for (const auto& combo : combos) {
          SweepRun run;
          run.config = TrainConfig::for_algorithm(algo);
          if (preset) apply_preset(run.config, *preset);
          apply_json(run.config, common, where + ": common");
          set_key(run.config, "env", tasks[t].get<std::string>(), tt);
          run.config.seed = seeds[s].get<std::uint64_t>();
          if (steps > 0) run.config.total_steps = steps;
          run.name = fmt::format("{}_{}_s{}", algo, run.config.env, run.config.seed);
          for (const auto& [key, value] : combo) {
            apply_json(run.config, Json{{key, value}}, where + ": keys");
            run.name += "_" + key + "=" + name_text(value);
          }
          try {
            validate(run.config);
          } catch (const InputError& e) {
            throw InputError(where + ": run " + run.name, e.what());
          }
          if (!names.insert(run.name).second)
            throw InputError(where, "two runs are named '" + run.name + "' (a repeated value?)");
          const auto [it, fresh] =
              configs.emplace(algo + " " + params_to_json(run.config).dump(), run.name);
          if (!fresh)
            throw InputError(where, "runs '" + it->second + "' and '" + run.name +
                                        "' have the same configuration (a value repeated "
                                        "in another spelling?)");
          grid.runs.push_back(std::move(run));
        }
      }
    }
  }
  return grid;
}

RunState run_state(const std::string& dir, const TrainConfig& config) {
  std::error_code ec;
  if (unstarted_run_dir(dir)) return RunState::kNew;  // also a start killed mid-write
  if (!fs::exists(fs::path(dir) / "config.json", ec))
    throw InputError(dir, "exists and is not a run directory (no config.json)");
  const TrainConfig stored = load_run_config(dir);
  if (stored.algo != config.algo || params_to_json(stored) != params_to_json(config))
    throw InputError(dir + "/config.json",
                     "holds another configuration than the grid's run; move it away or "
                     "give the sweep another out");
  const std::string latest = latest_checkpoint(dir);
  if (!fs::exists(latest, ec)) return RunState::kNew;  // killed before its first epoch
  const Json j = read_json_file(latest);
  const std::int64_t epoch = json_get<std::int64_t>(j, "epoch", latest);
  return epoch >= config.epochs() ? RunState::kFinished : RunState::kPartial;
}

void rank_from_environment(SweepOptions& o) {
  const std::pair<const char*, const char*> launchers[] = {
      {"OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE"},
      {"PMI_RANK", "PMI_SIZE"},
      {"SLURM_PROCID", "SLURM_NTASKS"}};
  for (const auto& [rank_var, size_var] : launchers) {
    const char* r = std::getenv(rank_var);
    const char* n = std::getenv(size_var);
    if (r == nullptr || n == nullptr) continue;
    char* end_r = nullptr;
    char* end_n = nullptr;
    const long rank = std::strtol(r, &end_r, 10), size = std::strtol(n, &end_n, 10);
    if (*end_r != '\0' || *end_n != '\0' || size < 1 || rank < 0 || rank >= size)
      throw InputError(std::string(rank_var) + "/" + size_var,
                       fmt::format("not a rank of a job: '{}' of '{}'", r, n));
    o.rank = static_cast<int>(rank);
    o.ranks = static_cast<int>(size);
    return;
  }
}

std::vector<SweepOutcome> run_sweep(const SweepGrid& grid, const SweepOptions& o) {
  if (o.jobs < 1) throw InputError("--jobs", "must be >= 1");
  if (o.ranks < 1 || o.rank < 0 || o.rank >= o.ranks)
    throw InputError("rank", fmt::format("{} of {} is not a rank", o.rank, o.ranks));
  if (grid.out.empty()) throw InputError("out", "the sweep needs an output folder");

  // This rank's runs and where each stands, all checked before anything starts.
  std::vector<SweepOutcome> outcomes;
  std::vector<const SweepRun*> runs;
  for (std::size_t i = 0; i < grid.runs.size(); ++i) {
    if (static_cast<int>(i % static_cast<std::size_t>(o.ranks)) != o.rank) continue;
    const SweepRun& run = grid.runs[i];
    SweepOutcome r;
    r.name = run.name;
    r.dir = (fs::path(grid.out) / run.name).string();
    r.before = run_state(r.dir, run.config);
    outcomes.push_back(r);
    runs.push_back(&run);
  }
  if (o.dry_run) return outcomes;
  fs::create_directories(fs::path(grid.out) / "logs");
  // One sweep (of each rank) on a folder at a time: a second one would count the first
  // one's held runs as failures and share its record and logs.
  const DirLock lock(grid.out, fmt::format(".sweep_rank{}.lock", o.rank),
                     fmt::format("is being swept by another mice sweep as rank {}", o.rank));

  // At most `jobs` children at once; each finished one is recorded at once.
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (outcomes[i].before != RunState::kFinished) todo.push_back(i);
  const std::size_t total = todo.size();
  std::map<pid_t, std::pair<std::size_t, std::chrono::steady_clock::time_point>> running;
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t next = 0, finished = 0;
  const pid_t self = getpid();
  if (o.progress && outcomes.size() > total)
    std::cerr << fmt::format("sweep: {} of {} runs of rank {} already finished\n",
                             outcomes.size() - total, outcomes.size(), o.rank);
  while (next < total || !running.empty()) {
    while (next < total && static_cast<int>(running.size()) < o.jobs) {
      const std::size_t i = todo[next++];
      const std::string log = (fs::path(grid.out) / "logs" / (runs[i]->name + ".log")).string();
      std::cout.flush();
      std::cerr.flush();
      const pid_t pid = fork();
      if (pid < 0) throw NumericalError("sweep: fork failed");
      if (pid == 0) child(*runs[i], outcomes[i].dir, outcomes[i].before, log, self);
      running[pid] = {i, std::chrono::steady_clock::now()};
      if (o.progress)
        std::cerr << fmt::format("sweep: start {} ({}), log {}\n", runs[i]->name,
                                 outcomes[i].before == RunState::kPartial ? "resume" : "new", log);
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) throw NumericalError("sweep: waitpid failed");
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const auto [i, started] = it->second;
    running.erase(it);
    SweepOutcome& r = outcomes[i];
    r.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    ++finished;
    write_record(grid, o, outcomes);
    if (o.progress) {
      const double elapsed =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta =
          elapsed / static_cast<double>(finished) * static_cast<double>(total - finished);
      std::cerr << fmt::format("sweep: [{}/{}] {} exit {} in {:.1f} s, ETA {:.0f} s\n", finished,
                               total, r.name, r.exit_status, r.seconds, eta);
    }
  }
  write_record(grid, o, outcomes);
  return outcomes;
}

}  // namespace mice::deep
