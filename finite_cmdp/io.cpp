#include "finite_cmdp/io.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "lib/error.hpp"

namespace mice::cmdp {

namespace {

std::string field(const std::string& where, const std::string& name) {
  return where.empty() ? name : where + ": " + name;
}

// A number at j, or an error naming the field.
double number(const Json& j, const std::string& where) {
  if (!j.is_number())
    throw InputError(where, "expected a number, found " + std::string(j.type_name()));
  return j.get<double>();
}

// An integer at j (written as an integer, or as an integral number such as 1e3), or an
// error naming the field; never truncated or wrapped: a value beyond 64 bits is refused.
Index integer(const Json& j, const std::string& where) {
  const auto out_of_range = [&] {
    return InputError(where, j.dump() + " is out of range for a 64-bit integer");
  };
  if (j.is_number_unsigned()) {
    if (j.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<Index>::max()))
      throw out_of_range();
    return static_cast<Index>(j.get<std::uint64_t>());
  }
  if (j.is_number_integer()) return j.get<std::int64_t>();
  if (j.is_number_float() && std::floor(j.get<double>()) == j.get<double>()) {
    // [-2^63, 2^63) holds exactly the doubles that convert to a 64-bit integer.
    const double x = j.get<double>();
    if (!(x >= -0x1p63 && x < 0x1p63)) throw out_of_range();
    return static_cast<Index>(x);
  }
  throw InputError(where, "expected an integer, found " +
                              (j.is_number() ? j.dump() : std::string(j.type_name())));
}

const Json& member(const Json& j, const std::string& key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(field(where, key), "missing field");
  return *it;
}

const Json& array_of(const Json& j, Index expected, const std::string& where) {
  if (!j.is_array())
    throw InputError(where, "expected an array, found " + std::string(j.type_name()));
  if (expected >= 0 && static_cast<Index>(j.size()) != expected)
    throw InputError(where, "has " + std::to_string(j.size()) + " entries, expected " +
                                std::to_string(expected));
  return j;
}

}  // namespace

RowMat table_from_json(const Json& j, Index S, Index A, const std::string& where) {
  array_of(j, S, where);
  RowMat t(S, A);
  for (Index s = 0; s < S; ++s) {
    const std::string row_where = where + "[" + std::to_string(s) + "]";
    const Json& row = array_of(j[s], A, row_where);
    for (Index a = 0; a < A; ++a)
      t(s, a) = number(row[a], row_where + "[" + std::to_string(a) + "]");
  }
  return t;
}

namespace {

void check_format(const Json& j, const char* format, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected a JSON object at top level");
  const Json& f = member(j, "format", where);
  if (!f.is_string() || f.get<std::string>() != format)
    throw InputError(field(where, "format"), std::string("expected \"") + format + "\"");
  const Index version = integer(member(j, "version", where), field(where, "version"));
  if (version != kFormatVersion)
    throw InputError(field(where, "version"), "unsupported version " + std::to_string(version) +
                                                  " (this build reads " +
                                                  std::to_string(kFormatVersion) + ")");
}

// A table as an array of row arrays.
Json table_to_json(const RowMat& t) {
  Json rows = Json::array();
  for (Index s = 0; s < t.rows(); ++s)
    rows.push_back(std::vector<double>(t.row(s).begin(), t.row(s).end()));
  return rows;
}

}  // namespace

Cmdp model_from_json(const Json& j, const std::string& where) {
  check_format(j, kModelFormat, where);
  Cmdp m;

  // Sizes and scalars.
  m.num_states = integer(member(j, "states", where), field(where, "states"));
  m.num_actions = integer(member(j, "actions", where), field(where, "actions"));
  if (m.num_states <= 0) throw InputError(field(where, "states"), "must be positive");
  if (m.num_actions <= 0) throw InputError(field(where, "actions"), "must be positive");
  const Index S = m.num_states, A = m.num_actions;
  require_model_size(S, A, field(where, "actions"));
  m.gamma = number(member(j, "gamma", where), field(where, "gamma"));
  if (!(m.gamma >= 0.0 && m.gamma < 1.0))
    throw InputError(field(where, "gamma"), "must be in [0, 1), got " + fmt::format("{}", m.gamma));
  m.threshold = number(member(j, "threshold", where), field(where, "threshold"));
  if (j.contains("name")) {
    if (!j["name"].is_string()) throw InputError(field(where, "name"), "expected a string");
    m.name = j["name"].get<std::string>();
  }

  // Reward, cost and initial distribution (dense).
  m.R = table_from_json(member(j, "reward", where), S, A, field(where, "reward"));
  m.C = table_from_json(member(j, "cost", where), S, A, field(where, "cost"));
  const Json& init = array_of(member(j, "initial", where), S, field(where, "initial"));
  m.rho.resize(S);
  for (Index s = 0; s < S; ++s)
    m.rho[s] = number(init[s], field(where, "initial[" + std::to_string(s) + "]"));

  // Transitions: a list of [s, a, s', p]; each entry checked where it stands.
  const std::string tw = field(where, "transitions");
  const Json& tr = array_of(member(j, "transitions", where), -1, tw);
  std::vector<Triplet> triplets;
  triplets.reserve(tr.size());
  for (std::size_t k = 0; k < tr.size(); ++k) {
    const std::string ew = tw + "[" + std::to_string(k) + "]";
    const Json& e = array_of(tr[k], 4, ew);
    const Index s = integer(e[0], ew + "[0]"), a = integer(e[1], ew + "[1]"),
                s2 = integer(e[2], ew + "[2]");
    const double p = number(e[3], ew + "[3]");
    if (s < 0 || s >= S)
      throw InputError(ew + "[0]", "state " + std::to_string(s) + " out of range [0, " +
                                       std::to_string(S) + ")");
    if (a < 0 || a >= A)
      throw InputError(ew + "[1]", "action " + std::to_string(a) + " out of range [0, " +
                                       std::to_string(A) + ")");
    if (s2 < 0 || s2 >= S)
      throw InputError(ew + "[2]", "state " + std::to_string(s2) + " out of range [0, " +
                                       std::to_string(S) + ")");
    if (!(p >= 0.0)) throw InputError(ew + "[3]", "negative probability " + fmt::format("{}", p));
    triplets.emplace_back(s * A + a, s2, p);
  }

  // Duplicate (s, a, s') entries are an error, not summed silently.
  std::vector<std::size_t> order(triplets.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return std::pair(triplets[x].row(), triplets[x].col()) <
           std::pair(triplets[y].row(), triplets[y].col());
  });
  for (std::size_t k = 1; k < order.size(); ++k) {
    const Triplet &u = triplets[order[k - 1]], &v = triplets[order[k]];
    if (u.row() == v.row() && u.col() == v.col())
      throw InputError(tw + "[" + std::to_string(std::max(order[k - 1], order[k])) + "]",
                       "duplicate entry for (s=" + std::to_string(v.row() / A) + ", a=" +
                           std::to_string(v.row() % A) + ", s'=" + std::to_string(v.col()) + ")");
  }
  m.P.resize(S * A, S);
  m.P.setFromTriplets(triplets.begin(), triplets.end());
  m.P.makeCompressed();

  // Optional names and features.
  if (j.contains("state_names")) {
    const Json& names = array_of(j["state_names"], S, field(where, "state_names"));
    for (Index s = 0; s < S; ++s) {
      if (!names[s].is_string())
        throw InputError(field(where, "state_names[" + std::to_string(s) + "]"),
                         "expected a string");
      m.state_names.push_back(names[s].get<std::string>());
    }
  }
  if (j.contains("features")) {
    const Json& f = array_of(j["features"], S, field(where, "features"));
    if (!f[0].is_array()) throw InputError(field(where, "features[0]"), "expected an array");
    m.features = table_from_json(f, S, static_cast<Index>(f[0].size()), field(where, "features"));
  }

  // Whole-model invariants (row sums, rho sum) with (s, a) positions.
  validate(m, where);
  return m;
}

Json model_to_json(const Cmdp& m) {
  Json j;
  j["format"] = kModelFormat;
  j["version"] = kFormatVersion;
  if (!m.name.empty()) j["name"] = m.name;
  j["states"] = m.num_states;
  j["actions"] = m.num_actions;
  j["gamma"] = m.gamma;
  j["threshold"] = m.threshold;
  j["reward"] = table_to_json(m.R);
  j["cost"] = table_to_json(m.C);
  j["initial"] = std::vector<double>(m.rho.data(), m.rho.data() + m.rho.size());
  Json tr = Json::array();
  for (Index row = 0; row < m.P.rows(); ++row)
    for (SpMat::InnerIterator it(m.P, row); it; ++it)
      tr.push_back({row / m.num_actions, row % m.num_actions, it.col(), it.value()});
  j["transitions"] = std::move(tr);
  if (!m.state_names.empty()) j["state_names"] = m.state_names;
  if (m.features.size() != 0) j["features"] = table_to_json(m.features);
  return j;
}

Cmdp load_model(const std::string& path) { return model_from_json(read_json_file(path), path); }

void save_model(const Cmdp& m, const std::string& path) {
  validate(m);
  write_file_atomic(path, model_to_json(m).dump() + "\n");
}

Policy policy_from_json(const Cmdp& m, const Json& j, const std::string& path) {
  check_format(j, kPolicyFormat, path);
  const Index S = integer(member(j, "states", path), field(path, "states"));
  const Index A = integer(member(j, "actions", path), field(path, "actions"));
  if (S != m.num_states || A != m.num_actions)
    throw InputError(path, "policy is for " + std::to_string(S) + " states x " + std::to_string(A) +
                               " actions, the model has " + std::to_string(m.num_states) + " x " +
                               std::to_string(m.num_actions));
  Policy pi = table_from_json(member(j, "probabilities", path), S, A, field(path, "probabilities"));
  validate_policy(m, pi, field(path, "probabilities"));
  return pi;
}

Policy load_policy(const Cmdp& m, const std::string& path) {
  return policy_from_json(m, read_json_file(path), path);
}

Json policy_to_json(const Policy& pi) {
  Json j;
  j["format"] = kPolicyFormat;
  j["version"] = kFormatVersion;
  j["states"] = pi.rows();
  j["actions"] = pi.cols();
  j["probabilities"] = table_to_json(pi);
  return j;
}

}  // namespace mice::cmdp
