// Example: a regression test that your policy update keeps the true constraint cost of
// the next policy within the worst-case violation bound, exactly, on a finite CMDP.
// Replace my_update() with your own update rule (tabular, or a projection of your deep
// policy onto the model's states).
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include "finite_cmdp/generators.hpp"
#include "proofs_check/bound.hpp"

using namespace mice;

namespace {

// Your update. Here: the exact MICE-CPO step of the toolkit, as a stand-in.
cmdp::Policy my_update(const cmdp::Cmdp& m, const cmdp::Policy& pi_k, const RowMat& ci,
                       double delta) {
  return proofs::cpo_update(m, pi_k, ci, delta);
}

}  // namespace

TEST_CASE("my update stays within the worst-case violation bound") {
  // The teaching gridworld with a threshold the uniform policy can be moved towards.
  cmdp::GridworldParams g;
  g.threshold = 3.0;
  const cmdp::Cmdp m = cmdp::gridworld(g);
  const cmdp::Policy pi_k = cmdp::uniform_policy(m);
  const RowMat ci = RowMat::Constant(m.num_states, m.num_actions, 0.01);  // your c^I(s, a)
  const double delta = 0.01;
  const cmdp::Policy pi_next = my_update(m, pi_k, ci, delta);

  const proofs::UpdateBound b = proofs::check_update(m, pi_k, pi_next, ci, delta);
  // No form that is a theorem for this update (and whose premise holds) is exceeded.
  REQUIRE(b.holds());
  // The update is a problem-9 step: the bound its proof supports applies, and says by how
  // much the true cost may still exceed d.
  CHECK(b.feasible_mice);
  for (const proofs::BoundForm& f : b.forms) {
    INFO(f.name << ": bound " << f.value << ", J_C(pi_k+1) " << b.J_C_next << ", slack " << f.slack
                << ", dominant term " << f.dominant);
    if (f.name == "proof_supported") CHECK(f.applies);
    if (f.applies && f.expected_to_hold) CHECK(f.slack >= -b.tolerance);
  }
}
