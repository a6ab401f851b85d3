// lib/rng.hpp: the portable distributions. Exact identities against the engine's
// standardized output (the C++ standard fixes mt19937_64's stream, [rand.predef]), and
// the laws (uniformity, normality, unbiased indices and permutations) checked by
// goodness-of-fit statistics with fixed seeds.
// Source: lib/rng.hpp.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <vector>

#include "lib/rng.hpp"

using namespace mice;

namespace {

// Pearson's chi-square statistic of counts against equal expected counts.
double chi_square(const std::vector<double>& counts) {
  const double total = std::accumulate(counts.begin(), counts.end(), 0.0);
  const double expected = total / static_cast<double>(counts.size());
  double x2 = 0.0;
  for (double c : counts) x2 += (c - expected) * (c - expected) / expected;
  return x2;
}

}  // namespace

TEST_CASE("uniform01 maps the standardized mt19937_64 stream exactly", "[rng]") {
  // The standard requires the 10000th output of a default-constructed mt19937_64 to be
  // 9981545732273789042; uniform01 is its top 53 bits times 2^-53.
  Rng engine;
  for (int i = 0; i < 9999; ++i) engine();
  Rng same = engine;
  CHECK(engine() == 9981545732273789042ULL);
  CHECK(uniform01(same) == static_cast<double>(9981545732273789042ULL >> 11) * 0x1.0p-53);

  // Every draw lies in [0, 1) and is a multiple of 2^-53.
  Rng rng(7);
  for (int i = 0; i < 100000; ++i) {
    const double u = uniform01(rng);
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    REQUIRE(std::ldexp(u, 53) == std::floor(std::ldexp(u, 53)));
  }
}

TEST_CASE("uniform is an affine map of one uniform01 draw with one rounding", "[rng]") {
  Rng a(3), b(3);
  for (int i = 0; i < 1000; ++i) {
    const double lo = -2.5, hi = 4.0;
    const double x = uniform(a, lo, hi);
    CHECK(x == std::fma(hi - lo, uniform01(b), lo));
    CHECK(x >= lo);
    CHECK(x < hi);
  }
  // Ten equal bins over [-1, 1): chi-square with 9 degrees of freedom below its 0.999
  // quantile (27.88).
  Rng rng(11);
  std::vector<double> bins(10, 0.0);
  for (int i = 0; i < 200000; ++i)
    bins[static_cast<std::size_t>((uniform(rng, -1.0, 1.0) + 1.0) * 5.0)] += 1;
  CHECK(chi_square(bins) < 27.88);
}

TEST_CASE("uniform_index is exact for powers of two and unbiased otherwise", "[rng]") {
  // For n = 2^k no draw is rejected (2^64 mod n = 0) and the result is the top k bits.
  for (int k : {1, 5, 32, 63}) {
    Rng a(static_cast<std::uint64_t>(k)), b(static_cast<std::uint64_t>(k));
    const std::uint64_t n = std::uint64_t{1} << k;
    for (int i = 0; i < 1000; ++i) REQUIRE(uniform_index(a, n) == (b() >> (64 - k)));
  }
  // n = 1 always gives 0.
  Rng one(1);
  for (int i = 0; i < 100; ++i) REQUIRE(uniform_index(one, 1) == 0);

  // n = 2^63 + 1: nearly half of the raw draws are rejected; the two halves of the range
  // must still be equally likely (a biased map would put about 2/3 in the lower half).
  Rng big(5);
  const std::uint64_t n = (std::uint64_t{1} << 63) + 1;
  double lower = 0;
  const int draws = 100000;
  for (int i = 0; i < draws; ++i) {
    const std::uint64_t x = uniform_index(big, n);
    REQUIRE(x < n);
    if (x < n / 2) lower += 1;
  }
  CHECK(std::abs(lower / draws - 0.5) < 5 * 0.5 / std::sqrt(double(draws)));

  // n = 7: counts of 140,000 draws, chi-square with 6 degrees of freedom below 22.46 (0.999).
  Rng seven(9);
  std::vector<double> counts(7, 0.0);
  for (int i = 0; i < 140000; ++i) counts[uniform_index(seven, 7)] += 1;
  CHECK(chi_square(counts) < 22.46);
}

TEST_CASE("normal follows the polar method and the standard normal law", "[rng]") {
  // The first draw, recomputed from the engine's raw outputs by the method's definition.
  Rng a(42), b(42);
  double expected = 0.0;
  for (;;) {
    const double u = 2.0 * (static_cast<double>(b() >> 11) * 0x1.0p-53) - 1.0;
    const double v = 2.0 * (static_cast<double>(b() >> 11) * 0x1.0p-53) - 1.0;
    const double s = std::fma(u, u, v * v);
    if (s > 0.0 && s < 1.0) {
      expected = u * std::sqrt(-2.0 * std::log(s) / s);
      break;
    }
  }
  CHECK(normal(a) == expected);
  CHECK(a() == b());  // the same number of raw draws consumed

  // 200,000 draws: mean and variance within 5 standard errors; the Kolmogorov-Smirnov
  // distance to Phi below its 0.001 critical value 1.95 / sqrt(n).
  Rng rng(2026);
  const int n = 200000;
  std::vector<double> x(n);
  for (double& v : x) v = normal(rng);
  const double mean = std::accumulate(x.begin(), x.end(), 0.0) / n;
  double var = 0.0;
  for (double v : x) var += (v - mean) * (v - mean);
  var /= n - 1;
  CHECK(std::abs(mean) < 5.0 / std::sqrt(double(n)));
  CHECK(std::abs(var - 1.0) < 5.0 * std::sqrt(2.0 / n));
  std::sort(x.begin(), x.end());
  double ks = 0.0;
  for (int i = 0; i < n; ++i) {
    const double phi = 0.5 * std::erfc(-x[static_cast<std::size_t>(i)] / std::sqrt(2.0));
    ks = std::max({ks, std::abs(phi - double(i) / n), std::abs(phi - double(i + 1) / n)});
  }
  CHECK(ks < 1.95 / std::sqrt(double(n)));

  // Location and scale.
  Rng c(8), d(8);
  CHECK(normal(c, 3.0, 0.5) == std::fma(0.5, normal(d), 3.0));
}

TEST_CASE("shuffle gives every permutation with equal probability", "[rng]") {
  // A permutation of the input, and the same one for the same seed.
  std::vector<int> v(50), w(50);
  std::iota(v.begin(), v.end(), 0);
  std::iota(w.begin(), w.end(), 0);
  Rng a(4), b(4);
  mice::shuffle(v.begin(), v.end(), a);
  mice::shuffle(w.begin(), w.end(), b);
  CHECK(v == w);
  std::vector<int> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  for (int i = 0; i < 50; ++i) REQUIRE(sorted[static_cast<std::size_t>(i)] == i);

  // The 24 orders of 4 items over 120,000 shuffles: chi-square with 23 degrees of
  // freedom below 49.73 (0.999).
  Rng rng(17);
  std::map<std::array<int, 4>, double> seen;
  for (int i = 0; i < 120000; ++i) {
    std::array<int, 4> p{0, 1, 2, 3};
    mice::shuffle(p.begin(), p.end(), rng);
    seen[p] += 1;
  }
  REQUIRE(seen.size() == 24);
  std::vector<double> counts;
  for (const auto& [p, c] : seen) counts.push_back(c);
  CHECK(chi_square(counts) < 49.73);

  // Empty and one-element ranges draw nothing.
  Rng e(1), f(1);
  std::vector<int> empty, single{9};
  mice::shuffle(empty.begin(), empty.end(), e);
  mice::shuffle(single.begin(), single.end(), e);
  CHECK(e() == f());
  CHECK(single[0] == 9);
}

TEST_CASE("uniform_int covers both ends and exponential has rate 1", "[rng]") {
  // [lo, hi] with both ends: lo + uniform_index(hi - lo + 1) on the same stream.
  Rng a(6), b(6);
  std::vector<double> counts(5, 0.0);
  for (int i = 0; i < 50000; ++i) {
    const std::int64_t k = uniform_int(a, -2, 2);
    REQUIRE(k == -2 + static_cast<std::int64_t>(uniform_index(b, 5)));
    counts[static_cast<std::size_t>(k + 2)] += 1;
  }
  CHECK(chi_square(counts) < 18.47);  // 4 degrees of freedom, 0.999
  Rng c(1);
  for (int i = 0; i < 100; ++i) REQUIRE(uniform_int(c, 7, 7) == 7);

  // Exponential(1): -log1p(-u) exactly; mean 1 and P(X > 1) = 1/e within 5 standard errors.
  Rng d(12), e(12);
  CHECK(exponential(d) == -std::log1p(-uniform01(e)));
  Rng rng(13);
  const int n = 200000;
  double sum = 0.0, above = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = exponential(rng);
    REQUIRE(x >= 0.0);
    REQUIRE(std::isfinite(x));
    sum += x;
    if (x > 1.0) above += 1;
  }
  CHECK(std::abs(sum / n - 1.0) < 5.0 / std::sqrt(double(n)));
  const double p = std::exp(-1.0);
  CHECK(std::abs(above / n - p) < 5.0 * std::sqrt(p * (1 - p) / n));
}
