// Statistics of a few numbers, one per seed: mean, the two standard deviations,
// Student-t intervals and Welch's two-sample t-test (Welch 1947, "The generalization of
// 'Student's' problem when several different population variances are involved",
// eqs. for t and the Satterthwaite degrees of freedom), distributions from Boost.Math.
#pragma once

#include <vector>

namespace mice::stats {

/// Arithmetic mean; throws InputError on an empty sample.
double mean(const std::vector<double>& x);

/// Population standard deviation sqrt(sum (x - mean)^2 / n) (the spread of the
/// seeds that were run, as learning-curve bands show it); 0 for one value.
double population_sd(const std::vector<double>& x);

/// Sample standard deviation sqrt(sum (x - mean)^2 / (n - 1)) (the estimate of the
/// spread of all seeds); throws InputError when n < 2.
double sample_sd(const std::vector<double>& x);

/// A two-sided interval around an estimate.
struct Interval {
  double estimate = 0, low = 0, high = 0;
};

/// mean +- t_{n-1, (1+confidence)/2} sample_sd / sqrt(n). Throws InputError when
/// n < 2 or confidence is not in (0, 1).
Interval t_interval(const std::vector<double>& x, double confidence);

/// Welch's unequal-variance t-test of the difference mean(b) - mean(a).
struct WelchResult {
  double difference = 0;      ///< mean(b) - mean(a)
  double standard_error = 0;  ///< sqrt(s_a^2 / n_a + s_b^2 / n_b)
  double t = 0;               ///< difference / standard_error (0 when both are 0)
  double df = 0;              ///< Welch-Satterthwaite degrees of freedom
  double p_value = 1;         ///< two-sided, P(|T_df| >= |t|)
  Interval interval;          ///< difference +- t_{df, (1+confidence)/2} standard_error
};

/// Welch's test of b against a (each n >= 2, finite values). With zero variance in
/// both samples the standard error is 0: p = 1 and the interval is the difference
/// itself when the means agree, p = 0 otherwise. Throws InputError on a sample of fewer
/// than 2 values, a non-finite value or confidence outside (0, 1).
WelchResult welch_test(const std::vector<double>& a, const std::vector<double>& b,
                       double confidence = 0.95);

}  // namespace mice::stats
