// Tests for lib/nn/mlp: gradients against central differences, the Jacobian-vector
// product, initialization, serialization and the absence of heap allocation.
// Source: lib/nn/mlp.cpp.
#include <catch2/catch.hpp>
#include <cstring>

#include "lib/error.hpp"
#include "lib/nn/mlp.hpp"
#include "tests/lib/nn/fd.hpp"

using namespace mice;
using namespace mice::nn;
using namespace mice::nn::test;

namespace {

// Gradient checks use h = 1e-5; with O(1) values the central-difference error is
// about 1e-10, so a relative error below 1e-6 leaves a wide margin.
constexpr double kGradTol = 1e-6;

const Activation kAll[] = {Activation::kIdentity, Activation::kTanh, Activation::kRelu,
                           Activation::kSigmoid};

MlpSpec spec_of(Index in, std::vector<Index> hidden, Index out, Activation h, Activation o) {
  MlpSpec s;
  s.input_dim = in;
  s.hidden = std::move(hidden);
  s.output_dim = out;
  s.hidden_activation = h;
  s.output_activation = o;
  return s;
}

// L(theta, X) = sum_ij C_ij y_ij(theta, X): a scalar whose gradient is backward(C).
double weighted_output(const Mlp& mlp, const Vec& theta, const RowMat& x, const RowMat& c) {
  MlpWorkspace ws(mlp, x.rows());
  mlp.forward(theta, x, ws);
  return (ws.output().array() * c.array()).sum();
}

// Checks backward's parameter and input gradients of sum C .* y against central
// differences for one architecture.
void check_gradients(const MlpSpec& spec, std::uint64_t seed) {
  Rng rng(seed);
  const Mlp mlp(spec);
  Vec theta(mlp.num_params());
  mlp.init(theta, {}, rng);
  theta += random_vector(theta.size(), rng, 0.1);  // nonzero biases everywhere
  const Index b = 5;
  const RowMat x = random_matrix(b, spec.input_dim, rng);
  const RowMat c = random_matrix(b, spec.output_dim, rng);

  // Analytic gradients.
  MlpWorkspace ws(mlp, 8);
  mlp.forward(theta, x, ws);
  Vec grad = Vec::Zero(mlp.num_params());
  mlp.backward(theta, c, ws, grad, true);
  const RowMat dx = ws.input_grad();

  // Numeric gradients.
  const Vec num_theta =
      numeric_gradient([&](const Vec& t) { return weighted_output(mlp, t, x, c); }, theta);
  const Vec num_x = numeric_gradient(
      [&](const Vec& xv) {
        const RowMat xm = Eigen::Map<const RowMat>(xv.data(), b, spec.input_dim);
        return weighted_output(mlp, theta, xm, c);
      },
      flat(x));
  INFO("hidden " << name_of(spec.hidden_activation) << ", output "
                 << name_of(spec.output_activation));
  CHECK(rel_error(grad, num_theta) < kGradTol);
  CHECK(rel_error(flat(dx), num_x) < kGradTol);
}

}  // namespace

TEST_CASE("each activation as a single layer matches central differences", "[nn][mlp]") {
  for (Activation a : kAll) check_gradients(spec_of(4, {}, 3, Activation::kIdentity, a), 11);
}

TEST_CASE("each activation as hidden layers of a deep MLP matches central differences",
          "[nn][mlp]") {
  for (Activation h : kAll) {
    for (Activation o : kAll) check_gradients(spec_of(3, {6, 5}, 2, h, o), 12);
  }
}

TEST_CASE("the default 64x64 tanh MLP matches central differences", "[nn][mlp]") {
  check_gradients(spec_of(11, {64, 64}, 3, Activation::kTanh, Activation::kIdentity), 13);
}

TEST_CASE("backward accumulates into the gradient instead of overwriting it", "[nn][mlp]") {
  Rng rng(5);
  const Mlp mlp(spec_of(3, {4}, 2, Activation::kTanh, Activation::kIdentity));
  Vec theta(mlp.num_params());
  mlp.init(theta, {}, rng);
  const RowMat x = random_matrix(3, 3, rng), c = random_matrix(3, 2, rng);
  MlpWorkspace ws(mlp, 3);
  mlp.forward(theta, x, ws);
  Vec once = Vec::Zero(mlp.num_params()), twice = Vec::Zero(mlp.num_params());
  mlp.backward(theta, c, ws, once);
  mlp.backward(theta, c, ws, twice);
  mlp.backward(theta, c, ws, twice);
  CHECK((twice - 2.0 * once).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("jvp equals central differences of the forward pass along v", "[nn][mlp]") {
  for (Activation h : kAll) {
    Rng rng(21);
    const Mlp mlp(spec_of(5, {7, 6}, 3, h, Activation::kSigmoid));
    Vec theta(mlp.num_params());
    mlp.init(theta, {}, rng);
    const Vec v = random_vector(mlp.num_params(), rng);
    const RowMat x = random_matrix(4, 5, rng);

    MlpWorkspace ws(mlp, 4);
    mlp.jvp(theta, v, x, ws);
    const RowMat tangent = ws.tangent();
    const RowMat out_jvp = ws.output();

    // (f(theta + h v) - f(theta - h v)) / 2h, and the plain forward output.
    const double step = 1e-5;
    mlp.forward(theta + step * v, x, ws);
    const RowMat up = ws.output();
    mlp.forward(theta - step * v, x, ws);
    const RowMat down = ws.output();
    mlp.forward(theta, x, ws);
    INFO("hidden " << name_of(h));
    CHECK(rel_error(flat(tangent), flat((up - down) / (2.0 * step))) < kGradTol);
    CHECK(flat(out_jvp) == flat(ws.output()));
  }
}

TEST_CASE("jvp and backward are adjoint: <u, J v> = <J^T u, v>", "[nn][mlp]") {
  Rng rng(22);
  const Mlp mlp(spec_of(11, {64, 64}, 3, Activation::kTanh, Activation::kIdentity));
  Vec theta(mlp.num_params());
  mlp.init(theta, {}, rng);
  const Vec v = random_vector(mlp.num_params(), rng);
  const RowMat x = random_matrix(32, 11, rng), u = random_matrix(32, 3, rng);
  MlpWorkspace ws(mlp, 32);
  mlp.jvp(theta, v, x, ws);
  const double lhs = (u.array() * ws.tangent().array()).sum();
  Vec jtu = Vec::Zero(mlp.num_params());
  mlp.backward(theta, u, ws, jtu);
  CHECK(std::abs(lhs - jtu.dot(v)) < 1e-10 * std::max(1.0, std::abs(lhs)));
}

TEST_CASE("parameter layout is PyTorch's: W (out x in, row-major) then b per layer", "[nn][mlp]") {
  const Mlp mlp(spec_of(2, {3}, 1, Activation::kRelu, Activation::kIdentity));
  REQUIRE(mlp.num_params() == 2 * 3 + 3 + 3 * 1 + 1);
  // W1 = [[1,2],[3,4],[5,6]], b1 = [-1, 0, 1], W2 = [1, -1, 2], b2 = 0.5.
  Vec theta(13);
  theta << 1, 2, 3, 4, 5, 6, -1, 0, 1, 1, -1, 2, 0.5;
  RowMat x(1, 2);
  x << 1.0, -1.0;
  MlpWorkspace ws(mlp, 1);
  mlp.forward(theta, x, ws);
  // Hidden: relu([1-2-1, 3-4+0, 5-6+1]) = relu([-2, -1, 0]) = 0; output = 0.5.
  CHECK(ws.output()(0, 0) == 0.5);
  x << 2.0, 0.0;
  mlp.forward(theta, x, ws);
  // Hidden: relu([2-1, 6, 10+1]) = [1, 6, 11]; output = 1 - 6 + 22 + 0.5 = 17.5.
  CHECK(ws.output()(0, 0) == 17.5);
}

TEST_CASE("initialization: same seed same parameters, bounds of each scheme", "[nn][mlp]") {
  const Mlp mlp(spec_of(11, {64, 64}, 3, Activation::kTanh, Activation::kIdentity));
  Vec a(mlp.num_params()), b(mlp.num_params()), c(mlp.num_params());
  Rng r1(7), r2(7), r3(8);
  mlp.init(a, {}, r1);
  mlp.init(b, {}, r2);
  mlp.init(c, {}, r3);
  CHECK(a == b);
  CHECK(a != c);

  // PyTorch default: weights and biases within 1/sqrt(fan_in), spread over the range.
  for (Index l = 0; l < mlp.num_layers(); ++l) {
    const double bound = 1.0 / std::sqrt(static_cast<double>(mlp.fan_in(l)));
    const auto layer =
        a.segment(mlp.weight_offset(l), mlp.fan_in(l) * mlp.fan_out(l) + mlp.fan_out(l));
    CHECK(layer.cwiseAbs().maxCoeff() <= bound);
    CHECK(layer.cwiseAbs().maxCoeff() > 0.9 * bound);
  }

  // Orthogonal with gain 2 and output scale 0.01: W W^T = 4 I (rows <= cols) or
  // W^T W = 4 I, last layer scaled by 0.01, zero biases.
  InitParams ortho;
  ortho.scheme = InitScheme::kOrthogonal;
  ortho.gain = 2.0;
  ortho.output_scale = 0.01;
  Rng r4(9);
  mlp.init(a, ortho, r4);
  for (Index l = 0; l < mlp.num_layers(); ++l) {
    const Eigen::Map<const RowMat> w(a.data() + mlp.weight_offset(l), mlp.fan_out(l),
                                     mlp.fan_in(l));
    const double g = 2.0 * (l + 1 == mlp.num_layers() ? 0.01 : 1.0);
    const Mat gram = w.rows() <= w.cols() ? Mat(w * w.transpose()) : Mat(w.transpose() * w);
    CHECK((gram - g * g * Mat::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff() < 1e-12);
    CHECK(a.segment(mlp.bias_offset(l), mlp.fan_out(l)).isZero(0.0));
  }

  // Xavier uniform: weights within gain * sqrt(6 / (in + out)), zero biases.
  InitParams xavier;
  xavier.scheme = InitScheme::kXavierUniform;
  Rng r5(10);
  mlp.init(a, xavier, r5);
  for (Index l = 0; l < mlp.num_layers(); ++l) {
    const double bound = std::sqrt(6.0 / static_cast<double>(mlp.fan_in(l) + mlp.fan_out(l)));
    const auto w = a.segment(mlp.weight_offset(l), mlp.fan_in(l) * mlp.fan_out(l));
    CHECK(w.cwiseAbs().maxCoeff() <= bound);
    CHECK(w.cwiseAbs().maxCoeff() > 0.9 * bound);
    CHECK(a.segment(mlp.bias_offset(l), mlp.fan_out(l)).isZero(0.0));
  }
}

TEST_CASE("MLP JSON round trip is bit-exact", "[nn][mlp]") {
  const Mlp mlp(spec_of(4, {5, 3}, 2, Activation::kRelu, Activation::kSigmoid));
  Vec theta(mlp.num_params());
  Rng rng(3);
  mlp.init(theta, {}, rng);
  theta[0] = 1.0 / 3.0;
  theta[1] = -5e-310;  // subnormal
  const std::string text = mlp_to_json(mlp, theta).dump();
  Vec back;
  const Mlp copy = mlp_from_json(Json::parse(text), "net", back);
  CHECK(copy.spec().hidden == mlp.spec().hidden);
  CHECK(copy.spec().hidden_activation == Activation::kRelu);
  CHECK(copy.spec().output_activation == Activation::kSigmoid);
  REQUIRE(back.size() == theta.size());
  CHECK(std::memcmp(back.data(), theta.data(), sizeof(double) * theta.size()) == 0);
}

TEST_CASE("bad MLP JSON gives InputError naming the field", "[nn][mlp]") {
  const Mlp mlp(spec_of(2, {3}, 1, Activation::kTanh, Activation::kIdentity));
  const Json good = mlp_to_json(mlp, Vec::Zero(mlp.num_params()));
  Vec theta;
  auto fails_with = [&](Json j, const std::string& text) {
    try {
      mlp_from_json(j, "critic.mlp", theta);
      FAIL("no error for " << text);
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Catch::Contains(text));
    }
  };
  Json j = good;
  j.erase("params");
  fails_with(j, "critic.mlp.params: missing field");
  j = good;
  j["params"].push_back(1.0);
  fails_with(j, "critic.mlp.params: expected 13 entries, found 14");
  j = good;
  j["params"][2] = "x";
  fails_with(j, "critic.mlp.params[2]");
  j = good;
  j["hidden_activation"] = "gelu";
  fails_with(j, "critic.mlp.hidden_activation: unknown value 'gelu'");
  j = good;
  j["hidden"] = Json::array({3, 0});
  fails_with(j, "critic.mlp.hidden[1]");
  j = good;
  j["input_dim"] = 0;
  fails_with(j, "critic.mlp.input_dim: must be >= 1");
}

TEST_CASE("float passes agree with double ones to float rounding", "[nn][mlp][precision]") {
  for (Activation h : kAll) {
    Rng rng(23);
    const Mlp mlp(spec_of(11, {64, 64}, 3, h, Activation::kIdentity));
    Vec theta(mlp.num_params());
    mlp.init(theta, {}, rng);
    const Vec v = random_vector(mlp.num_params(), rng);
    const RowMat x = random_matrix(50, 11, rng), dy = random_matrix(50, 3, rng);

    // The same calls in each precision.
    struct Result {
      RowMat out, tangent, dx;
      Vec grad;
    };
    const auto run = [&](Precision p) {
      MlpWorkspace ws(mlp, 64, p);
      Result r;
      mlp.jvp(theta, v, x, ws);
      r.out = ws.output();
      r.tangent = ws.tangent();
      r.grad = Vec::Constant(mlp.num_params(), 0.5);  // backward adds to what is there
      mlp.backward(theta, dy, ws, r.grad, true);
      r.dx = ws.input_grad();
      return r;
    };
    const Result d = run(Precision::kDouble), f = run(Precision::kFloat);

    // Float rounding (2^-24 ~ 6e-8 per operation, 64-term sums) and no more; and not
    // bit-identical, so the float path really ran.
    INFO("hidden " << name_of(h));
    CHECK(rel_error(flat(f.out), flat(d.out)) < 1e-5);
    CHECK(rel_error(flat(f.tangent), flat(d.tangent)) < 1e-5);
    CHECK(rel_error(f.grad, d.grad) < 1e-5);
    CHECK(rel_error(flat(f.dx), flat(d.dx)) < 1e-5);
    CHECK(flat(f.out) != flat(d.out));
  }
}

TEST_CASE("precision names round-trip and bad ones are rejected", "[nn][mlp][precision]") {
  for (Precision p : {Precision::kDouble, Precision::kFloat})
    CHECK(parse_enum<nn::Precision>(name_of(p), "precision") == p);
  CHECK_THROWS_WITH(
      parse_enum<nn::Precision>("half", "key precision"),
      Catch::Contains("key precision") && Catch::Contains("expected one of: double, float"));
}

TEST_CASE("forward, backward and jvp allocate nothing for batches up to the workspace size",
          "[nn][mlp][alloc]") {
  // The counter sees allocations at all (so the test below can fail).
  AllocationCounter::start();
  { volatile Vec probe = Vec::Zero(100); }
  CHECK(AllocationCounter::stop() > 0);

  const Mlp mlp(spec_of(11, {64, 64}, 3, Activation::kTanh, Activation::kIdentity));
  Vec theta(mlp.num_params()), grad = Vec::Zero(mlp.num_params());
  Rng rng(1);
  mlp.init(theta, {}, rng);
  const Vec v = random_vector(mlp.num_params(), rng);
  const Index max_batch = 20000;  // an OmniSafe epoch (docs/parity.md 1.6)
  const RowMat x = random_matrix(max_batch, 11, rng), dy = random_matrix(max_batch, 3, rng);
  MlpWorkspace ws(mlp, max_batch);
  const double* out_data = ws.output().data();

  MlpWorkspace wsf(mlp, max_batch, Precision::kFloat);
  const double* out_data_f = wsf.output().data();

  for (Index b : {Index(1), Index(10), Index(64), Index(1000), max_batch}) {
    AllocationCounter::start();
    mlp.forward(theta, x.topRows(b), ws);
    mlp.backward(theta, dy.topRows(b), ws, grad, true);
    mlp.jvp(theta, v, x.topRows(b), ws);
    mlp.forward(theta, x.topRows(b), wsf);
    mlp.backward(theta, dy.topRows(b), wsf, grad, true);
    mlp.jvp(theta, v, x.topRows(b), wsf);
    const long count = AllocationCounter::stop();
    INFO("batch " << b);
    CHECK(count == 0);
    CHECK(ws.output().data() == out_data);
    CHECK(wsf.output().data() == out_data_f);
  }
}

TEST_CASE("mismatched sizes are rejected before any buffer is touched", "[nn][mlp]") {
  const Mlp mlp(spec_of(3, {4}, 2, Activation::kTanh, Activation::kIdentity));
  const Mlp other(spec_of(3, {5}, 2, Activation::kTanh, Activation::kIdentity));
  const Vec theta = Vec::Zero(mlp.num_params());
  MlpWorkspace ws(mlp, 4), wrong(other, 4);
  CHECK_THROWS_WITH(mlp.forward(theta, RowMat::Zero(5, 3), ws),
                    Catch::Contains("does not fit the workspace"));
  CHECK_THROWS_WITH(mlp.forward(theta, RowMat::Zero(2, 4), ws), Catch::Contains("columns"));
  CHECK_THROWS_WITH(mlp.forward(theta, RowMat::Zero(2, 3), wrong),
                    Catch::Contains("different MLP"));
  CHECK_THROWS_WITH(mlp.forward(Vec::Zero(3), RowMat::Zero(2, 3), ws),
                    Catch::Contains("parameter vector"));
  mlp.forward(theta, RowMat::Zero(2, 3), ws);
  Vec grad = Vec::Zero(mlp.num_params());
  CHECK_THROWS_AS(mlp.backward(theta, RowMat::Zero(3, 2), ws, grad), InputError);
}

TEST_CASE("each activation matches its definition, including far tails", "[nn][mlp]") {
  const std::vector<double> xs = {-800.0, -30.0, -2.5, -1e-9, 0.0, 1e-9, 0.7, 30.0, 800.0};
  RowMat x(static_cast<Index>(xs.size()), 1);
  for (std::size_t i = 0; i < xs.size(); ++i) x(static_cast<Index>(i), 0) = xs[i];
  for (Activation a : kAll) {
    const Mlp mlp(spec_of(1, {}, 1, Activation::kIdentity, a));
    const Vec theta = (Vec(2) << 1.0, 0.0).finished();  // y = f(x)
    MlpWorkspace ws(mlp, x.rows());
    mlp.forward(theta, x, ws);
    for (std::size_t i = 0; i < xs.size(); ++i) {
      const double v = xs[i];
      const double expected = a == Activation::kTanh      ? std::tanh(v)
                              : a == Activation::kSigmoid ? 1.0 / (1.0 + std::exp(-v))
                              : a == Activation::kRelu    ? std::max(v, 0.0)
                                                          : v;
      INFO(name_of(a) << "(" << v << ")");
      CHECK(std::abs(ws.output()(static_cast<Index>(i), 0) - expected) <= 1e-15);
    }
  }
}
