// Fast sampling for tabular learners: a small counter-based RNG and alias tables for
// the rows of the transition matrix, so one transition costs a few nanoseconds.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "finite_cmdp/model.hpp"
#include "lib/rng.hpp"

namespace mice::cmdp {

/// SplitMix64 (Steele, Lea and Flood, 2014): 64-bit state advanced by a constant, output
/// mixed by two multiply-xorshift rounds. One add and two multiplies per draw; passes
/// BigCrush. Used in the inner loops of the tabular learners; seed it with derive_seed.
/// Satisfies UniformRandomBitGenerator and lib/rng.hpp's Uniform64.
class FastRng {
 public:
  using result_type = std::uint64_t;
  explicit FastRng(std::uint64_t seed = 0) : state_(seed) {}

  /// The next 64 uniform bits.
  std::uint64_t next() { return splitmix64_mix(state_ += kSplitMixIncrement); }
  std::uint64_t operator()() { return next(); }
  static constexpr std::uint64_t min() { return 0; }
  static constexpr std::uint64_t max() { return std::numeric_limits<std::uint64_t>::max(); }

  /// Uniform double in [0, 1) from the top 53 bits.
  double uniform() { return uniform01(*this); }

 private:
  std::uint64_t state_;
};

/// Maps 32 uniform bits to an index in [0, n) without division (multiply-shift).
inline std::uint32_t scale32(std::uint32_t u, std::uint32_t n) {
  return static_cast<std::uint32_t>((static_cast<std::uint64_t>(u) * n) >> 32);
}

/// Alias tables (Walker; Vose's construction) for every row of a row-stochastic sparse
/// matrix. sample(row, u) uses one 32-bit uniform u: its product with the row length gives
/// the bucket (high word) and a uniform fraction (low word) that picks the bucket's
/// primary or alias entry, so probabilities are exact up to 2^-32. Immutable.
class AliasRows {
 public:
  /// Builds the tables from the CSR rows of P (each row summing to 1, no empty rows).
  explicit AliasRows(const SpMat& P);
  /// Builds one table for a dense distribution (e.g. rho).
  explicit AliasRows(const Vec& distribution);

  /// Draws a column of row `row` with its probability, from 32 uniform bits.
  std::uint32_t sample(Index row, std::uint32_t u) const {
    return sample_at(start_[row], static_cast<std::uint32_t>(start_[row + 1] - start_[row]), u);
  }

  /// The same draw for a row given by its first bucket and length (lets a caller keep
  /// both next to its own per-row data, saving a cache miss).
  std::uint32_t sample_at(std::int64_t begin, std::uint32_t len, std::uint32_t u) const {
    const std::uint64_t prod = static_cast<std::uint64_t>(u) * len;
    const Bucket& b = buckets_[begin + static_cast<std::int64_t>(prod >> 32)];
    return static_cast<std::uint32_t>(prod) < b.threshold ? b.primary : b.alias;
  }

  /// First bucket of `row`.
  std::int64_t row_begin(Index row) const { return start_[row]; }
  /// Number of buckets of `row`.
  std::uint32_t row_length(Index row) const {
    return static_cast<std::uint32_t>(start_[row + 1] - start_[row]);
  }
  /// Total number of buckets.
  std::int64_t buckets() const { return start_.back(); }

  /// The probability that sample(row, .) returns `column` (from the tables, for tests).
  double probability(Index row, Index column) const;

 private:
  struct Bucket {
    std::uint32_t primary = 0, alias = 0;
    std::uint32_t threshold = 0;  // primary when the low word is below it
  };
  void build_row(const std::vector<std::uint32_t>& columns, const std::vector<double>& p);

  std::vector<std::int64_t> start_;
  std::vector<Bucket> buckets_;
};

}  // namespace mice::cmdp
