#include "lib/cost_model/generator.hpp"

#include <algorithm>
#include <numeric>

#include "lib/error.hpp"
#include "lib/nn/json_vec.hpp"

namespace mice::cost {

RowMat prefix_summaries(const RowMat& x, double ema_rate, double t_max) {
  const Index T = x.rows(), d = x.cols();
  RowMat out(T, 2 * d + 1);
  Vec ema = T > 0 ? Vec(x.row(0).transpose()) : Vec::Zero(d);
  for (Index t = 0; t < T; ++t) {
    if (t > 0) ema = (1.0 - ema_rate) * ema + ema_rate * x.row(t).transpose();
    out.row(t).head(d) = x.row(t);
    out.row(t).segment(d, d) = ema.transpose();
    out(t, 2 * d) = double(t) / t_max;
  }
  return out;
}

namespace {
nn::MlpSpec generator_spec(const CostModelParams& p, Index dim) {
  nn::MlpSpec spec;
  spec.input_dim = 2 * dim + 1;
  spec.hidden.assign(static_cast<std::size_t>(p.generator_layers), p.generator_hidden);
  spec.output_dim = 1;
  spec.hidden_activation = nn::Activation::kTanh;
  spec.output_activation = nn::Activation::kSigmoid;
  return spec;
}
}  // namespace

IntrinsicGenerator::IntrinsicGenerator(const CostModelParams& p, Index dim, nn::Precision precision)
    : params_(p), mlp_(generator_spec(p, dim)), rng_(p.generator_seed) {
  validate(p);
  theta_.resize(mlp_.num_params());
  grad_.resize(mlp_.num_params());
  mlp_.init(theta_, nn::InitParams{}, rng_);
  nn::AdamParams ap;
  ap.lr = p.generator_lr;
  adam_ = nn::Adam(mlp_.num_params(), ap);
  ws_ = nn::MlpWorkspace(mlp_, p.generator_batch, precision);
  batch_x_.resize(p.generator_batch, mlp_.input_dim());
  dy_.resize(p.generator_batch, 1);
}

Vec IntrinsicGenerator::evaluate(const RowMat& summaries) {
  // Forward in chunks of the workspace's batch size; G = sigmoid / 2.
  const Index n = summaries.rows(), B = ws_.max_batch();
  Vec out(n);
  for (Index first = 0; first < n; first += B) {
    const Index b = std::min(B, n - first);
    mlp_.forward(theta_, summaries.middleRows(first, b), ws_);
    out.segment(first, b) = 0.5 * ws_.output().col(0);
  }
  return out;
}

Vec IntrinsicGenerator::predict(const RowMat& x) {
  if (x.cols() * 2 + 1 != mlp_.input_dim())
    throw InputError("cost.generator", "steps have dimension " + std::to_string(x.cols()));
  return evaluate(prefix_summaries(x, params_.generator_ema, params_.generator_t_max));
}

Vec IntrinsicGenerator::intrinsic_costs(const RowMat& x, double k) {
  return params_.h * std::pow(params_.gamma_I, k) * predict(x);
}

double IntrinsicGenerator::train(const RowMat& summaries, const Vec& labels) {
  const Index n = summaries.rows(), B = ws_.max_batch();
  if (labels.size() != n || summaries.cols() != mlp_.input_dim())
    throw InputError("cost.generator", "summaries and labels do not match the generator");
  std::vector<Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Index(0));

  // Shuffled minibatches; loss mean (G - label)^2, so dL/dy = (G - label) / b (G = y / 2).
  for (Index epoch = 0; epoch < params_.generator_epochs; ++epoch) {
    mice::shuffle(order.begin(), order.end(), rng_);
    for (Index first = 0; first < n; first += B) {
      const Index b = std::min(B, n - first);
      for (Index i = 0; i < b; ++i) batch_x_.row(i) = summaries.row(order[first + i]);
      mlp_.forward(theta_, batch_x_.topRows(b), ws_);
      for (Index i = 0; i < b; ++i)
        dy_(i, 0) = (0.5 * ws_.output()(i, 0) - labels[order[first + i]]) / double(b);
      grad_.setZero();
      mlp_.backward(theta_, dy_.topRows(b), ws_, grad_);
      adam_.step(theta_, grad_);
    }
  }
  return n > 0 ? (evaluate(summaries) - labels).squaredNorm() / double(n) : 0.0;
}

Json IntrinsicGenerator::to_json() const {
  return Json{
      {"theta", nn::vec_to_json(theta_)}, {"adam", adam_.to_json()}, {"rng", rng_to_string(rng_)}};
}

void IntrinsicGenerator::load_json(const Json& j, const std::string& where) {
  Vec theta = nn::json_to_vec(j, "theta", where, mlp_.num_params());
  if (!j.contains("adam") || !j.contains("rng") || !j.at("rng").is_string())
    throw InputError(where, "needs theta, adam and rng");
  nn::Adam adam = nn::Adam::from_json(j.at("adam"), where + ".adam");
  if (adam.num_params() != mlp_.num_params())
    throw InputError(where + ".adam", "has the wrong size");
  rng_ = rng_from_string(j.at("rng").get<std::string>(), where + ".rng");
  theta_ = std::move(theta);
  adam_ = std::move(adam);
}

double IntrinsicGenerator::train_on_memory(const FlashbulbMemory& memory, ThreadPool* pool) {
  // Stack every stored step's summary with its exact eq. 3 label, entry by entry.
  const std::vector<MemoryEntry>& entries = memory.entries();
  const auto n = static_cast<Index>(entries.size());
  std::vector<Index> first(entries.size() + 1, 0);
  for (Index i = 0; i < n; ++i) first[i + 1] = first[i] + entries[i].x.rows();
  RowMat summaries(first[n], mlp_.input_dim());
  Vec labels(first[n]);
  auto stack = [&](Index begin, Index end) {
    for (Index i = begin; i < end; ++i) {
      const RowMat& x = entries[i].x;
      summaries.middleRows(first[i], x.rows()) =
          prefix_summaries(x, params_.generator_ema, params_.generator_t_max);
      labels.segment(first[i], x.rows()) = generator_labels(params_, memory, x);
    }
  };
  if (pool != nullptr)
    pool->parallel_for(n, stack);
  else
    stack(0, n);
  return train(summaries, labels);
}

}  // namespace mice::cost
