#include "lib/params.hpp"

#include <cmath>

#include <fmt/format.h>

#include "lib/parse.hpp"

namespace mice::params {

const char* type_name(Type t) {
  switch (t) {
    case Type::kBool:
      return "bool";
    case Type::kInt:
      return "int";
    case Type::kDouble:
      return "double";
    case Type::kString:
      return "string";
    case Type::kEnum:
      return "name";
  }
  return "?";
}

Json parse_text(Type t, const std::string& text, const std::string& where) {
  switch (t) {
    case Type::kString:
    case Type::kEnum:
      return Json(text);
    case Type::kBool:
      if (text == "true" || text == "1") return Json(true);
      if (text == "false" || text == "0") return Json(false);
      throw InputError(where, "expected true or false, got '" + text + "'");
    case Type::kInt: {
      // Signed 64-bit first, then unsigned (a seed above 2^63); the field checks its range.
      try {
        return Json(parse_int64(text, where, std::numeric_limits<std::int64_t>::min(),
                                std::numeric_limits<std::int64_t>::max()));
      } catch (const InputError&) {
      }
      try {
        return Json(parse_uint64(text, where, ~std::uint64_t{0}));
      } catch (const InputError&) {
        throw InputError(where, "expected an integer, got '" + text + "'");
      }
    }
    case Type::kDouble: {
      char* end = nullptr;
      const double d = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0')
        throw InputError(where, "expected a number, got '" + text + "'");
      if (!std::isfinite(d)) throw InputError(where, "must be a finite number, got '" + text + "'");
      return Json(d);
    }
  }
  return Json();
}

std::string describe_line(const std::string& name, const Json& value, Type type,
                          const std::string& doc, const std::vector<std::string>& choices) {
  std::string line =
      fmt::format("  {:<28} {:<6} {:<10} {}", name, type_name(type), value.dump(), doc);
  if (!choices.empty()) {
    line += " (one of:";
    for (std::size_t i = 0; i < choices.size(); ++i) line += (i ? ", " : " ") + choices[i];
    line += ")";
  }
  return line + "\n";
}

}  // namespace mice::params
