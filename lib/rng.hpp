// Random numbers: one engine type, seeded explicitly everywhere.
#pragma once

#include <cstdint>
#include <random>
#include <sstream>
#include <string>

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
