// Multilayer perceptrons on Eigen: immutable architecture, flat parameter vectors,
// batched forward, backward and forward-mode Jacobian-vector products that never
// allocate once a workspace exists.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "lib/json_io.hpp"
#include "lib/nn/gemm.hpp"
#include "lib/params.hpp"
#include "lib/rng.hpp"
#include "lib/types.hpp"

namespace mice::nn {

/// Read-only view of a flat vector (a whole Vec or a contiguous segment of one).
using ConstVecRef = Eigen::Ref<const Vec>;
/// Writable view of a flat vector (a whole Vec or a contiguous segment of one).
using VecRef = Eigen::Ref<Vec>;
/// Read-only view of a row-major batch (rows = samples), e.g. `batch.topRows(b)`.
using ConstBatchRef = Eigen::Ref<const RowMat>;
/// Writable view of a row-major batch.
using BatchRef = Eigen::Ref<RowMat>;

/// Elementwise activation applied after a layer's affine map.
enum class Activation { kIdentity, kTanh, kRelu, kSigmoid };
/// Names of Activation's values (lib/params.hpp).
constexpr std::array<EnumName<Activation>, 4> enum_names(Activation) {
  return {{
      {Activation::kIdentity, "identity"},
      {Activation::kTanh, "tanh"},
      {Activation::kRelu, "relu"},
      {Activation::kSigmoid, "sigmoid"},
  }};
}

/// Sizes and activations of an MLP. Defaults: two hidden layers of 64 with tanh and an
/// identity output (paper table 1; OmniSafe actor and critics, docs/parity.md 1.3).
struct MlpSpec {
  Index input_dim = 1;                               ///< features per sample
  std::vector<Index> hidden = {64, 64};              ///< hidden widths (table 1: 2 x 64)
  Index output_dim = 1;                              ///< outputs per sample
  Activation hidden_activation = Activation::kTanh;  ///< table 1: tanh
  /// docs/parity.md 1.3: unbounded mean / value
  Activation output_activation = Activation::kIdentity;
};

/// Weight initialization schemes.
enum class InitScheme {
  /// PyTorch's default nn.Linear init, which OmniSafe uses for actor and critics
  /// (kaiming_uniform with a = sqrt(5), docs/parity.md 1.3): weights and biases
  /// uniform on [-1/sqrt(fan_in), 1/sqrt(fan_in)].
  kTorchDefault,
  /// Glorot/Xavier uniform: weights uniform on +-gain*sqrt(6/(fan_in+fan_out)), biases 0.
  kXavierUniform,
  /// Orthogonal rows or columns scaled by gain (as torch.nn.init.orthogonal_), biases 0.
  kOrthogonal,
};

/// How to initialize an MLP's parameters.
struct InitParams {
  InitScheme scheme = InitScheme::kTorchDefault;  ///< docs/parity.md 1.3: OmniSafe's init
  double gain = 1.0;          ///< Xavier/orthogonal gain of every layer (torch's default 1)
  double output_scale = 1.0;  ///< multiplies the last layer's weights (OmniSafe: 1, no rescale)
};

/// Arithmetic of the forward, backward and jvp passes. Parameters, gradients and
/// every input and output of the calls stay double; with kFloat the layers compute in
/// float (the weights are rounded to float at each call, the gradient is accumulated in
/// float and added to the double gradient). Float halves the GEMM time (docs/benchmarks.md)
/// and is what OmniSafe's PyTorch networks compute in; double is exact to ~1e-16 and is
/// what the finite-difference and explicit-Fisher tests check.
enum class Precision { kDouble, kFloat };
/// Names of Precision's values (lib/params.hpp).
constexpr std::array<EnumName<Precision>, 2> enum_names(Precision) {
  return {{
      {Precision::kDouble, "double"},
      {Precision::kFloat, "float"},
  }};
}

class Mlp;

namespace detail {
/// One precision's per-layer buffers of a workspace.
template <typename S>
struct MlpBuffers {
  using Batch = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  std::vector<Batch> act;      // act[0] input copy, act[l] output of layer l
  std::vector<Batch> delta;    // delta[l]: dL/d(pre-activation) of layer l (backward)
  std::vector<Batch> tangent;  // tangent[l]: d(act[l]) along the direction (jvp)
  Batch input_grad;            // dL/dX
  std::vector<BasicGemmBlocking<S>> forward;      // per layer: x W^T (forward, jvp)
  std::vector<BasicGemmBlocking<S>> down;         // per layer: delta W (to the layer below)
  std::vector<BasicGemmBlocking<S>> weight_grad;  // per layer: delta^T x (weight gradient)
};
}  // namespace detail

/// Mutable per-call buffers of one MLP, sized for batches of up to `max_batch` rows.
/// Forward, backward and jvp with batch <= max_batch only write into these buffers.
/// The workspace fixes the precision of the passes run on it. A workspace belongs to
/// one thread at a time.
class MlpWorkspace {
 public:
  MlpWorkspace() = default;
  /// Allocates every buffer `mlp` needs for batches of up to `max_batch` samples.
  MlpWorkspace(const Mlp& mlp, Index max_batch, Precision precision = Precision::kDouble);

  /// Largest batch these buffers hold.
  Index max_batch() const { return max_batch_; }
  /// Rows of the last forward or jvp.
  Index batch() const { return batch_; }
  /// The precision of the passes.
  Precision precision() const { return precision_; }
  /// Output of the last forward or jvp (batch x output_dim).
  ConstBatchRef output() const;
  /// J_theta(output) v from the last jvp (batch x output_dim).
  ConstBatchRef tangent() const;
  /// dL/dX from the last backward with `input_grad` (batch x input_dim).
  ConstBatchRef input_grad() const;

 private:
  friend class Mlp;
  Index max_batch_ = 0;
  Index batch_ = 0;
  Precision precision_ = Precision::kDouble;
  detail::MlpBuffers<double> d_;  // the passes in double
  detail::MlpBuffers<float> f_;   // the passes in float (empty in double)
  // Float only: the rounded parameters and direction, the float gradient, and the
  // double copies of what output(), tangent() and input_grad() return.
  VecF theta_f_, v_f_, grad_f_;
  RowMat output_, tangent_out_, input_grad_out_;
};

/// The architecture of an MLP and the computations on it. Parameters are not owned:
/// every call takes a flat parameter vector `theta` of length num_params(), laid out
/// layer by layer as W (out x in, row-major) then b (out), i.e. the order of PyTorch's
/// parameters_to_vector on a Sequential of Linear layers. `theta` may be a segment of
/// a larger flat vector (a policy stores its log-std after the MLP's parameters).
/// An Mlp is immutable after construction and can be shared between threads.
/// Every product runs on the calling thread (see gemm.hpp) with whole-batch GEMMs.
class Mlp {
 public:
  Mlp() = default;
  /// Validates the sizes (all >= 1); throws InputError naming the bad field.
  explicit Mlp(const MlpSpec& spec);

  /// Sizes and activations.
  const MlpSpec& spec() const { return spec_; }
  /// Number of affine layers (hidden layers + 1).
  Index num_layers() const { return static_cast<Index>(layers_.size()); }
  /// Length of the flat parameter vector.
  Index num_params() const { return num_params_; }
  /// Input features per sample.
  Index input_dim() const { return spec_.input_dim; }
  /// Outputs per sample.
  Index output_dim() const { return spec_.output_dim; }
  /// Offset in theta of layer l's weights (0-based l), then of its biases.
  Index weight_offset(Index l) const { return layers_[l].weight_offset; }
  Index bias_offset(Index l) const { return layers_[l].bias_offset; }
  /// Fan-in and fan-out of layer l.
  Index fan_in(Index l) const { return layers_[l].in; }
  Index fan_out(Index l) const { return layers_[l].out; }

  /// Writes initial parameters into theta (length num_params()) from `rng`.
  /// The draws are layer by layer, weights row by row then biases: same seed, same theta.
  void init(VecRef theta, const InitParams& params, Rng& rng) const;

  /// Batched forward: x is batch x input_dim (batch <= ws.max_batch()); the result is
  /// ws.output(). Keeps what backward needs in ws.
  void forward(const ConstVecRef& theta, const ConstBatchRef& x, MlpWorkspace& ws) const;

  /// Backward after forward on the same theta and ws: adds d(sum_ij dy_ij y_ij)/dtheta
  /// to `grad` (length num_params(); not zeroed here). dy is batch x output_dim, the
  /// gradient of the loss with respect to the outputs. With `input_grad`, also stores
  /// dL/dX in ws.input_grad().
  void backward(const ConstVecRef& theta, const ConstBatchRef& dy, MlpWorkspace& ws, VecRef grad,
                bool input_grad = false) const;

  /// Forward-mode product along a parameter direction v (length num_params()): computes
  /// the forward pass (ws.output()) and J_theta(output) v (ws.tangent()) in one pass.
  /// backward may follow it as after forward.
  void jvp(const ConstVecRef& theta, const ConstVecRef& v, const ConstBatchRef& x,
           MlpWorkspace& ws) const;
  /// The tangent half of jvp alone: J_theta(output) v into ws.tangent(), from the forward
  /// pass that ws already holds (a forward or jvp on the same theta). Bit-identical to
  /// jvp's tangent; what the forward pass left (ws.output(), backward's inputs) is kept.
  void tangent(const ConstVecRef& theta, const ConstVecRef& v, MlpWorkspace& ws) const;

 private:
  struct Layer {
    Index in = 0, out = 0;
    Index weight_offset = 0, bias_offset = 0;
    Activation activation = Activation::kIdentity;
  };
  // One precision's passes on raw parameter pointers (theta, v, grad of num_params()).
  template <typename S>
  void forward_pass(const S* theta, detail::MlpBuffers<S>& buf, Index b) const;
  template <typename S>
  void backward_pass(const S* theta, detail::MlpBuffers<S>& buf, Index b, S* grad,
                     bool input_grad) const;
  template <typename S>
  void tangent_pass(const S* theta, const S* v, detail::MlpBuffers<S>& buf, Index b) const;
  void check_workspace(const MlpWorkspace& ws, const char* what) const;
  void check_batch(const ConstVecRef& theta, const ConstBatchRef& x, const MlpWorkspace& ws,
                   const char* what) const;

  MlpSpec spec_;
  std::vector<Layer> layers_;
  Index num_params_ = 0;
};

/// The architecture and parameters as JSON: sizes, activation names and the flat
/// parameter vector (exact doubles).
Json mlp_to_json(const Mlp& mlp, const ConstVecRef& theta);

/// Reads what mlp_to_json wrote. Throws InputError naming the bad field under `where`
/// (e.g. "policy.mlp.params": wrong length, not finite).
Mlp mlp_from_json(const Json& j, const std::string& where, Vec& theta);

}  // namespace mice::nn
