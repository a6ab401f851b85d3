// lib/stats: means, standard deviations, Student-t intervals and Welch's test against
// values worked out by hand and against the t distribution's density integrated
// numerically (independent of Boost's cdf).
// Source: lib/stats/stats.cpp.
#include <catch2/catch.hpp>
#include <cmath>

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
