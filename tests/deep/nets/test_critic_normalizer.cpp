// Tests for deep/nets/critic (loss and gradient with the L2 term) and
// deep/nets/normalizer (running statistics against two-pass statistics, clipping).
// Source: deep/nets/critic.cpp, deep/nets/normalizer.cpp.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>

#include "deep/nets/critic.hpp"
#include "deep/nets/normalizer.hpp"
#include "lib/error.hpp"
#include "tests/lib/nn/fd.hpp"

using namespace mice;
using namespace mice::deep;
using namespace mice::nn::test;

TEST_CASE("critic loss is MSE plus OmniSafe's L2 term, gradient matches central differences",
          "[nn][critic]") {
  CriticParams p;
  p.hidden = {6, 5};
  CHECK(p.weight_decay == 1e-3);
  Critic critic(4, p);
  Rng rng(1);
  critic.init(rng);
  const RowMat obs = random_matrix(9, 4, rng);
  const Vec targets = random_vector(9, rng);
  auto ws = critic.workspace(16);

  // The loss from its definition.
  const Vec v = critic.values(obs, ws);
  const double mse = (v - targets).squaredNorm() / 9.0;
  CHECK(critic.loss(obs, targets, ws) ==
        Approx(mse + 1e-3 * critic.params().squaredNorm()).epsilon(1e-14));

  // The gradient, accumulated into grad().
  critic.zero_grad();
  critic.loss_backward(obs, targets, ws);
  Critic probe = critic;
  const Vec num = numeric_gradient(
      [&](const Vec& theta) {
        probe.params() = theta;
        return probe.loss(obs, targets, ws);
      },
      critic.params());
  CHECK(rel_error(critic.grad(), num) < 1e-6);
}

TEST_CASE("critic JSON round trip is bit-exact, its batch calls allocate nothing",
          "[nn][critic][alloc]") {
  Critic critic(11);
  Rng rng(2);
  critic.init(rng);
  const Critic back = Critic::from_json(Json::parse(critic.to_json().dump()), "critic");
  REQUIRE(back.num_params() == critic.num_params());
  CHECK(std::memcmp(back.params().data(), critic.params().data(),
                    sizeof(double) * critic.num_params()) == 0);
  CHECK(back.weight_decay() == critic.weight_decay());
  Json bad = critic.to_json();
  bad["weight_decay"] = -1.0;
  CHECK_THROWS_WITH(Critic::from_json(bad, "cost_critic"),
                    Catch::Contains("cost_critic.weight_decay"));

  const RowMat obs = random_matrix(128, 11, rng);
  const Vec targets = random_vector(128, rng);
  auto ws = critic.workspace(128);
  AllocationCounter::start();
  critic.loss_backward(obs, targets, ws);
  CHECK(AllocationCounter::stop() == 0);
}

TEST_CASE("running normalizer equals two-pass mean and variance of all data", "[nn][normalizer]") {
  Rng rng(3);
  RowMat all = random_matrix(1000, 3, rng, 2.0);
  all.col(1).array() += 100.0;  // a large offset (catastrophic cancellation would show)
  RunningNormalizer n(3);
  RunningNormalizer first(3), second(3);
  Index row = 0;
  for (Index size : {1, 2, 7, 90, 400, 500}) {
    n.update(all.middleRows(row, size));
    (row < 500 ? first : second).update(all.middleRows(row, size));
    row += size;
  }
  REQUIRE(row == 1000);

  // Two-pass reference.
  const Vec mean = all.colwise().mean().transpose();
  const Vec var = (all.rowwise() - mean.transpose()).colwise().squaredNorm().transpose() / 999.0;
  CHECK(n.count() == 1000);
  CHECK(rel_error(n.mean(), mean) < 1e-13);
  CHECK(rel_error(n.variance(), var) < 1e-12);

  // Merging two normalizers gives the same statistics.
  first.merge(second);
  CHECK(first.count() == 1000);
  CHECK(rel_error(first.mean(), mean) < 1e-13);
  CHECK(rel_error(first.variance(), var) < 1e-12);
}

TEST_CASE("normalize: raw first sample, std floor, clip at 5", "[nn][normalizer]") {
  const NormalizerParams defaults;
  CHECK(defaults.clip == 5.0);
  CHECK(defaults.std_floor == 1e-2);
  RunningNormalizer n(2);
  RowMat x(1, 2);
  x << 3.0, 7.0;
  n.update(x);
  RowMat out(1, 2);
  n.normalize(x, out);
  CHECK(out == x);  // the very first sample passes through

  // Feature 0 spreads (std 1 after these samples), feature 1 is constant (floored std).
  RowMat more(2, 2);
  more << 2.0, 7.0, 4.0, 7.0;
  n.update(more);
  CHECK(n.mean()[0] == Approx(3.0));
  CHECK(n.variance()[0] == Approx(1.0));
  CHECK(n.std()[1] == 1e-2);
  RowMat probe(3, 2);
  probe << 4.5, 7.001, 30.0, 7.0, -30.0, 6.0;
  RowMat y(3, 2);
  n.normalize(probe, y);
  CHECK(y(0, 0) == Approx(1.5));
  CHECK(y(0, 1) == Approx(0.1));
  CHECK(y(1, 0) == 5.0);
  CHECK(y(1, 1) == Approx(0.0).margin(1e-12));
  CHECK(y(2, 0) == -5.0);
  CHECK(y(2, 1) == -5.0);

  // In place.
  n.normalize(probe, probe);
  CHECK(probe == y);
}

TEST_CASE("normalizer JSON round trip is bit-exact, update allocates nothing",
          "[nn][normalizer][alloc]") {
  Rng rng(4);
  RunningNormalizer n(5);
  const RowMat data = random_matrix(37, 5, rng);
  n.update(data);
  const RunningNormalizer back =
      RunningNormalizer::from_json(Json::parse(n.to_json().dump()), "obs");
  CHECK(back.count() == n.count());
  CHECK(back.mean() == n.mean());
  CHECK(back.sum_squares() == n.sum_squares());
  CHECK(back.std() == n.std());
  Json bad = n.to_json();
  bad["sum_squares"][3] = -1.0;
  CHECK_THROWS_WITH(RunningNormalizer::from_json(bad, "obs_norm"),
                    Catch::Contains("obs_norm.sum_squares"));
  bad = n.to_json();
  bad.erase("count");
  CHECK_THROWS_WITH(RunningNormalizer::from_json(bad, "obs_norm"),
                    Catch::Contains("obs_norm.count: missing field"));

  RowMat out(37, 5);
  AllocationCounter::start();
  n.update(data.topRows(1));
  n.update(data);
  n.normalize(data, out);
  CHECK(AllocationCounter::stop() == 0);
}
