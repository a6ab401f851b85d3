// Instances of the finite-CMDP statements: a model, two policies and an intrinsic cost.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "finite_cmdp/model.hpp"
#include "lib/cost_model/params.hpp"
#include "lib/json_io.hpp"
#include "lib/rng.hpp"

namespace mice::proofs {

/// One instance every check runs on: the model, the policies pi (pi_k) and pi'
/// (pi_{k+1}), the intrinsic cost c^I(s, a) >= 0 with its bound h/2 (paper section
/// 4.2), the trust-region size delta of problem 9 and the time step t of eq. 72.
struct Instance {
  std::string id;                       ///< where it came from, e.g. "random:1:17" or a file name
  cmdp::Cmdp model;                     ///< the CMDP
  cmdp::Policy pi;                      ///< pi, the current policy pi_k
  cmdp::Policy pi_next;                 ///< pi', the updated policy pi_{k+1}
  RowMat intrinsic;                     ///< c^I(s, a), S x A
  double h = cost::IntrinsicDecay{}.h;  ///< intrinsic factor h (paper C.2.1, table 1)
  double delta = 0.01;  ///< trust-region size delta of problem 9 (CPO's default 0.01)
  Index horizon = 20;   ///< the time step t of eq. 72
  /// Problem 9's maximizer from pi, as solved when the case was saved: theorem2 and
  /// cpo_bound use it instead of solving again, so a saved case replays to the same
  /// numbers on any build (SLSQP's path depends on the floating-point code the
  /// compiler emits). Absent: solved anew.
  std::optional<cmdp::Policy> problem9;
};

/// Checks sizes, simplex rows and finiteness of everything in `x` (c^I may lie
/// outside [0, h/2]: that is what ci_bounds reports). Throws InputError.
void validate(const Instance& x, const std::string& where);

/// Sets the model's threshold d = L + xi * sqrt(delta) * max|A^EI| / (2 (1-gamma)), where
/// L(pi) = J_C(pi) + 1/(1-gamma) E_{s~d^pi, a~pi}[c^I] is problem 9's cost constraint at pi_k = pi.
void set_threshold(Instance& x, double xi);

/// Sets the model's threshold d around L(pi) = J_C(pi) + 1/(1-gamma) E_{s~d^pi, a~pi}[c^I],
/// the value of problem 9's cost constraint at pi_k = pi: d = L + xi * sqrt(delta) *
/// max|A^EI| / (2 (1-gamma)) with xi ~ U[-0.5, 1], so pi_k is infeasible a third of
/// the time and problem 9 may or may not be feasible.
void draw_threshold(Instance& x, Rng& rng);

/// Ranges of the seeded random (Garnet-style) instances.
struct RandomInstanceParams {
  Index min_states = 2;     ///< smallest S (small models make tight instances likely)
  Index max_states = 12;    ///< largest S
  Index min_actions = 2;    ///< smallest A
  Index max_actions = 4;    ///< largest A
  double min_gamma = 0.5;   ///< smallest discount
  double max_gamma = 0.99;  ///< largest discount
  double max_h = 1.0;       ///< h ~ U(0, max_h]; the paper uses h = 0.6 (C.2.1)
  double max_delta = 0.1;   ///< delta ~ U(0, max_delta]
};

/// Instance `index` of the random stream seeded with `seed`: a Garnet model with
/// random size, branching and gamma; pi random; pi' random, a mixture of pi with a
/// random policy, or deterministic; c^I ~ U[0, h/2] with some entries at 0 or h/2.
Instance random_instance(std::uint64_t seed, std::uint64_t index,
                         const RandomInstanceParams& p = {});

/// Instance `index` on a built-in teaching model: even indices the gridworld with
/// hazards, odd ones the chain (finite_cmdp/generators.hpp), with random policies
/// and intrinsic costs drawn from the stream seeded with `seed`.
Instance builtin_instance(std::uint64_t seed, std::uint64_t index);

/// Writes `x` as DIR/NAME.model.json, NAME.pi.json, NAME.pi_next.json (and
/// NAME.problem9.json when x.problem9 is set) and the
/// descriptor NAME.json (which names the others and holds c^I, h, delta, t and
/// `extra`, e.g. the check, variant and verdict). Returns the descriptor path.
std::string save_instance(const Instance& x, const std::string& dir, const std::string& name,
                          const Json& extra);

/// Reads a descriptor written by save_instance (files resolved next to it) and
/// validates everything; throws InputError naming the file and field.
Instance load_instance(const std::string& path, Json* descriptor = nullptr);

}  // namespace mice::proofs
