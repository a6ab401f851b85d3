// Tests of lib/parse: strict integers, scientific notation, ranges without clamping.
// Source: lib/parse.cpp.
#include <catch2/catch.hpp>

#include <cstdint>

#include "lib/error.hpp"
#include "lib/parse.hpp"

using namespace mice;

TEST_CASE("parse_int64: digits and integral scientific notation, in range", "[parse]") {
  CHECK(parse_int64("42", "x", 0, 100) == 42);
  CHECK(parse_int64("-7", "x", -10, 10) == -7);
  CHECK(parse_int64("1e7", "x", 1, std::int64_t{1} << 53) == 10000000);
  CHECK(parse_int64("2.5e3", "x", 1, 10000) == 2500);
  CHECK(parse_int64("9223372036854775807", "x", 0, INT64_MAX) == INT64_MAX);
}

TEST_CASE("parse_int64: malformed or out-of-range text is refused, never clamped", "[parse]") {
  for (const char* bad : {"", " 1", "1 ", "+1", "2.5", "1e", "abc", "0x10", "nan", "inf"})
    CHECK_THROWS_WITH(parse_int64(bad, "--steps", 0, 100),
                      Catch::Contains("--steps") && Catch::Contains("not an integer"));
  CHECK_THROWS_WITH(parse_int64("1e20", "--steps", 1, std::int64_t{1} << 53),
                    Catch::Contains("1e20 is out of range"));
  CHECK_THROWS_WITH(parse_int64("99999999999999999999", "--steps", 1, INT64_MAX),
                    Catch::Contains("out of range"));
  CHECK_THROWS_WITH(parse_int64("0", "--steps", 1, 10),
                    Catch::Contains("0 is out of range [1, 10]"));
}

TEST_CASE("parse_uint64: the whole unsigned range and nothing beyond", "[parse]") {
  CHECK(parse_uint64("18446744073709551615", "--seed", UINT64_MAX) == UINT64_MAX);
  CHECK_THROWS_WITH(parse_uint64("18446744073709551616", "--seed", UINT64_MAX),
                    Catch::Contains("--seed") && Catch::Contains("out of range"));
  CHECK_THROWS_WITH(parse_uint64("-1", "--seed", UINT64_MAX), Catch::Contains("out of range"));
  CHECK_THROWS_AS(parse_uint64("1.5", "--seed", UINT64_MAX), InputError);
}
