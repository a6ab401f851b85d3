// The PPO-clip gradient weight against finite differences of the clipped objective.
// Source: deep/algos/ppo.cpp.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "deep/algos/ppo.hpp"

using namespace mice::deep;

TEST_CASE("ppo clip weight: equals the derivative of the clipped objective in log pi") {
  const double clip = 0.2;
  const auto objective = [&](double logp, double adv) {
    const double ratio = std::exp(logp);
    return std::min(ratio * adv, std::clamp(ratio, 1 - clip, 1 + clip) * adv);
  };
  for (const double ratio : {0.5, 0.79, 0.9, 1.0, 1.1, 1.21, 1.6}) {
    for (const double adv : {-1.3, 0.7}) {
      const double lp = std::log(ratio), h = 1e-6;
      const double fd = (objective(lp + h, adv) - objective(lp - h, adv)) / (2 * h);
      INFO("ratio " << ratio << " adv " << adv);
      CHECK(ppo_clip_weight(ratio, adv, clip) == Approx(fd).margin(1e-6));
    }
  }
}
