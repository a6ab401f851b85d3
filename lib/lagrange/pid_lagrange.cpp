#include "lib/lagrange/pid_lagrange.hpp"

#include <algorithm>
#include <cmath>

#include "lib/error.hpp"

namespace mice::lagrange {

const params::Table<PidLagrangeParams>& param_table() {
  using P = PidLagrangeParams;
  using params::Range;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("pid_kp", &P::kp, "PID proportional gain")
        .in(Range::at_least(0))
        .add("pid_ki", &P::ki, "PID integral gain")
        .in(Range::at_least(0))
        .add("pid_kd", &P::kd, "PID derivative gain")
        .in(Range::at_least(0))
        .add("pid_d_delay", &P::d_delay, "derivative delay in updates")
        .in(Range::at_least(1))
        .add("pid_delta_p_ema_alpha", &P::delta_p_ema_alpha, "EMA factor of the error")
        .in(Range::closed(0, 1))
        .add("pid_delta_d_ema_alpha", &P::delta_d_ema_alpha, "EMA factor of the cost")
        .in(Range::closed(0, 1))
        .add("sum_norm", &P::sum_norm, "sum_norm")
        .add("diff_norm", &P::diff_norm, "diff_norm: clip I and lambda to [0, 1]")
        .add("penalty_max", &P::penalty_max, "lambda cap without sum_norm/diff_norm")
        .in(Range::at_least(0))
        .add("lagrangian_multiplier_init", &P::multiplier_init, "initial I term")
        .in(Range::at_least(0));
    return t;
  }();
  return table;
}

PidLagrange::PidLagrange(const PidLagrangeParams& params)
    : params_(params), i_(params.multiplier_init), cost_ds_{0.0} {
  param_table().check(params);
}

void PidLagrange::update(double ep_cost, double cost_limit) {
  if (!std::isfinite(ep_cost)) throw NumericalError("pid: the cost estimate is not finite");
  // 1-2: error and integral (kept non-negative).
  const double error = ep_cost - cost_limit;
  i_ = std::max(0.0, i_ + params_.ki * error);
  if (params_.diff_norm) i_ = std::clamp(i_, 0.0, 1.0);
  // 3: proportional term on the EMA of the error.
  const double a_p = params_.delta_p_ema_alpha, a_d = params_.delta_d_ema_alpha;
  delta_p_ = a_p * delta_p_ + (1.0 - a_p) * error;
  // 4: derivative term on the EMA of the cost, against d_delay updates ago.
  cost_d_ = a_d * cost_d_ + (1.0 - a_d) * ep_cost;
  const double derivative = std::max(0.0, cost_d_ - cost_ds_.front());
  // 5: the multiplier.
  lambda_ = std::max(0.0, params_.kp * delta_p_ + i_ + params_.kd * derivative);
  if (params_.diff_norm) lambda_ = std::min(lambda_, 1.0);
  if (!params_.diff_norm && !params_.sum_norm) lambda_ = std::min(lambda_, params_.penalty_max);
  // 6: remember the filtered cost (a window of d_delay values).
  cost_ds_.push_back(cost_d_);
  while (static_cast<int>(cost_ds_.size()) > params_.d_delay) cost_ds_.pop_front();
}

Json PidLagrange::to_json() const {
  return Json{{"i_term", i_},
              {"delta_p", delta_p_},
              {"cost_d", cost_d_},
              {"lambda", lambda_},
              {"cost_ds", Json(std::vector<double>(cost_ds_.begin(), cost_ds_.end()))}};
}

void PidLagrange::load_json(const Json& j, const std::string& where) {
  const double i = json_get<double>(j, "i_term", where), dp = json_get<double>(j, "delta_p", where),
               cd = json_get<double>(j, "cost_d", where), l = json_get<double>(j, "lambda", where);
  const auto ds = json_get<std::vector<double>>(j, "cost_ds", where);
  if (ds.empty() || static_cast<int>(ds.size()) > params_.d_delay)
    throw InputError(where + ".cost_ds", "must hold 1 to d_delay values");
  i_ = i;
  delta_p_ = dp;
  cost_d_ = cd;
  lambda_ = l;
  cost_ds_.assign(ds.begin(), ds.end());
}

}  // namespace mice::lagrange
