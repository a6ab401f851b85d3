// Hand-made instances whose every quantity is known in closed form.
#pragma once

#include <vector>

#include "proofs_check/instance.hpp"

namespace mice::proofs::testing {

/// One state, two actions, both looping back: V = stage / (1 - gamma), d = 1,
/// A(s, a) = stage(a) - stage_pi. pi = (p, 1-p), pi' = (q, 1-q), c^I = (i0, i1).
inline Instance one_state(double p, double q, double i0, double i1, double h = 0.6,
                          double gamma = 0.8) {
  Instance x;
  x.id = "one_state";
  cmdp::Cmdp& m = x.model;
  m.num_states = 1;
  m.num_actions = 2;
  m.P.resize(2, 1);
  std::vector<Triplet> t = {{0, 0, 1.0}, {1, 0, 1.0}};
  m.P.setFromTriplets(t.begin(), t.end());
  m.R = RowMat(1, 2);
  m.R << 1.0, 0.25;
  m.C = RowMat(1, 2);
  m.C << 0.5, 2.0;
  m.rho = Vec::Ones(1);
  m.gamma = gamma;
  x.pi = cmdp::Policy(1, 2);
  x.pi << p, 1 - p;
  x.pi_next = cmdp::Policy(1, 2);
  x.pi_next << q, 1 - q;
  x.intrinsic = RowMat(1, 2);
  x.intrinsic << i0, i1;
  x.h = h;
  x.horizon = 5;
  return x;
}

/// Two states, two actions, every pair moves to either state with probability 1/2; c^E is
/// 0 for action s and 1 for the other. Q*_C = c^E (the zero-cost action is always there),
/// while eq. 66 read literally (one a' for both successors) pays 1/2 each step after the
/// first: its fixed point is c^E + g m with m = 1/2 + g m.
inline Instance coin_flip(double gamma) {
  Instance x;
  x.id = "coin_flip";
  cmdp::Cmdp& m = x.model;
  m.num_states = 2;
  m.num_actions = 2;
  m.P.resize(4, 2);
  std::vector<Triplet> t;
  for (int sa = 0; sa < 4; ++sa) t.insert(t.end(), {{sa, 0, 0.5}, {sa, 1, 0.5}});
  m.P.setFromTriplets(t.begin(), t.end());
  m.R = RowMat::Zero(2, 2);
  m.C = RowMat(2, 2);
  m.C << 0.0, 1.0, 1.0, 0.0;
  m.rho = Vec::Constant(2, 0.5);
  m.gamma = gamma;
  x.pi = cmdp::Policy::Constant(2, 2, 0.5);
  x.pi_next = x.pi;
  x.intrinsic = RowMat::Zero(2, 2);
  return x;
}

}  // namespace mice::proofs::testing
