#include "deep/algos/mice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "lib/error.hpp"
#include "lib/nn/json_vec.hpp"
#include "lib/rng.hpp"

namespace mice::deep {

namespace {

// Seed streams of the cost model, derived from the run's MICE seed.
constexpr std::uint64_t kProjectionStream = 0, kGeneratorStream = 1, kEmbeddingStream = 2;

// c^I above this counts as active (MICE/ActiveShare).
constexpr double kActive = 1e-6;

cost::CostModelParams seeded(cost::CostModelParams p, std::uint64_t seed) {
  p.generator_seed = derive_seed(derive_seed(seed, kGeneratorStream), p.generator_seed);
  return p;
}

}  // namespace

cost::CostModelParams deep_cost_model_defaults() {
  cost::CostModelParams p;
  p.generator_epochs = 1;  // see the declaration
  return p;
}

void validate(const MiceParams& p) {
  try {
    cost::validate(p.model);
  } catch (const InputError& e) {
    // The cost model names its keys "cost.<key>"; here they are "mice.<key>".
    std::string what = e.what();
    if (what.rfind("cost.", 0) == 0) what = "key mice." + what.substr(5);
    throw InputError("", what);
  }
  if (!(std::isfinite(p.constant) && p.constant >= 0.0))
    throw InputError("key mice.constant", "must be a finite number >= 0 (0: off)");
}

MiceCost::MiceCost(const MiceParams& p, Index num_envs, Index steps_per_env, Index obs_dim,
                   Index act_dim, Index max_episode_steps, std::uint64_t seed, Comm& comm,
                   Index first_env, ThreadPool* pool, nn::Precision precision)
    : params_((validate(p), p)),
      obs_dim_(obs_dim),
      act_dim_(act_dim),
      comm_(&comm),
      pool_(pool),
      first_env_(first_env),
      projection_(obs_dim + act_dim, p.model.latent_dim,
                  derive_seed(derive_seed(seed, kProjectionStream), p.model.embed_seed)),
      memory_(p.model),
      embedding_(obs_dim, p.model.release_dim,
                 derive_seed(derive_seed(seed, kEmbeddingStream), p.model.embed_seed)) {
  const bool paper = p.model.variant == cost::Variant::Paper;
  if (paper) {
    cursor_ = std::make_unique<cost::IntrinsicCursor>(p.model, memory_);
    if (p.model.generator == cost::Generator::Network)
      generator_ = std::make_unique<cost::IntrinsicGenerator>(seeded(p.model, seed),
                                                              projection_.output_dim(), precision);
    raw_.resize(steps_per_env, obs_dim + act_dim);
    x_.resize(steps_per_env, projection_.output_dim());
  } else {
    for (Index e = 0; e < num_envs; ++e) {
      knn_.emplace_back(p.model);
      beta_.emplace_back(p.model);
    }
    emb_.resize(p.model.release_dim);
  }
  ci_.resize(steps_per_env + 1);
  const Index bins = (std::max<Index>(max_episode_steps, 1) + kStepBin - 1) / kStepBin;
  by_step_.setZero(bins);
  bin_count_.setZero(bins);
}

void MiceCost::store_unsafe_paths(const RolloutBuffer& buffer, const std::vector<PathSpan>& paths,
                                  double cost_limit) {
  // The environment's own costs (before any cost normalization) against d and in eq. 4.
  // One process: the paths in their own order (by last step, then by environment).
  if (comm_->size() == 1) {
    for (const PathSpan& path : paths) {
      const Index len = path.end - path.begin;
      if (!memory_.is_unsafe(buffer.raw_costs().segment(path.begin, len).sum(), cost_limit))
        continue;
      embed_path(buffer, path);
      memory_.insert(x_.topRows(len), buffer.raw_costs().segment(path.begin, len));
      stored_ += 1.0;
    }
    return;
  }
  // Several ranks: each sends its unsafe paths as records [last step, global env, length,
  // embedded steps, costs]; every rank inserts all of them in the one-process order.
  const Index dim = projection_.output_dim();
  send_.clear();
  for (const PathSpan& path : paths) {
    const Index len = path.end - path.begin;
    if (!memory_.is_unsafe(buffer.raw_costs().segment(path.begin, len).sum(), cost_limit)) continue;
    embed_path(buffer, path);
    send_.push_back(static_cast<double>(path.end - 1 - buffer.row(path.env, 0)));
    send_.push_back(static_cast<double>(first_env_ + path.env));
    send_.push_back(static_cast<double>(len));
    for (Index t = 0; t < len; ++t)
      for (Index k = 0; k < dim; ++k) send_.push_back(x_(t, k));
    for (Index t = 0; t < len; ++t) send_.push_back(buffer.raw_costs()[path.begin + t]);
  }
  comm_->gather_concat(send_, gathered_);
  std::vector<std::tuple<double, double, std::size_t>> order;  // (last step, env, offset)
  for (std::size_t i = 0; i < gathered_.size();) {
    order.emplace_back(gathered_[i], gathered_[i + 1], i);
    i += 3 + static_cast<std::size_t>(gathered_[i + 2]) * static_cast<std::size_t>(dim + 1);
  }
  std::sort(order.begin(), order.end());
  for (const auto& [step, env, at] : order) {
    const auto len = static_cast<Index>(gathered_[at + 2]);
    const double* x = gathered_.data() + at + 3;
    for (Index t = 0; t < len; ++t)
      for (Index k = 0; k < dim; ++k) x_(t, k) = x[t * dim + k];
    const Eigen::Map<const Vec> costs(x + len * dim, len);
    memory_.insert(x_.topRows(len), costs);
    stored_ += 1.0;
  }
}

void MiceCost::embed_path(const RolloutBuffer& buffer, const PathSpan& path) {
  // x_t = R [s_t; a_t] (the identity for latent_dim = 0), s_t the normalized observation.
  const Index len = path.end - path.begin;
  raw_.topRows(len).leftCols(obs_dim_) = buffer.obs().middleRows(path.begin, len);
  raw_.topRows(len).rightCols(act_dim_) = buffer.actions().middleRows(path.begin, len);
  if (projection_.matrix().size() == 0)
    x_.topRows(len) = raw_.topRows(len);
  else
    x_.topRows(len).noalias() = raw_.topRows(len) * projection_.matrix().transpose();
}

double MiceCost::apply(RolloutBuffer& buffer, const std::vector<PathSpan>& paths, int epoch,
                       double cost_limit, double gamma) {
  Vec& intr = buffer.intrinsic();
  intr.setZero();
  generator_loss_ = std::numeric_limits<double>::quiet_NaN();
  stored_ = 0.0;
  if (params_.constant > 0.0) {
    // Figure 6's ablation: a constant in the cost value instead of any intrinsic cost.
    offset_ = params_.constant;
  } else if (params_.model.variant == cost::Variant::Paper) {
    apply_paper(buffer, paths, epoch, cost_limit, gamma);
  } else {
    apply_release(buffer, paths, epoch, gamma);
  }
  if (params_.offset == ConstraintOffset::kNone && params_.constant == 0.0) offset_ = 0.0;
  summarize(buffer, paths);
  return offset_;
}

// Algorithm 1, paper variant: store every unsafe path (sum of c^E > store_fraction * d),
// train G_phi on the memory (eq. 5), then c^I_t of eq. 3 for every step (exactly, or by
// G_phi), and I_hat_k = the mean over the epoch's paths of sum_t gamma^t c^I_t.
void MiceCost::apply_paper(RolloutBuffer& buffer, const std::vector<PathSpan>& paths, int epoch,
                           double cost_limit, double gamma) {
  store_unsafe_paths(buffer, paths, cost_limit);
  cursor_->reset();  // the memory may have changed
  const bool network = generator_ && memory_.size() > 0;
  if (network) generator_loss_ = generator_->train_on_memory(memory_, pool_);

  const double k = epoch;
  double discounted_sum = 0.0;
  Vec& intr = buffer.intrinsic();
  for (const PathSpan& path : paths) {
    const Index len = path.end - path.begin;
    embed_path(buffer, path);
    if (network) {
      intr.segment(path.begin, len) = generator_->intrinsic_costs(x_.topRows(len), k);
    } else {
      // Eq. 3 exactly (printed: step t sees the prefix x_0..x_{t-1}).
      cursor_->reset();
      for (Index t = 0; t < len; ++t)
        intr[path.begin + t] = cursor_->step_cost(x_.row(t).transpose(), k);
    }
    double discount = 1.0;
    for (Index t = 0; t < len; ++t) {
      discounted_sum += discount * intr[path.begin + t];
      discount *= gamma;
    }
  }
  // The mean over every rank's paths.
  double sums[2] = {discounted_sum, static_cast<double>(paths.size())};
  comm_->allreduce_sum(sums, 2);
  offset_ = sums[1] == 0.0 ? 0.0 : sums[0] / sums[1];
}

// The released code (docs/parity.md 7): per environment, every step's embedded state enters
// that environment's kNN memory when its raw cost is > 0, then c^I_t is the kNN kernel cost;
// per path the adaptive beta_t weights it in the cost GAE, and the offset is the mean over
// the buffer's rows of each path's sum_t gamma^t beta_t c^I_t (broadcast over the path).
void MiceCost::apply_release(RolloutBuffer& buffer, const std::vector<PathSpan>& paths, int epoch,
                             double gamma) {
  Vec& intr = buffer.intrinsic();
  double weighted = 0.0;
  for (const PathSpan& path : paths) {
    const Index len = path.end - path.begin;
    const auto e = static_cast<std::size_t>(path.env);
    for (Index t = 0; t < len; ++t) {
      const Index i = path.begin + t;
      embedding_.apply(buffer.obs().row(i).transpose(), emb_);
      ci_[t] = knn_[e].step(emb_, buffer.raw_costs()[i], epoch);
    }
    // Values V_0..V_T of the path (V_T the bootstrap) for beta_t.
    Vec values(len + 1);
    values.head(len) = buffer.values_c().segment(path.begin, len);
    values[len] = path.boot_c;
    const Vec ci = ci_.head(len);
    // beta_t from the cost TD errors in the critic's units (the normalized cost with
    // cost_normalize, as mice_buffer.py does).
    const Vec beta_t = beta_[e].path(buffer.costs().segment(path.begin, len), ci, values, gamma);
    intr.segment(path.begin, len) = beta_t.cwiseProduct(ci);
    weighted += static_cast<double>(len) * cost::discounted_weighted_intrinsic(beta_t, ci, gamma);
  }
  // The mean over every rank's rows.
  double sums[2] = {weighted, static_cast<double>(buffer.size())};
  comm_->allreduce_sum(sums, 2);
  offset_ = sums[0] / sums[1];
}

void MiceCost::summarize(const RolloutBuffer& buffer, const std::vector<PathSpan>& paths) {
  // c^I itself (the release variant's beta_t c^I_t is what the GAE sees; its c^I is ci_).
  // Sums and counts over every rank's rows; the maximum over every rank's maximum.
  const Vec& intr = buffer.intrinsic();
  const int ranks = comm_->size();
  double sums[2] = {intr.sum(), static_cast<double>((intr.array() > kActive).count())};
  comm_->allreduce_sum(sums, 2);
  const double rows = comm_->sum(static_cast<double>(intr.size()));
  ci_mean_ = sums[0] / rows;
  active_ = sums[1] / rows;
  ci_max_ = intr.maxCoeff();
  if (ranks > 1) {
    send_.assign(1, ci_max_);
    comm_->gather_concat(send_, gathered_);
    ci_max_ = *std::max_element(gathered_.begin(), gathered_.end());
  }
  by_step_.setZero();
  bin_count_.setZero();
  for (const PathSpan& path : paths)
    for (Index t = 0; t < path.end - path.begin; ++t) {
      const Index bin = std::min<Index>(t / kStepBin, by_step_.size() - 1);
      by_step_[bin] += intr[path.begin + t];
      bin_count_[bin] += 1.0;
    }
  comm_->allreduce_sum(by_step_);
  comm_->allreduce_sum(bin_count_);
  for (Index b = 0; b < by_step_.size(); ++b)
    by_step_[b] =
        bin_count_[b] > 0 ? by_step_[b] / bin_count_[b] : std::numeric_limits<double>::quiet_NaN();
}

void MiceCost::log(LogRow& row) const {
  const bool paper = params_.model.variant == cost::Variant::Paper;
  double memory = static_cast<double>(memory_.size()), beta = std::nan("");
  if (!paper) {
    // Means over every rank's environments.
    const double envs = comm_->sum(static_cast<double>(knn_.size()));
    double sums[2] = {0.0, 0.0};
    for (std::size_t e = 0; e < knn_.size(); ++e) {
      sums[0] += static_cast<double>(knn_[e].size()) / envs;
      sums[1] += beta_[e].beta() / envs;
    }
    comm_->allreduce_sum(sums, 2);
    memory = sums[0];
    beta = sums[1];
  }
  row.set("MICE/CiMean", ci_mean_);
  row.set("MICE/CiMax", ci_max_);
  row.set("MICE/ActiveShare", active_);
  row.set("MICE/MemorySize", memory);
  row.set("MICE/Stored", stored_);
  row.set("MICE/Offset", offset_);
  row.set("MICE/Beta", beta);
  row.set("MICE/GeneratorLoss", generator_loss_);
}

Json MiceCost::state() const {
  Json j = Json::object();
  if (params_.model.variant == cost::Variant::Paper) {
    j["memory"] = memory_.to_json();
    if (generator_) j["generator"] = generator_->to_json();
  } else {
    // Per environment, in global order: every rank's block, gathered as text (beta as its
    // exact double in JSON).
    Json knn = Json::array(), beta = Json::array();
    for (std::size_t e = 0; e < knn_.size(); ++e) {
      knn.push_back(knn_[e].to_json());
      beta.push_back(beta_[e].beta());
    }
    if (comm_->size() > 1) {
      const std::vector<std::string> all =
          comm_->allgather(Json{{"knn", knn}, {"beta", beta}}.dump());
      knn = Json::array();
      beta = Json::array();
      for (const std::string& text : all) {
        const Json r = Json::parse(text);
        for (const Json& k : r.at("knn")) knn.push_back(k);
        for (const Json& b : r.at("beta")) beta.push_back(b);
      }
    }
    j["knn"] = knn;
    j["beta"] = beta;
  }
  return j;
}

void MiceCost::load_state(const Json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected an object");
  if (params_.model.variant == cost::Variant::Paper) {
    if (!j.contains("memory")) throw InputError(where, "missing field memory");
    cost::FlashbulbMemory memory(params_.model);
    memory.load_json(j.at("memory"), where + ".memory");
    if (memory.size() > 0 && memory.dim() != projection_.output_dim())
      throw InputError(where + ".memory", "holds steps of another dimension");
    if (generator_) {
      if (!j.contains("generator")) throw InputError(where, "missing field generator");
      generator_->load_json(j.at("generator"), where + ".generator");
    }
    memory_ = std::move(memory);
    cursor_->reset();
    return;
  }
  // Every environment of the run is in the document; this rank takes its block.
  const auto envs = static_cast<std::size_t>(comm_->size()) * knn_.size();
  if (!j.contains("knn") || !j.at("knn").is_array() || j.at("knn").size() != envs ||
      !j.contains("beta") || !j.at("beta").is_array() || j.at("beta").size() != envs)
    throw InputError(
        where, "needs one knn memory and one beta per environment (" + std::to_string(envs) + ")");
  std::vector<cost::KnnMemory> knn = knn_;
  for (std::size_t e = 0; e < knn.size(); ++e) {
    const std::size_t g = static_cast<std::size_t>(first_env_) + e;
    const std::string at = where + ".knn[" + std::to_string(g) + "]";
    knn[e].load_json(j.at("knn")[g], at);
    if (knn[e].size() > 0 && j.at("knn")[g].at("dim").get<Index>() != params_.model.release_dim)
      throw InputError(at + ".dim", "differs from release_dim");
    if (!j.at("beta")[g].is_number() || !std::isfinite(j.at("beta")[g].get<double>()))
      throw InputError(where + ".beta[" + std::to_string(g) + "]", "expected a finite number");
  }
  knn_ = std::move(knn);
  for (std::size_t e = 0; e < beta_.size(); ++e)
    beta_[e].set_beta(j.at("beta")[static_cast<std::size_t>(first_env_) + e].get<double>());
}

}  // namespace mice::deep
