// Statistics of a few numbers, one per seed: mean, the two standard deviations,
// Student-t intervals and Welch's two-sample t-test (Welch 1947, "The generalization of
// 'Student's' problem when several different population variances are involved",
// eqs. for t and the Satterthwaite degrees of freedom), distributions from Boost.Math;
// and the distribution-free companions for few seeds: the exact permutation test of the
// difference in means (Fisher 1935, section 21), the exact Mann-Whitney test (Mann and
// Whitney 1947), the percentile bootstrap interval (Efron and Tibshirani 1993, ch. 13)
// and Holm's step-down correction (Holm 1979).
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

/// The largest number of splits the exact tests enumerate: C(n_a + n_b, n_a) <= 2e6
/// (10 seeds against 10 is 184,756).
inline constexpr double kMaxSplits = 2e6;

/// Exact two-sided permutation p-value of mean(b) - mean(a): the share of the
/// C(n_a + n_b, n_a) ways to split the pooled values into groups of n_a and n_b whose
/// |difference of means| is at least the observed one (ties within 1e-12 relative
/// count). With 5 seeds against 5 the smallest possible p is 2 / 252. Throws
/// InputError on an empty sample, a non-finite value or more than kMaxSplits splits.
double permutation_p(const std::vector<double>& a, const std::vector<double>& b);

/// Exact two-sided Mann-Whitney p-value: U of b (the number of pairs (x in a, y in b)
/// with y > x, ties 1/2) against its exact distribution over every split of the pooled
/// ranks (midranks for ties); p = the share of splits with |U - n_a n_b / 2| at least
/// the observed. The same limits as permutation_p.
double mann_whitney_p(const std::vector<double>& a, const std::vector<double>& b);

/// Percentile bootstrap interval of mean(b) - mean(a): `resamples` resamples of each
/// group with replacement (its own size), from a fixed `seed`, the (1 - confidence) / 2
/// and (1 + confidence) / 2 quantiles of the differences. Throws InputError on an empty
/// sample, a non-finite value, confidence outside (0, 1) or resamples < 100.
Interval bootstrap_interval(const std::vector<double>& a, const std::vector<double>& b,
                            double confidence = 0.95, int resamples = 10000,
                            unsigned long long seed = 1);

/// Holm's step-down adjusted p-values of a family of m tests, in the input's order:
/// with p sorted ascending, adj_(i) = max_{j <= i} min(1, (m - j + 1) p_(j)). Rejecting
/// where adj <= alpha controls the family-wise error at alpha. Throws InputError on a
/// p outside [0, 1].
std::vector<double> holm(const std::vector<double>& p);

}  // namespace mice::stats
