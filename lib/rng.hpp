// Random numbers: one engine type, seeded explicitly everywhere, and the distributions
// the toolkit draws from. The standard's distributions (std::normal_distribution,
// std::uniform_real_distribution, std::shuffle, ...) leave their algorithms to the
// library, so the same seed gives other numbers under libc++ or MSVC than under
// libstdc++; the functions below fix the algorithm, so a seed names the same stream
// wherever the toolkit is built.
#pragma once

#include <cmath>
#include <cstdint>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <utility>

#include "lib/error.hpp"

namespace mice {

/// The toolkit's random engine. Same seed, same stream, on every run.
using Rng = std::mt19937_64;

/// SplitMix64's increment (the golden ratio in 64 bits; Steele, Lea and Flood, 2014).
inline constexpr std::uint64_t kSplitMixIncrement = 0x9E3779B97F4A7C15ULL;

/// SplitMix64's output function: two multiply-xorshift rounds that mix all 64 bits.
constexpr std::uint64_t splitmix64_mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// Derives an independent seed for stream `stream` of a run seeded with `seed`
/// (SplitMix64 finalizer), so per-environment or per-instance streams never overlap.
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  return splitmix64_mix(seed + kSplitMixIncrement * (stream + 1));
}

/// A generator of 64 uniform bits per call (std::mt19937_64, cmdp::FastRng).
template <typename G>
concept Uniform64 = requires(G& g) {
  { g() } -> std::convertible_to<std::uint64_t>;
}
&&G::min() == 0 && G::max() == std::numeric_limits<std::uint64_t>::max();

/// Uniform double in [0, 1): the top 53 bits of one draw times 2^-53 (every value is a
/// multiple of 2^-53; the conversion is exact).
template <Uniform64 G>
double uniform01(G& g) {
  return static_cast<double>(static_cast<std::uint64_t>(g()) >> 11) * 0x1.0p-53;
}

/// Uniform double in [lo, hi) (lo < hi): lo + (hi - lo) u from one uniform01 draw, with
/// one rounding (std::fma), so the result does not depend on whether the compiler
/// contracts the expression.
template <Uniform64 G>
double uniform(G& g, double lo, double hi) {
  return std::fma(hi - lo, uniform01(g), lo);
}

/// Uniform integer in [0, n) for n >= 1, exactly unbiased: Lemire's multiply-and-reject
/// (Lemire 2019, "Fast random integer generation in an interval", algorithm 5): the
/// high word of x n for a 64-bit draw x, redrawn while the low word falls in the
/// 2^64 mod n values that would favour some results.
template <Uniform64 G>
std::uint64_t uniform_index(G& g, std::uint64_t n) {
  unsigned __int128 m = static_cast<unsigned __int128>(static_cast<std::uint64_t>(g())) * n;
  auto low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = (0 - n) % n;  // 2^64 mod n
    while (low < threshold) {
      m = static_cast<unsigned __int128>(static_cast<std::uint64_t>(g())) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

/// Uniform integer in [lo, hi] (lo <= hi, both ends included): lo + uniform_index(hi - lo + 1).
template <Uniform64 G>
std::int64_t uniform_int(G& g, std::int64_t lo, std::int64_t hi) {
  const std::uint64_t span = static_cast<std::uint64_t>(hi) - static_cast<std::uint64_t>(lo);
  const std::uint64_t k = span == std::numeric_limits<std::uint64_t>::max()
                              ? static_cast<std::uint64_t>(g())
                              : uniform_index(g, span + 1);
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(lo) + k);
}

/// Exponential draw of rate 1: -log(1 - u) for one uniform01 draw u (finite: 1 - u > 0).
template <Uniform64 G>
double exponential(G& g) {
  return -std::log1p(-uniform01(g));
}

/// Standard normal draw: Marsaglia and Bray's polar method (1964). Two uniforms on
/// (-1, 1) are redrawn until they fall inside the unit disc (probability pi/4); then
/// u sqrt(-2 ln s / s), s = u^2 + v^2, is N(0, 1). The second normal of the pair (v in
/// place of u) is not kept, so a draw depends on the generator alone. Uses only
/// multiplications, one sqrt (exactly rounded by IEEE 754) and one log (the C library's).
template <Uniform64 G>
double normal(G& g) {
  for (;;) {
    const double u = 2.0 * uniform01(g) - 1.0, v = 2.0 * uniform01(g) - 1.0;
    const double s = std::fma(u, u, v * v);
    if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
  }
}

/// Normal draw with the given mean and standard deviation: mean + stddev normal(g).
template <Uniform64 G>
double normal(G& g, double mean, double stddev) {
  return std::fma(stddev, normal(g), mean);
}

/// Shuffles [first, last) uniformly: Fisher-Yates (Durstenfeld's in-place form), the
/// element at i swapped with one at uniform_index(i + 1), for i from the last down to 1.
template <std::random_access_iterator It, Uniform64 G>
void shuffle(It first, It last, G& g) {
  using Diff = std::iter_difference_t<It>;
  for (Diff i = (last - first) - 1; i > 0; --i) {
    const auto j = static_cast<Diff>(uniform_index(g, static_cast<std::uint64_t>(i) + 1));
    std::iter_swap(first + i, first + j);
  }
}

/// The engine's complete state as text (the standard's stream format), for checkpoints.
inline std::string rng_to_string(const Rng& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

/// Restores what rng_to_string wrote; throws InputError naming `where` otherwise.
inline Rng rng_from_string(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  Rng r;
  in >> r;
  if (in.fail()) throw InputError(where, "not a random-engine state");
  return r;
}

}  // namespace mice
