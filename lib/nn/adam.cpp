#include "lib/nn/adam.hpp"

#include <cmath>

#include "lib/error.hpp"
#include "lib/nn/json_vec.hpp"

namespace mice::nn {

namespace {

// Rejects settings under which Adam's update is undefined.
void validate(const AdamParams& p, const std::string& where) {
  if (!(p.lr >= 0.0) || !std::isfinite(p.lr))
    throw InputError(field_name(where, "lr"), "must be >= 0");
  if (!(p.beta1 >= 0.0 && p.beta1 < 1.0)) {
    throw InputError(field_name(where, "beta1"), "must be in [0, 1)");
  }
  if (!(p.beta2 >= 0.0 && p.beta2 < 1.0)) {
    throw InputError(field_name(where, "beta2"), "must be in [0, 1)");
  }
  if (!(p.eps > 0.0) || !std::isfinite(p.eps))
    throw InputError(field_name(where, "eps"), "must be > 0");
}

}  // namespace

Adam::Adam(Index num_params, const AdamParams& params)
    : params_(params), m_(Vec::Zero(num_params)), v_(Vec::Zero(num_params)) {
  validate(params, "adam");
}

void Adam::set_lr(double lr) {
  AdamParams p = params_;
  p.lr = lr;
  validate(p, "adam");
  params_ = p;
}

void Adam::step(VecRef theta, const ConstVecRef& grad) {
  if (theta.size() != m_.size() || grad.size() != m_.size()) {
    throw InputError("adam", "parameter or gradient length differs from the optimizer's");
  }
  ++t_;

  // Moments, then the bias-corrected step.
  m_ = params_.beta1 * m_ + (1.0 - params_.beta1) * grad;
  v_ = params_.beta2 * v_ + (1.0 - params_.beta2) * grad.cwiseAbs2();
  const double correction1 = 1.0 - std::pow(params_.beta1, static_cast<double>(t_));
  const double correction2 = 1.0 - std::pow(params_.beta2, static_cast<double>(t_));
  const double step_size = params_.lr / correction1;
  const double sqrt_c2 = std::sqrt(correction2);
  theta.array() -= step_size * m_.array() / (v_.array().sqrt() / sqrt_c2 + params_.eps);
}

Json Adam::to_json() const {
  Json j;
  j["lr"] = params_.lr;
  j["beta1"] = params_.beta1;
  j["beta2"] = params_.beta2;
  j["eps"] = params_.eps;
  j["steps"] = t_;
  j["m"] = vec_to_json(m_);
  j["v"] = vec_to_json(v_);
  return j;
}

Adam Adam::from_json(const Json& j, const std::string& where) {
  AdamParams p;
  p.lr = json_to_double(j, "lr", where);
  p.beta1 = json_to_double(j, "beta1", where);
  p.beta2 = json_to_double(j, "beta2", where);
  p.eps = json_to_double(j, "eps", where);
  validate(p, where);
  Adam adam;
  adam.params_ = p;
  adam.t_ = json_to_index(j, "steps", where, 0);
  adam.m_ = json_to_vec(j, "m", where);
  adam.v_ = json_to_vec(j, "v", where, adam.m_.size());
  if ((adam.v_.array() < 0.0).any()) throw InputError(field_name(where, "v"), "must be >= 0");
  return adam;
}

double clip_grad_norm(VecRef grad, double max_norm) {
  if (!(max_norm > 0.0)) throw InputError("max_grad_norm", "must be > 0");
  const double norm = grad.norm();
  const double scale = max_norm / (norm + 1e-6);
  if (scale < 1.0) grad *= scale;
  return norm;
}

}  // namespace mice::nn
