#include "lib/nn/json_vec.hpp"

#include <cmath>

#include "lib/error.hpp"

namespace mice::nn {

std::string field_name(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + "." + key;
}

Json vec_to_json(const Eigen::Ref<const Vec>& v) {
  Json out = Json::array();
  for (Index i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

Vec json_to_vec(const Json& j, const std::string& key, const std::string& where,
                Index expected_size) {
  const std::string name = field_name(where, key);
  if (!j.is_object()) throw InputError(where, "expected a JSON object");
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(name, "missing field");
  if (!it->is_array()) {
    throw InputError(name,
                     "expected an array of numbers (found " + std::string(it->type_name()) + ")");
  }
  const Index n = static_cast<Index>(it->size());
  if (expected_size >= 0 && n != expected_size) {
    throw InputError(
        name, "expected " + std::to_string(expected_size) + " entries, found " + std::to_string(n));
  }

  // Every entry must be a finite number.
  Vec v(n);
  for (Index i = 0; i < n; ++i) {
    const Json& e = (*it)[static_cast<std::size_t>(i)];
    if (!e.is_number()) {
      throw InputError(name + "[" + std::to_string(i) + "]",
                       "expected a number (found " + std::string(e.type_name()) + ")");
    }
    v[i] = e.get<double>();
    if (!std::isfinite(v[i])) throw InputError(name + "[" + std::to_string(i) + "]", "not finite");
  }
  return v;
}

Index json_to_index(const Json& j, const std::string& key, const std::string& where,
                    Index min_value) {
  const std::string name = field_name(where, key);
  const Index value = json_get<std::int64_t>(j, key, where);
  if (!j.at(key).is_number_integer()) throw InputError(name, "expected an integer");
  if (value < min_value) throw InputError(name, "must be >= " + std::to_string(min_value));
  return value;
}

double json_to_double(const Json& j, const std::string& key, const std::string& where) {
  const double value = json_get<double>(j, key, where);
  if (!std::isfinite(value)) throw InputError(field_name(where, key), "not finite");
  return value;
}

}  // namespace mice::nn
