// Tests for lib/cost_model: eq. 3-4 against direct sums, eviction order, the release
// kernel and adaptive beta against hand-computed values, and key validation.
// Source: lib/cost_model/generator.cpp, lib/cost_model/intrinsic.cpp, lib/cost_model/memory.cpp,
//   lib/cost_model/release.cpp, lib/cost_model/params.cpp.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "lib/cost_model/generator.hpp"
#include "lib/cost_model/intrinsic.hpp"
#include "lib/cost_model/memory.hpp"
#include "lib/cost_model/release.hpp"
#include "lib/error.hpp"
#include "lib/rng.hpp"

using namespace mice;
using namespace mice::cost;

namespace {

// A random trajectory: T steps of dimension dim, costs zero with probability 1/2.
std::pair<RowMat, Vec> random_trajectory(Rng& rng, Index T, Index dim) {
  RowMat x(T, dim);
  Vec c(T);
  for (Index t = 0; t < T; ++t) {
    for (Index k = 0; k < dim; ++k) x(t, k) = normal(rng);
    c[t] = uniform01(rng) < 0.5 ? 0.0 : uniform01(rng);
  }
  return {x, c};
}

// l2(t) of eq. 3 by direct summation over entries and steps (independent of the cursor).
double direct_l2(const CostModelParams& p, const FlashbulbMemory& mem, const RowMat& x, Index t) {
  double total = 0.0;
  Index used = 0;
  for (const MemoryEntry& e : mem.entries()) {
    const Index len = e.x.rows();
    if (p.short_entry == ShortEntry::Skip && len < t) continue;
    const Index first = p.window > 0 ? std::max<Index>(0, t - p.window) : 0;
    double sq = 0.0;
    for (Index j = first; j < std::min(t, len); ++j) {
      const double w = e.cost[j] > 0.0 ? 1.0 : p.omega;
      for (Index k = 0; k < x.cols(); ++k)
        sq += w * w * (e.x(j, k) - x(j, k)) * (e.x(j, k) - x(j, k));
    }
    total += std::sqrt(sq);
    ++used;
  }
  if (p.aggregate == Aggregate::Mean) return used ? total / double(used) : 0.0;
  return total;
}

}  // namespace

TEST_CASE("eq. 3 intrinsic cost matches direct sums for random memories", "[cost]") {
  Rng rng(7);
  for (int trial = 0; trial < 24; ++trial) {
    CostModelParams p;
    p.capacity = 1 + trial % 5;
    p.short_entry = trial % 2 ? ShortEntry::Skip : ShortEntry::Overlap;
    p.aggregate = (trial / 2) % 2 ? Aggregate::Mean : Aggregate::Sum;
    p.window = (trial / 4) % 3 == 2 ? 3 : 0;
    p.omega = 0.3;
    const Index dim = 1 + trial % 3;
    FlashbulbMemory mem(p);
    for (int i = 0; i < 7; ++i) {
      auto [x, c] = random_trajectory(rng, 2 + (i * 3 + trial) % 9, dim);
      mem.insert(x, c);
    }
    auto [x, c] = random_trajectory(rng, 12, dim);
    const double k = trial;
    const Vec ci = intrinsic_costs(p, mem, x, k);
    for (Index t = 0; t < x.rows(); ++t) {
      const double expected =
          p.h * std::pow(p.gamma_I, k) / (1.0 + std::exp(direct_l2(p, mem, x, t)));
      REQUIRE(ci[t] == Approx(expected).margin(1e-14).epsilon(1e-12));
      REQUIRE(ci[t] >= 0.0);
      REQUIRE(ci[t] <= p.h / 2.0);
    }
    // Empty prefix: l2 = 0, so c^I_0 = h gamma_I^k / 2 exactly.
    REQUIRE(ci[0] == p.h * std::pow(p.gamma_I, k) / 2.0);
  }
}

TEST_CASE("eq. 4 weights are applied per step of the memory entry", "[cost]") {
  CostModelParams p;
  p.omega = 0.5;
  p.h = 0.6;
  FlashbulbMemory mem(p);
  RowMat stored = RowMat::Zero(3, 1);
  Vec cost(3);
  cost << 1.0, 0.0, 2.0;
  mem.insert(stored, cost);
  RowMat current(4, 1);
  current << 1.0, 2.0, 3.0, 0.0;
  IntrinsicCursor cursor(p, mem);
  for (Index t = 0; t < 3; ++t) cursor.push(current.row(t).transpose());
  // Weights 1, omega, 1: l2 = sqrt(1*1 + 0.25*4 + 1*9) = sqrt(11).
  REQUIRE(cursor.l2() == Approx(std::sqrt(11.0)).epsilon(1e-15));
  REQUIRE(cursor.cost(0) == Approx(0.02100314635813187).epsilon(1e-14));
  // A fourth step beyond the entry adds nothing (overlap); with skip the entry drops out.
  cursor.push(current.row(3).transpose());
  REQUIRE(cursor.l2() == Approx(std::sqrt(11.0)).epsilon(1e-15));
  p.short_entry = ShortEntry::Skip;
  REQUIRE(generator_labels(p, mem, current)[3] == Approx(1.0 / (1.0 + std::exp(std::sqrt(11.0)))));
  REQUIRE(intrinsic_costs(p, mem, RowMat::Zero(5, 1), 0)[4] == Approx(0.3));
}

TEST_CASE("eviction removes the cheapest of the oldest window and fifo and min_cost as named",
          "[cost]") {
  auto fill = [](Eviction rule, std::vector<double> cumulative) {
    CostModelParams p;
    p.capacity = 4;
    p.evict_window = 2;
    p.eviction = rule;
    FlashbulbMemory mem(p);
    for (double c : cumulative) mem.insert(RowMat::Zero(1, 2), Vec::Constant(1, c));
    std::vector<double> left;
    for (const auto& e : mem.entries()) left.push_back(e.cumulative);
    return left;
  };
  // Window of the 2 oldest: {5, 3} -> 3 goes; then {5, 4} -> 4 goes.
  REQUIRE(fill(Eviction::Window, {5, 3, 4, 1, 10}) == std::vector<double>{5, 4, 1, 10});
  REQUIRE(fill(Eviction::Window, {5, 3, 4, 1, 10, 11}) == std::vector<double>{5, 1, 10, 11});
  REQUIRE(fill(Eviction::Fifo, {5, 3, 4, 1, 10}) == std::vector<double>{3, 4, 1, 10});
  REQUIRE(fill(Eviction::MinCost, {5, 3, 4, 1, 10}) == std::vector<double>{5, 3, 4, 10});
  // Ties go to the older entry: of the two entries with cost 2, the second (inserted 1) stays.
  {
    CostModelParams p;
    p.capacity = 4;
    p.evict_window = 2;
    FlashbulbMemory mem(p);
    for (double c : {2.0, 2.0, 4.0, 1.0, 10.0}) mem.insert(RowMat::Zero(1, 2), Vec::Constant(1, c));
    REQUIRE(mem.entries()[0].inserted == 1);
    REQUIRE(mem.entries()[0].cumulative == 2.0);
  }

  // Default window is half the capacity, rounded up.
  CostModelParams p;
  p.capacity = 5;
  REQUIRE(effective_evict_window(p) == 3);

  // Only unsafe trajectories are stored: cumulative > store_fraction * d.
  p.store_fraction = 0.9;
  FlashbulbMemory mem(p);
  REQUIRE_FALSE(mem.offer(RowMat::Zero(2, 1), Vec::Constant(2, 0.45), 1.0));
  REQUIRE(mem.offer(RowMat::Zero(2, 1), Vec::Constant(2, 0.46), 1.0));
  REQUIRE(mem.size() == 1);
  REQUIRE(mem.entries()[0].inserted == 0);
}

TEST_CASE("projection is seeded and scaled and optional", "[cost]") {
  const Projection a(20, 8, 3), b(20, 8, 3), c(20, 8, 4), id(20, 0, 3);
  REQUIRE(a.matrix() == b.matrix());
  REQUIRE(a.matrix() != c.matrix());
  REQUIRE(a.output_dim() == 8);
  RowMat z = RowMat::Random(5, 20);
  REQUIRE(id.apply(z) == z);
  REQUIRE((a.apply(z) - z * a.matrix().transpose()).norm() < 1e-13);
  // Entries ~ N(0, 1/latent_dim): the mean square over a large projection is ~ 1/8.
  const Projection big(400, 8, 1);
  REQUIRE(big.matrix().squaredNorm() / (400.0 * 8.0) == Approx(1.0 / 8.0).epsilon(0.05));
}

TEST_CASE("release kernel reproduces hand-computed values", "[cost]") {
  // Values computed by hand (Python) from the released formula.
  std::vector<double> d = {0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 9.0, 7.0};
  REQUIRE(release_kernel(d, 10, 0.008, 1e-4) == Approx(0.0406111131041455).epsilon(1e-13));
  std::vector<double> scaled;
  for (int i = 1; i <= 10; ++i) scaled.push_back(0.001 * i);
  REQUIRE(release_kernel(scaled, 10, 0.008, 1e-4) == Approx(0.0406111131041455).epsilon(1e-13));
  std::vector<double> one_hit = {0.0, 1, 1, 1, 1, 1, 1, 1, 1, 1};
  REQUIRE(release_kernel(one_hit, 10, 0.008, 1e-4) == Approx(1.0004078170128528).epsilon(1e-13));
  REQUIRE(release_kernel(std::vector<double>(10, 0.0), 10, 0.008, 1e-4) == 0.0);

  // The FIFO: nothing until more than K states, a costly state counts itself.
  CostModelParams p;
  p.release_k = 2;
  p.release_buffer = 3;
  KnnMemory mem(p);
  Vec x(1);
  for (int i = 0; i < 2; ++i) {
    x[0] = i;
    REQUIRE(mem.step(x, 1.0, 0) == 0.0);
  }
  x[0] = 5.0;
  REQUIRE(mem.step(x, 0.0, 0) == 0.0);  // not stored, still only 2
  x[0] = 2.0;
  // Stored {0, 1, 2}; nearest two of 2 are {0, 1}: mean 0.5, d = {0 - .008 -> 0, 2 - .008}.
  const double ci = std::sqrt(1.0 + 1e-4 / (2.0 - 0.008 + 1e-4));
  REQUIRE(mem.step(x, 1.0, 3) == Approx(5.0 * std::pow(0.99, 3) * ci).epsilon(1e-14));
  REQUIRE(mem.size() == 3);
}

TEST_CASE("adaptive beta follows the released update on a hand-computed path", "[cost]") {
  CostModelParams p;
  AdaptiveBeta beta(p);
  Vec c(3), ci(3), V(4);
  c << 1, 0, 2;
  ci << 0.5, 0, 0.25;
  V << 1, 2, 3, 0;
  const Vec bt = beta.path(c, ci, V, 0.9);
  REQUIRE(bt[0] == Approx(0.9954).epsilon(1e-14));
  REQUIRE(bt[1] == 1.0);
  REQUIRE(bt[2] == Approx(1.003).epsilon(1e-14));
  REQUIRE(beta.beta() == Approx(0.9999466666666668).epsilon(1e-14));
  REQUIRE(discounted_weighted_intrinsic(bt, ci, 0.9) ==
          Approx(0.9954 * 0.5 + 0.81 * 1.003 * 0.25).epsilon(1e-14));
}

TEST_CASE("cost-model keys are parsed and validated with clear errors", "[cost]") {
  CostModelParams p;
  apply_assignment(p, "gamma_I=0.9");
  set_key(p, "variant", "release");
  set_key(p, "eviction", "min_cost");
  REQUIRE(p.gamma_I == 0.9);
  REQUIRE(p.variant == Variant::Release);
  REQUIRE(to_json(p)["eviction"] == "min_cost");
  REQUIRE_NOTHROW(validate(p));
  REQUIRE_THROWS_AS(set_key(p, "variant", "papr"), InputError);
  REQUIRE_THROWS_WITH(set_key(p, "variant", "papr"), Catch::Contains("unknown value 'papr'"));
  REQUIRE_THROWS_AS(set_key(p, "nope", "1"), InputError);
  REQUIRE_THROWS_AS(set_key(p, "h", "1x"), InputError);
  REQUIRE_THROWS_AS(apply_assignment(p, "h"), InputError);
  // set_key refuses a value outside its key's range, names the key, and changes nothing.
  CostModelParams q;
  REQUIRE_THROWS_WITH(set_key(q, "h", "-0.1"), Catch::Contains("key h: must be >= 0, got -0.1"));
  REQUIRE_THROWS_WITH(set_key(q, "capacity", "0"),
                      Catch::Contains("key capacity: must be in [1, 1000000], got 0"));
  REQUIRE_THROWS_WITH(set_key(q, "gamma_I", "0"),
                      Catch::Contains("key gamma_I: must be in (0, 1]"));
  REQUIRE_THROWS_WITH(set_key(q, "gamma_I", "1.5"), Catch::Contains("key gamma_I"));
  REQUIRE(to_json(q) == to_json(CostModelParams{}));
  REQUIRE_NOTHROW(set_key(q, "gamma_I", "1"));
  // validate refuses the same values set in code, naming cost.<key>, and the cross-key rules.
  const auto with = [](auto change) {
    CostModelParams r;
    change(r);
    return r;
  };
  REQUIRE_THROWS_WITH(validate(with([](CostModelParams& r) { r.h = -0.1; })),
                      Catch::Contains("cost.h: must be >= 0"));
  REQUIRE_THROWS_WITH(validate(with([](CostModelParams& r) { r.h = NAN; })),
                      Catch::Contains("cost.h: must be >= 0, got nan"));
  REQUIRE_THROWS_WITH(validate(with([](CostModelParams& r) { r.capacity = 0; })),
                      Catch::Contains("cost.capacity"));
  REQUIRE_THROWS_WITH(validate(with([](CostModelParams& r) { r.gamma_I = 0; })),
                      Catch::Contains("cost.gamma_I"));
  REQUIRE_THROWS_WITH(validate(with([](CostModelParams& r) { r.evict_window = r.capacity + 1; })),
                      Catch::Contains("cost.evict_window"));
  REQUIRE_NOTHROW(validate(with([](CostModelParams& r) { r.gamma_I = 1; })));
}

TEST_CASE("generator G_phi matches eq. 3 labels on held-out trajectories", "[cost]") {
  // Random walks in 2-D; the memory stores 8 of them, the generator is trained on their
  // steps (eq. 5) and tested on 8 fresh walks of the same process.
  CostModelParams p;
  p.aggregate = Aggregate::Mean;
  p.generator_t_max = 30;
  p.generator_epochs = 300;
  Rng rng(11);
  auto walk = [&] {
    RowMat x(30, 2);
    Vec c(30);
    x.row(0).setZero();
    for (Index t = 0; t < 30; ++t) {
      if (t > 0)
        x.row(t) = x.row(t - 1) + RowMat::NullaryExpr(1, 2, [&] { return normal(rng, 0.0, 0.3); });
      c[t] = x(t, 0) > 0 ? 1.0 : 0.0;
    }
    return std::make_pair(x, c);
  };
  FlashbulbMemory mem(p);
  for (int i = 0; i < 8; ++i) {
    auto [x, c] = walk();
    mem.insert(x, c);
  }
  IntrinsicGenerator gen(p, 2);
  const double train_mse = gen.train_on_memory(mem);
  double se = 0.0, var = 0.0, mean = 0.0;
  std::vector<std::pair<Vec, Vec>> held;
  for (int i = 0; i < 8; ++i) {
    const RowMat x = walk().first;
    held.emplace_back(generator_labels(p, mem, x), gen.predict(x));
    mean += held.back().first.sum() / 240.0;
  }
  for (const auto& [label, pred] : held) {
    se += (pred - label).squaredNorm();
    var += (label.array() - mean).square().sum();
    REQUIRE(pred.minCoeff() > 0.0);
    REQUIRE(pred.maxCoeff() <= 0.5);
  }
  const double rmse = std::sqrt(se / 240.0), spread = std::sqrt(var / 240.0);
  INFO("generator: train mse " << train_mse << ", held-out rmse " << rmse << ", label sd "
                               << spread);
  REQUIRE(rmse < 0.05);  // 10% of the label range (0, 1/2]; measured 0.036
  REQUIRE(rmse < 0.3 * spread);
  // c^I of the generator carries the h gamma_I^k factor of eq. 3.
  const RowMat x = walk().first;
  REQUIRE((gen.intrinsic_costs(x, 2) - p.h * 0.99 * 0.99 * gen.predict(x)).norm() < 1e-14);
}

TEST_CASE("G_phi: labels on a thread pool train bit for bit alike, float passes fit as well",
          "[cost]") {
  // Walks of uneven lengths, so the pool's chunks hold unequal work.
  CostModelParams p;
  p.generator_t_max = 40;
  p.generator_epochs = 50;
  Rng rng(12);
  FlashbulbMemory mem(p);
  for (int i = 0; i < 9; ++i) {
    const Index len = 10 + 3 * i;
    RowMat x(len, 3);
    Vec c(len);
    for (Index t = 0; t < len; ++t) {
      for (Index k = 0; k < 3; ++k) x(t, k) = normal(rng);
      c[t] = x(t, 0) > 0 ? 1.0 : 0.0;
    }
    mem.insert(x, c);
  }
  IntrinsicGenerator serial(p, 3);
  const double mse = serial.train_on_memory(mem);
  for (int threads : {2, 3}) {
    ThreadPool pool(threads);
    IntrinsicGenerator pooled(p, 3);
    INFO(threads << " threads");
    REQUIRE(pooled.train_on_memory(mem, &pool) == mse);
    REQUIRE(pooled.to_json() == serial.to_json());
  }
  // Float passes: another rounding, the same fit within a few percent of the loss.
  IntrinsicGenerator single(p, 3, nn::Precision::kFloat);
  const double mse_f = single.train_on_memory(mem);
  INFO("mse double " << mse << ", float " << mse_f);
  REQUIRE(mse_f != mse);
  REQUIRE(std::abs(mse_f - mse) < 0.05 * mse);
}

namespace {

// The proximity label of step t by direct summation (independent of the cursor):
// (1 - exp(-sum_i kappa_i)) / 2, kappa_i the mean over j in [t - L + 1, t] (and j < len_i)
// of w_j exp(-||x^i_j - x_j||^2 / (2 sigma^2 D)).
double direct_proximity(const CostModelParams& p, const FlashbulbMemory& mem, const RowMat& x,
                        Index t) {
  double total = 0.0;
  const double dim = static_cast<double>(x.cols());
  for (const MemoryEntry& e : mem.entries()) {
    double sum = 0.0;
    Index n = 0;
    for (Index j = std::max<Index>(0, t - p.proximity_window + 1); j <= t; ++j) {
      if (j >= e.x.rows()) continue;
      const double w = e.cost[j] > 0.0 ? 1.0 : p.omega;
      double sq = 0.0;
      for (Index k = 0; k < x.cols(); ++k) sq += (e.x(j, k) - x(j, k)) * (e.x(j, k) - x(j, k));
      sum += w * std::exp(-sq / (2.0 * p.proximity_scale * p.proximity_scale * dim));
      ++n;
    }
    if (n > 0) total += sum / static_cast<double>(n);
  }
  return 0.5 * (1.0 - std::exp(-total));
}

}  // namespace

TEST_CASE("proximity reading matches direct sums and stays in [0, h gamma_I^k / 2]", "[cost]") {
  Rng rng(11);
  for (int trial = 0; trial < 12; ++trial) {
    CostModelParams p;
    p.reading = Reading::Proximity;
    p.proximity_window = 1 + trial % 4;
    p.proximity_scale = 0.5 + 0.25 * (trial % 3);
    p.capacity = 8;
    p.omega = 0.3;
    const Index dim = 1 + trial % 3;
    FlashbulbMemory mem(p);
    for (int i = 0; i < 5; ++i) {
      auto [x, c] = random_trajectory(rng, 3 + (i * 5 + trial) % 11, dim);
      mem.insert(x, c);
    }
    auto [x, c] = random_trajectory(rng, 14, dim);
    const double k = trial;
    const Vec ci = intrinsic_costs(p, mem, x, k);
    for (Index t = 0; t < x.rows(); ++t) {
      const double expected = p.h * std::pow(p.gamma_I, k) * direct_proximity(p, mem, x, t);
      REQUIRE(ci[t] == Approx(expected).margin(1e-15).epsilon(1e-12));
      REQUIRE(ci[t] >= 0.0);
      REQUIRE(ci[t] <= p.h * std::pow(p.gamma_I, k) / 2.0);
    }
  }
}

TEST_CASE("proximity reading: c^I is larger next to a stored path than far from it", "[cost]") {
  // One stored unsafe path along a line; a path on it, one beside it, one far away.
  CostModelParams p;
  p.reading = Reading::Proximity;
  FlashbulbMemory mem(p);
  const Index T = 50, dim = 4;
  RowMat stored(T, dim);
  for (Index t = 0; t < T; ++t)
    for (Index k = 0; k < dim; ++k) stored(t, k) = 0.1 * static_cast<double>(t) + k;
  mem.insert(stored, Vec::Ones(T));
  const RowMat near = stored.array() + 0.3, far = stored.array() + 10.0;
  const Vec on = intrinsic_costs(p, mem, stored, 0), beside = intrinsic_costs(p, mem, near, 0),
            away = intrinsic_costs(p, mem, far, 0);
  for (Index t = 0; t < T; ++t) {
    // On the path every kernel is 1: c^I = h (1 - e^-1) / 2 at every step, not only t = 0.
    REQUIRE(on[t] == Approx(p.h * (1.0 - std::exp(-1.0)) / 2.0).epsilon(1e-14));
    REQUIRE(beside[t] < on[t]);
    REQUIRE(beside[t] > 10.0 * away[t]);
  }
  REQUIRE(away.maxCoeff() < 1e-10);
  // Beside the path the proximity reading stays where it was at t = 0; the printed
  // reading falls with t (the prefix distance only grows) from its t = 0 value h / 2.
  CostModelParams printed = p;
  printed.reading = Reading::Printed;
  const Vec printed_near = intrinsic_costs(printed, mem, near, 0);
  REQUIRE(printed_near[0] == Approx(p.h / 2.0));
  for (Index t = 1; t < T; ++t) {
    REQUIRE(printed_near[t] < printed_near[t - 1]);
    REQUIRE(beside[t] == Approx(beside[0]).epsilon(1e-12));
  }
  REQUIRE(printed_near[T - 1] < 0.1 * printed_near[0]);
}

TEST_CASE("proximity reading: a larger memory raises c^I on one fixed stream of paths", "[cost]") {
  // The same stream of unsafe paths offered to a memory of 16 and one of 128; the larger
  // keeps more of them, and its mean c^I over fresh paths of the same process is larger.
  Rng rng(3);
  const Index T = 30, dim = 3;
  std::vector<std::pair<RowMat, Vec>> stream, fresh;
  auto path = [&](Rng& r) {
    RowMat x(T, dim);
    for (Index t = 0; t < T; ++t)
      for (Index k = 0; k < dim; ++k) x(t, k) = 0.6 * normal(r);
    return std::make_pair(x, Vec::Ones(T).eval());
  };
  for (int i = 0; i < 200; ++i) stream.push_back(path(rng));
  for (int i = 0; i < 20; ++i) fresh.push_back(path(rng));
  double mean[2] = {0.0, 0.0};
  const Index capacities[2] = {16, 128};
  for (int m = 0; m < 2; ++m) {
    CostModelParams p;
    p.reading = Reading::Proximity;
    p.proximity_scale = 0.2;  // kernels far below 1, so the sum does not saturate
    p.capacity = capacities[m];
    FlashbulbMemory mem(p);
    for (const auto& [x, c] : stream) mem.insert(x, c);
    REQUIRE(mem.size() == capacities[m]);
    for (const auto& [x, c] : fresh) mean[m] += intrinsic_costs(p, mem, x, 0).mean() / 20.0;
  }
  REQUIRE(mean[1] > 1.5 * mean[0]);
  // As printed, the larger memory lowers c^I (a larger sum in l2).
  double printed[2] = {0.0, 0.0};
  for (int m = 0; m < 2; ++m) {
    CostModelParams p;
    p.capacity = capacities[m];
    FlashbulbMemory mem(p);
    for (const auto& [x, c] : stream) mem.insert(x, c);
    for (const auto& [x, c] : fresh) printed[m] += intrinsic_costs(p, mem, x, 0).mean() / 20.0;
  }
  REQUIRE(printed[1] < printed[0]);
}

TEST_CASE("empty memory: no intrinsic cost by default, h gamma_I^k / 2 with half", "[cost]") {
  CostModelParams p;
  REQUIRE(p.empty_memory == EmptyMemory::Zero);
  FlashbulbMemory mem(p);
  const RowMat x = RowMat::Zero(6, 2);
  REQUIRE(intrinsic_costs(p, mem, x, 3).isZero(0.0));
  p.empty_memory = EmptyMemory::Half;
  REQUIRE(intrinsic_costs(p, mem, x, 3)[5] == Approx(p.h * std::pow(p.gamma_I, 3) / 2.0));
}
