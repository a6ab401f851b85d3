#include "deep/nets/critic.hpp"

#include <cmath>

#include "lib/error.hpp"
#include "lib/nn/json_vec.hpp"

namespace mice::deep {

CriticWorkspace::CriticWorkspace(const nn::Mlp& net, Index max_batch, nn::Precision precision)
    : mlp_(net, max_batch, precision), dvalue_(RowMat::Zero(max_batch, 1)) {}

Critic::Critic(Index obs_dim, const CriticParams& params)
    : init_(params.init), weight_decay_(params.weight_decay) {
  if (!(params.weight_decay >= 0.0) || !std::isfinite(params.weight_decay)) {
    throw InputError("weight_decay", "must be >= 0");
  }
  nn::MlpSpec spec;
  spec.input_dim = obs_dim;
  spec.hidden = params.hidden;
  spec.output_dim = 1;
  spec.hidden_activation = params.activation;
  spec.output_activation = nn::Activation::kIdentity;
  mlp_ = nn::Mlp(spec);
  params_ = Vec::Zero(mlp_.num_params());
  grad_ = Vec::Zero(mlp_.num_params());
}

void Critic::init(Rng& rng) { mlp_.init(params_, init_, rng); }

Eigen::Map<const Vec> Critic::values(const nn::ConstBatchRef& obs, CriticWorkspace& ws) const {
  mlp_.forward(params_, obs, ws.mlp_);
  return Eigen::Map<const Vec>(ws.mlp_.output().data(), obs.rows());
}

double Critic::loss(const nn::ConstBatchRef& obs, const nn::ConstVecRef& targets,
                    CriticWorkspace& ws) const {
  if (targets.size() != obs.rows()) throw InputError("critic loss", "one target per row");
  const auto v = values(obs, ws);
  return (v - targets).squaredNorm() / static_cast<double>(obs.rows()) +
         weight_decay_ * params_.squaredNorm();
}

double Critic::loss_backward(const nn::ConstBatchRef& obs, const nn::ConstVecRef& targets,
                             CriticWorkspace& ws) {
  const double value = loss(obs, targets, ws);

  // dL/dV = 2 (V - target) / N, then back through the MLP; the L2 term adds 2 c theta.
  const Index b = obs.rows();
  const auto v = Eigen::Map<const Vec>(ws.mlp_.output().data(), b);
  auto dv = ws.dvalue_.topRows(b);
  dv.col(0) = (2.0 / static_cast<double>(b)) * (v - targets);
  mlp_.backward(params_, dv, ws.mlp_, grad_);
  grad_ += 2.0 * weight_decay_ * params_;
  return value;
}

Json Critic::to_json() const {
  Json j;
  j["kind"] = "critic";
  j["mlp"] = nn::mlp_to_json(mlp_, params_);
  j["weight_decay"] = weight_decay_;
  return j;
}

Critic Critic::from_json(const Json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected a JSON object");
  if (json_get<std::string>(j, "kind", where) != "critic") {
    throw InputError(nn::field_name(where, "kind"), "expected \"critic\"");
  }
  const std::string mlp_where = nn::field_name(where, "mlp");
  Vec theta;
  const nn::Mlp mlp = nn::mlp_from_json(json_member(j, "mlp", where), mlp_where, theta);
  if (mlp.output_dim() != 1 || mlp.spec().output_activation != nn::Activation::kIdentity) {
    throw InputError(mlp_where, "a critic has one identity output");
  }
  CriticParams params;
  params.hidden = mlp.spec().hidden;
  params.activation = mlp.spec().hidden_activation;
  params.weight_decay = nn::json_to_double(j, "weight_decay", where);
  if (params.weight_decay < 0.0) {
    throw InputError(nn::field_name(where, "weight_decay"), "must be >= 0");
  }
  Critic critic(mlp.input_dim(), params);
  critic.params_ = theta;
  return critic;
}

}  // namespace mice::deep
