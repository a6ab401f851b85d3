#include "deep/nets/normalizer.hpp"

#include <cmath>

#include "lib/error.hpp"
#include "lib/nn/json_vec.hpp"

namespace mice::deep {

namespace {

// Rejects a clip or floor that is not positive and finite.
void validate(const NormalizerParams& p, const std::string& where) {
  if (!(p.clip > 0.0) || !std::isfinite(p.clip)) {
    throw InputError(nn::field_name(where, "clip"), "must be > 0");
  }
  if (!(p.std_floor > 0.0) || !std::isfinite(p.std_floor)) {
    throw InputError(nn::field_name(where, "std_floor"), "must be > 0");
  }
}

}  // namespace

RunningNormalizer::RunningNormalizer(Index dim, const NormalizerParams& params)
    : params_(params),
      mean_(Vec::Zero(dim)),
      m2_(Vec::Zero(dim)),
      std_(Vec::Ones(dim)),
      inv_std_(Vec::Ones(dim)),
      batch_mean_(Vec::Zero(dim)),
      batch_m2_(Vec::Zero(dim)) {
  if (dim < 1) throw InputError("normalizer", "dimension must be >= 1");
  validate(params, "normalizer");
}

Vec RunningNormalizer::variance() const {
  if (count_ <= 1) return Vec::Ones(dim());
  return m2_ / static_cast<double>(count_ - 1);
}

void RunningNormalizer::refresh_std() {
  if (count_ <= 1) {
    std_.setOnes();
  } else {
    std_ = (m2_ / static_cast<double>(count_ - 1)).cwiseSqrt().cwiseMax(params_.std_floor);
  }
  inv_std_ = std_.cwiseInverse();
}

void RunningNormalizer::merge_moments(Index n_b, const Vec& mean_b, const Vec& m2_b) {
  if (n_b == 0) return;
  const Index n = count_ + n_b;
  const double fa = static_cast<double>(count_), fb = static_cast<double>(n_b);
  const double fn = static_cast<double>(n);

  // Chan et al.: shift the mean by d n_b / n, add both M2s and d^2 n_a n_b / n.
  m2_.array() += m2_b.array() + (mean_b - mean_).array().square() * (fa * fb / fn);
  mean_ += (mean_b - mean_) * (fb / fn);
  count_ = n;
  refresh_std();
}

void RunningNormalizer::update(const nn::ConstBatchRef& batch) {
  if (batch.cols() != dim()) {
    throw InputError("normalizer update", "batch has " + std::to_string(batch.cols()) +
                                              " columns, expected " + std::to_string(dim()));
  }
  if (batch.rows() == 0) return;

  // The batch's own mean and sum of squared deviations (two passes), then merge.
  batch_mean_ = batch.colwise().mean().transpose();
  batch_m2_ = (batch.rowwise() - batch_mean_.transpose()).colwise().squaredNorm().transpose();
  merge_moments(batch.rows(), batch_mean_, batch_m2_);
}

void RunningNormalizer::merge(const RunningNormalizer& other) {
  if (other.dim() != dim()) throw InputError("normalizer merge", "dimensions differ");
  merge_moments(other.count_, other.mean_, other.m2_);
}

void RunningNormalizer::normalize(const nn::ConstBatchRef& in, nn::BatchRef out) const {
  if (in.cols() != dim() || out.rows() != in.rows() || out.cols() != in.cols()) {
    throw InputError("normalize", "input and output must be batch x " + std::to_string(dim()));
  }
  if (count_ <= 1) {
    out = in;
    return;
  }
  out = ((in.rowwise() - mean_.transpose()) * inv_std_.asDiagonal())
            .cwiseMax(-params_.clip)
            .cwiseMin(params_.clip);
}

Json RunningNormalizer::to_json() const {
  Json j;
  j["kind"] = "running_normalizer";
  j["clip"] = params_.clip;
  j["std_floor"] = params_.std_floor;
  j["count"] = count_;
  j["mean"] = nn::vec_to_json(mean_);
  j["sum_squares"] = nn::vec_to_json(m2_);
  return j;
}

RunningNormalizer RunningNormalizer::from_json(const Json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected a JSON object");
  if (json_get<std::string>(j, "kind", where) != "running_normalizer") {
    throw InputError(nn::field_name(where, "kind"), "expected \"running_normalizer\"");
  }
  NormalizerParams p;
  p.clip = nn::json_to_double(j, "clip", where);
  p.std_floor = nn::json_to_double(j, "std_floor", where);
  validate(p, where);
  const Vec mean = nn::json_to_vec(j, "mean", where);
  if (mean.size() < 1) throw InputError(nn::field_name(where, "mean"), "must not be empty");
  RunningNormalizer n(mean.size(), p);
  n.count_ = nn::json_to_index(j, "count", where, 0);
  n.mean_ = mean;
  n.m2_ = nn::json_to_vec(j, "sum_squares", where, mean.size());
  if ((n.m2_.array() < 0.0).any()) {
    throw InputError(nn::field_name(where, "sum_squares"), "must be >= 0");
  }
  n.refresh_std();
  return n;
}

}  // namespace mice::deep
