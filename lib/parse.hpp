// Strict text-to-integer conversion for command-line values and key=value text.
#pragma once

#include <cstdint>
#include <string>

namespace mice {

/// The integer written in `text`: decimal digits with an optional leading '-', or an
/// integral number in scientific notation below 2^53 (1e7), nothing else (no spaces,
/// fraction or '+'), within [lo, hi]. Throws InputError naming `where` otherwise, with
/// the text and the range ("--steps: 2.5 is not an integer", "--seed:
/// 18446744073709551616 is out of range [0, 18446744073709551615]"). Nothing is clamped.
std::int64_t parse_int64(const std::string& text, const std::string& where, std::int64_t lo,
                         std::int64_t hi);
/// The same for unsigned 64-bit values (seeds), within [0, hi].
std::uint64_t parse_uint64(const std::string& text, const std::string& where, std::uint64_t hi);

}  // namespace mice
