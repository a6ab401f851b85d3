#include "lib/nn/mlp.hpp"

#include <cmath>

#include "lib/error.hpp"
#include "lib/nn/gemm.hpp"
#include "lib/nn/json_vec.hpp"

namespace mice::nn {

namespace {

using ConstWeights = Eigen::Map<const RowMat>;
using Weights = Eigen::Map<RowMat>;
using ConstBias = Eigen::Map<const Vec>;
using Bias = Eigen::Map<Vec>;

// Applies the activation in place to a batch of pre-activations.
void activate(Activation a, BatchRef z) {
  switch (a) {
    case Activation::kIdentity:
      break;
    case Activation::kTanh:
      // tanh z = 1 - 2 / (exp(2z) + 1): Eigen vectorizes exp for doubles but not tanh
      // (tens of times faster); absolute error within a few ulps of 1, exact limits.
      z.array() = 1.0 - 2.0 / ((2.0 * z.array()).exp() + 1.0);
      break;
    case Activation::kRelu:
      z.array() = z.array().max(0.0);
      break;
    case Activation::kSigmoid:
      z.array() = 1.0 / (1.0 + (-z.array()).exp());
      break;
  }
}

// Multiplies t elementwise by the activation's derivative, written in terms of the
// activation's output y (tanh' = 1 - y^2, sigmoid' = y (1 - y), relu' = [y > 0]).
void times_derivative(Activation a, const ConstBatchRef& y, BatchRef t) {
  switch (a) {
    case Activation::kIdentity:
      break;
    case Activation::kTanh:
      t.array() *= 1.0 - y.array().square();
      break;
    case Activation::kRelu:
      t.array() *= (y.array() > 0.0).cast<double>();
      break;
    case Activation::kSigmoid:
      t.array() *= y.array() * (1.0 - y.array());
      break;
  }
}

// Fills an out x in matrix with orthonormal rows or columns (whichever are fewer),
// from the QR factorization of a Gaussian matrix with the signs of diag(R) folded in.
RowMat orthogonal(Index out, Index in, Rng& rng) {
  const bool tall = out >= in;
  const Index rows = tall ? out : in, cols = tall ? in : out;
  Mat g(rows, cols);
  for (Index i = 0; i < rows; ++i) {
    for (Index j = 0; j < cols; ++j) g(i, j) = normal(rng);
  }
  const Eigen::HouseholderQR<Mat> qr(g);
  Mat q = qr.householderQ() * Mat::Identity(rows, cols);
  const Mat r = qr.matrixQR().topRows(cols).triangularView<Eigen::Upper>();
  for (Index j = 0; j < cols; ++j) {
    if (r(j, j) < 0.0) q.col(j) *= -1.0;
  }
  return tall ? RowMat(q) : RowMat(q.transpose());
}

}  // namespace

std::string to_string(Activation a) {
  switch (a) {
    case Activation::kIdentity:
      return "identity";
    case Activation::kTanh:
      return "tanh";
    case Activation::kRelu:
      return "relu";
    case Activation::kSigmoid:
      return "sigmoid";
  }
  return "identity";
}

Activation activation_from_string(const std::string& name, const std::string& where) {
  for (Activation a :
       {Activation::kIdentity, Activation::kTanh, Activation::kRelu, Activation::kSigmoid}) {
    if (name == to_string(a)) return a;
  }
  throw InputError(where,
                   "unknown activation '" + name + "' (expected identity, tanh, relu or sigmoid)");
}

// ---- workspace ----

MlpWorkspace::MlpWorkspace(const Mlp& mlp, Index max_batch) : max_batch_(max_batch) {
  if (max_batch < 1) throw InputError("max_batch", "must be >= 1");
  act_.emplace_back(RowMat::Zero(max_batch, mlp.input_dim()));
  for (Index l = 0; l < mlp.num_layers(); ++l) {
    act_.emplace_back(RowMat::Zero(max_batch, mlp.fan_out(l)));
    delta_.emplace_back(RowMat::Zero(max_batch, mlp.fan_out(l)));
    tangent_.emplace_back(RowMat::Zero(max_batch, mlp.fan_out(l)));
    forward_.emplace_back(max_batch, mlp.fan_out(l), mlp.fan_in(l));
    down_.emplace_back(max_batch, mlp.fan_in(l), mlp.fan_out(l));
    weight_grad_.emplace_back(mlp.fan_out(l), mlp.fan_in(l), max_batch);
  }
  input_grad_ = RowMat::Zero(max_batch, mlp.input_dim());
}

ConstBatchRef MlpWorkspace::output() const { return act_.back().topRows(batch_); }

ConstBatchRef MlpWorkspace::tangent() const { return tangent_.back().topRows(batch_); }

ConstBatchRef MlpWorkspace::input_grad() const { return input_grad_.topRows(batch_); }

// ---- architecture ----

Mlp::Mlp(const MlpSpec& spec) : spec_(spec) {
  if (spec.input_dim < 1) throw InputError("input_dim", "must be >= 1");
  if (spec.output_dim < 1) throw InputError("output_dim", "must be >= 1");
  for (std::size_t i = 0; i < spec.hidden.size(); ++i) {
    if (spec.hidden[i] < 1) throw InputError("hidden[" + std::to_string(i) + "]", "must be >= 1");
  }

  // Lay the layers out one after the other: W (out x in, row-major), then b.
  Index in = spec.input_dim;
  for (std::size_t i = 0; i <= spec.hidden.size(); ++i) {
    const bool last = i == spec.hidden.size();
    Layer layer;
    layer.in = in;
    layer.out = last ? spec.output_dim : spec.hidden[i];
    layer.activation = last ? spec.output_activation : spec.hidden_activation;
    layer.weight_offset = num_params_;
    layer.bias_offset = num_params_ + layer.in * layer.out;
    num_params_ = layer.bias_offset + layer.out;
    layers_.push_back(layer);
    in = layer.out;
  }
}

void Mlp::check_workspace(const MlpWorkspace& ws, const char* what) const {
  // The products write through raw pointers: the buffers must have this MLP's widths.
  bool ok = static_cast<Index>(ws.act_.size()) == num_layers() + 1 &&
            ws.act_[0].cols() == spec_.input_dim;
  for (Index l = 0; ok && l < num_layers(); ++l) {
    ok = ws.act_[l + 1].cols() == layers_[l].out;
  }
  if (!ok) throw InputError(what, "workspace was made for a different MLP");
}

void Mlp::check_batch(const ConstVecRef& theta, const ConstBatchRef& x, const MlpWorkspace& ws,
                      const char* what) const {
  check_workspace(ws, what);
  if (theta.size() != num_params_) {
    throw InputError(what, "parameter vector has " + std::to_string(theta.size()) +
                               " entries, expected " + std::to_string(num_params_));
  }
  if (x.cols() != spec_.input_dim) {
    throw InputError(what, "input has " + std::to_string(x.cols()) + " columns, expected " +
                               std::to_string(spec_.input_dim));
  }
  if (x.rows() > ws.max_batch_) {
    throw InputError(what, "batch of " + std::to_string(x.rows()) +
                               " rows does not fit the workspace (max " +
                               std::to_string(ws.max_batch_) + ")");
  }
}

void Mlp::init(VecRef theta, const InitParams& params, Rng& rng) const {
  if (theta.size() != num_params_) throw InputError("init", "parameter vector has wrong length");
  for (Index l = 0; l < num_layers(); ++l) {
    const Layer& layer = layers_[l];
    Weights w(theta.data() + layer.weight_offset, layer.out, layer.in);
    Bias b(theta.data() + layer.bias_offset, layer.out);

    // Draw the weights, then the biases, of this layer.
    switch (params.scheme) {
      case InitScheme::kTorchDefault: {
        const double bound = 1.0 / std::sqrt(static_cast<double>(layer.in));
        for (Index i = 0; i < w.size(); ++i) w.data()[i] = uniform(rng, -bound, bound);
        for (Index i = 0; i < b.size(); ++i) b[i] = uniform(rng, -bound, bound);
        break;
      }
      case InitScheme::kXavierUniform: {
        const double bound =
            params.gain * std::sqrt(6.0 / static_cast<double>(layer.in + layer.out));
        for (Index i = 0; i < w.size(); ++i) w.data()[i] = uniform(rng, -bound, bound);
        b.setZero();
        break;
      }
      case InitScheme::kOrthogonal:
        w = params.gain * orthogonal(layer.out, layer.in, rng);
        b.setZero();
        break;
    }
    if (l + 1 == num_layers()) w *= params.output_scale;
  }
}

// ---- forward, backward, jvp ----

void Mlp::forward(const ConstVecRef& theta, const ConstBatchRef& x, MlpWorkspace& ws) const {
  check_batch(theta, x, ws, "forward");
  const Index b = x.rows();
  ws.batch_ = b;
  ws.act_[0].topRows(b) = x;

  // Each layer: y = f(x W^T + b) on the whole batch.
  for (Index l = 0; l < num_layers(); ++l) {
    const Layer& layer = layers_[l];
    const ConstWeights w(theta.data() + layer.weight_offset, layer.out, layer.in);
    const ConstBias bias(theta.data() + layer.bias_offset, layer.out);
    auto y = ws.act_[l + 1].topRows(b);
    y.rowwise() = bias.transpose();
    gemm_abt(ws.act_[l].topRows(b), w, y, ws.forward_[l]);
    activate(layer.activation, y);
  }
}

void Mlp::backward(const ConstVecRef& theta, const ConstBatchRef& dy, MlpWorkspace& ws, VecRef grad,
                   bool input_grad) const {
  check_workspace(ws, "backward");
  const Index b = ws.batch_;
  if (theta.size() != num_params_)
    throw InputError("backward", "parameter vector has wrong length");
  if (dy.rows() != b || dy.cols() != spec_.output_dim) {
    throw InputError("backward", "output gradient must be " + std::to_string(b) + " x " +
                                     std::to_string(spec_.output_dim) +
                                     " (the batch of the last forward)");
  }
  if (grad.size() != num_params_) throw InputError("backward", "gradient has wrong length");

  // Output layer: dL/dz = dL/dy * f'(z).
  const Index last = num_layers() - 1;
  ws.delta_[last].topRows(b) = dy;
  times_derivative(layers_[last].activation, ws.act_[last + 1].topRows(b),
                   ws.delta_[last].topRows(b));

  // Walk back: accumulate dW = delta^T x and db = column sums, then pass delta down.
  for (Index l = last; l >= 0; --l) {
    const Layer& layer = layers_[l];
    const auto delta = ws.delta_[l].topRows(b);
    Weights gw(grad.data() + layer.weight_offset, layer.out, layer.in);
    Bias gb(grad.data() + layer.bias_offset, layer.out);
    gemm_atb(delta, ws.act_[l].topRows(b), gw, ws.weight_grad_[l]);
    gb += delta.colwise().sum().transpose();

    const ConstWeights w(theta.data() + layer.weight_offset, layer.out, layer.in);
    if (l > 0) {
      auto below = ws.delta_[l - 1].topRows(b);
      below.setZero();
      gemm_ab(delta, w, below, ws.down_[l]);
      times_derivative(layers_[l - 1].activation, ws.act_[l].topRows(b), below);
    } else if (input_grad) {
      auto dx = ws.input_grad_.topRows(b);
      dx.setZero();
      gemm_ab(delta, w, dx, ws.down_[l]);
    }
  }
}

void Mlp::jvp(const ConstVecRef& theta, const ConstVecRef& v, const ConstBatchRef& x,
              MlpWorkspace& ws) const {
  check_batch(theta, x, ws, "jvp");
  if (v.size() != num_params_) throw InputError("jvp", "direction has wrong length");
  const Index b = x.rows();
  ws.batch_ = b;
  ws.act_[0].topRows(b) = x;

  // Each layer: y = f(z), z = x W^T + b, and dy = f'(z) (dx W^T + x dW^T + db).
  for (Index l = 0; l < num_layers(); ++l) {
    const Layer& layer = layers_[l];
    const ConstWeights w(theta.data() + layer.weight_offset, layer.out, layer.in);
    const ConstBias bias(theta.data() + layer.bias_offset, layer.out);
    const ConstWeights dw(v.data() + layer.weight_offset, layer.out, layer.in);
    const ConstBias dbias(v.data() + layer.bias_offset, layer.out);
    const auto x_in = ws.act_[l].topRows(b);
    auto y = ws.act_[l + 1].topRows(b);
    auto t = ws.tangent_[l].topRows(b);

    y.rowwise() = bias.transpose();
    gemm_abt(x_in, w, y, ws.forward_[l]);
    activate(layer.activation, y);

    t.rowwise() = dbias.transpose();
    gemm_abt(x_in, dw, t, ws.forward_[l]);
    if (l > 0) gemm_abt(ws.tangent_[l - 1].topRows(b), w, t, ws.forward_[l]);
    times_derivative(layer.activation, y, t);
  }
}

void Mlp::tangent(const ConstVecRef& theta, const ConstVecRef& v, MlpWorkspace& ws) const {
  check_workspace(ws, "tangent");
  if (theta.size() != num_params_) throw InputError("tangent", "parameter vector has wrong length");
  if (v.size() != num_params_) throw InputError("tangent", "direction has wrong length");
  const Index b = ws.batch_;

  // Each layer: dy = f'(z) (dx W^T + x dW^T + db), with x and y from the forward pass.
  for (Index l = 0; l < num_layers(); ++l) {
    const Layer& layer = layers_[l];
    const ConstWeights w(theta.data() + layer.weight_offset, layer.out, layer.in);
    const ConstWeights dw(v.data() + layer.weight_offset, layer.out, layer.in);
    const ConstBias dbias(v.data() + layer.bias_offset, layer.out);
    auto t = ws.tangent_[l].topRows(b);
    t.rowwise() = dbias.transpose();
    gemm_abt(ws.act_[l].topRows(b), dw, t, ws.forward_[l]);
    if (l > 0) gemm_abt(ws.tangent_[l - 1].topRows(b), w, t, ws.forward_[l]);
    times_derivative(layer.activation, ws.act_[l + 1].topRows(b), t);
  }
}

// ---- serialization ----

Json mlp_to_json(const Mlp& mlp, const ConstVecRef& theta) {
  if (theta.size() != mlp.num_params()) {
    throw InputError("mlp_to_json", "parameter vector has wrong length");
  }
  Json j;
  j["input_dim"] = mlp.spec().input_dim;
  j["hidden"] = mlp.spec().hidden;
  j["output_dim"] = mlp.spec().output_dim;
  j["hidden_activation"] = to_string(mlp.spec().hidden_activation);
  j["output_activation"] = to_string(mlp.spec().output_activation);
  j["params"] = vec_to_json(theta);
  return j;
}

Mlp mlp_from_json(const Json& j, const std::string& where, Vec& theta) {
  MlpSpec spec;
  spec.input_dim = json_to_index(j, "input_dim", where, 1);
  spec.output_dim = json_to_index(j, "output_dim", where, 1);

  // Hidden widths: an array of positive integers.
  const std::string hidden_name = field_name(where, "hidden");
  const auto it = j.find("hidden");
  if (it == j.end()) throw InputError(hidden_name, "missing field");
  if (!it->is_array()) throw InputError(hidden_name, "expected an array of integers");
  spec.hidden.clear();
  for (std::size_t i = 0; i < it->size(); ++i) {
    const Json& e = (*it)[i];
    if (!e.is_number_integer() || e.get<Index>() < 1) {
      throw InputError(hidden_name + "[" + std::to_string(i) + "]", "expected an integer >= 1");
    }
    spec.hidden.push_back(e.get<Index>());
  }

  spec.hidden_activation = activation_from_string(
      json_get<std::string>(j, "hidden_activation", where), field_name(where, "hidden_activation"));
  spec.output_activation = activation_from_string(
      json_get<std::string>(j, "output_activation", where), field_name(where, "output_activation"));
  Mlp mlp(spec);
  theta = json_to_vec(j, "params", where, mlp.num_params());
  return mlp;
}

}  // namespace mice::nn
