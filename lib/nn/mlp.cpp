#include "lib/nn/mlp.hpp"

#include <cmath>

#include "lib/error.hpp"
#include "lib/nn/gemm.hpp"
#include "lib/nn/json_vec.hpp"

namespace mice::nn {

namespace {

using Weights = Eigen::Map<RowMat>;
using Bias = Eigen::Map<Vec>;

template <typename S>
using BatchRefT = Eigen::Ref<Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
template <typename S>
using ConstBatchRefT =
    Eigen::Ref<const Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

// Applies the activation in place to a batch of pre-activations.
template <typename S>
void activate(Activation a, BatchRefT<S> z) {
  switch (a) {
    case Activation::kIdentity:
      break;
    case Activation::kTanh:
      // tanh z = 1 - 2 / (exp(2z) + 1): Eigen vectorizes exp for doubles but not tanh
      // (tens of times faster); absolute error within a few ulps of 1, exact limits.
      z.array() = S(1) - S(2) / ((S(2) * z.array()).exp() + S(1));
      break;
    case Activation::kRelu:
      z.array() = z.array().max(S(0));
      break;
    case Activation::kSigmoid:
      z.array() = S(1) / (S(1) + (-z.array()).exp());
      break;
  }
}

// Multiplies t elementwise by the activation's derivative, written in terms of the
// activation's output y (tanh' = 1 - y^2, sigmoid' = y (1 - y), relu' = [y > 0]).
template <typename S>
void times_derivative(Activation a, const ConstBatchRefT<S>& y, BatchRefT<S> t) {
  switch (a) {
    case Activation::kIdentity:
      break;
    case Activation::kTanh:
      t.array() *= S(1) - y.array().square();
      break;
    case Activation::kRelu:
      t.array() *= (y.array() > S(0)).template cast<S>();
      break;
    case Activation::kSigmoid:
      t.array() *= y.array() * (S(1) - y.array());
      break;
  }
}

// Sizes one precision's buffers for `mlp` and batches of up to `max_batch` rows.
template <typename S>
void size_buffers(detail::MlpBuffers<S>& buf, const Mlp& mlp, Index max_batch) {
  using Batch = typename detail::MlpBuffers<S>::Batch;
  buf.act.emplace_back(Batch::Zero(max_batch, mlp.input_dim()));
  for (Index l = 0; l < mlp.num_layers(); ++l) {
    buf.act.emplace_back(Batch::Zero(max_batch, mlp.fan_out(l)));
    buf.delta.emplace_back(Batch::Zero(max_batch, mlp.fan_out(l)));
    buf.tangent.emplace_back(Batch::Zero(max_batch, mlp.fan_out(l)));
    buf.forward.emplace_back(max_batch, mlp.fan_out(l), mlp.fan_in(l));
    buf.down.emplace_back(max_batch, mlp.fan_in(l), mlp.fan_out(l));
    buf.weight_grad.emplace_back(mlp.fan_out(l), mlp.fan_in(l), max_batch);
  }
  buf.input_grad = Batch::Zero(max_batch, mlp.input_dim());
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

// ---- workspace ----

MlpWorkspace::MlpWorkspace(const Mlp& mlp, Index max_batch, Precision precision)
    : max_batch_(max_batch), precision_(precision) {
  if (max_batch < 1) throw InputError("max_batch", "must be >= 1");
  if (precision == Precision::kDouble) {
    size_buffers(d_, mlp, max_batch);
    return;
  }
  size_buffers(f_, mlp, max_batch);
  theta_f_.setZero(mlp.num_params());
  v_f_.setZero(mlp.num_params());
  grad_f_.setZero(mlp.num_params());
  output_ = RowMat::Zero(max_batch, mlp.output_dim());
  tangent_out_ = RowMat::Zero(max_batch, mlp.output_dim());
  input_grad_out_ = RowMat::Zero(max_batch, mlp.input_dim());
}

ConstBatchRef MlpWorkspace::output() const {
  return (precision_ == Precision::kDouble ? d_.act.back() : output_).topRows(batch_);
}

ConstBatchRef MlpWorkspace::tangent() const {
  return (precision_ == Precision::kDouble ? d_.tangent.back() : tangent_out_).topRows(batch_);
}

ConstBatchRef MlpWorkspace::input_grad() const {
  return (precision_ == Precision::kDouble ? d_.input_grad : input_grad_out_).topRows(batch_);
}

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
  const auto widths_match = [this](const auto& act) {
    bool ok = static_cast<Index>(act.size()) == num_layers() + 1 && act[0].cols() == input_dim();
    for (Index l = 0; ok && l < num_layers(); ++l) ok = act[l + 1].cols() == layers_[l].out;
    return ok;
  };
  const bool ok = ws.precision_ == Precision::kDouble
                      ? widths_match(ws.d_.act)
                      : widths_match(ws.f_.act) && ws.theta_f_.size() == num_params_;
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

template <typename S>
void Mlp::forward_pass(const S* theta, detail::MlpBuffers<S>& buf, Index b) const {
  using ConstW = Eigen::Map<const typename detail::MlpBuffers<S>::Batch>;
  using ConstB = Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>;
  // Each layer: y = f(x W^T + b) on the whole batch.
  for (Index l = 0; l < num_layers(); ++l) {
    const Layer& layer = layers_[l];
    const ConstW w(theta + layer.weight_offset, layer.out, layer.in);
    const ConstB bias(theta + layer.bias_offset, layer.out);
    auto y = buf.act[l + 1].topRows(b);
    y.rowwise() = bias.transpose();
    gemm_abt(buf.act[l].topRows(b), w, y, buf.forward[l]);
    activate<S>(layer.activation, y);
  }
}

template <typename S>
void Mlp::backward_pass(const S* theta, detail::MlpBuffers<S>& buf, Index b, S* grad,
                        bool input_grad) const {
  using ConstW = Eigen::Map<const typename detail::MlpBuffers<S>::Batch>;
  using W = Eigen::Map<typename detail::MlpBuffers<S>::Batch>;
  using B = Eigen::Map<Eigen::Matrix<S, Eigen::Dynamic, 1>>;
  // Output layer: dL/dz = dL/dy * f'(z) (buf.delta[last] holds dL/dy).
  const Index last = num_layers() - 1;
  times_derivative<S>(layers_[last].activation, buf.act[last + 1].topRows(b),
                      buf.delta[last].topRows(b));

  // Walk back: accumulate dW = delta^T x and db = column sums, then pass delta down.
  for (Index l = last; l >= 0; --l) {
    const Layer& layer = layers_[l];
    const auto delta = buf.delta[l].topRows(b);
    W gw(grad + layer.weight_offset, layer.out, layer.in);
    B gb(grad + layer.bias_offset, layer.out);
    gemm_atb(delta, buf.act[l].topRows(b), gw, buf.weight_grad[l]);
    gb += delta.colwise().sum().transpose();

    const ConstW w(theta + layer.weight_offset, layer.out, layer.in);
    if (l > 0) {
      auto below = buf.delta[l - 1].topRows(b);
      below.setZero();
      gemm_ab(delta, w, below, buf.down[l]);
      times_derivative<S>(layers_[l - 1].activation, buf.act[l].topRows(b), below);
    } else if (input_grad) {
      auto dx = buf.input_grad.topRows(b);
      dx.setZero();
      gemm_ab(delta, w, dx, buf.down[l]);
    }
  }
}

template <typename S>
void Mlp::tangent_pass(const S* theta, const S* v, detail::MlpBuffers<S>& buf, Index b) const {
  using ConstW = Eigen::Map<const typename detail::MlpBuffers<S>::Batch>;
  using ConstB = Eigen::Map<const Eigen::Matrix<S, Eigen::Dynamic, 1>>;
  // Each layer: dy = f'(z) (dx W^T + x dW^T + db), with x and y from the forward pass.
  for (Index l = 0; l < num_layers(); ++l) {
    const Layer& layer = layers_[l];
    const ConstW w(theta + layer.weight_offset, layer.out, layer.in);
    const ConstW dw(v + layer.weight_offset, layer.out, layer.in);
    const ConstB dbias(v + layer.bias_offset, layer.out);
    auto t = buf.tangent[l].topRows(b);
    t.rowwise() = dbias.transpose();
    gemm_abt(buf.act[l].topRows(b), dw, t, buf.forward[l]);
    if (l > 0) gemm_abt(buf.tangent[l - 1].topRows(b), w, t, buf.forward[l]);
    times_derivative<S>(layer.activation, buf.act[l + 1].topRows(b), t);
  }
}

void Mlp::forward(const ConstVecRef& theta, const ConstBatchRef& x, MlpWorkspace& ws) const {
  check_batch(theta, x, ws, "forward");
  const Index b = x.rows();
  ws.batch_ = b;
  if (ws.precision_ == Precision::kDouble) {
    ws.d_.act[0].topRows(b) = x;
    forward_pass(theta.data(), ws.d_, b);
    return;
  }
  // Float: round the parameters and the input, run the layers, widen the output.
  ws.theta_f_ = theta.cast<float>();
  ws.f_.act[0].topRows(b) = x.cast<float>();
  forward_pass(ws.theta_f_.data(), ws.f_, b);
  ws.output_.topRows(b) = ws.f_.act.back().topRows(b).cast<double>();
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

  const Index last = num_layers() - 1;
  if (ws.precision_ == Precision::kDouble) {
    ws.d_.delta[last].topRows(b) = dy;
    backward_pass(theta.data(), ws.d_, b, grad.data(), input_grad);
    return;
  }
  // Float: the gradient of this call in float, then added to the double gradient.
  ws.theta_f_ = theta.cast<float>();
  ws.f_.delta[last].topRows(b) = dy.cast<float>();
  ws.grad_f_.setZero();
  backward_pass(ws.theta_f_.data(), ws.f_, b, ws.grad_f_.data(), input_grad);
  grad += ws.grad_f_.cast<double>();
  if (input_grad) ws.input_grad_out_.topRows(b) = ws.f_.input_grad.topRows(b).cast<double>();
}

void Mlp::jvp(const ConstVecRef& theta, const ConstVecRef& v, const ConstBatchRef& x,
              MlpWorkspace& ws) const {
  // The forward pass, then the tangent along v on it: y = f(z), z = x W^T + b, and
  // dy = f'(z) (dx W^T + x dW^T + db).
  forward(theta, x, ws);
  tangent(theta, v, ws);
}

void Mlp::tangent(const ConstVecRef& theta, const ConstVecRef& v, MlpWorkspace& ws) const {
  check_workspace(ws, "tangent");
  if (theta.size() != num_params_) throw InputError("tangent", "parameter vector has wrong length");
  if (v.size() != num_params_) throw InputError("tangent", "direction has wrong length");
  const Index b = ws.batch_;
  if (ws.precision_ == Precision::kDouble) {
    tangent_pass(theta.data(), v.data(), ws.d_, b);
    return;
  }
  ws.theta_f_ = theta.cast<float>();
  ws.v_f_ = v.cast<float>();
  tangent_pass(ws.theta_f_.data(), ws.v_f_.data(), ws.f_, b);
  ws.tangent_out_.topRows(b) = ws.f_.tangent.back().topRows(b).cast<double>();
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
  j["hidden_activation"] = name_of(mlp.spec().hidden_activation);
  j["output_activation"] = name_of(mlp.spec().output_activation);
  j["params"] = vec_to_json(theta);
  return j;
}

Mlp mlp_from_json(const Json& j, const std::string& where, Vec& theta) {
  MlpSpec spec;
  spec.input_dim = json_to_index(j, "input_dim", where, 1);
  spec.output_dim = json_to_index(j, "output_dim", where, 1);

  // Hidden widths: an array of positive integers.
  const std::string hidden_name = field_name(where, "hidden");
  const Json* it = &json_member(j, "hidden", where);
  if (!it->is_array()) throw InputError(hidden_name, "expected an array of integers");
  spec.hidden.clear();
  for (std::size_t i = 0; i < it->size(); ++i) {
    const Json& e = (*it)[i];
    if (!e.is_number_integer() || e.get<Index>() < 1) {
      throw InputError(hidden_name + "[" + std::to_string(i) + "]", "expected an integer >= 1");
    }
    spec.hidden.push_back(e.get<Index>());
  }

  spec.hidden_activation = parse_enum<nn::Activation>(
      json_get<std::string>(j, "hidden_activation", where), field_name(where, "hidden_activation"));
  spec.output_activation = parse_enum<nn::Activation>(
      json_get<std::string>(j, "output_activation", where), field_name(where, "output_activation"));
  Mlp mlp(spec);
  theta = json_to_vec(j, "params", where, mlp.num_params());
  return mlp;
}

}  // namespace mice::nn
