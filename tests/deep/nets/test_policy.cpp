// Tests for deep/nets/gaussian_policy: log-likelihood, entropy and KL against closed
// forms and central differences, the Fisher-vector product against the explicit
// Fisher matrix and the finite-difference Hessian of the KL, sampling, serialization.
// Source: deep/nets/gaussian_policy.cpp.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>

#include "deep/nets/gaussian_policy.hpp"
#include "lib/error.hpp"
#include "tests/lib/nn/fd.hpp"

using namespace mice;
using namespace mice::deep;
using namespace mice::nn::test;

namespace {

// Central differences with h = 1e-5 on O(1) quantities: error about 1e-10.
constexpr double kGradTol = 1e-6;

// A small policy with random weights and a non-trivial log-std.
GaussianPolicy small_policy(KlReduction reduction, std::uint64_t seed) {
  GaussianPolicyParams p;
  p.hidden = {5, 4};
  p.kl_reduction = reduction;
  GaussianPolicy pi(3, 2, p);
  Rng rng(seed);
  pi.init(rng);
  pi.params().tail(2) << -0.3, 0.4;
  return pi;
}

// log N(a; mu, sigma^2) summed over dimensions, written out element by element.
double scalar_log_prob(const Eigen::Ref<const RowMat>& mu, const Eigen::Ref<const Vec>& log_std,
                       const Eigen::Ref<const RowMat>& a, Index i) {
  double s = 0.0;
  for (Index j = 0; j < a.cols(); ++j) {
    const double sigma = std::exp(log_std[j]);
    const double d = a(i, j) - mu(i, j);
    s += -d * d / (2.0 * sigma * sigma) - std::log(sigma) - 0.5 * std::log(2.0 * M_PI);
  }
  return s;
}

// KL(N(mu0, s0^2) || N(mu1, s1^2)) of one dimension.
double scalar_kl(double mu0, double ls0, double mu1, double ls1) {
  const double s0 = std::exp(ls0), s1 = std::exp(ls1);
  return std::log(s1 / s0) + (s0 * s0 + (mu0 - mu1) * (mu0 - mu1)) / (2.0 * s1 * s1) - 0.5;
}

}  // namespace

TEST_CASE("policy defaults follow OmniSafe: 64x64 tanh, log_std 0, mean KL", "[nn][policy]") {
  const GaussianPolicy pi(11, 3);
  CHECK(pi.mlp().spec().hidden == std::vector<Index>{64, 64});
  CHECK(pi.mlp().spec().hidden_activation == nn::Activation::kTanh);
  CHECK(pi.mlp().spec().output_activation == nn::Activation::kIdentity);
  CHECK(pi.log_std().isZero(0.0));
  CHECK(pi.num_params() == pi.mlp().num_params() + 3);
  CHECK(pi.kl_reduction() == KlReduction::kMeanOverActions);
}

TEST_CASE("log_prob equals the Gaussian density written out", "[nn][policy]") {
  GaussianPolicy pi = small_policy(KlReduction::kSumOverActions, 1);
  Rng rng(2);
  const RowMat obs = random_matrix(6, 3, rng), act = random_matrix(6, 2, rng);
  auto ws = pi.workspace(8);
  Vec lp(6);
  pi.log_prob(obs, act, ws, lp);
  const RowMat mu = ws.mean();
  for (Index i = 0; i < 6; ++i) {
    CHECK(lp[i] == Approx(scalar_log_prob(mu, pi.log_std(), act, i)).epsilon(1e-13));
  }
}

TEST_CASE("log_prob gradient (MLP and log-std) matches central differences", "[nn][policy]") {
  GaussianPolicy pi = small_policy(KlReduction::kSumOverActions, 3);
  Rng rng(4);
  const RowMat obs = random_matrix(7, 3, rng), act = random_matrix(7, 2, rng);
  const Vec w = random_vector(7, rng);
  auto ws = pi.workspace(7);
  Vec lp(7);
  pi.log_prob(obs, act, ws, lp);
  Vec grad = Vec::Zero(pi.num_params());
  pi.log_prob_backward(act, w, ws, grad);

  GaussianPolicy probe = pi;
  const Vec num = numeric_gradient(
      [&](const Vec& theta) {
        probe.params() = theta;
        probe.log_prob(obs, act, ws, lp);
        return w.dot(lp);
      },
      pi.params());
  CHECK(rel_error(grad, num) < kGradTol);
  CHECK(rel_error(grad.tail(2), num.tail(2)) < kGradTol);
}

TEST_CASE("entropy and its gradient", "[nn][policy]") {
  GaussianPolicy pi = small_policy(KlReduction::kSumOverActions, 5);
  const double expected = 0.5 * std::log(2.0 * M_PI * M_E * std::exp(2.0 * -0.3)) +
                          0.5 * std::log(2.0 * M_PI * M_E * std::exp(2.0 * 0.4));
  CHECK(pi.entropy() == Approx(expected).epsilon(1e-14));
  Vec grad = Vec::Zero(pi.num_params());
  pi.entropy_backward(2.0, grad);
  GaussianPolicy probe = pi;
  const Vec num = numeric_gradient(
      [&](const Vec& theta) {
        probe.params() = theta;
        return 2.0 * probe.entropy();
      },
      pi.params());
  CHECK(rel_error(grad, num) < kGradTol);
}

TEST_CASE("KL equals the closed form per dimension and vanishes at old = new", "[nn][policy]") {
  for (KlReduction red : {KlReduction::kSumOverActions, KlReduction::kMeanOverActions}) {
    GaussianPolicy pi = small_policy(red, 6);
    Rng rng(7);
    const RowMat obs = random_matrix(5, 3, rng);
    auto ws = pi.workspace(5);
    const RowMat old_mean = RowMat(pi.mean(obs, ws)) + random_matrix(5, 2, rng, 0.3);
    Vec old_log_std(2);
    old_log_std << 0.1, -0.2;
    Vec per(5);
    const double mean_kl = pi.kl(obs, old_mean, old_log_std, ws, per);
    const RowMat mu = ws.mean();
    const double s = red == KlReduction::kMeanOverActions ? 2.0 : 1.0;
    double total = 0.0;
    for (Index i = 0; i < 5; ++i) {
      double k = 0.0;
      for (Index j = 0; j < 2; ++j) {
        k += scalar_kl(old_mean(i, j), old_log_std[j], mu(i, j), pi.log_std()[j]);
      }
      CHECK(per[i] == Approx(k / s).epsilon(1e-12));
      total += k / s;
    }
    CHECK(mean_kl == Approx(total / 5.0).epsilon(1e-12));

    // KL(pi || pi) = 0.
    const RowMat same = pi.mean(obs, ws);
    CHECK(std::abs(pi.kl(obs, same, pi.log_std(), ws, per)) < 1e-15);
  }
}

TEST_CASE("KL gradient matches central differences", "[nn][policy]") {
  for (KlReduction red : {KlReduction::kSumOverActions, KlReduction::kMeanOverActions}) {
    GaussianPolicy pi = small_policy(red, 8);
    Rng rng(9);
    const RowMat obs = random_matrix(6, 3, rng);
    auto ws = pi.workspace(6);
    const RowMat old_mean = RowMat(pi.mean(obs, ws)) + random_matrix(6, 2, rng, 0.5);
    const Vec old_log_std = (Vec(2) << 0.2, 0.1).finished();
    Vec per(6);
    pi.kl(obs, old_mean, old_log_std, ws, per);
    Vec grad = Vec::Zero(pi.num_params());
    pi.kl_backward(old_mean, old_log_std, ws, grad);

    GaussianPolicy probe = pi;
    const Vec num = numeric_gradient(
        [&](const Vec& theta) {
          probe.params() = theta;
          return probe.kl(obs, old_mean, old_log_std, ws, per);
        },
        pi.params());
    CHECK(rel_error(grad, num) < kGradTol);
  }
}

TEST_CASE("reverse KL(new || ref) and its gradient match a closed form and finite differences",
          "[nn][policy]") {
  for (KlReduction red : {KlReduction::kSumOverActions, KlReduction::kMeanOverActions}) {
    GaussianPolicy pi = small_policy(red, 12);
    Rng rng(5);
    const RowMat obs = random_matrix(6, 3, rng);
    auto ws = pi.workspace(6);
    const RowMat ref_mean = RowMat(pi.mean(obs, ws)) + random_matrix(6, 2, rng, 0.5);
    const Vec ref_log_std = (Vec(2) << 0.2, -0.3).finished();
    Vec per(6);
    const double mean_kl = pi.reverse_kl(obs, ref_mean, ref_log_std, ws, per);
    // The closed form per dimension: log(s_ref/s) + (s^2 + (mu - mu_ref)^2) / (2 s_ref^2) - 1/2.
    const RowMat mu = pi.mean(obs, ws);
    const double scale = red == KlReduction::kMeanOverActions ? 0.5 : 1.0;
    for (Index i = 0; i < 6; ++i) {
      double kl = 0.0;
      for (Index j = 0; j < 2; ++j) {
        const double s = std::exp(pi.log_std()[j]), sr = std::exp(ref_log_std[j]);
        const double dm = mu(i, j) - ref_mean(i, j);
        kl += std::log(sr / s) + (s * s + dm * dm) / (2 * sr * sr) - 0.5;
      }
      CHECK(per[i] == Approx(scale * kl).epsilon(1e-12));
    }
    CHECK(mean_kl == Approx(per.mean()).epsilon(1e-14));
    // The gradient of the mean (weight 1 / N), added to what grad held.
    pi.reverse_kl(obs, ref_mean, ref_log_std, ws, per);
    Vec grad = Vec::Constant(pi.num_params(), 0.25);
    pi.reverse_kl_backward(ref_mean, ref_log_std, 1.0 / 6.0, ws, grad);
    grad.array() -= 0.25;
    GaussianPolicy probe = pi;
    const Vec num = numeric_gradient(
        [&](const Vec& theta) {
          probe.params() = theta;
          return probe.reverse_kl(obs, ref_mean, ref_log_std, ws, per);
        },
        pi.params());
    CHECK(rel_error(grad, num) < kGradTol);
  }
}

TEST_CASE("Fisher-vector product equals the explicit Fisher matrix times v", "[nn][policy]") {
  for (KlReduction red : {KlReduction::kSumOverActions, KlReduction::kMeanOverActions}) {
    const GaussianPolicy pi = small_policy(red, 10);
    const Index n = pi.num_params(), p = pi.mlp().num_params(), batch = 9, act = 2;
    const double s = red == KlReduction::kMeanOverActions ? 2.0 : 1.0;
    Rng rng(11);
    const RowMat obs = random_matrix(batch, 3, rng);
    const Vec v = random_vector(n, rng);

    // J (batch*act x p) column by column: the jvp along each unit vector.
    nn::MlpWorkspace mws(pi.mlp(), batch);
    Mat jac(batch * act, p);
    for (Index k = 0; k < p; ++k) {
      pi.mlp().jvp(pi.params().head(p), Vec::Unit(p, k), obs, mws);
      jac.col(k) = flat(mws.tangent());
    }
    Vec inv_var(batch * act);
    for (Index i = 0; i < batch; ++i) {
      for (Index j = 0; j < act; ++j) inv_var[i * act + j] = std::exp(-2.0 * pi.log_std()[j]);
    }
    Mat fisher = Mat::Zero(n, n);
    fisher.topLeftCorner(p, p) = jac.transpose() * inv_var.asDiagonal() * jac / (batch * s);
    fisher.bottomRightCorner(act, act) = (2.0 / s) * Mat::Identity(act, act);

    auto ws = pi.workspace(batch);
    Vec fv(n);
    pi.fisher_vector_product(obs, v, ws, fv);
    const Vec expected = fisher * v;
    CHECK(rel_error(fv, expected) < 1e-12);
  }
}

TEST_CASE("Fisher-vector product equals the finite-difference Hessian of the mean KL",
          "[nn][policy]") {
  const GaussianPolicy pi = small_policy(KlReduction::kMeanOverActions, 12);
  const Index n = pi.num_params(), batch = 8;
  Rng rng(13);
  const RowMat obs = random_matrix(batch, 3, rng);
  const Vec v = random_vector(n, rng);
  auto ws = pi.workspace(batch);
  const RowMat old_mean = pi.mean(obs, ws);
  const Vec old_log_std = pi.log_std();

  // H v = (grad KL(theta0 + h v) - grad KL(theta0 - h v)) / 2h with old = theta0.
  GaussianPolicy probe = pi;
  Vec per(batch);
  auto kl_grad = [&](const Vec& theta) {
    probe.params() = theta;
    probe.kl(obs, old_mean, old_log_std, ws, per);
    Vec g = Vec::Zero(n);
    probe.kl_backward(old_mean, old_log_std, ws, g);
    return g;
  };
  const double h = 1e-5;
  const Vec hv = (kl_grad(pi.params() + h * v) - kl_grad(pi.params() - h * v)) / (2.0 * h);
  Vec fv(n);
  pi.fisher_vector_product(obs, v, ws, fv);
  CHECK(rel_error(fv, hv) < 1e-6);
}

TEST_CASE("sampling: same seed same actions, moments match mean and std", "[nn][policy]") {
  GaussianPolicy pi = small_policy(KlReduction::kMeanOverActions, 14);
  const Index n = 20000;
  RowMat obs(n, 3);
  obs.rowwise() = (Eigen::RowVector3d() << 0.3, -0.2, 0.5).finished();
  auto ws = pi.workspace(n);
  RowMat a1(n, 2), a2(n, 2);
  Rng r1(99), r2(99);
  pi.sample(obs, r1, ws, a1);
  pi.sample(obs, r2, ws, a2);
  CHECK(a1 == a2);

  const Eigen::RowVectorXd mu = pi.mean(obs.topRows(1), ws);
  for (Index j = 0; j < 2; ++j) {
    const double sigma = std::exp(pi.log_std()[j]);
    const double m = a1.col(j).mean();
    const double sd = std::sqrt((a1.col(j).array() - m).square().sum() / (n - 1));
    // Five standard errors: fails by chance with probability below 1e-6.
    CHECK(std::abs(m - mu[j]) < 5.0 * sigma / std::sqrt(double(n)));
    CHECK(std::abs(sd - sigma) < 5.0 * sigma / std::sqrt(2.0 * n));
  }
}

TEST_CASE("policy JSON round trip is bit-exact, bad files name the field", "[nn][policy]") {
  const GaussianPolicy pi = small_policy(KlReduction::kSumOverActions, 15);
  const GaussianPolicy back = GaussianPolicy::from_json(Json::parse(pi.to_json().dump()), "p");
  REQUIRE(back.num_params() == pi.num_params());
  CHECK(std::memcmp(back.params().data(), pi.params().data(), sizeof(double) * pi.num_params()) ==
        0);
  CHECK(back.kl_reduction() == KlReduction::kSumOverActions);
  CHECK(back.mlp().spec().hidden == pi.mlp().spec().hidden);

  Json bad = pi.to_json();
  bad["log_std"].push_back(0.0);
  CHECK_THROWS_WITH(GaussianPolicy::from_json(bad, "policy"),
                    Catch::Contains("policy.log_std: expected 2 entries"));
  bad = pi.to_json();
  bad["mlp"].erase("output_dim");
  CHECK_THROWS_WITH(GaussianPolicy::from_json(bad, "policy"),
                    Catch::Contains("policy.mlp.output_dim: missing field"));
  bad = pi.to_json();
  bad["kl_reduction"] = "max";
  CHECK_THROWS_WITH(GaussianPolicy::from_json(bad, "policy"),
                    Catch::Contains("policy.kl_reduction"));
}

TEST_CASE("policy batch calls allocate nothing", "[nn][policy][alloc]") {
  GaussianPolicy pi(11, 3);
  Rng rng(16);
  pi.init(rng);
  const Index n = 2048;
  const RowMat obs = random_matrix(n, 11, rng), act = random_matrix(n, 3, rng);
  const Vec w = random_vector(n, rng), v = random_vector(pi.num_params(), rng);
  auto ws = pi.workspace(n);
  const RowMat old_mean = pi.mean(obs, ws);
  const Vec old_log_std = pi.log_std();
  Vec lp(n), per(n), grad = Vec::Zero(pi.num_params()), fv(pi.num_params());
  RowMat sampled(n, 3);

  AllocationCounter::start();
  pi.log_prob(obs, act, ws, lp);
  pi.log_prob_backward(act, w, ws, grad);
  pi.kl(obs, old_mean, old_log_std, ws, per);
  pi.kl_backward(old_mean, old_log_std, ws, grad);
  pi.fisher_vector_product(obs, v, ws, fv);
  pi.sample(obs.topRows(4), rng, ws, sampled.topRows(4));
  CHECK(AllocationCounter::stop() == 0);
}
