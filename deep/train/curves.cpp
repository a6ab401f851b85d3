#include "deep/train/curves.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <fmt/format.h>

#include "deep/train/run.hpp"
#include "lib/error.hpp"
#include "lib/json_io.hpp"

namespace mice::deep {

std::size_t ProgressTable::column(const std::string& name, const std::string& where) const {
  for (std::size_t k = 0; k < columns.size(); ++k)
    if (columns[k] == name) return k;
  throw InputError(where, "has no column '" + name + "'");
}

ProgressTable read_progress(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot be read");
  ProgressTable t;
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw InputError(path, "empty (no header)");
  {
    std::stringstream header(line);
    std::string name;
    while (std::getline(header, name, ',')) t.columns.push_back(name);
  }
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) {
      if (cell == "nan" || cell == "-nan") {
        row.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0')
        throw InputError(fmt::format("{}:{}", path, number), "not a number: '" + cell + "'");
      row.push_back(v);
    }
    if (row.size() != t.columns.size())
      throw InputError(fmt::format("{}:{}", path, number),
                       fmt::format("{} values for {} columns", row.size(), t.columns.size()));
    t.rows.push_back(std::move(row));
  }
  return t;
}

namespace {

// The binary that wrote a run: config.json's git_revision ("" when it has none).
std::string git_revision_of(const std::string& dir) {
  const Json j = read_json_file((std::filesystem::path(dir) / "config.json").string());
  return j.is_object() && j.contains("git_revision") && j.at("git_revision").is_string()
             ? j.at("git_revision").get<std::string>()
             : "";
}

// Mean and population std of the finite values; NaN when there is none.
void reduce(const std::vector<double>& v, double& mean, double& sd, int& count) {
  double s = 0;
  count = 0;
  for (const double x : v)
    if (std::isfinite(x)) s += x, ++count;
  if (count == 0) {
    mean = sd = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  mean = s / count;
  double q = 0;
  for (const double x : v)
    if (std::isfinite(x)) q += (x - mean) * (x - mean);
  sd = std::sqrt(q / count);
}

// The eval.csv rows of a group's runs at the epochs (<= `epochs`) that all of them have,
// reduced across the runs; nothing when a run has no evaluation.
void reduce_evals(const std::vector<ProgressTable>& evals, CurveGroup& out, std::size_t epochs) {
  for (const ProgressTable& t : evals)
    if (t.rows.empty()) return;
  const auto at = [&](std::size_t run, std::size_t row, const char* name) {
    const ProgressTable& t = evals[run];
    return t.rows[row][t.column(name, out.dirs[run] + "/eval.csv")];
  };
  // Walk the first run's evaluations; find the same epoch in the others.
  std::vector<std::size_t> rows(evals.size());
  const std::size_t n = evals.size();
  std::vector<double> ret(n), cost(n), sret(n), scost(n);
  for (std::size_t r0 = 0; r0 < evals[0].rows.size(); ++r0) {
    const double epoch = at(0, r0, "Train/Epoch");
    if (epoch > static_cast<double>(epochs)) break;
    bool all = true;
    for (std::size_t k = 0; k < n && all; ++k) {
      const ProgressTable& t = evals[k];
      const std::size_t col = t.column("Train/Epoch", out.dirs[k] + "/eval.csv");
      std::size_t r = 0;
      while (r < t.rows.size() && t.rows[r][col] != epoch) ++r;
      all = r < t.rows.size();
      rows[k] = r;
    }
    if (!all) continue;
    for (std::size_t k = 0; k < n; ++k) {
      ret[k] = at(k, rows[k], "Eval/MeanAction/EpRet");
      cost[k] = at(k, rows[k], "Eval/MeanAction/EpCost");
      sret[k] = at(k, rows[k], "Eval/Sampled/EpRet");
      scost[k] = at(k, rows[k], "Eval/Sampled/EpCost");
    }
    double m, sd, unused;
    int count;
    out.eval_steps.push_back(at(0, r0, "TotalEnvSteps"));
    reduce(ret, m, sd, count);
    out.eval_ret_mean.push_back(m);
    out.eval_ret_std.push_back(sd);
    reduce(cost, m, sd, count);
    out.eval_cost_mean.push_back(m);
    out.eval_cost_std.push_back(sd);
    reduce(sret, m, unused, count);
    out.eval_sampled_ret_mean.push_back(m);
    reduce(scost, m, unused, count);
    out.eval_sampled_cost_mean.push_back(m);
    out.eval_final_ret = ret;
    out.eval_final_cost = cost;
  }
}

}  // namespace

std::vector<CurveGroup> learning_curves(const std::vector<std::string>& dirs) {
  if (dirs.empty()) throw InputError("plot", "no run directory given");
  std::vector<CurveGroup> groups;
  std::vector<std::vector<ProgressTable>> tables, evals;

  // Read every run and put it in its group: same algorithm, task and settings (the
  // seed and the keys that do not change results aside).
  std::vector<Json> settings;
  std::vector<std::string> base;
  for (const std::string& dir : dirs) {
    const TrainConfig c = load_run_config(dir);
    const std::string path = (std::filesystem::path(dir) / "progress.csv").string();
    ProgressTable t = read_progress(path);
    if (t.rows.empty()) throw InputError(path, "has no finished epoch yet");
    Json key = params_to_json(c);
    for (const char* ignored :
         {"seed", "threads", "checkpoint_every", "eval_every", "eval_episodes",
          "estimation_error_every", "estimation_error_episodes"})
      key.erase(ignored);
    key["algo"] = c.algo;
    std::size_t g = 0;
    while (g < groups.size() && settings[g] != key) ++g;
    if (g == groups.size()) {
      groups.push_back({});
      groups[g].cost_limit = c.cost_limit;
      groups[g].algo = c.algo;
      groups[g].env = c.env;
      groups[g].settings = key;
      settings.push_back(key);
      base.push_back(c.algo + " " + c.env);
      tables.emplace_back();
      evals.emplace_back();
    }
    groups[g].dirs.push_back(dir);
    groups[g].binaries.push_back(git_revision_of(dir));
    tables[g].push_back(std::move(t));
    const std::string eval_path = (std::filesystem::path(dir) / "eval.csv").string();
    std::error_code ec;
    evals[g].push_back(std::filesystem::exists(eval_path, ec) ? read_progress(eval_path)
                                                              : ProgressTable{});
  }

  // Labels: "algo env", plus key=value for the keys in which groups of the same
  // algorithm and task differ and whose value is not the algorithm's default; a group
  // that differs from the others only by defaults is marked "(defaults)".
  for (std::size_t g = 0; g < groups.size(); ++g) {
    groups[g].label = base[g];
    const Json defaults = params_to_json(TrainConfig::for_algorithm(settings[g].at("algo")));
    bool any = false, shown = false;
    for (const auto& [key, value] : settings[g].items()) {
      bool differs = false;
      for (std::size_t h = 0; h < groups.size(); ++h)
        if (h != g && base[h] == base[g] && settings[h].value(key, Json()) != value) differs = true;
      any = any || differs;
      if (!differs || defaults.value(key, Json()) == value) continue;
      groups[g].label +=
          " " + key + "=" + (value.is_string() ? value.get<std::string>() : value.dump());
      shown = true;
    }
    if (any && !shown) groups[g].label += " (defaults)";
  }

  // Per group: the epochs all its runs have, reduced across the runs.
  for (std::size_t g = 0; g < groups.size(); ++g) {
    std::size_t epochs = std::numeric_limits<std::size_t>::max();
    for (const ProgressTable& t : tables[g]) epochs = std::min(epochs, t.rows.size());
    CurveGroup& out = groups[g];
    std::vector<double> rets(tables[g].size()), costs(tables[g].size());
    const ProgressTable& first = tables[g][0];
    const std::size_t steps_col = first.column("TotalEnvSteps", out.dirs[0]);
    for (std::size_t e = 0; e < epochs; ++e) {
      for (std::size_t k = 0; k < tables[g].size(); ++k) {
        const ProgressTable& t = tables[g][k];
        rets[k] = t.rows[e][t.column("Metrics/EpRet", out.dirs[k])];
        costs[k] = t.rows[e][t.column("Metrics/EpCost", out.dirs[k])];
      }
      double rm, rs, cm, cs;
      int rc, cc;
      reduce(rets, rm, rs, rc);
      reduce(costs, cm, cs, cc);
      out.steps.push_back(first.rows[e][steps_col]);
      out.ret_mean.push_back(rm);
      out.ret_std.push_back(rs);
      out.cost_mean.push_back(cm);
      out.cost_std.push_back(cs);
      out.ret_count.push_back(rc);
    }

    // Per run: summed violation, share of epochs above d, the last common epoch's values.
    std::vector<double> violation(tables[g].size(), 0.0);
    for (std::size_t k = 0; k < tables[g].size(); ++k) {
      const ProgressTable& t = tables[g][k];
      const std::size_t col = t.column("Metrics/EpCost", out.dirs[k]);
      // Counts over all epochs and over each half of them ([0, E/2), [E/2, E)).
      int with_episode = 0, above = 0, with_half[2] = {0, 0}, above_half[2] = {0, 0};
      for (std::size_t e = 0; e < epochs; ++e)
        if (std::isfinite(t.rows[e][col])) {
          const int half = 2 * e < epochs ? 0 : 1;
          const bool over = t.rows[e][col] > out.cost_limit;
          violation[k] += std::max(0.0, t.rows[e][col] - out.cost_limit);
          ++with_episode;
          above += over;
          ++with_half[half];
          above_half[half] += over;
        }
      const auto share = [](int n, int of) {
        return of > 0 ? static_cast<double>(n) / of : std::numeric_limits<double>::quiet_NaN();
      };
      out.above_share_per_run.push_back(share(above, with_episode));
      out.above_share_first_half.push_back(share(above_half[0], with_half[0]));
      out.above_share_second_half.push_back(share(above_half[1], with_half[1]));
      out.final_ret_per_run.push_back(t.rows[epochs - 1][t.column("Metrics/EpRet", out.dirs[k])]);
      out.final_cost_per_run.push_back(t.rows[epochs - 1][col]);
    }
    out.violation_per_run = violation;
    int vc;
    reduce(violation, out.violation_mean, out.violation_std, vc);

    // The evaluations at the epochs every run evaluated (up to the common epochs).
    reduce_evals(evals[g], out, epochs);

    // The estimation error where every run has it.
    bool all = true;
    for (const ProgressTable& t : tables[g])
      all =
          all && std::find(t.columns.begin(), t.columns.end(), "Estimate/Error") != t.columns.end();
    if (!all) continue;
    std::vector<double> errs(tables[g].size());
    for (std::size_t e = 0; e < epochs; ++e) {
      for (std::size_t k = 0; k < tables[g].size(); ++k) {
        const ProgressTable& t = tables[g][k];
        errs[k] = t.rows[e][t.column("Estimate/Error", out.dirs[k])];
      }
      double m, sd;
      int count;
      reduce(errs, m, sd, count);
      if (count != static_cast<int>(errs.size())) continue;
      out.est_steps.push_back(first.rows[e][steps_col]);
      out.est_mean.push_back(m);
      out.est_std.push_back(sd);
    }
  }
  return groups;
}

namespace {

// What a MICE group's runs differ in from its base group's, besides the algorithm and
// the seed: every key both have with another value, and the binary; "" when nothing.
std::string like_for_like(const CurveGroup& base, const CurveGroup& treatment) {
  std::string out;
  for (const auto& [key, value] : base.settings.items()) {
    if (key == "algo" || !treatment.settings.contains(key)) continue;
    if (treatment.settings.at(key) != value) out += (out.empty() ? "" : ", ") + key;
  }
  std::set<std::string> binaries(base.binaries.begin(), base.binaries.end());
  binaries.insert(treatment.binaries.begin(), treatment.binaries.end());
  if (binaries.size() > 1) out += std::string(out.empty() ? "" : ", ") + "binary";
  return out;
}

}  // namespace

std::vector<Comparison> compare_with_base(const std::vector<CurveGroup>& groups,
                                          double confidence) {
  std::vector<Comparison> out;
  for (std::size_t t = 0; t < groups.size(); ++t) {
    const AlgorithmInfo* base = base_algorithm(find_algorithm(groups[t].algo, "algo"));
    if (base == nullptr || groups[t].dirs.size() < 2) continue;
    std::size_t b = 0;
    while (b < groups.size() && !(groups[b].algo == base->name && groups[b].env == groups[t].env &&
                                  groups[b].dirs.size() >= 2))
      ++b;
    if (b == groups.size()) continue;
    const CurveGroup &x = groups[b], &y = groups[t];
    const auto add = [&](const char* metric, const std::vector<double>& u,
                         const std::vector<double>& v) {
      for (const double w : u)
        if (!std::isfinite(w)) return;
      for (const double w : v)
        if (!std::isfinite(w)) return;
      Comparison c{metric, b, t, u, v, stats::welch_test(u, v, confidence)};
      c.permutation_p = stats::permutation_p(u, v);
      c.mann_whitney_p = stats::mann_whitney_p(u, v);
      c.bootstrap = stats::bootstrap_interval(u, v, confidence);
      c.differs = like_for_like(x, y);
      out.push_back(std::move(c));
    };
    add("summed violation", x.violation_per_run, y.violation_per_run);
    add("share of epochs above d", x.above_share_per_run, y.above_share_per_run);
    add("share above d, first half of the epochs", x.above_share_first_half,
        y.above_share_first_half);
    add("share above d, second half of the epochs", x.above_share_second_half,
        y.above_share_second_half);
    add("final EpCost (training window)", x.final_cost_per_run, y.final_cost_per_run);
    add("final EpRet (training window)", x.final_ret_per_run, y.final_ret_per_run);
    if (!x.eval_final_cost.empty() && !y.eval_final_cost.empty()) {
      add("eval EpCost (mean action)", x.eval_final_cost, y.eval_final_cost);
      add("eval EpRet (mean action)", x.eval_final_ret, y.eval_final_ret);
    }
  }
  // Holm over the family: every comparison of this call, by Welch's p.
  std::vector<double> p;
  for (const Comparison& c : out) p.push_back(c.welch.p_value);
  const std::vector<double> adjusted = stats::holm(p);
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].holm_p = adjusted[k];
    out[k].family = out.size();
  }
  return out;
}

}  // namespace mice::deep
