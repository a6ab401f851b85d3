// The PID Lagrange multiplier (lib/lagrange) against values worked out by hand from
// docs/parity.md 3.2.
// Source: lib/lagrange/pid_lagrange.cpp.
#include <catch2/catch.hpp>

#include "lib/error.hpp"
#include "lib/lagrange/pid_lagrange.hpp"

using namespace mice;
using namespace mice::lagrange;

TEST_CASE("pid lagrange: four updates with the CPPOPID defaults, by hand") {
  // d = 25, I_0 = 0.001, Kp 0.1, Ki 0.01, Kd 0.01, EMA alphas 0.95, d_delay 10.
  // J=35: e=10, I=0.101, P=0.5, costEMA=1.75, D=1.75: lambda=0.05+0.101+0.0175
  // J=30: e=5, I=0.151, P=0.725, costEMA=3.1625, D=3.1625: lambda=0.0725+0.151+0.031625
  // J=10: e=-15, I=0.001, P=-0.06125, costEMA=3.504375, D=3.504375
  // J=0: e=-25, I=0 (clamped), P=-1.3081875, costEMA=3.32915625: lambda clamped to 0
  PidLagrange pid;
  CHECK(pid.lambda() == 0.0);
  pid.update(35, 25);
  CHECK(pid.lambda() == Approx(0.1685).epsilon(1e-12));
  pid.update(30, 25);
  CHECK(pid.lambda() == Approx(0.255125).epsilon(1e-12));
  pid.update(10, 25);
  CHECK(pid.i_term() == Approx(0.001).epsilon(1e-12));
  CHECK(pid.delta_p() == Approx(-0.06125).epsilon(1e-12));
  CHECK(pid.lambda() == Approx(-0.006125 + 0.001 + 0.03504375).epsilon(1e-12));
  pid.update(0, 25);
  CHECK(pid.i_term() == 0.0);
  CHECK(pid.cost_d() == Approx(3.32915625).epsilon(1e-12));
  CHECK(pid.lambda() == 0.0);
}

TEST_CASE("pid lagrange: the derivative compares with the cost EMA d_delay updates ago") {
  PidLagrangeParams p;
  p.kp = 0;
  p.ki = 0;
  p.kd = 1;
  p.multiplier_init = 0;
  p.d_delay = 2;
  p.delta_d_ema_alpha = 0;  // the EMA is the cost itself
  PidLagrange pid(p);
  pid.update(10, 25);  // window [0]: D = 10 - 0
  CHECK(pid.lambda() == 10.0);
  pid.update(14, 25);  // window [0, 10]: D = 14 - 0
  CHECK(pid.lambda() == 14.0);
  pid.update(20, 25);  // window [10, 14]: D = 20 - 10
  CHECK(pid.lambda() == 10.0);
  pid.update(15, 25);  // window [14, 20]: D = max(0, 15 - 14)
  CHECK(pid.lambda() == 1.0);
}

TEST_CASE("pid lagrange: diff_norm clips I and lambda to [0, 1], and the state round-trips") {
  PidLagrangeParams p;
  p.diff_norm = true;
  p.ki = 1.0;
  PidLagrange pid(p);
  pid.update(100, 25);
  CHECK(pid.i_term() == 1.0);
  CHECK(pid.lambda() == 1.0);
  PidLagrange copy(p);
  copy.load_json(pid.to_json(), "pid");
  pid.update(30, 25);
  copy.update(30, 25);
  CHECK(copy.lambda() == pid.lambda());
}

TEST_CASE("the PID multiplier follows hand-worked OmniSafe steps", "[pid]") {
  // Defaults (kp 0.1, ki 0.01, kd 0.01, I_0 = 0.001, EMA 0.95), d = 1, J_C = 3, 2, 0.5:
  // e = 2:    I = 0.021, P = 0.1,     D_cost = 0.15,     lambda = 0.01 + 0.021 + 0.0015
  // e = 1:    I = 0.031, P = 0.145,   D_cost = 0.2425,   lambda = 0.0145 + 0.031 + 0.002425
  // e = -0.5: I = 0.026, P = 0.11275, D_cost = 0.255375, lambda = 0.011275 + 0.026 + 0.00255375
  PidLagrange pid;
  CHECK(pid.lambda() == 0.0);
  pid.update(3.0, 1.0);
  CHECK(pid.lambda() == Approx(0.0325).epsilon(1e-12));
  pid.update(2.0, 1.0);
  CHECK(pid.lambda() == Approx(0.047925).epsilon(1e-12));
  pid.update(0.5, 1.0);
  CHECK(pid.lambda() == Approx(0.03982875).epsilon(1e-12));

  // The delay line and the clamp of I: kp 0, ki 1, kd 1, d_delay 2, I_0 0, d = 3.
  // J_C = 2: I = 0, D_cost = 0.1, history [0] -> D = 0.1; history [0, 0.1].
  // J_C = 4: I = 1, D_cost = 0.295, oldest 0 -> D = 0.295; history [0.1, 0.295].
  // J_C = 1: I = max(0, 1 - 2) = 0, D_cost = 0.33025, oldest 0.1 -> D = 0.23025.
  PidLagrangeParams q;
  q.kp = 0.0;
  q.ki = 1.0;
  q.kd = 1.0;
  q.d_delay = 2;
  q.multiplier_init = 0.0;
  PidLagrange delayed(q);
  delayed.update(2.0, 3.0);
  CHECK(delayed.lambda() == Approx(0.1).epsilon(1e-12));
  delayed.update(4.0, 3.0);
  CHECK(delayed.lambda() == Approx(1.295).epsilon(1e-12));
  delayed.update(1.0, 3.0);
  CHECK(delayed.lambda() == Approx(0.23025).epsilon(1e-12));

  q.d_delay = 0;
  CHECK_THROWS_AS(PidLagrange(q), InputError);
}
