#include "lib/stats/stats.hpp"

#include <cmath>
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

}  // namespace mice::stats
