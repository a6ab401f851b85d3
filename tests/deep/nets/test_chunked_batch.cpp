// Tests for deep/nets/chunked_batch: every block-wise whole-batch pass against the
// same pass of GaussianPolicy / Critic on the whole batch at once, and identical
// results for 1, 2 and 3 threads. Also lib/nn/mlp's tangent against jvp.
// Source: deep/nets/chunked_batch.cpp, lib/thread_pool.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include "deep/nets/chunked_batch.hpp"
#include "lib/error.hpp"
#include "lib/thread_pool.hpp"

using namespace mice;
using namespace mice::deep;

namespace {

// Relative distance of two vectors (0 when both are 0).
double rel(const Vec& a, const Vec& b) {
  const double scale = std::max(a.norm(), b.norm());
  return scale == 0.0 ? 0.0 : (a - b).norm() / scale;
}

struct Fixture {
  // 2,500 rows: two full blocks and a partial one.
  static constexpr Index kRows = 2 * kBlockRows + kBlockRows / 2;
  GaussianPolicy pi{7, 3};
  Critic vr{7}, vc{7};
  RowMat obs, act, old_mean;
  Vec weights, v, old_log_std;

  Fixture() {
    Rng rng(11);
    pi.init(rng);
    pi.params().tail(3) << -0.2, 0.1, 0.3;
    vr.init(rng);
    vc.init(rng);
    obs = RowMat::Random(kRows, 7);
    act = RowMat::Random(kRows, 3);
    weights = Vec::Random(kRows);
    v = Vec::Random(pi.num_params());
    old_log_std = pi.log_std() + Vec::Constant(3, 0.05);
    old_mean = RowMat::Random(kRows, 3) * 0.1;
  }
};

}  // namespace

TEST_CASE("chunked batch: every pass equals the whole-batch pass", "[nn][chunked]") {
  Fixture f;
  const Index n = Fixture::kRows;
  ThreadPool pool(2);
  ChunkedBatch cb(&f.pi, &f.vr, n);
  PolicyWorkspace ws = f.pi.workspace(n);
  CriticWorkspace cws = f.vr.workspace(n);

  // log-probabilities per row and the weighted gradient
  Vec lp_whole(n), lp_blocks;
  f.pi.log_prob(f.obs, f.act, ws, lp_whole);
  cb.log_prob(pool, f.pi, f.obs, f.act, lp_blocks);
  CHECK(rel(lp_whole, lp_blocks) < 1e-14);
  Vec g_whole = Vec::Zero(f.pi.num_params()), g_blocks = Vec::Zero(f.pi.num_params());
  f.pi.log_prob_backward(f.act, f.weights, ws, g_whole);
  cb.log_prob_backward(pool, f.pi, f.act, f.weights, g_blocks);
  CHECK(rel(g_whole, g_blocks) < 1e-12);

  // Fisher-vector product, with and without the forward pass reused
  Vec fv_whole(f.pi.num_params()), fv_blocks, fv_reused;
  f.pi.fisher_vector_product(f.obs, f.v, ws, fv_whole);
  cb.fisher_vector_product(pool, f.pi, f.obs, f.v, fv_blocks);
  CHECK(rel(fv_whole, fv_blocks) < 1e-12);
  cb.fisher_vector_product(pool, f.pi, f.obs, f.v, fv_reused, /*reuse_forward=*/true);
  CHECK(fv_reused == fv_blocks);

  // means and KL
  RowMat mu_blocks;
  cb.mean(pool, f.pi, f.obs, mu_blocks);
  const RowMat mu_whole = f.pi.mean(f.obs, ws);
  CHECK((mu_whole - mu_blocks).norm() <= 1e-14 * mu_whole.norm());
  Vec kl_whole(n), kl_blocks;
  const double m_whole = f.pi.kl(f.obs, f.old_mean, f.old_log_std, ws, kl_whole);
  const double m_blocks = cb.kl(pool, f.pi, f.obs, f.old_mean, f.old_log_std, kl_blocks);
  CHECK(rel(kl_whole, kl_blocks) < 1e-14);
  CHECK(std::abs(m_whole - m_blocks) <= 1e-14 * std::abs(m_whole));
  // the same blocks on the calling thread: bit-identical to the pooled call
  Vec kl_here;
  CHECK(cb.kl(f.pi, f.obs, f.old_mean, f.old_log_std, kl_here) == m_blocks);
  CHECK(kl_here == kl_blocks);

  // critic values of a prefix of the rows
  const Index rows = n - 17;
  Vec r(n), c(n);
  cb.values(pool, f.vr, f.vc, f.obs, rows, r, c);
  const Vec r_whole = f.vr.values(f.obs.topRows(rows), cws);
  const Vec c_whole = f.vc.values(f.obs.topRows(rows), cws);
  CHECK(rel(r.head(rows), r_whole) < 1e-14);
  CHECK(rel(c.head(rows), c_whole) < 1e-14);

  // a batch larger than planned is refused
  RowMat big = RowMat::Zero(n + 1, 7);
  CHECK_THROWS_AS(cb.mean(pool, f.pi, big, mu_blocks), InputError);
  // a batch planned for the critics only refuses policy passes
  ChunkedBatch critics_only(nullptr, &f.vr, n);
  CHECK_THROWS_AS(critics_only.mean(pool, f.pi, f.obs, mu_blocks), InputError);
  critics_only.values(pool, f.vr, f.vc, f.obs, rows, r, c);
  CHECK(rel(r.head(rows), r_whole) < 1e-14);
}

TEST_CASE("chunked batch: results do not depend on the number of threads", "[nn][chunked]") {
  Fixture f;
  const Index n = Fixture::kRows;
  Vec g1, fv1, kl1;
  for (int threads : {1, 2, 3}) {
    INFO(threads << " threads");
    ThreadPool pool(threads);
    ChunkedBatch cb(&f.pi, &f.vr, n);
    Vec lp, g = Vec::Zero(f.pi.num_params()), fv, kl;
    cb.log_prob(pool, f.pi, f.obs, f.act, lp);
    cb.log_prob_backward(pool, f.pi, f.act, f.weights, g);
    cb.fisher_vector_product(pool, f.pi, f.obs, f.v, fv, true);
    cb.kl(pool, f.pi, f.obs, f.old_mean, f.old_log_std, kl);
    if (threads == 1) {
      g1 = g;
      fv1 = fv;
      kl1 = kl;
    } else {
      CHECK(g == g1);
      CHECK(fv == fv1);
      CHECK(kl == kl1);
    }
  }
}

TEST_CASE("mlp tangent after forward is jvp's tangent, bit for bit", "[nn][mlp]") {
  nn::MlpSpec spec;
  spec.input_dim = 5;
  spec.hidden = {8, 6};
  spec.output_dim = 2;
  const nn::Mlp mlp(spec);
  Rng rng(3);
  Vec theta(mlp.num_params());
  mlp.init(theta, {}, rng);
  const Vec v = Vec::Random(mlp.num_params());
  const RowMat x = RowMat::Random(9, 5);
  nn::MlpWorkspace a(mlp, 9), b(mlp, 9);
  mlp.jvp(theta, v, x, a);
  mlp.forward(theta, x, b);
  mlp.tangent(theta, v, b);
  CHECK(RowMat(a.tangent()) == RowMat(b.tangent()));
  CHECK(RowMat(a.output()) == RowMat(b.output()));
}
