#include "finite_cmdp/learning/sampler.hpp"

#include <cmath>

#include "lib/error.hpp"

namespace mice::cmdp {

AliasRows::AliasRows(const SpMat& P) {
  if (P.cols() > std::numeric_limits<std::uint32_t>::max())
    throw InputError("sampler", "more than 2^32 states");
  start_.reserve(P.rows() + 1);
  buckets_.reserve(P.nonZeros());
  start_.push_back(0);
  std::vector<std::uint32_t> columns;
  std::vector<double> p;
  for (Index row = 0; row < P.rows(); ++row) {
    columns.clear();
    p.clear();
    for (SpMat::InnerIterator it(P, row); it; ++it) {
      if (it.value() <= 0.0) continue;
      columns.push_back(static_cast<std::uint32_t>(it.col()));
      p.push_back(it.value());
    }
    if (columns.empty())
      throw InputError("sampler", "row " + std::to_string(row) + " of P is empty");
    build_row(columns, p);
  }
}

AliasRows::AliasRows(const Vec& distribution) {
  start_.push_back(0);
  std::vector<std::uint32_t> columns;
  std::vector<double> p;
  for (Index i = 0; i < distribution.size(); ++i) {
    if (distribution[i] <= 0.0) continue;
    columns.push_back(static_cast<std::uint32_t>(i));
    p.push_back(distribution[i]);
  }
  if (columns.empty()) throw InputError("sampler", "distribution has no positive entry");
  build_row(columns, p);
}

void AliasRows::build_row(const std::vector<std::uint32_t>& columns, const std::vector<double>& p) {
  // Scale to mean 1 and split into under- and over-full buckets (Vose).
  const std::size_t n = columns.size();
  double total = 0.0;
  for (double v : p) total += v;
  std::vector<double> scaled(n);
  std::vector<std::size_t> small, large;
  for (std::size_t i = 0; i < n; ++i) {
    scaled[i] = p[i] * double(n) / total;
    (scaled[i] < 1.0 ? small : large).push_back(i);
  }

  // Pair each under-full bucket with an over-full donor.
  std::vector<Bucket> row(n);
  std::vector<double> keep(n, 1.0);
  while (!small.empty() && !large.empty()) {
    const std::size_t s = small.back(), l = large.back();
    small.pop_back();
    keep[s] = scaled[s];
    row[s].alias = columns[l];
    scaled[l] -= 1.0 - scaled[s];
    if (scaled[l] < 1.0) {
      large.pop_back();
      small.push_back(l);
    }
  }

  // Thresholds in units of 2^-32; full buckets alias to themselves.
  for (std::size_t i = 0; i < n; ++i) {
    row[i].primary = columns[i];
    if (keep[i] >= 1.0) {
      row[i].alias = columns[i];
      row[i].threshold = std::numeric_limits<std::uint32_t>::max();
    } else {
      row[i].threshold = static_cast<std::uint32_t>(std::ldexp(keep[i], 32));
    }
  }
  buckets_.insert(buckets_.end(), row.begin(), row.end());
  start_.push_back(static_cast<std::int64_t>(buckets_.size()));
}

double AliasRows::probability(Index row, Index column) const {
  const std::int64_t begin = start_[row], end = start_[row + 1];
  const double len = double(end - begin);
  double p = 0.0;
  for (std::int64_t k = begin; k < end; ++k) {
    const Bucket& b = buckets_[k];
    const double keep = b.primary == b.alias ? 1.0 : std::ldexp(double(b.threshold), -32);
    if (b.primary == column) p += keep / len;
    if (b.alias == column && b.primary != b.alias) p += (1.0 - keep) / len;
  }
  return p;
}

}  // namespace mice::cmdp
