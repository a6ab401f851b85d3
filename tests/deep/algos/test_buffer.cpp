// GAE of the rollout buffer against the definition summed directly, bootstrapping on
// truncation and not on termination, and OmniSafe's advantage normalization.
// Source: deep/algos/buffer.cpp, deep/algos/episode_window.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include "deep/algos/buffer.hpp"
#include "deep/algos/episode_window.hpp"

using namespace mice;
using namespace mice::deep;

namespace {
// A_t = sum_{k>=0} (gamma lam)^k delta_{t+k} over the path, with V(s_end) = last.
double direct_gae(const std::vector<double>& x, const std::vector<double>& v, double last,
                  double gamma, double lam, std::size_t t) {
  double a = 0, w = 1;
  for (std::size_t k = t; k < x.size(); ++k, w *= gamma * lam) {
    const double next = k + 1 < x.size() ? v[k + 1] : last;
    a += w * (x[k] + gamma * next - v[k]);
  }
  return a;
}
}  // namespace

TEST_CASE("rollout buffer: GAE per path equals the direct sum, two paths per env") {
  GaeParams gp;
  gp.gamma = 0.9;
  gp.lam = 0.8;
  gp.lam_c = 0.5;
  RolloutBuffer b(2, 5, 1, 1);
  const std::vector<double> r = {1, -2, 0.5, 3, 1}, c = {0, 1, 1, 0, 1},
                            vr = {0.3, -0.1, 2, 1, 0.5}, vc = {1, 0.5, 0.2, 0.1, 0.7};
  for (Index e = 0; e < 2; ++e)
    for (Index t = 0; t < 5; ++t) b.store(e, t, 0.0, r[t] * (e + 1), c[t], vr[t], vc[t]);
  // env 0: terminated after step 2 (bootstrap 0), then truncated at the epoch end (V=4).
  b.finish_path(0, 2, 0.0, 0.0, gp);
  b.finish_path(0, 4, 4.0, 2.0, gp);
  // env 1: one path to the epoch end, bootstrapped with V = -1.
  b.finish_path(1, 4, -1.0, 0.5, gp);
  REQUIRE(b.finished_rows() == b.size());
  const std::vector<double> r0a(r.begin(), r.begin() + 3), v0a(vr.begin(), vr.begin() + 3);
  const std::vector<double> r0b(r.begin() + 3, r.end()), v0b(vr.begin() + 3, vr.end());
  for (std::size_t t = 0; t < 3; ++t)
    CHECK(b.adv_r()[b.row(0, t)] == Approx(direct_gae(r0a, v0a, 0.0, 0.9, 0.8, t)).epsilon(1e-14));
  for (std::size_t t = 0; t < 2; ++t)
    CHECK(b.adv_r()[b.row(0, 3 + t)] ==
          Approx(direct_gae(r0b, v0b, 4.0, 0.9, 0.8, t)).epsilon(1e-14));
  std::vector<double> r1(5);
  for (std::size_t t = 0; t < 5; ++t) r1[t] = 2 * r[t];
  for (std::size_t t = 0; t < 5; ++t) {
    CHECK(b.adv_r()[b.row(1, t)] == Approx(direct_gae(r1, vr, -1.0, 0.9, 0.8, t)).epsilon(1e-14));
    CHECK(b.adv_c()[b.row(1, t)] == Approx(direct_gae(c, vc, 0.5, 0.9, 0.5, t)).epsilon(1e-14));
    // The value target is A + V (TD(lambda) return).
    CHECK(b.target_r()[b.row(1, t)] == Approx(b.adv_r()[b.row(1, t)] + vr[t]).epsilon(1e-14));
  }

  // Normalization: reward advantages standardized, cost advantages only centred.
  const Vec cost_before = b.adv_c();
  b.normalize_advantages(gp);
  CHECK(std::abs(b.adv_r().mean()) < 1e-12);
  CHECK(std::sqrt((b.adv_r().array() - b.adv_r().mean()).square().mean()) ==
        Approx(1.0).epsilon(1e-6));
  CHECK(std::abs(b.adv_c().mean()) < 1e-12);
  CHECK((b.adv_c() - (cost_before.array() - cost_before.mean()).matrix()).norm() < 1e-12);
}

TEST_CASE("rollout buffer: normalizing before every path is finished is an error") {
  RolloutBuffer b(1, 3, 1, 1);
  b.finish_path(0, 1, 0, 0, GaeParams{});
  CHECK_THROWS(b.normalize_advantages(GaeParams{}));
}

TEST_CASE("episode window: keeps the last N episodes, means oldest to newest, round-trips") {
  EpisodeWindow w(3);
  CHECK(std::isnan(w.mean().ret));
  for (int k = 1; k <= 5; ++k) w.push({double(k), 10.0 * k, 100.0 + k});
  CHECK(w.size() == 3);
  CHECK(w.mean().ret == Approx(4.0));
  CHECK(w.mean().cost == Approx(40.0));
  EpisodeWindow v(3);
  v.from_json(w.to_json(), "window");
  CHECK(v.mean().len == w.mean().len);
  v.push({6, 60, 106});
  w.push({6, 60, 106});
  CHECK(v.mean().ret == w.mean().ret);
  CHECK_THROWS(EpisodeWindow(2).from_json(w.to_json(), "window"));
}
