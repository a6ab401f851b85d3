// Exact evaluation against independent computations.
// Source: finite_cmdp/evaluate.cpp.
#include <catch2/catch.hpp>

#include "finite_cmdp/evaluate.hpp"
#include "helpers.hpp"

using namespace mice;
using namespace mice::cmdp;
using namespace mice::cmdp::testing;

namespace {

// Sup-norm error bound of a solve with relative residual `res`: ||M^-1||_inf <= 1/(1-gamma).
double error_bound(const Cmdp& m, double res, const Vec& b) {
  return res * std::max(1.0, b.lpNorm<Eigen::Infinity>()) / (1.0 - m.gamma);
}

// Policy evaluation by fixed-point iteration V <- r + gamma P_pi V to round-off.
Vec iterate_values(const Cmdp& m, const Policy& pi, const RowMat& stage) {
  const SpMat Ppi = policy_transition_matrix(m, pi);
  const Vec r = policy_average(pi, stage);
  Vec V = Vec::Zero(m.num_states);
  for (int k = 0; k < 5000; ++k) V = r + m.gamma * (Ppi * V);
  return V;
}

}  // namespace

TEST_CASE("evaluation equals a dense LU solve and value iteration", "[evaluate]") {
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const Cmdp m = small_garnet(seed);
    const Policy pi = random_policy(m, 100 + seed);
    for (SolverKind kind : {SolverKind::LU, SolverKind::Krylov}) {
      SolveOptions o;
      o.solver = kind;
      const Evaluation e = evaluate(m, pi, o);
      REQUIRE(e.report.residual <= 1e-10);
      const Vec rR = policy_average(pi, m.R), rC = policy_average(pi, m.C);
      // The dense solve has its own round-off: allow 1e-13 on top of our bound.
      CHECK((e.V_R - dense_values(m, pi, m.R)).lpNorm<Eigen::Infinity>() <=
            error_bound(m, e.report.residual, rR) + 1e-13);
      CHECK((e.V_C - dense_values(m, pi, m.C)).lpNorm<Eigen::Infinity>() <=
            error_bound(m, e.report.residual, rC) + 1e-13);
      CHECK((e.V_R - iterate_values(m, pi, m.R)).lpNorm<Eigen::Infinity>() <=
            error_bound(m, e.report.residual, rR) + 1e-12);
    }
  }
}

TEST_CASE("Q, A and J follow from V by their definitions", "[evaluate]") {
  const Cmdp m = small_garnet(7);
  const Policy pi = random_policy(m, 8);
  const Evaluation e = evaluate(m, pi);
  const Mat P = Mat(m.P);
  for (Index s = 0; s < m.num_states; ++s) {
    for (Index a = 0; a < m.num_actions; ++a) {
      const double q = m.R(s, a) + m.gamma * P.row(m.sa(s, a)).dot(e.V_R);
      CHECK(e.Q_R(s, a) == Approx(q).margin(1e-13));
      CHECK(e.A_R(s, a) == Approx(q - e.V_R[s]).margin(1e-13));
    }
    // V(s) = sum_a pi(a|s) Q(s, a) and the policy-averaged advantage vanishes.
    CHECK(pi.row(s).dot(e.Q_C.row(s)) == Approx(e.V_C[s]).margin(1e-12));
    CHECK(std::abs(pi.row(s).dot(e.A_R.row(s))) <= 1e-12);
  }
  CHECK(e.J_R == Approx(m.rho.dot(e.V_R)).epsilon(1e-15));
}

TEST_CASE("occupancy sums to one and solves the transposed system", "[evaluate]") {
  for (SolverKind kind : {SolverKind::LU, SolverKind::Krylov}) {
    const Cmdp m = small_garnet(3, 20, 4, 5, 0.95);
    const Policy pi = random_policy(m, 4);
    SolveOptions o;
    o.solver = kind;
    const Evaluation e = evaluate(m, pi, o);
    CHECK(e.occupancy.sum() == Approx(1.0).epsilon(1e-12));
    CHECK(e.occupancy.minCoeff() >= -1e-14);
    // (I - gamma P_pi^T) d = (1 - gamma) rho, with P_pi assembled densely and independently.
    const Mat Ppi = dense_P_pi(m, pi);
    const Vec lhs = e.occupancy - m.gamma * Ppi.transpose() * e.occupancy;
    CHECK((lhs - (1.0 - m.gamma) * m.rho).lpNorm<Eigen::Infinity>() <= 1e-10);
    // J = <d, r_pi> / (1 - gamma), the occupancy form of the return (eq. 49).
    CHECK(e.occupancy.dot(policy_average(pi, m.R)) / (1.0 - m.gamma) ==
          Approx(e.J_R).epsilon(1e-10));
  }
}

TEST_CASE("LU and BiCGSTAB agree on a grid within their residual bounds", "[evaluate]") {
  GridworldParams p;
  p.width = 40;
  p.height = 30;
  p.gamma = 0.99;
  p.step_reward = -0.01;
  p.hazards = {{10, 10, 1.0}, {11, 10, 1.0}, {20, 5, 0.5}};
  p.goal = {39, 0, 0.0};
  const Cmdp m = gridworld(p);
  const Policy pi = uniform_policy(m);
  SolveOptions lu, kr;
  lu.solver = SolverKind::LU;
  kr.solver = SolverKind::Krylov;
  const Evaluation a = evaluate(m, pi, lu), b = evaluate(m, pi, kr);
  REQUIRE(b.report.solver == SolverKind::Krylov);
  const Vec rR = policy_average(pi, m.R);
  CHECK((a.V_R - b.V_R).lpNorm<Eigen::Infinity>() <=
        error_bound(m, a.report.residual, rR) + error_bound(m, b.report.residual, rR));
  // Occupancies: ||M^-T||_1 = ||M^-1||_inf <= 1/(1-gamma), so the 1-norm error is
  // bounded by the 1-norms of the two residuals, computed here independently.
  const SpMat Mt = SpMat(SpMat(Eigen::MatrixXd::Identity(m.num_states, m.num_states).sparseView()) -
                         m.gamma * policy_transition_matrix(m, pi))
                       .transpose();
  const Vec b0 = (1.0 - m.gamma) * m.rho;
  const double r1 = (b0 - Mt * a.occupancy).lpNorm<1>() + (b0 - Mt * b.occupancy).lpNorm<1>();
  CHECK((a.occupancy - b.occupancy).lpNorm<1>() <= r1 / (1.0 - m.gamma) + 1e-15);
}

TEST_CASE("auto picks LU on small models and the report names the solver", "[evaluate]") {
  const Cmdp m = small_garnet(1);
  const Evaluation e = evaluate(m, uniform_policy(m));
  CHECK(e.report.solver == SolverKind::LU);
  SolveOptions o;
  o.auto_lu_max_states = 5;
  CHECK(evaluate(m, uniform_policy(m), o).report.solver == SolverKind::Krylov);
}

TEST_CASE("gamma = 0 gives V = r_pi exactly", "[evaluate]") {
  Cmdp m = small_garnet(2);
  m.gamma = 0.0;
  const Policy pi = random_policy(m, 3);
  const Evaluation e = evaluate(m, pi);
  CHECK((e.V_R - policy_average(pi, m.R)).lpNorm<Eigen::Infinity>() <= 1e-15);
  CHECK((e.occupancy - m.rho).lpNorm<Eigen::Infinity>() <= 1e-15);
}
