// CPO's dual solve against the geometric solution of the linearized problem
//   max g^T d  s.t.  c + b^T d <= 0,  d^T H d / 2 <= delta,
// computed independently in whitened coordinates u = H^{1/2} d.
// Source: deep/algos/cpo.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include <Eigen/Eigenvalues>

#include "deep/algos/cpo.hpp"
#include "lib/rng.hpp"

using namespace mice;
using namespace mice::deep;

namespace {

struct Linearized {
  Mat H;
  Vec g, b;
  double c = 0, delta = 0.01;
};

// The optimum by geometry. In u: max gt^T u s.t. bt^T u <= -c, |u|^2 <= 2 delta with
// gt = H^{-1/2} g, bt = H^{-1/2} b. If the ball's top point along gt is feasible it is
// the answer; else the answer lies on the plane: its foot point -c bt/|bt|^2 plus the
// component of gt orthogonal to bt scaled to the disc radius; with no intersection
// (infeasible) the point of least cost -sqrt(2 delta) bt/|bt|.
Vec geometric_optimum(const Linearized& p, int& kind) {
  Eigen::SelfAdjointEigenSolver<Mat> es(p.H);
  const Mat h_inv_half = es.eigenvectors() *
                         es.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() *
                         es.eigenvectors().transpose();
  const Vec gt = h_inv_half * p.g, bt = h_inv_half * p.b;
  const double radius = std::sqrt(2 * p.delta);
  Vec u = radius * gt / gt.norm();
  if (p.c + bt.dot(u) <= 0) {
    kind = 0;  // the trust region's best point is feasible
  } else {
    const double s = bt.squaredNorm();
    const double disc = 2 * p.delta - p.c * p.c / s;
    if (disc >= 0 && p.c * p.c / s <= 2 * p.delta) {
      const Vec foot = -p.c * bt / s;
      const Vec w = gt - bt * (gt.dot(bt) / s);
      u = foot + std::sqrt(disc) * w / w.norm();
      kind = 1;  // on the constraint plane
    } else {
      u = -radius * bt / bt.norm();
      kind = 2;  // infeasible everywhere: least cost
    }
  }
  return h_inv_half * u;
}

// The step cpo_dual gives for the same problem.
Vec dual_step(const Linearized& p, CpoDualForm form, CpoProjection proj, CpoDual& d) {
  const Vec x = p.H.ldlt().solve(p.g), pv = p.H.ldlt().solve(p.b);
  const double q = x.dot(p.H * x), r = p.g.dot(pv), s = p.b.dot(pv);
  d = cpo_dual(q, r, s, p.c, p.delta, p.b.squaredNorm(), form, proj);
  return d.coef_x * x + d.coef_p * pv;
}

Linearized random_problem(Rng& rng, int n) {
  Linearized p;
  Mat m(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m(i, j) = normal(rng);
  p.H = m * m.transpose() + 0.5 * Mat::Identity(n, n);
  p.g.resize(n);
  p.b.resize(n);
  for (int i = 0; i < n; ++i) {
    p.g[i] = normal(rng);
    p.b[i] = normal(rng);
  }
  p.c = uniform(rng, -0.6, 0.6);
  p.delta = 0.01;
  return p;
}

}  // namespace

TEST_CASE("cpo dual: the exact form is the optimum of the linearized problem in every case") {
  Rng rng(7);
  int seen[5] = {0, 0, 0, 0, 0};
  for (int trial = 0; trial < 400; ++trial) {
    const Linearized p = random_problem(rng, 3);
    int kind = 0;
    const Vec best = geometric_optimum(p, kind);
    CpoDual d;
    const Vec step = dual_step(p, CpoDualForm::kExact, CpoProjection::kExcludeEmpty, d);
    ++seen[d.optim_case];
    INFO("trial " << trial << " case " << d.optim_case << " geometric kind " << kind);
    // Cases 1-4 solve the problem; case 0 (no feasible point) takes the least-cost point.
    REQUIRE((step - best).norm() <= 1e-6 * (1 + best.norm()));
  }
  // The random problems reach every case but 4 (b is never ~0 here).
  CHECK(seen[0] > 0);
  CHECK(seen[1] > 0);
  CHECK(seen[2] > 0);
  CHECK(seen[3] > 0);
}

TEST_CASE("cpo dual: case 4 is the TRPO step when b vanishes and c < 0") {
  Linearized p;
  p.H = Mat::Identity(2, 2);
  p.g = Vec::Constant(2, 1.0);
  p.b = Vec::Zero(2);
  p.c = -1.0;
  CpoDual d;
  const Vec step = dual_step(p, CpoDualForm::kExact, CpoProjection::kExcludeEmpty, d);
  CHECK(d.optim_case == 4);
  // |step| = sqrt(2 delta) along g: (0.1, 0.1) for delta = 0.01.
  CHECK(step[0] == Approx(0.1).epsilon(1e-6));
  CHECK(step[1] == Approx(0.1).epsilon(1e-6));
  CHECK(d.nu == 0.0);
}

TEST_CASE("cpo dual: hand-worked case 2 with H = I, g = (1,0), b = (0.6,0.8), c = -0.05") {
  // The trust-region point (0.1414, 0) costs -0.05 + 0.6 * 0.1414 > 0: the optimum is on
  // the plane 0.6 d1 + 0.8 d2 = 0.05 at radius 0.1414: d = (0.13583, -0.03937).
  Linearized p;
  p.H = Mat::Identity(2, 2);
  p.g = (Vec(2) << 1.0, 0.0).finished();
  p.b = (Vec(2) << 0.6, 0.8).finished();
  p.c = -0.05;
  CpoDual d;
  const Vec exact = dual_step(p, CpoDualForm::kExact, CpoProjection::kExcludeEmpty, d);
  CHECK(d.optim_case == 2);
  // Closed form: foot (0.03, 0.04) + sqrt(0.02 - 0.0025) * (0.8, -0.6).
  const double w = std::sqrt(0.0175);
  CHECK(exact[0] == Approx(0.03 + 0.8 * w).epsilon(1e-6));
  CHECK(exact[1] == Approx(0.04 - 0.6 * w).epsilon(1e-6));
  // OmniSafe's form: rho = r / c < 0 so its lambda_a interval [0, rho] is empty; the
  // torch.clamp projection returns rho < 0 and the step points against g.
  CpoDual o;
  const Vec omni = dual_step(p, CpoDualForm::kOmniSafe, CpoProjection::kTorchClamp, o);
  CHECK(o.lambda < 0);
  CHECK(omni.dot(p.g) < 0);
  // With the empty interval dropped it takes the plain TRPO step, which leaves the
  // linearized constraint: c + b^T d = 0.0349 > 0.
  const Vec dropped = dual_step(p, CpoDualForm::kOmniSafe, CpoProjection::kExcludeEmpty, o);
  CHECK(p.c + p.b.dot(dropped) == Approx(-0.05 + 0.6 * std::sqrt(0.02)).epsilon(1e-6));
}

TEST_CASE(
    "cpo dual: the lower_end projection (safety-starter-agents) picks 0 on an empty interval") {
  // With the exact form an empty interval means the cost term is inactive (r' < 0):
  // lambda_a's interval [0, rho] is empty; lower_end evaluates f_a(0), which is -inf
  // like, so lambda_b wins and the answer equals exclude_empty's.
  Linearized p;
  p.H = Mat::Identity(2, 2);
  p.g = (Vec(2) << 1.0, 0.0).finished();
  p.b = (Vec(2) << -0.6, 0.8).finished();
  p.c = -0.01;
  CpoDual a, b;
  const Vec s1 = dual_step(p, CpoDualForm::kExact, CpoProjection::kExcludeEmpty, a);
  const Vec s2 = dual_step(p, CpoDualForm::kExact, CpoProjection::kLowerEnd, b);
  REQUIRE(a.optim_case == 2);
  CHECK((s1 - s2).norm() < 1e-12);
  int kind = 0;
  CHECK((s1 - geometric_optimum(p, kind)).norm() < 1e-9);
}
