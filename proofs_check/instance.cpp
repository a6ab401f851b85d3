#include "proofs_check/instance.hpp"

#include <cmath>
#include <filesystem>

#include "finite_cmdp/evaluate.hpp"
#include "finite_cmdp/generators.hpp"
#include "finite_cmdp/io.hpp"
#include "lib/error.hpp"

namespace mice::proofs {

namespace {

constexpr const char* kInstanceFormat = "mice-proof-instance";

// A random policy: rows drawn uniformly from the simplex (normalized exponentials).
cmdp::Policy random_policy(Index S, Index A, Rng& rng) {
  cmdp::Policy pi(S, A);
  for (Index s = 0; s < S; ++s) {
    for (Index a = 0; a < A; ++a) pi(s, a) = exponential(rng) + 1e-12;
    pi.row(s) /= pi.row(s).sum();
  }
  return pi;
}

// pi' from pi: independent random, a mixture of pi and a random policy, or deterministic.
cmdp::Policy random_next_policy(const cmdp::Policy& pi, Rng& rng) {
  const Index S = pi.rows(), A = pi.cols();
  switch (uniform_index(rng, 3)) {
    case 0:
      return random_policy(S, A, rng);
    case 1: {
      const double lambda =
          std::pow(uniform01(rng), 3.0);  // mostly small steps, as in a trust region
      return (1.0 - lambda) * pi + lambda * random_policy(S, A, rng);
    }
    default: {
      cmdp::Policy d = cmdp::Policy::Zero(S, A);
      for (Index s = 0; s < S; ++s)
        d(s, static_cast<Index>(uniform_index(rng, static_cast<std::uint64_t>(A)))) = 1.0;
      return d;
    }
  }
}

// c^I ~ U[0, h/2], with about one entry in ten put at 0 and one in ten at h/2.
RowMat random_intrinsic(Index S, Index A, double h, Rng& rng) {
  RowMat c(S, A);
  for (Index s = 0; s < S; ++s)
    for (Index a = 0; a < A; ++a) {
      const double r = uniform01(rng);
      c(s, a) = r < 0.1 ? 0.0 : r > 0.9 ? h / 2 : uniform01(rng) * h / 2;
    }
  return c;
}

// The policies, c^I, h and delta of an instance on model `m`.
Instance with_random_parts(cmdp::Cmdp m, std::string id, double max_h, double max_delta, Rng& rng) {
  Instance x;
  x.id = std::move(id);
  x.h = max_h * (1.0 - uniform01(rng));  // in (0, max_h]
  x.delta = max_delta * (1.0 - uniform01(rng));
  x.pi = random_policy(m.num_states, m.num_actions, rng);
  x.pi_next = random_next_policy(x.pi, rng);
  x.intrinsic = random_intrinsic(m.num_states, m.num_actions, x.h, rng);
  x.model = std::move(m);
  draw_threshold(x, rng);
  return x;
}

}  // namespace

void set_threshold(Instance& x, double xi) {
  const cmdp::Cmdp& m = x.model;
  const cmdp::Evaluation e = cmdp::evaluate(m, x.pi);
  const double g = m.gamma;
  const double L = e.J_C + e.occupancy.dot(cmdp::policy_average(x.pi, x.intrinsic)) / (1.0 - g);
  const double spread =
      std::sqrt(x.delta) * (e.A_C + x.intrinsic).cwiseAbs().maxCoeff() / (2.0 * (1.0 - g));
  x.model.threshold = L + xi * spread;
}

void draw_threshold(Instance& x, Rng& rng) { set_threshold(x, uniform(rng, -0.5, 1.0)); }

void validate(const Instance& x, const std::string& where) {
  cmdp::validate(x.model, where);
  cmdp::validate_policy(x.model, x.pi, where + ": pi");
  cmdp::validate_policy(x.model, x.pi_next, where + ": pi_next");
  if (x.intrinsic.rows() != x.model.num_states || x.intrinsic.cols() != x.model.num_actions)
    throw InputError(where, "intrinsic cost table has the wrong size");
  if (!x.intrinsic.allFinite()) throw InputError(where, "intrinsic cost is not finite");
  if (!(std::isfinite(x.h) && x.h > 0)) throw InputError(where, "h must be a positive number");
  if (!(std::isfinite(x.delta) && x.delta > 0))
    throw InputError(where, "delta must be a positive number");
  if (x.horizon < 1) throw InputError(where, "horizon must be at least 1");
}

Instance random_instance(std::uint64_t seed, std::uint64_t index, const RandomInstanceParams& p) {
  Rng rng(derive_seed(seed, index));
  cmdp::GarnetParams g;
  g.states = uniform_int(rng, p.min_states, p.max_states);
  g.actions = uniform_int(rng, p.min_actions, p.max_actions);
  g.branching = uniform_int(rng, 1, g.states);
  g.cost_density = uniform01(rng);
  g.gamma = uniform(rng, p.min_gamma, p.max_gamma);
  g.seed = rng();
  g.threshold = 0.0;  // replaced by draw_threshold
  Instance x = with_random_parts(cmdp::garnet(g),
                                 "random:" + std::to_string(seed) + ":" + std::to_string(index),
                                 p.max_h, p.max_delta, rng);
  x.horizon = uniform_int(rng, 1, 50);
  return x;
}

Instance builtin_instance(std::uint64_t seed, std::uint64_t index) {
  Rng rng(derive_seed(seed, ~index));
  const bool grid = index % 2 == 0;
  cmdp::Cmdp m = grid ? cmdp::gridworld(cmdp::GridworldParams{}) : cmdp::chain(cmdp::ChainParams{});
  return with_random_parts(std::move(m),
                           std::string(grid ? "gridworld:" : "chain:") + std::to_string(seed) +
                               ":" + std::to_string(index),
                           1.0, 0.1, rng);
}

std::string save_instance(const Instance& x, const std::string& dir, const std::string& name,
                          const Json& extra) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, "cannot create folder: " + ec.message());
  const std::string base = (fs::path(dir) / name).string();
  cmdp::save_model(x.model, base + ".model.json");
  write_file_atomic(base + ".pi.json", cmdp::policy_to_json(x.pi).dump() + "\n");
  write_file_atomic(base + ".pi_next.json", cmdp::policy_to_json(x.pi_next).dump() + "\n");
  Json j = extra;
  if (x.problem9) {
    write_file_atomic(base + ".problem9.json", cmdp::policy_to_json(*x.problem9).dump() + "\n");
    j["problem9"] = name + ".problem9.json";
  }
  j["format"] = kInstanceFormat;
  j["version"] = 1;
  j["id"] = x.id;
  j["model"] = name + ".model.json";
  j["pi"] = name + ".pi.json";
  j["pi_next"] = name + ".pi_next.json";
  Json rows = Json::array();
  for (Index s = 0; s < x.intrinsic.rows(); ++s) {
    Json row = Json::array();
    for (Index a = 0; a < x.intrinsic.cols(); ++a) row.push_back(x.intrinsic(s, a));
    rows.push_back(row);
  }
  j["intrinsic"] = rows;
  j["h"] = x.h;
  j["delta"] = x.delta;
  j["horizon"] = x.horizon;
  write_file_atomic(base + ".json", j.dump(2) + "\n");
  return base + ".json";
}

Instance load_instance(const std::string& path, Json* descriptor) {
  namespace fs = std::filesystem;
  const Json j = read_json_file(path);
  if (!j.is_object() || !j.contains("format") || j["format"] != kInstanceFormat)
    throw InputError(
        path, std::string("not a proof instance (format must be '") + kInstanceFormat + "')");
  if (json_get<std::int64_t>(j, "version", path) != 1)
    throw InputError(path + ".version", "unsupported version");
  const fs::path folder = fs::path(path).parent_path();
  const auto beside = [&](const std::string& key) {
    const std::string name = json_get<std::string>(j, key, path);
    if (name.empty()) throw InputError(path + "." + key, "is empty (a file name beside the case)");
    return (folder / name).string();
  };
  Instance x;
  x.id = json_get<std::string>(j, "id", path);
  x.model = cmdp::load_model(beside("model"));
  x.pi = cmdp::load_policy(x.model, beside("pi"));
  x.pi_next = cmdp::load_policy(x.model, beside("pi_next"));
  if (!j.contains("intrinsic")) throw InputError(path + ".intrinsic", "missing field");
  x.intrinsic = cmdp::table_from_json(j["intrinsic"], x.model.num_states, x.model.num_actions,
                                      path + ".intrinsic");
  if (j.contains("problem9")) x.problem9 = cmdp::load_policy(x.model, beside("problem9"));
  x.h = json_get<double>(j, "h", path);
  x.delta = json_get<double>(j, "delta", path);
  x.horizon = json_get<std::int64_t>(j, "horizon", path);
  validate(x, path);
  // c^I is a cost (paper section 4.2: c^I >= 0), as `mice bound` requires of its input.
  if (x.intrinsic.minCoeff() < 0)
    throw InputError(path + ".intrinsic", "must not be negative (c^I is a cost)");
  if (descriptor) *descriptor = j;
  return x;
}

}  // namespace mice::proofs
