// lib/stats: means, standard deviations, Student-t intervals and Welch's test against
// values worked out by hand and against the t distribution's density integrated
// numerically (independent of Boost's cdf); the exact permutation and Mann-Whitney
// tests against a brute force over all subsets, the bootstrap, Holm by hand.
// Source: lib/stats/stats.cpp.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "lib/error.hpp"
#include "lib/stats/stats.hpp"

using namespace mice;
using namespace mice::stats;

namespace {

// P(|T_df| >= t) by Simpson's rule on the Student-t density over [|t|, |t| + 400], twice.
double two_sided_p(double t, double df) {
  const double c = std::exp(std::lgamma((df + 1) / 2) - std::lgamma(df / 2)) /
                   std::sqrt(df * 3.14159265358979323846);
  const auto f = [&](double x) { return c * std::pow(1 + x * x / df, -(df + 1) / 2); };
  const int n = 400000;
  const double a = std::abs(t), h = 400.0 / n;
  double s = f(a) + f(a + 400.0);
  for (int k = 1; k < n; ++k) s += (k % 2 ? 4 : 2) * f(a + k * h);
  return 2 * s * h / 3;
}

}  // namespace

TEST_CASE("stats: mean, population and sample standard deviation by hand") {
  const std::vector<double> x{2, 4, 4, 4, 5, 5, 7, 9};
  CHECK(mean(x) == 5);
  CHECK(population_sd(x) == 2);  // sum of squares 32, / 8
  CHECK(sample_sd(x) == Approx(std::sqrt(32.0 / 7)).epsilon(1e-15));
  CHECK(population_sd({3}) == 0);
  CHECK_THROWS_AS(sample_sd({3}), InputError);
  CHECK_THROWS_AS(mean({}), InputError);
}

TEST_CASE("stats: Student-t interval of a mean") {
  // n = 4, mean 2.5, s = sqrt(5/3); t_{3, 0.975} = 3.182446305284263.
  const Interval i = t_interval({1, 2, 3, 4}, 0.95);
  const double half = 3.182446305284263 * std::sqrt(5.0 / 3) / 2;
  CHECK(i.estimate == 2.5);
  CHECK(i.low == Approx(2.5 - half).epsilon(1e-12));
  CHECK(i.high == Approx(2.5 + half).epsilon(1e-12));
  CHECK_THROWS_AS(t_interval({1}, 0.95), InputError);
  CHECK_THROWS_AS(t_interval({1, 2}, 1.0), InputError);
}

TEST_CASE("stats: Welch's test against the formulas by hand and a numerical p") {
  // a = 1..5 (s^2 = 2.5), b = 2, 4, .., 10 (s^2 = 10): se^2 = 0.5 + 2 = 2.5, t = 3 / sqrt(2.5),
  // df = 2.5^2 / (0.5^2 / 4 + 2^2 / 4) = 6.25 / 1.0625.
  const WelchResult r = welch_test({1, 2, 3, 4, 5}, {2, 4, 6, 8, 10});
  CHECK(r.difference == 3);
  CHECK(r.standard_error == Approx(std::sqrt(2.5)).epsilon(1e-15));
  CHECK(r.t == Approx(3 / std::sqrt(2.5)).epsilon(1e-15));
  CHECK(r.df == Approx(6.25 / 1.0625).epsilon(1e-14));
  CHECK(r.p_value == Approx(two_sided_p(r.t, r.df)).epsilon(1e-8));
  CHECK(r.p_value > 0.10);
  CHECK(r.p_value < 0.11);
  // The interval holds the difference and excludes no value a 0.107 p-value allows: 0 is
  // inside the 95% interval, outside the 80% one.
  CHECK(r.interval.low < 0);
  CHECK(r.interval.high > 6);
  const WelchResult r80 = welch_test({1, 2, 3, 4, 5}, {2, 4, 6, 8, 10}, 0.8);
  CHECK(r80.interval.low > 0);
  // Equal sizes and variances: df = 2n - 2, the pooled Student test.
  const WelchResult e = welch_test({0, 1, 2}, {1, 2, 3});
  CHECK(e.df == Approx(4).epsilon(1e-14));
  CHECK(e.t == Approx(1 / std::sqrt(2.0 / 3)).epsilon(1e-14));
  // Sign: b below a gives a negative difference and t; p is symmetric.
  const WelchResult n = welch_test({2, 4, 6, 8, 10}, {1, 2, 3, 4, 5});
  CHECK(n.t == Approx(-r.t));
  CHECK(n.p_value == Approx(r.p_value));
  // Constant samples: the difference is exact.
  CHECK(welch_test({1, 1}, {1, 1}).p_value == 1);
  CHECK(welch_test({1, 1}, {2, 2}).p_value == 0);
  CHECK_THROWS_AS(welch_test({1}, {1, 2}), InputError);
  CHECK_THROWS_AS(welch_test({1, NAN}, {1, 2}), InputError);
}

namespace {

// Brute force over all 2^n subsets (independent of the library's enumeration): the share
// of subsets of size n_a whose statistic(a', b') is >= the observed one.
template <typename Stat>
double brute_force_p(const std::vector<double>& a, const std::vector<double>& b, Stat stat) {
  std::vector<double> pooled = a;
  pooled.insert(pooled.end(), b.begin(), b.end());
  const std::size_t n = pooled.size();
  const double t0 = stat(a, b);
  double hits = 0, total = 0;
  for (unsigned mask = 0; mask < (1u << n); ++mask) {
    if (static_cast<std::size_t>(__builtin_popcount(mask)) != a.size()) continue;
    std::vector<double> x, y;
    for (std::size_t i = 0; i < n; ++i) (mask >> i & 1u ? x : y).push_back(pooled[i]);
    total += 1;
    if (stat(x, y) >= t0 - 1e-12 * std::max(1.0, std::abs(t0))) hits += 1;
  }
  return hits / total;
}

double abs_mean_difference(const std::vector<double>& x, const std::vector<double>& y) {
  return std::abs(mean(y) - mean(x));
}

// |U - n_a n_b / 2| with U counted pair by pair (ties 1/2), not from ranks.
double abs_u(const std::vector<double>& x, const std::vector<double>& y) {
  double u = 0;
  for (double xi : x)
    for (double yj : y) u += yj > xi ? 1.0 : yj == xi ? 0.5 : 0.0;
  return std::abs(u - static_cast<double>(x.size() * y.size()) / 2.0);
}

}  // namespace

TEST_CASE("exact permutation and Mann-Whitney p-values against brute force and closed forms",
          "[stats]") {
  // Fully separated, 5 against 5: only the observed split and its mirror are as extreme.
  const std::vector<double> lo = {1, 2, 3, 4, 5}, hi = {6, 7, 8, 9, 10};
  CHECK(permutation_p(lo, hi) == Approx(2.0 / 252.0).epsilon(1e-14));
  CHECK(mann_whitney_p(lo, hi) == Approx(2.0 / 252.0).epsilon(1e-14));
  // 4 against 5 (the smallest exact p is 2 / 126 = 0.0159) and identical groups (p = 1).
  CHECK(mann_whitney_p({1, 2, 3, 4}, {6, 7, 8, 9, 10}) == Approx(2.0 / 126.0).epsilon(1e-14));
  CHECK(permutation_p({3, 3}, {3, 3, 3}) == 1.0);
  // Random groups with ties: the library's enumeration equals the brute force.
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> value(0, 6);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<double> a(2 + trial % 4), b(3 + trial % 3);
    for (double& v : a) v = value(rng) * 0.5;
    for (double& v : b) v = value(rng) * 0.5 + (trial % 2);
    INFO("trial " << trial);
    CHECK(permutation_p(a, b) == Approx(brute_force_p(a, b, abs_mean_difference)).epsilon(1e-14));
    CHECK(mann_whitney_p(a, b) == Approx(brute_force_p(a, b, abs_u)).epsilon(1e-14));
  }
  CHECK_THROWS_WITH(permutation_p({}, {1}), Catch::Contains("at least 1 value"));
  CHECK_THROWS_WITH(mann_whitney_p({1, NAN}, {1}), Catch::Contains("non-finite"));
}

TEST_CASE("bootstrap interval: deterministic, degenerate for constants, around the estimate",
          "[stats]") {
  const std::vector<double> a = {1.0, 2.0, 4.0, 3.5, 2.2}, b = {5.0, 6.5, 4.0, 7.0};
  const Interval i1 = bootstrap_interval(a, b, 0.95, 4000, 9),
                 i2 = bootstrap_interval(a, b, 0.95, 4000, 9);
  CHECK(i1.low == i2.low);
  CHECK(i1.high == i2.high);
  CHECK(i1.estimate == Approx(mean(b) - mean(a)));
  CHECK(i1.low < i1.estimate);
  CHECK(i1.estimate < i1.high);
  // Every resampled difference lies between the extreme possible ones.
  CHECK(i1.low >= 4.0 - 4.0);
  CHECK(i1.high <= 7.0 - 1.0);
  const Interval c = bootstrap_interval({2, 2, 2}, {5, 5}, 0.9, 200, 1);
  CHECK(c.low == 3.0);
  CHECK(c.high == 3.0);
  CHECK_THROWS_WITH(bootstrap_interval(a, b, 1.0), Catch::Contains("(0, 1)"));
}

TEST_CASE("Holm's adjusted p-values, worked by hand", "[stats]") {
  // Sorted: 0.005 x 4 = 0.02, 0.01 x 3 = 0.03, 0.03 x 2 = 0.06, 0.04 x 1 -> max 0.06.
  const std::vector<double> adj = holm({0.01, 0.04, 0.03, 0.005});
  CHECK(adj[0] == Approx(0.03));
  CHECK(adj[1] == Approx(0.06));
  CHECK(adj[2] == Approx(0.06));
  CHECK(adj[3] == Approx(0.02));
  CHECK(holm({0.6, 0.9})[0] == 1.0);  // capped at 1
  CHECK(holm({}).empty());
  CHECK_THROWS_WITH(holm({1.5}), Catch::Contains("[0, 1]"));
}
