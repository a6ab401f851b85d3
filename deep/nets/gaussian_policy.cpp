#include "deep/nets/gaussian_policy.hpp"

#include <cmath>

#include "lib/error.hpp"
#include "lib/nn/json_vec.hpp"

namespace mice::deep {

namespace {

constexpr double kLog2Pi = 1.8378770664093454835606594728112;  // log(2 pi)

// Throws unless `m` is rows x cols.
void check_shape(const ConstBatchRef& m, Index rows, Index cols, const char* what) {
  if (m.rows() != rows || m.cols() != cols) {
    throw InputError(what, "expected " + std::to_string(rows) + " x " + std::to_string(cols) +
                               ", found " + std::to_string(m.rows()) + " x " +
                               std::to_string(m.cols()));
  }
}

}  // namespace

PolicyWorkspace::PolicyWorkspace(const nn::Mlp& net, Index max_batch, nn::Precision precision)
    : mlp_(net, max_batch, precision),
      z_(RowMat::Zero(max_batch, net.output_dim())),
      dmean_(RowMat::Zero(max_batch, net.output_dim())),
      inv_std_(Vec::Ones(net.output_dim())) {}

GaussianPolicy::GaussianPolicy(Index obs_dim, Index act_dim, const GaussianPolicyParams& params)
    : init_log_std_(params.init_log_std), init_(params.init), kl_reduction_(params.kl_reduction) {
  nn::MlpSpec spec;
  spec.input_dim = obs_dim;
  spec.hidden = params.hidden;
  spec.output_dim = act_dim;
  spec.hidden_activation = params.activation;
  spec.output_activation = nn::Activation::kIdentity;
  mlp_ = nn::Mlp(spec);
  params_ = Vec::Zero(mlp_.num_params() + act_dim);
  params_.tail(act_dim).setConstant(init_log_std_);
}

void GaussianPolicy::init(Rng& rng) {
  mlp_.init(params_.head(mlp_.num_params()), init_, rng);
  params_.tail(act_dim()).setConstant(init_log_std_);
}

void GaussianPolicy::set_inv_std(PolicyWorkspace& ws) const {
  ws.inv_std_ = (-log_std().array()).exp().matrix();
}

double GaussianPolicy::kl_scale() const {
  return kl_reduction_ == KlReduction::kMeanOverActions ? 1.0 / static_cast<double>(act_dim())
                                                        : 1.0;
}

ConstBatchRef GaussianPolicy::mean(const ConstBatchRef& obs, PolicyWorkspace& ws) const {
  mlp_.forward(mlp_params(), obs, ws.mlp_);
  return ws.mlp_.output();
}

void GaussianPolicy::sample(const ConstBatchRef& obs, Rng& rng, PolicyWorkspace& ws,
                            BatchRef actions) const {
  const Index b = obs.rows();
  check_shape(actions, b, act_dim(), "sample: actions");
  mlp_.forward(mlp_params(), obs, ws.mlp_);
  set_inv_std(ws);

  // a = mu + sigma * eps, drawn row by row.
  const auto mu = ws.mlp_.output();
  for (Index i = 0; i < b; ++i) {
    for (Index j = 0; j < act_dim(); ++j) actions(i, j) = mu(i, j) + normal(rng) / ws.inv_std_[j];
  }
}

void GaussianPolicy::sample(const ConstBatchRef& obs, std::span<Rng> rngs, PolicyWorkspace& ws,
                            BatchRef actions, VecRef log_probs) const {
  const Index b = obs.rows();
  check_shape(actions, b, act_dim(), "sample: actions");
  if (log_probs.size() != b || static_cast<Index>(rngs.size()) != b)
    throw InputError("sample", "log_probs or random engines differ from the batch in length");
  mlp_.forward(mlp_params(), obs, ws.mlp_);
  set_inv_std(ws);

  // a = mu + sigma * eps, row i drawn from its own engine.
  const auto mu = ws.mlp_.output();
  for (Index i = 0; i < b; ++i) {
    Rng& rng = rngs[static_cast<std::size_t>(i)];
    for (Index j = 0; j < act_dim(); ++j) actions(i, j) = mu(i, j) + normal(rng) / ws.inv_std_[j];
  }

  // The log-probabilities as log_prob computes them, from the means already in ws.
  log_prob_from_mean(actions, ws, log_probs);
}

void GaussianPolicy::log_prob(const ConstBatchRef& obs, const ConstBatchRef& actions,
                              PolicyWorkspace& ws, VecRef out) const {
  const Index b = obs.rows();
  check_shape(actions, b, act_dim(), "log_prob: actions");
  if (out.size() != b) throw InputError("log_prob", "output length differs from the batch");
  mlp_.forward(mlp_params(), obs, ws.mlp_);
  set_inv_std(ws);
  log_prob_from_mean(actions, ws, out);
}

void GaussianPolicy::log_prob_from_mean(const ConstBatchRef& actions, PolicyWorkspace& ws,
                                        VecRef out) const {
  // log pi = -1/2 |z|^2 - sum log sigma - A/2 log(2 pi), z = (a - mu) / sigma.
  auto z = ws.z_.topRows(actions.rows());
  z.noalias() = (actions - ws.mlp_.output()) * ws.inv_std_.asDiagonal();
  const double constant = log_std().sum() + 0.5 * static_cast<double>(act_dim()) * kLog2Pi;
  out = -0.5 * z.rowwise().squaredNorm();
  out.array() -= constant;
}

void GaussianPolicy::log_prob_backward(const ConstBatchRef& actions, const ConstVecRef& weights,
                                       PolicyWorkspace& ws, VecRef grad) const {
  const Index b = ws.mlp_.batch();
  check_shape(actions, b, act_dim(), "log_prob_backward: actions");
  if (weights.size() != b || grad.size() != num_params()) {
    throw InputError("log_prob_backward", "weights or gradient has the wrong length");
  }

  // d log pi / d mu = z / sigma; d log pi / d log_std = z^2 - 1.
  auto z = ws.z_.topRows(b);
  z.noalias() = (actions - ws.mlp_.output()) * ws.inv_std_.asDiagonal();
  auto dmean = ws.dmean_.topRows(b);
  dmean.noalias() = weights.asDiagonal() * z * ws.inv_std_.asDiagonal();
  mlp_.backward(mlp_params(), dmean, ws.mlp_, grad.head(mlp_.num_params()));
  z.array() = z.array().square();
  grad.tail(act_dim()).noalias() += z.transpose() * weights;
  grad.tail(act_dim()).array() -= weights.sum();
}

double GaussianPolicy::entropy() const {
  return log_std().sum() + 0.5 * static_cast<double>(act_dim()) * (1.0 + kLog2Pi);
}

void GaussianPolicy::entropy_backward(double weight, VecRef grad) const {
  if (grad.size() != num_params()) throw InputError("entropy_backward", "wrong gradient length");
  grad.tail(act_dim()).array() += weight;
}

double GaussianPolicy::kl(const ConstBatchRef& obs, const ConstBatchRef& old_mean,
                          const ConstVecRef& old_log_std, PolicyWorkspace& ws,
                          VecRef per_sample) const {
  const Index b = obs.rows();
  check_shape(old_mean, b, act_dim(), "kl: old_mean");
  if (old_log_std.size() != act_dim() || per_sample.size() != b) {
    throw InputError("kl", "old log-std or output has the wrong length");
  }
  mlp_.forward(mlp_params(), obs, ws.mlp_);
  set_inv_std(ws);

  // Per dimension: log(s_new/s_old) + (s_old^2 + (mu_old - mu_new)^2) / (2 s_new^2) - 1/2
  // = c_j + r^2 / 2 with r = (mu_new - mu_old) / s_new.
  auto r = ws.z_.topRows(b);
  r.noalias() = (ws.mlp_.output() - old_mean) * ws.inv_std_.asDiagonal();
  const double c = (log_std() - old_log_std).sum() +
                   0.5 * ((2.0 * (old_log_std - log_std())).array().exp().sum() -
                          static_cast<double>(act_dim()));
  per_sample = 0.5 * r.rowwise().squaredNorm();
  per_sample.array() += c;
  per_sample *= kl_scale();
  return per_sample.mean();
}

void GaussianPolicy::kl_backward(const ConstBatchRef& old_mean, const ConstVecRef& old_log_std,
                                 PolicyWorkspace& ws, VecRef grad) const {
  const Index b = ws.mlp_.batch();
  check_shape(old_mean, b, act_dim(), "kl_backward: old_mean");
  if (old_log_std.size() != act_dim() || grad.size() != num_params()) {
    throw InputError("kl_backward", "old log-std or gradient has the wrong length");
  }
  const double scale = kl_scale() / static_cast<double>(b);

  // d/d mu_new = r / s_new; d/d log s_new = 1 - s_old^2 / s_new^2 - r^2.
  auto r = ws.z_.topRows(b);
  r.noalias() = (ws.mlp_.output() - old_mean) * ws.inv_std_.asDiagonal();
  auto dmean = ws.dmean_.topRows(b);
  dmean.noalias() = scale * r * ws.inv_std_.asDiagonal();
  mlp_.backward(mlp_params(), dmean, ws.mlp_, grad.head(mlp_.num_params()));
  auto g = grad.tail(act_dim());
  g.array() +=
      scale * static_cast<double>(b) * (1.0 - (2.0 * (old_log_std - log_std())).array().exp());
  g -= scale * r.colwise().squaredNorm().transpose();
}

double GaussianPolicy::reverse_kl(const ConstBatchRef& obs, const ConstBatchRef& ref_mean,
                                  const ConstVecRef& ref_log_std, PolicyWorkspace& ws,
                                  VecRef per_sample) const {
  const Index b = obs.rows();
  check_shape(ref_mean, b, act_dim(), "reverse_kl: ref_mean");
  if (ref_log_std.size() != act_dim() || per_sample.size() != b) {
    throw InputError("reverse_kl", "reference log-std or output has the wrong length");
  }
  mlp_.forward(mlp_params(), obs, ws.mlp_);
  // = c_j + q^2 / 2 with q = (mu_new - mu_ref) / s_ref, c_j = log(s_ref/s_new) +
  // s_new^2 / (2 s_ref^2) - 1/2.
  const Vec inv_ref = (-ref_log_std.array()).exp();
  auto q = ws.z_.topRows(b);
  q.noalias() = (ws.mlp_.output() - ref_mean) * inv_ref.asDiagonal();
  const double c = (ref_log_std - log_std()).sum() +
                   0.5 * ((2.0 * (log_std() - ref_log_std)).array().exp().sum() -
                          static_cast<double>(act_dim()));
  per_sample = 0.5 * q.rowwise().squaredNorm();
  per_sample.array() += c;
  per_sample *= kl_scale();
  return per_sample.mean();
}

void GaussianPolicy::reverse_kl_backward(const ConstBatchRef& ref_mean,
                                         const ConstVecRef& ref_log_std, double weight,
                                         PolicyWorkspace& ws, VecRef grad) const {
  const Index b = ws.mlp_.batch();
  check_shape(ref_mean, b, act_dim(), "reverse_kl_backward: ref_mean");
  if (ref_log_std.size() != act_dim() || grad.size() != num_params()) {
    throw InputError("reverse_kl_backward", "reference log-std or gradient has the wrong length");
  }
  const double scale = weight * kl_scale();
  // d/d mu_new = (mu_new - mu_ref) / s_ref^2 = q / s_ref; d/d log s_new = s_new^2 / s_ref^2 - 1.
  const Vec inv_ref = (-ref_log_std.array()).exp();
  auto q = ws.z_.topRows(b);
  auto dmean = ws.dmean_.topRows(b);
  dmean.noalias() = scale * q * inv_ref.asDiagonal();
  mlp_.backward(mlp_params(), dmean, ws.mlp_, grad.head(mlp_.num_params()));
  grad.tail(act_dim()).array() +=
      scale * static_cast<double>(b) * ((2.0 * (log_std() - ref_log_std)).array().exp() - 1.0);
}

void GaussianPolicy::fisher_vector_product(const ConstBatchRef& obs, const ConstVecRef& v,
                                           PolicyWorkspace& ws, VecRef out, Index total_rows,
                                           bool reuse_forward) const {
  const Index b = obs.rows();
  const Index p = mlp_.num_params();
  const Index n = total_rows > 0 ? total_rows : b;
  if (v.size() != num_params() || out.size() != num_params()) {
    throw InputError("fisher_vector_product", "vector has the wrong length");
  }
  set_inv_std(ws);

  // Mean part: J^T diag(1/sigma^2) J v / (N s), with J v from the jvp.
  if (reuse_forward) {
    if (ws.mlp_.batch() != b)
      throw InputError("fisher_vector_product", "reuse_forward with another batch size");
    mlp_.tangent(mlp_params(), v.head(p), ws.mlp_);
  } else {
    mlp_.jvp(mlp_params(), v.head(p), obs, ws.mlp_);
  }
  const double scale = kl_scale() / static_cast<double>(n);
  auto u = ws.dmean_.topRows(b);
  u.noalias() = scale * ws.mlp_.tangent() * ws.inv_std_.cwiseAbs2().asDiagonal();
  out.setZero();
  mlp_.backward(mlp_params(), u, ws.mlp_, out.head(p));

  // Log-std part: the Hessian of the KL in log-std is 2 per coordinate (times 1/s).
  const double share = n == b ? 1.0 : static_cast<double>(b) / static_cast<double>(n);
  out.tail(act_dim()) = (2.0 * kl_scale() * share) * v.tail(act_dim());
}

Json GaussianPolicy::to_json() const {
  Json j;
  j["kind"] = "gaussian_policy";
  j["mlp"] = nn::mlp_to_json(mlp_, mlp_params());
  j["log_std"] = nn::vec_to_json(log_std());
  j["kl_reduction"] = name_of(kl_reduction_);
  return j;
}

GaussianPolicy GaussianPolicy::from_json(const Json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected a JSON object");
  if (json_get<std::string>(j, "kind", where) != "gaussian_policy") {
    throw InputError(nn::field_name(where, "kind"), "expected \"gaussian_policy\"");
  }
  const std::string mlp_where = nn::field_name(where, "mlp");
  Vec theta;
  const nn::Mlp mlp = nn::mlp_from_json(json_member(j, "mlp", where), mlp_where, theta);
  const Vec log_std = nn::json_to_vec(j, "log_std", where, mlp.output_dim());

  GaussianPolicyParams params;
  params.hidden = mlp.spec().hidden;
  params.activation = mlp.spec().hidden_activation;
  params.kl_reduction = parse_enum<KlReduction>(json_get<std::string>(j, "kl_reduction", where),
                                                nn::field_name(where, "kl_reduction"));
  if (mlp.spec().output_activation != nn::Activation::kIdentity) {
    throw InputError(nn::field_name(mlp_where, "output_activation"),
                     "a Gaussian policy's mean has an identity output");
  }
  GaussianPolicy policy(mlp.input_dim(), mlp.output_dim(), params);
  policy.params_ << theta, log_std;
  return policy;
}

}  // namespace mice::deep
