#include "deep/algos/saute.hpp"

#include <algorithm>
#include <cmath>

#include "lib/error.hpp"

namespace mice::deep {

const params::Table<SauteParams>& saute_param_table() {
  using P = SauteParams;
  using params::Range;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("safety_budget", &P::safety_budget, "Saute's episode cost budget")
        .in(Range::above(0))
        .add("saute_gamma", &P::saute_gamma, "discount of the safety state z")
        .in(Range::open_closed(0, 1))
        .add("max_ep_len", &P::max_ep_len, "T of the per-step budget (1 - g^T) / ((1 - g) T)")
        .in(Range::closed(1, 1e7))
        .add("unsafe_reward", &P::unsafe_reward, "the reward once z <= 0");
    return t;
  }();
  return table;
}

const params::Table<SimmerParams>& simmer_param_table() {
  using P = SimmerParams;
  using params::Range;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("upper_budget", &P::upper_budget, "upper clamp of Simmer's budget")
        .in(Range::above(0))
        .add("simmer.kp", &P::kp, "P gain of the budget controller (control_cfgs.kp)")
        .in(Range::at_least(0))
        .add("simmer.ki", &P::ki, "I gain, on the sum of the last 10 blurred errors")
        .in(Range::at_least(0))
        .add("simmer.kd", &P::kd, "D gain (control_cfgs.kd)")
        .in(Range::at_least(0))
        .add("simmer.polyak", &P::polyak, "blur of the error: polyak prev + (1 - polyak) e")
        .in(Range::closed(0, 1));
    return t;
  }();
  return table;
}

double saute_scale(const SauteParams& p) {
  // saute_gamma = 1 is the limit T / T = 1 (the undiscounted budget).
  if (p.saute_gamma == 1.0) return 1.0;
  const double t = static_cast<double>(p.max_ep_len);
  return (1.0 - std::pow(p.saute_gamma, t)) / ((1.0 - p.saute_gamma) * t);
}

// ---- Simmer's controller ----

SimmerController::SimmerController(const SimmerParams& params, const SauteParams& saute)
    : params_(params), scale_(saute_scale(saute)) {
  simmer_param_table().check(params);
  saute_param_table().check(saute);
  budget_ = saute.safety_budget * scale_;
  upper_ = params.upper_budget * scale_;
}

double SimmerController::update(double ep_cost) {
  if (!std::isfinite(ep_cost)) throw NumericalError("simmer: the cost estimate is not finite");
  // The error of the scaled J_C against the budget, blurred (polyak), then P + I + D.
  const double error = budget_ - ep_cost * scale_;
  const double blurred = params_.polyak * prev_error_ + (1.0 - params_.polyak) * error;
  integral_.push_back(blurred);
  if (integral_.size() > 10) integral_.pop_front();
  double sum = 0.0;
  for (double e : integral_) sum += e;
  const double raw =
      params_.kp * blurred + params_.ki * sum + params_.kd * (prev_action_ - prev_raw_);
  // The action clipped to [-1, 1], the budget to [1e-6, upper]; the step actually taken
  // is what the D term remembers.
  const double next = std::clamp(budget_ + std::clamp(raw, -1.0, 1.0), 1e-6, upper_);
  prev_action_ = next - budget_;
  prev_raw_ = raw;
  prev_error_ = blurred;
  budget_ = next;
  return budget_;
}

Json SimmerController::to_json() const {
  return Json{{"budget", budget_},
              {"prev_error", prev_error_},
              {"prev_action", prev_action_},
              {"prev_raw_action", prev_raw_},
              {"integral", std::vector<double>(integral_.begin(), integral_.end())}};
}

void SimmerController::load_json(const Json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected a JSON object");
  const double budget = json_get<double>(j, "budget", where);
  if (!(budget >= 1e-6 && budget <= upper_))
    throw InputError(where + ".budget", "out of range [1e-6, scaled upper_budget]");
  const double pe = json_get<double>(j, "prev_error", where);
  const double pa = json_get<double>(j, "prev_action", where);
  const double pr = json_get<double>(j, "prev_raw_action", where);
  if (!std::isfinite(pe) || !std::isfinite(pa) || !std::isfinite(pr))
    throw InputError(where, "controller state is not finite");
  const Json& in = json_member(j, "integral", where);
  if (!in.is_array() || in.size() > 10)
    throw InputError(where + ".integral", "expected an array of at most 10 numbers");
  std::deque<double> integral;
  for (std::size_t k = 0; k < in.size(); ++k) {
    if (!in[k].is_number() || !std::isfinite(in[k].get<double>()))
      throw InputError(where + ".integral[" + std::to_string(k) + "]", "expected a finite number");
    integral.push_back(in[k].get<double>());
  }
  budget_ = budget;
  prev_error_ = pe;
  prev_action_ = pa;
  prev_raw_ = pr;
  integral_ = std::move(integral);
}

// ---- the safety state ----

SafetyState::SafetyState(const SauteParams& params, Index num_envs, bool simmer,
                         const SimmerParams& simmer_params)
    : params_(params), simmer_(simmer) {
  saute_param_table().check(params);
  if (simmer) controller_ = SimmerController(simmer_params, params);
  budget_ = params.safety_budget * saute_scale(params);
  upper_ = simmer ? controller_.upper() : budget_;
  z_ = Vec::Ones(num_envs);
}

void SafetyState::reset() {
  // saute_adapter.py reset: z = 1; simmer_adapter.py reset: z = B / B_upper.
  z_.setConstant(simmer_ ? controller_.budget() / upper_ : 1.0);
  unsafe_steps_ = steps_ = 0.0;
}

void SafetyState::step(const Vec& rewards, const Vec& costs, const std::vector<std::uint8_t>& done,
                       Vec& out) {
  const double b = budget();
  out.resize(rewards.size());
  for (Index e = 0; e < z_.size(); ++e) {
    // Eq. 5 of Saute RL with OmniSafe's per-step budget: z <- (z - c / B) / gamma_s.
    z_[e] = (z_[e] - costs[e] / b) / params_.saute_gamma;
    // Eq. 7: the reward is kept while budget is left, else replaced.
    const bool safe = z_[e] > 0.0;
    out[e] = safe ? rewards[e] : params_.unsafe_reward;
    unsafe_steps_ += safe ? 0.0 : 1.0;
    steps_ += 1.0;
    // The autoreset starts the next episode at z = 1.
    if (done[static_cast<std::size_t>(e)]) z_[e] = 1.0;
  }
}

void SafetyState::control(double ep_cost) {
  if (simmer_) controller_.update(ep_cost);
}

Json SafetyState::to_json() const {
  return simmer_ ? Json{{"simmer", controller_.to_json()}} : Json::object();
}

void SafetyState::load_json(const Json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where, "expected a JSON object");
  if (!simmer_) return;
  if (!j.contains("simmer")) throw InputError(where, "missing field 'simmer'");
  controller_.load_json(j.at("simmer"), where + ".simmer");
}

}  // namespace mice::deep
