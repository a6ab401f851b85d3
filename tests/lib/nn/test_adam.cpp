// Tests for lib/nn/adam: Adam against a hand-computed two-step update, gradient
// clipping, state serialization.
// Source: lib/nn/adam.cpp.
#include <catch2/catch.hpp>

#include "lib/error.hpp"
#include "lib/nn/adam.hpp"

using namespace mice;
using namespace mice::nn;

TEST_CASE("Adam defaults are PyTorch's with table 1's learning rate", "[nn][adam]") {
  const AdamParams p;
  CHECK(p.lr == 3e-4);
  CHECK(p.beta1 == 0.9);
  CHECK(p.beta2 == 0.999);
  CHECK(p.eps == 1e-8);
}

TEST_CASE("Adam matches a hand-computed two-step update", "[nn][adam]") {
  // lr 0.1, theta0 = (1, -2), g1 = (0.5, -1), g2 = (0.1, 0.3).
  // Step 1: m_hat = g1, v_hat = g1^2, so theta1 = theta0 - 0.1 g1 / (|g1| + 1e-8)
  //   = (1 - 0.1 * 0.5/(0.5 + 1e-8), -2 + 0.1 * 1/(1 + 1e-8)) = (0.900000002, -1.900000001).
  // Step 2, first coordinate: m = 0.9*0.05 + 0.1*0.1 = 0.055, v = 0.999*0.00025 +
  //   0.001*0.01 = 0.00025975, m_hat = 0.055/0.19, v_hat = 0.00025975/0.001999,
  //   theta2 = 0.900000002 - 0.1 * m_hat / (sqrt(v_hat) + 1e-8) = 0.81969590638465...
  AdamParams p;
  p.lr = 0.1;
  Adam adam(2, p);
  Vec theta(2);
  theta << 1.0, -2.0;
  Vec g(2);
  g << 0.5, -1.0;
  adam.step(theta, g);
  CHECK(theta[0] == Approx(0.900000002).epsilon(1e-14));
  CHECK(theta[1] == Approx(-1.900000001).epsilon(1e-14));
  g << 0.1, 0.3;
  adam.step(theta, g);
  CHECK(theta[0] == Approx(0.8196959063846517).epsilon(1e-13));
  CHECK(theta[1] == Approx(-1.8572151424292265).epsilon(1e-13));
  CHECK(adam.steps() == 2);
}

TEST_CASE("Adam state round-trips through JSON and continues identically", "[nn][adam]") {
  Adam a(3);
  Vec theta = Vec::LinSpaced(3, -1.0, 1.0), g(3);
  g << 0.3, -0.7, 1.1;
  a.step(theta, g);
  a.step(theta, 0.5 * g);
  Adam b = Adam::from_json(Json::parse(a.to_json().dump()), "adam");
  CHECK(b.first_moment() == a.first_moment());
  CHECK(b.second_moment() == a.second_moment());
  Vec ta = theta, tb = theta;
  a.step(ta, g);
  b.step(tb, g);
  CHECK(ta == tb);

  Json bad = a.to_json();
  bad["v"].erase(0);
  CHECK_THROWS_WITH(Adam::from_json(bad, "opt"), Catch::Contains("opt.v: expected 3 entries"));
  bad = a.to_json();
  bad["beta2"] = 1.0;
  CHECK_THROWS_WITH(Adam::from_json(bad, "opt"), Catch::Contains("opt.beta2"));
}

TEST_CASE("clip_grad_norm scales to max_norm as torch and returns the norm", "[nn][adam]") {
  Vec g(2);
  g << 3.0, 4.0;
  CHECK(clip_grad_norm(g, 10.0) == 5.0);
  CHECK(g == Vec((Vec(2) << 3.0, 4.0).finished()));
  CHECK(clip_grad_norm(g, 1.0) == 5.0);
  CHECK(g[0] == Approx(3.0 / (5.0 + 1e-6)).epsilon(1e-15));
  CHECK(g[1] == Approx(4.0 / (5.0 + 1e-6)).epsilon(1e-15));
  CHECK(g.norm() < 1.0);
  CHECK_THROWS_AS(clip_grad_norm(g, 0.0), InputError);
}
