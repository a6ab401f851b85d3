#include "lib/stats/stats.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <random>
#include <string>

#include <boost/math/distributions/students_t.hpp>

#include "lib/error.hpp"

namespace mice::stats {

namespace {

// Sum of squared deviations from the mean.
double squares(const std::vector<double>& x) {
  const double m = mean(x);
  double s = 0;
  for (const double v : x) s += (v - m) * (v - m);
  return s;
}

void require_sample(const std::vector<double>& x, const char* what) {
  if (x.size() < 2)
    throw InputError(what, "needs at least 2 values (seeds), got " + std::to_string(x.size()));
  for (const double v : x)
    if (!std::isfinite(v)) throw InputError(what, "holds a non-finite value");
}

void require_confidence(double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) throw InputError("confidence", "must be in (0, 1)");
}

// The two-sided quantile t_{df, (1 + confidence) / 2}.
double t_quantile(double df, double confidence) {
  const boost::math::students_t dist(df);
  return boost::math::quantile(boost::math::complement(dist, (1.0 - confidence) / 2.0));
}

}  // namespace

double mean(const std::vector<double>& x) {
  if (x.empty()) throw InputError("sample", "is empty");
  double s = 0;
  for (const double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double population_sd(const std::vector<double>& x) {
  return std::sqrt(squares(x) / static_cast<double>(x.size()));
}

double sample_sd(const std::vector<double>& x) {
  require_sample(x, "sample");
  return std::sqrt(squares(x) / static_cast<double>(x.size() - 1));
}

Interval t_interval(const std::vector<double>& x, double confidence) {
  require_sample(x, "sample");
  require_confidence(confidence);
  const double n = static_cast<double>(x.size());
  const double half = t_quantile(n - 1, confidence) * sample_sd(x) / std::sqrt(n);
  const double m = mean(x);
  return {m, m - half, m + half};
}

WelchResult welch_test(const std::vector<double>& a, const std::vector<double>& b,
                       double confidence) {
  require_sample(a, "first sample");
  require_sample(b, "second sample");
  require_confidence(confidence);
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  // Variances of the two means, s^2 / n.
  const double va = squares(a) / (na - 1) / na, vb = squares(b) / (nb - 1) / nb;
  WelchResult r;
  r.difference = mean(b) - mean(a);
  r.standard_error = std::sqrt(va + vb);
  if (r.standard_error == 0) {
    // Both samples constant: the difference is known exactly.
    r.df = na + nb - 2;
    r.t = 0;
    r.p_value = r.difference == 0 ? 1.0 : 0.0;
    r.interval = {r.difference, r.difference, r.difference};
    return r;
  }
  r.t = r.difference / r.standard_error;
  // Welch-Satterthwaite: (va + vb)^2 / (va^2 / (na - 1) + vb^2 / (nb - 1)).
  r.df = (va + vb) * (va + vb) / (va * va / (na - 1) + vb * vb / (nb - 1));
  const boost::math::students_t dist(r.df);
  r.p_value = 2.0 * boost::math::cdf(boost::math::complement(dist, std::abs(r.t)));
  const double half = t_quantile(r.df, confidence) * r.standard_error;
  r.interval = {r.difference, r.difference - half, r.difference + half};
  return r;
}

namespace {

void require_values(const std::vector<double>& x, const char* what) {
  if (x.empty()) throw InputError(what, "needs at least 1 value");
  for (const double v : x)
    if (!std::isfinite(v)) throw InputError(what, "holds a non-finite value");
}

// Calls f(chosen) for every subset of n_a of the n pooled indices (chosen[i] = 1 when
// index i is in the first group), after checking the count against kMaxSplits.
void for_each_split(std::size_t n_a, std::size_t n,
                    const std::function<void(const std::vector<char>&)>& f) {
  double splits = 1.0;
  for (std::size_t k = 1; k <= n_a; ++k) splits = splits * static_cast<double>(n - n_a + k) / k;
  if (splits > kMaxSplits)
    throw InputError("exact test",
                     "has " + std::to_string(splits) + " splits, more than the limit");
  std::vector<char> chosen(n, 0);
  std::fill(chosen.begin(), chosen.begin() + static_cast<std::ptrdiff_t>(n_a), 1);
  // prev_permutation over a sorted-descending 1...10...0 mask walks every subset once.
  do f(chosen);
  while (std::prev_permutation(chosen.begin(), chosen.end()));
}

// The share of splits whose statistic is at least the observed one (within rounding).
double exact_p(const std::vector<double>& pooled, std::size_t n_a,
               const std::function<double(const std::vector<char>&)>& statistic) {
  std::vector<char> observed(pooled.size(), 0);
  std::fill(observed.begin(), observed.begin() + static_cast<std::ptrdiff_t>(n_a), 1);
  const double t0 = statistic(observed);
  const double slack = 1e-12 * std::max(1.0, std::abs(t0));
  double hits = 0.0, total = 0.0;
  for_each_split(n_a, pooled.size(), [&](const std::vector<char>& chosen) {
    total += 1.0;
    if (statistic(chosen) >= t0 - slack) hits += 1.0;
  });
  return hits / total;
}

}  // namespace

double permutation_p(const std::vector<double>& a, const std::vector<double>& b) {
  require_values(a, "permutation test, first group");
  require_values(b, "permutation test, second group");
  std::vector<double> pooled = a;
  pooled.insert(pooled.end(), b.begin(), b.end());
  const double total = std::accumulate(pooled.begin(), pooled.end(), 0.0);
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  return exact_p(pooled, a.size(), [&](const std::vector<char>& chosen) {
    double sa = 0.0;
    for (std::size_t i = 0; i < pooled.size(); ++i)
      if (chosen[i]) sa += pooled[i];
    return std::abs((total - sa) / nb - sa / na);
  });
}

double mann_whitney_p(const std::vector<double>& a, const std::vector<double>& b) {
  require_values(a, "Mann-Whitney test, first group");
  require_values(b, "Mann-Whitney test, second group");
  std::vector<double> pooled = a;
  pooled.insert(pooled.end(), b.begin(), b.end());
  const std::size_t n = pooled.size();
  // Midranks (1-based) of the pooled values.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t i, std::size_t j) { return pooled[i] < pooled[j]; });
  std::vector<double> rank(n);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j + 1 < n && pooled[order[j + 1]] == pooled[order[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) rank[order[k]] = 0.5 * static_cast<double>(i + j) + 1.0;
    i = j + 1;
  }
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  const double total = std::accumulate(rank.begin(), rank.end(), 0.0);
  // U of the second group = R_b - n_b (n_b + 1) / 2; its mean is n_a n_b / 2.
  return exact_p(rank, a.size(), [&](const std::vector<char>& chosen) {
    double ra = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      if (chosen[i]) ra += rank[i];
    const double u = (total - ra) - nb * (nb + 1.0) / 2.0;
    return std::abs(u - na * nb / 2.0);
  });
}

Interval bootstrap_interval(const std::vector<double>& a, const std::vector<double>& b,
                            double confidence, int resamples, unsigned long long seed) {
  require_values(a, "bootstrap, first group");
  require_values(b, "bootstrap, second group");
  require_confidence(confidence);
  if (resamples < 100) throw InputError("bootstrap", "needs at least 100 resamples");
  std::mt19937_64 rng(seed);
  const auto resampled_mean = [&](const std::vector<double>& x) {
    std::uniform_int_distribution<std::size_t> pick(0, x.size() - 1);
    double s = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) s += x[pick(rng)];
    return s / static_cast<double>(x.size());
  };
  std::vector<double> diffs(static_cast<std::size_t>(resamples));
  for (double& d : diffs) {
    const double ma = resampled_mean(a);
    d = resampled_mean(b) - ma;
  }
  std::sort(diffs.begin(), diffs.end());
  // The empirical quantile at q: the value at index floor(q (R - 1)), interpolated.
  const auto quantile = [&](double q) {
    const double at = q * static_cast<double>(diffs.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(at));
    const std::size_t hi = std::min(lo + 1, diffs.size() - 1);
    return diffs[lo] + (at - static_cast<double>(lo)) * (diffs[hi] - diffs[lo]);
  };
  Interval out;
  out.estimate = mean(b) - mean(a);
  out.low = quantile((1.0 - confidence) / 2.0);
  out.high = quantile((1.0 + confidence) / 2.0);
  return out;
}

std::vector<double> holm(const std::vector<double>& p) {
  for (const double v : p)
    if (!(v >= 0.0 && v <= 1.0)) throw InputError("holm", "p-values must be in [0, 1]");
  const std::size_t m = p.size();
  std::vector<std::size_t> order(m);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t i, std::size_t j) { return p[i] < p[j]; });
  std::vector<double> adj(m);
  double running = 0.0;
  for (std::size_t k = 0; k < m; ++k) {
    running = std::max(running, std::min(1.0, static_cast<double>(m - k) * p[order[k]]));
    adj[order[k]] = running;
  }
  return adj;
}

}  // namespace mice::stats
