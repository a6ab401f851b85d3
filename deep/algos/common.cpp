#include "deep/algos/common.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "lib/error.hpp"

namespace mice::deep {

// ---- Agent: every learned parameter and optimizer moment, exact doubles.
Json Agent::to_json() const {
  Json j{{"policy", policy.to_json()},
         {"reward_critic", reward_critic.to_json()},
         {"cost_critic", cost_critic.to_json()},
         {"reward_opt", reward_opt.to_json()},
         {"cost_opt", cost_opt.to_json()}};
  if (twin_cost) {
    j["cost_critic2"] = cost_critic2.to_json();
    j["cost_opt2"] = cost_opt2.to_json();
  }
  return j;
}

namespace {
// Fetches object field `key` of `j` or throws naming it.
const Json& field(const Json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw InputError(where, "missing field '" + key + "'");
  return j.at(key);
}
// Throws unless a loaded parameter count equals the configured one.
void same_size(Index loaded, Index expected, const std::string& where) {
  if (loaded != expected)
    throw InputError(where, "has " + std::to_string(loaded) +
                                " parameters, the run's "
                                "configuration needs " +
                                std::to_string(expected));
}
}  // namespace

void Agent::load_json(const Json& j, const std::string& where) {
  GaussianPolicy p = GaussianPolicy::from_json(field(j, "policy", where), where + ".policy");
  Critic r = Critic::from_json(field(j, "reward_critic", where), where + ".reward_critic");
  Critic c = Critic::from_json(field(j, "cost_critic", where), where + ".cost_critic");
  nn::Adam ro = nn::Adam::from_json(field(j, "reward_opt", where), where + ".reward_opt");
  nn::Adam co = nn::Adam::from_json(field(j, "cost_opt", where), where + ".cost_opt");
  same_size(p.num_params(), policy.num_params(), where + ".policy");
  same_size(r.num_params(), reward_critic.num_params(), where + ".reward_critic");
  same_size(c.num_params(), cost_critic.num_params(), where + ".cost_critic");
  same_size(ro.num_params(), r.num_params(), where + ".reward_opt");
  same_size(co.num_params(), c.num_params(), where + ".cost_opt");
  if (twin_cost) {
    Critic c2 = Critic::from_json(field(j, "cost_critic2", where), where + ".cost_critic2");
    nn::Adam co2 = nn::Adam::from_json(field(j, "cost_opt2", where), where + ".cost_opt2");
    same_size(c2.num_params(), cost_critic2.num_params(), where + ".cost_critic2");
    same_size(co2.num_params(), c2.num_params(), where + ".cost_opt2");
    c2.set_precision(cost_critic2.precision());
    cost_critic2 = std::move(c2);
    cost_opt2 = std::move(co2);
  }
  // The precision is the run's setting, not part of the checkpoint.
  p.set_precision(policy.precision());
  r.set_precision(reward_critic.precision());
  c.set_precision(cost_critic.precision());
  policy = std::move(p);
  reward_critic = std::move(r);
  cost_critic = std::move(c);
  reward_opt = std::move(ro);
  cost_opt = std::move(co);
}

// ---- LogRow.
void LogRow::set(const std::string& name, double value) {
  for (auto& [n, v] : cols_)
    if (n == name) {
      v = value;
      return;
    }
  cols_.emplace_back(name, value);
}

double LogRow::get(const std::string& name) const {
  for (const auto& [n, v] : cols_)
    if (n == name) return v;
  return std::numeric_limits<double>::quiet_NaN();
}

// ---- Minibatches: one permutation, gathered copies sized once.
Minibatches::Minibatches(const RolloutBuffer& buffer, Index batch_size)
    : batch_size_(batch_size), perm_(static_cast<std::size_t>(buffer.size())) {
  if (batch_size < 1) throw InputError("batch_size", "must be >= 1");
  const Index m = std::min(batch_size, buffer.size());
  obs.resize(m, buffer.obs().cols());
  act.resize(m, buffer.actions().cols());
  for (Vec* v : {&logp, &adv_r, &adv_c, &target_r, &target_c}) v->setZero(m);
  std::iota(perm_.begin(), perm_.end(), Index{0});
}

void Minibatches::shuffle(Rng& rng) {
  std::iota(perm_.begin(), perm_.end(), Index{0});
  mice::shuffle(perm_.begin(), perm_.end(), rng);
}

Index Minibatches::count() const {
  const auto n = static_cast<Index>(perm_.size());
  return (n + batch_size_ - 1) / batch_size_;
}

Index Minibatches::gather(const RolloutBuffer& b, Index k, unsigned fields) {
  const auto n = static_cast<Index>(perm_.size());
  const Index begin = k * batch_size_, size = std::min(batch_size_, n - begin);
  const Index* rows = perm_.data() + begin;
  // One field at a time over the minibatch's rows: each pass reads one array of the
  // buffer (a critic needs two of the seven).
  if (fields & kObs)
    for (Index i = 0; i < size; ++i) obs.row(i) = b.obs().row(rows[i]);
  if (fields & kAct)
    for (Index i = 0; i < size; ++i) act.row(i) = b.actions().row(rows[i]);
  const auto column = [&](unsigned field, const Vec& from, Vec& to) {
    if (fields & field)
      for (Index i = 0; i < size; ++i) to[i] = from[rows[i]];
  };
  column(kLogp, b.log_probs(), logp);
  column(kAdvR, b.adv_r(), adv_r);
  column(kAdvC, b.adv_c(), adv_c);
  column(kTargetR, b.target_r(), target_r);
  column(kTargetC, b.target_c(), target_c);
  return size;
}

std::span<const Index> Minibatches::rows(Index k) const {
  const auto n = static_cast<Index>(perm_.size());
  const Index begin = k * batch_size_, size = std::min(batch_size_, n - begin);
  return {perm_.data() + begin, static_cast<std::size_t>(size)};
}

void Minibatches::follow(const Minibatches& other) {
  if (other.perm_.size() != perm_.size())
    throw InputError("minibatches", "follow needs a permutation of the same length");
  std::copy(other.perm_.begin(), other.perm_.end(), perm_.begin());
}

// ---- The critics' regression passes (OmniSafe's critic update, docs/deep.md).
CriticTask::CriticTask(const RolloutBuffer& buffer, const Critic& critic, Index batch_size)
    : mb(buffer, batch_size), ws(critic.workspace(std::min(batch_size, buffer.size()))) {}

namespace {
// Lays grads side by side in `joint` (sized on first use), sums it over the ranks and
// writes the means back, in joint's scalar type.
template <typename JointVec>
void average_in(std::span<Vec* const> grads, JointVec& joint, Comm& comm) {
  using Scalar = typename JointVec::Scalar;
  Index total = 0;
  for (const Vec* g : grads) total += g->size();
  if (joint.size() != total) joint.resize(total);
  Index at = 0;
  for (const Vec* g : grads) {
    joint.segment(at, g->size()) = g->template cast<Scalar>();
    at += g->size();
  }
  comm.allreduce_sum(joint.data(), joint.size());
  const double inv = 1.0 / static_cast<double>(comm.size());
  at = 0;
  for (Vec* g : grads) {
    *g = joint.segment(at, g->size()).template cast<double>() * inv;
    at += g->size();
  }
}
}  // namespace

void average_over_ranks(std::span<Vec* const> grads, GradientExchange& exchange, Comm& comm) {
  if (comm.size() == 1) return;
  if (exchange.in_float)
    average_in(grads, exchange.joint_f, comm);
  else
    average_in(grads, exchange.joint, comm);
}

double take_loss(CriticTask& task, Comm& comm) {
  const double loss = comm.sum(task.loss) / static_cast<double>(comm.size());
  task.loss = 0.0;
  task.steps = 0;
  return loss;
}

namespace {
// The critic and optimizer a kind names.
Critic& critic_of(Agent& agent, CriticKind kind) {
  return kind == CriticKind::kReward  ? agent.reward_critic
         : kind == CriticKind::kCost2 ? agent.cost_critic2
                                      : agent.cost_critic;
}
nn::Adam& optimizer_of(Agent& agent, CriticKind kind) {
  return kind == CriticKind::kReward  ? agent.reward_opt
         : kind == CriticKind::kCost2 ? agent.cost_opt2
                                      : agent.cost_opt;
}
}  // namespace

Vec& critic_grad(Agent& agent, CriticKind kind) { return critic_of(agent, kind).grad(); }

void critic_gradient(Agent& agent, CriticKind kind, const RolloutBuffer& b, CriticTask& task,
                     Index k) {
  Critic& critic = critic_of(agent, kind);
  const bool reward = kind == CriticKind::kReward;
  const Vec& targets = reward ? task.mb.target_r : task.mb.target_c;
  const Index n = task.mb.gather(
      b, k, Minibatches::kObs | (reward ? Minibatches::kTargetR : Minibatches::kTargetC));
  critic.zero_grad();
  task.loss += critic.loss_backward(task.mb.obs.topRows(n), targets.head(n), task.ws);
}

void critic_apply(Agent& agent, CriticKind kind, CriticTask& task, double max_grad_norm) {
  Critic& critic = critic_of(agent, kind);
  nn::clip_grad_norm(critic.grad(), max_grad_norm);
  optimizer_of(agent, kind).step(critic.params(), critic.grad());
  ++task.steps;
}

void critic_pass(Agent& agent, CriticKind kind, const RolloutBuffer& b, CriticTask& task,
                 double max_grad_norm) {
  for (Index k = 0; k < task.mb.count(); ++k) {
    critic_gradient(agent, kind, b, task, k);
    critic_apply(agent, kind, task, max_grad_norm);
  }
}

}  // namespace mice::deep
