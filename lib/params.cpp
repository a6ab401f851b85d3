#include "lib/params.hpp"

#include <cctype>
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
      // Only the words (as in JSON): 1 and 0 would read a number given for another key.
      if (text == "true") return Json(true);
      if (text == "false") return Json(false);
      throw InputError(where, "expected true or false, got '" + text + "'");
    case Type::kInt: {
      // An integer-valued number (also 1e7) as signed or, above 2^63, unsigned 64 bits;
      // parse_int64/parse_uint64 say "is out of range" beyond 64 bits, the field checks its
      // own range.
      char* end = nullptr;
      const double d = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !(d == std::floor(d)))
        throw InputError(where, "expected an integer, got '" + text + "'");
      if (text[0] == '-')
        return Json(parse_int64(text, where, std::numeric_limits<std::int64_t>::min(),
                                std::numeric_limits<std::int64_t>::max()));
      return Json(parse_uint64(text, where, ~std::uint64_t{0}));
    }
    case Type::kDouble: {
      // Decimal notation only: strtod also reads hex floats (0x1p3) and leading spaces.
      char* end = nullptr;
      const double d = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || text.find_first_of("xX") != std::string::npos ||
          std::isspace(static_cast<unsigned char>(text[0])))
        throw InputError(where, "expected a number, got '" + text + "'");
      if (!std::isfinite(d)) throw InputError(where, "must be a finite number, got '" + text + "'");
      return Json(d);
    }
  }
  return Json();
}

namespace {

// A bound in messages: an integer without exponent below 2^53, otherwise the shortest
// round-trip form.
std::string bound_text(double x) {
  if (std::abs(x) < 9007199254740992.0 && x == std::floor(x))
    return fmt::format("{}", static_cast<std::int64_t>(x));
  return fmt::format("{}", x);
}

}  // namespace

std::string Range::text() const {
  if (unbounded()) return "a finite number";
  if (std::isinf(hi) && hi > 0) return (lo_open ? "> " : ">= ") + bound_text(lo);
  if (std::isinf(lo) && lo < 0) return (hi_open ? "< " : "<= ") + bound_text(hi);
  return std::string("in ") + (lo_open ? "(" : "[") + bound_text(lo) + ", " + bound_text(hi) +
         (hi_open ? ")" : "]");
}

std::string number_text(const Json& v) {
  if (v.is_number_float()) return fmt::format("{}", v.get<double>());
  return v.dump();
}

std::string flag_name(const std::string& key) {
  std::string flag = "--" + key;
  for (char& c : flag)
    if (c == '_') c = '-';
  return flag;
}

std::string describe_line(const std::string& name, const Json& value, Type type,
                          const std::string& doc, const Range& range,
                          const std::vector<std::string>& choices) {
  std::string line =
      fmt::format("  {:<28} {:<6} {:<10} {}", name, type_name(type), value.dump(), doc);
  if (!range.unbounded()) line += " (" + range.text() + ")";
  if (!choices.empty()) {
    line += " (one of:";
    for (std::size_t i = 0; i < choices.size(); ++i) line += (i ? ", " : " ") + choices[i];
    line += ")";
  }
  return line + "\n";
}

}  // namespace mice::params
