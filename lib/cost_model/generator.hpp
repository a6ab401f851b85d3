// The intrinsic generator G_phi of equation 5 (docs/cost_model.md 1): an MLP from a fixed-size
// summary of the current prefix to G = 1/(1+exp(l2(t))), trained by squared error on
// the steps of stored (unsafe) trajectories with labels from equation 3.
#pragma once

#include "lib/cost_model/intrinsic.hpp"
#include "lib/nn/adam.hpp"
#include "lib/nn/mlp.hpp"
#include "lib/rng.hpp"
#include "lib/thread_pool.hpp"

namespace mice::cost {

/// Summary features of every step of a trajectory x (T x dim): row t is
/// [x_t, ema_t, t / t_max] with ema_0 = x_0, ema_t = (1 - rate) ema_{t-1} + rate x_t.
RowMat prefix_summaries(const RowMat& x, double ema_rate, double t_max);

/// G_phi: generator_layers x generator_hidden tanh layers, a sigmoid output scaled by 1/2,
/// so G lies in (0, 1/2] like the label. Owns its parameters, Adam state and workspaces.
class IntrinsicGenerator {
 public:
  /// A generator for embedded steps of dimension `dim`, initialized from generator_seed;
  /// its passes run in `precision` (nn::Precision: parameters and Adam stay double).
  IntrinsicGenerator(const CostModelParams& p, Index dim,
                     nn::Precision precision = nn::Precision::kDouble);

  /// G for every step of trajectory x (T x dim).
  Vec predict(const RowMat& x);

  /// c^I_t = h gamma_I^k G_t for every step of x.
  Vec intrinsic_costs(const RowMat& x, double k);

  /// Equation 5: generator_epochs passes of Adam over minibatches of (summary, label)
  /// rows. Returns the mean squared error over all rows after training.
  double train(const RowMat& summaries, const Vec& labels);

  /// Trains on every step of every trajectory in `memory`, labelled exactly by eq. 3
  /// against the same memory (the paper's targets). Returns the final mean squared error.
  /// With `pool`, the entries' summaries and labels are computed on its threads (each
  /// entry's on one thread, so the result does not depend on the number of threads).
  double train_on_memory(const FlashbulbMemory& memory, ThreadPool* pool = nullptr);

  /// Input dimension of the network (2 dim + 1).
  Index input_dim() const { return mlp_.input_dim(); }

  /// Parameters, Adam state and random engine, exact.
  Json to_json() const;
  /// Restores what to_json wrote into a generator of the same shape; throws InputError
  /// naming the field otherwise.
  void load_json(const Json& j, const std::string& where);

 private:
  Vec evaluate(const RowMat& summaries);

  CostModelParams params_;
  nn::Mlp mlp_;
  Vec theta_, grad_;
  nn::Adam adam_;
  nn::MlpWorkspace ws_;
  Rng rng_;
  RowMat batch_x_, dy_;
};

}  // namespace mice::cost
