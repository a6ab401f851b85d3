// What every on-policy algorithm shares: the agent (policy, two critics and their
// optimizers), the per-epoch context, the log row, and the critic regression step.
#pragma once

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "deep/algos/buffer.hpp"
#include "deep/nets/chunked_batch.hpp"
#include "deep/nets/critic.hpp"
#include "deep/nets/gaussian_policy.hpp"
#include "lib/comm.hpp"
#include "lib/json_io.hpp"
#include "lib/nn/adam.hpp"
#include "lib/rng.hpp"
#include "lib/thread_pool.hpp"

namespace mice::deep {

/// The learned parts of a run. Every algorithm updates the policy and the reward critic,
/// and all but Saute and Simmer the cost critic.
struct Agent {
  GaussianPolicy policy;
  Critic reward_critic, cost_critic;
  nn::Adam reward_opt, cost_opt;  ///< one Adam per critic (docs/parity.md 1.5)
  /// The TD3-style cost value (paper appendix C.2.4; Fujimoto et al. 2018, eq. 10 with max
  /// for a cost): a second cost critic, initialized and trained on its own on the same
  /// targets; V_C = max of the two. Off unless `td3_cost_critic` is set.
  bool twin_cost = false;
  /// OmniSafe's use_cost: the cost critic is trained (false for Saute and Simmer, whose
  /// update reads A_r alone; the critic then keeps its initial weights).
  bool use_cost = true;
  Critic cost_critic2;
  nn::Adam cost_opt2;

  Json to_json() const;
  /// Restores what to_json wrote into an agent of the same shapes.
  void load_json(const Json& j, const std::string& where);
};

/// What an update needs to know besides the batch.
struct UpdateContext {
  /// J_C: mean undiscounted episode cost of the window (docs/parity.md 2.2 step 6)
  double ep_cost = 0.0;
  double ep_len = 0.0;       ///< mean episode length of the window (for SSA's per-step scaling)
  double cost_limit = 25.0;  ///< d, the constraint threshold (docs/parity.md 2.1 / 3.1: cost_limit)
  int epoch = 0;             ///< 0-based index of this epoch
  int total_epochs = 1;      ///< epochs of the whole run (the actor's linear lr decay)
  /// Threads of the update (the trainer's pool, shared with the environments). Results do
  /// not depend on its size: whole-batch passes run in fixed blocks (ChunkedBatch) and
  /// independent networks train as separate tasks.
  ThreadPool* pool = nullptr;
  /// The data-parallel processes (null: this process alone). Every sum over the batch
  /// is all-reduced, so every rank takes the same step.
  Comm* comm = nullptr;
  /// Each rank's minibatch is the whole minibatch size, not its 1 / ranks share (the
  /// `minibatch_per_rank` key); nothing changes with one process.
  bool minibatch_per_rank = false;
  /// gamma and the GAE lambdas of the run (CUP's coefficient (1 - gamma lam) / (1 - gamma)).
  GaeParams gae = {};
};

/// The rows of one rank's minibatch: `batch` (per rank) or batch / ranks (its share).
inline Index local_minibatch(Index batch, int ranks, bool per_rank) {
  return per_rank ? batch : batch / ranks;
}

/// One progress.csv row in the making: named values in the order they were set.
class LogRow {
 public:
  /// Sets `name` (appended the first time it is set).
  void set(const std::string& name, double value);
  const std::vector<std::pair<std::string, double>>& columns() const { return cols_; }
  /// The value of `name`; NaN when it was not set.
  double get(const std::string& name) const;

 private:
  std::vector<std::pair<std::string, double>> cols_;
};

/// An on-policy algorithm: one update per epoch from a full rollout buffer, plus the
/// state it keeps between epochs (for checkpoints).
class Algorithm {
 public:
  virtual ~Algorithm() = default;
  /// Updates the agent from the epoch's buffer (advantages already computed and
  /// normalized) and writes its log columns into `row`.
  virtual void update(const RolloutBuffer& buffer, const UpdateContext& ctx, Agent& agent, Rng& rng,
                      LogRow& row) = 0;
  /// State carried between epochs (multipliers, actor optimizer), exact doubles.
  virtual Json state() const = 0;
  /// Restores what state() wrote.
  virtual void load_state(const Json& j, const std::string& where) = 0;
};

/// Minibatch machinery shared by the algorithms: a shuffled permutation of the rows of
/// a buffer and preallocated gathered copies of one minibatch.
class Minibatches {
 public:
  Minibatches() = default;
  Minibatches(const RolloutBuffer& buffer, Index batch_size);
  /// Reshuffles the permutation with `rng` (Fisher-Yates on the identity each time, lib/rng.hpp).
  void shuffle(Rng& rng);
  /// Takes the current permutation of `other` (same buffer size), so that several tasks
  /// can walk the same minibatches with their own gathered copies.
  void follow(const Minibatches& other);
  /// Number of minibatches per pass (the last one may be smaller).
  Index count() const;
  /// The fields of a row that gather() copies (a bit mask; kAll by default).
  enum Field : unsigned {
    kObs = 1u << 0,
    kAct = 1u << 1,
    kLogp = 1u << 2,
    kAdvR = 1u << 3,
    kAdvC = 1u << 4,
    kTargetR = 1u << 5,
    kTargetC = 1u << 6,
    kAll = (1u << 7) - 1,
  };
  /// Gathers `fields` of minibatch k of the current permutation (the others keep what
  /// they held); returns its size.
  Index gather(const RolloutBuffer& buffer, Index k, unsigned fields = kAll);
  /// The buffer rows of minibatch k of the current permutation, in order (for data kept
  /// beside the buffer, e.g. a snapshot of the policy's means).
  std::span<const Index> rows(Index k) const;

  RowMat obs, act;  ///< gathered rows (the first size rows are valid)
  Vec logp, adv_r, adv_c, target_r, target_c;

 private:
  Index batch_size_ = 1;
  std::vector<Index> perm_;
};

/// Which critic a pass trains.
enum class CriticKind { kReward, kCost, kCost2 };

/// One critic's share of an update: its own gathered minibatches and workspace, so the
/// reward and the cost critic can train at the same time on two threads.
struct CriticTask {
  CriticTask() = default;
  CriticTask(const RolloutBuffer& buffer, const Critic& critic, Index batch_size);
  Minibatches mb;
  CriticWorkspace ws;
  double loss = 0.0;  ///< summed minibatch losses since the last reset
  Index steps = 0;    ///< Adam steps since the last reset
};

/// The first half of one critic step: gathers minibatch k of task.mb and sets the
/// critic's gradient to that of MSE + weight decay against the TD(lambda) targets
/// (OmniSafe's critic update); adds the loss to task.loss.
void critic_gradient(Agent& agent, CriticKind kind, const RolloutBuffer& buffer, CriticTask& task,
                     Index k);
/// The second half: clips the critic's gradient norm to max_grad_norm and takes its Adam
/// step; counts it in task.steps.
void critic_apply(Agent& agent, CriticKind kind, CriticTask& task, double max_grad_norm);
/// The gradient buffer critic_gradient fills.
Vec& critic_grad(Agent& agent, CriticKind kind);

/// One pass of one critic of this process over every minibatch of task.mb in its
/// current order: critic_gradient and critic_apply per minibatch.
void critic_pass(Agent& agent, CriticKind kind, const RolloutBuffer& buffer, CriticTask& task,
                 double max_grad_norm);

/// Number of cost critics an update trains (on the same minibatch order): 1, 2 with a
/// twin, 0 without use_cost.
inline Index cost_critic_tasks(const Agent& agent) {
  return !agent.use_cost ? 0 : agent.twin_cost ? 2 : 1;
}

/// The buffer in which average_over_ranks lays the gradients of one minibatch side by
/// side: in double, or in float when the networks compute in float (`in_float`: half the
/// bytes on the wire, the precision the gradients were computed in; OmniSafe all-reduces
/// PyTorch's float32 gradients).
struct GradientExchange {
  bool in_float = false;
  Vec joint;     ///< double layout (sized on first use)
  VecF joint_f;  ///< float layout (sized on first use)
};

/// The mean over the ranks of gradients of per-rank means (equal rows per rank), with one
/// all-reduce for all of them: they are copied into the exchange's buffer (in its
/// precision), summed, scaled by 1 / size and copied back. Nothing for one rank.
void average_over_ranks(std::span<Vec* const> grads, GradientExchange& exchange, Comm& comm);

/// The mean over the ranks of task.loss; resets task.loss and task.steps.
double take_loss(CriticTask& task, Comm& comm);

/// What pass_networks runs after a network's pass when the caller gives nothing.
struct NoPassEnd {
  void operator()(Index) const {}
};

/// One pass of `nets` networks that never read each other over the same `count`
/// minibatches. A network's step on minibatch k is gradient(net, k), which fills
/// *grads[net], then apply(net), which clips and steps; after its last step comes
/// pass_end(net). With one process each network's pass (and its pass_end) is a task on
/// the pool's threads, so pass_end must not use the pool. With several ranks the
/// networks go in lockstep on this thread (MPI is called from one thread): per minibatch
/// every gradient, one all-reduce of all of them, every step; then pass_end of each
/// network in order. Either way each network takes the same steps as in a pass of its own.
template <typename Gradient, typename Apply, typename PassEnd = NoPassEnd>
void pass_networks(ThreadPool& pool, Comm& comm, Index nets, Index count,
                   std::span<Vec* const> grads, GradientExchange& exchange, Gradient gradient,
                   Apply apply, PassEnd pass_end = {}) {
  if (comm.size() == 1) {
    auto body = [&](Index first, Index last) {
      for (Index net = first; net < last; ++net) {
        for (Index k = 0; k < count; ++k) {
          gradient(net, k);
          apply(net);
        }
        pass_end(net);
      }
    };
    pool.parallel_for(nets, body);
    return;
  }
  for (Index k = 0; k < count; ++k) {
    for (Index net = 0; net < nets; ++net) gradient(net, k);
    average_over_ranks(grads, exchange, comm);
    for (Index net = 0; net < nets; ++net) apply(net);
  }
  for (Index net = 0; net < nets; ++net) pass_end(net);
}

}  // namespace mice::deep
