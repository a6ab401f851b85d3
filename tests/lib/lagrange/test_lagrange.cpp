// The Adam-trained Lagrange multiplier (lib/lagrange/lagrange.hpp) against Adam steps
// worked out by hand (torch.optim.Adam's law, OmniSafe's lagrange.py clamp).
// Source: lib/lagrange/lagrange.cpp.
#include <catch2/catch.hpp>

#include <cmath>

#include "lib/error.hpp"
#include "lib/lagrange/lagrange.hpp"

using namespace mice;
using namespace mice::lagrange;

TEST_CASE("lagrange: two Adam steps with PPOLag's defaults, by hand") {
  // lambda_0 = 0.001, lr 0.035, betas 0.9 / 0.999, eps 1e-8, d = 25.
  // J = 35: g = -(35 - 25) = -10; m = -1, v = 0.1; m^ = -10, v^ = 100;
  //   lambda = 0.001 + 0.035 * 10 / (10 + 1e-8).
  // J = 15: g = +10; m = -0.9 + 1 = 0.1, v = 0.0999 + 0.1 = 0.1999;
  //   m^ = 0.1 / 0.19, v^ = 0.1999 / (1 - 0.999^2); lambda -= 0.035 m^ / (sqrt(v^) + 1e-8).
  Lagrange l;
  CHECK(l.lambda() == 0.001);
  l.update(35, 25);
  const double first = 0.001 + 0.035 * 10.0 / (10.0 + 1e-8);
  CHECK(l.lambda() == Approx(first).epsilon(1e-14));
  l.update(15, 25);
  const double m_hat = 0.1 / (1 - 0.81), v_hat = 0.1999 / (1 - 0.999 * 0.999);
  CHECK(l.lambda() == Approx(first - 0.035 * m_hat / (std::sqrt(v_hat) + 1e-8)).epsilon(1e-12));
}

TEST_CASE("lagrange: lambda is projected on [0, upper bound] after the step") {
  // Below the limit from 0.001 the step of about -0.035 would leave [0, inf): clamped to 0.
  Lagrange low;
  low.update(0, 25);
  CHECK(low.lambda() == 0.0);
  // Above it with an upper bound of 0.02 (CUP.yaml uses 2.0): clamped to 0.02.
  Lagrange high(LagrangeParams{.upper_bound = 0.02});
  high.update(100, 25);
  CHECK(high.lambda() == 0.02);
  // A negative start is max(init, 0) (lagrange.py).
  CHECK(Lagrange(LagrangeParams{.multiplier_init = -1.0}).lambda() == 0.0);
}

TEST_CASE("lagrange: the state round-trips, bad settings and states are refused") {
  Lagrange a;
  a.update(40, 25);
  a.update(30, 25);
  Lagrange b;
  b.load_json(a.to_json(), "state");
  a.update(5, 25);
  b.update(5, 25);
  CHECK(a.lambda() == b.lambda());  // the Adam moments came along
  CHECK_THROWS_AS(Lagrange(LagrangeParams{.lambda_lr = 0.0}), InputError);
  CHECK_THROWS_AS(Lagrange(LagrangeParams{.upper_bound = -1.0}), InputError);
  CHECK_THROWS_AS(b.load_json(Json{{"lambda", -0.5}, {"adam", a.to_json().at("adam")}}, "s"),
                  InputError);
  CHECK_THROWS_AS(b.load_json(Json::object(), "s"), InputError);
  CHECK_THROWS_AS(a.update(std::nan(""), 25), NumericalError);
}
