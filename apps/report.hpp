// A flat, ordered key-value report printed either as aligned text or as JSON.
#pragma once

#include <iostream>
#include <string>
#include <utility>
#include <vector>

#include "lib/json_io.hpp"
#include "lib/table.hpp"

namespace mice::app {

/// Ordered (key, value) pairs: what a command measured.
class Report {
 public:
  /// Appends a value (a number, string, bool or any JSON).
  template <typename T>
  Report& add(const std::string& key, const T& value) {
    items_.emplace_back(key, Json(value));
    return *this;
  }

  /// The report as a JSON object (keys in insertion order are not guaranteed by JSON).
  Json json() const {
    Json j = Json::object();
    for (const auto& [k, v] : items_) j[k] = v;
    return j;
  }

  /// Prints JSON (pretty, one object) or an aligned two-column table.
  void print(bool as_json, std::ostream& out = std::cout) const {
    if (as_json) {
      out << json().dump(2) << "\n";
      return;
    }
    std::size_t width = 0;
    for (const auto& item : items_) width = std::max(width, item.first.size());
    for (const auto& [k, v] : items_) {
      const std::string text = v.is_string()         ? v.get<std::string>()
                               : v.is_number_float() ? fmt_g(v.get<double>(), 12)
                                                     : v.dump();
      out << k << std::string(width + 2 - k.size(), ' ') << text << "\n";
    }
  }

 private:
  std::vector<std::pair<std::string, Json>> items_;
};

}  // namespace mice::app
