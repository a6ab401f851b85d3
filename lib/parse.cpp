#include "lib/parse.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

#include <fmt/format.h>

#include "lib/error.hpp"

namespace mice {

namespace {

// from_chars over the whole text, or an InputError saying what is wrong.
template <typename T>
T parse_whole(const std::string& text, const std::string& where, T lo, T hi) {
  T value{};
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (!text.empty() && ptr == end && ec == std::errc()) {
    if (value < lo || value > hi)
      throw InputError(where, fmt::format("{} is out of range [{}, {}]", text, lo, hi));
    return value;
  }
  if (!text.empty() && ptr == end)  // all digits, beyond 64 bits
    throw InputError(where, fmt::format("{} is out of range [{}, {}]", text, lo, hi));
  // Integral scientific notation (1e7, 2.5e6), exactly representable below 2^53.
  double d = 0.0;
  const auto [dptr, dec] = std::from_chars(text.data(), end, d);
  if (text.empty() || dptr != end || dec != std::errc() || !std::isfinite(d) || d != std::floor(d))
    throw InputError(where, fmt::format("'{}' is not an integer", text));
  if (!(std::abs(d) < 9007199254740992.0) || d < static_cast<double>(lo) ||
      d > static_cast<double>(hi))
    throw InputError(where, fmt::format("{} is out of range [{}, {}]", text, lo, hi));
  return static_cast<T>(d);
}

}  // namespace

std::int64_t parse_int64(const std::string& text, const std::string& where, std::int64_t lo,
                         std::int64_t hi) {
  return parse_whole<std::int64_t>(text, where, lo, hi);
}

std::uint64_t parse_uint64(const std::string& text, const std::string& where, std::uint64_t hi) {
  if (!text.empty() && text[0] == '-')
    throw InputError(where, fmt::format("{} is out of range [0, {}]", text, hi));
  return parse_whole<std::uint64_t>(text, where, 0, hi);
}

}  // namespace mice
