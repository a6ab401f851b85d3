#include "lib/lagrange/lagrange.hpp"

#include <algorithm>
#include <cmath>

#include "lib/error.hpp"

namespace mice::lagrange {

const params::Table<LagrangeParams>& lagrange_param_table() {
  using P = LagrangeParams;
  using params::Range;
  static const params::Table<P> table = [] {
    params::Table<P> t;
    t.add("lagrangian_multiplier_init", &P::multiplier_init, "lambda before the first update")
        .add("lambda_lr", &P::lambda_lr, "Adam step size of lambda")
        .in(Range::above(0))
        .add("lagrangian_upper_bound", &P::upper_bound,
             "upper clamp of lambda (default the largest double: none)")
        .in(Range::at_least(0));
    return t;
  }();
  return table;
}

Lagrange::Lagrange(const LagrangeParams& params)
    : params_(params),
      lambda_(Vec::Constant(1, std::max(params.multiplier_init, 0.0))),
      grad_(Vec::Zero(1)) {
  lagrange_param_table().check(params);
  opt_ = nn::Adam(1, nn::AdamParams{.lr = params.lambda_lr});
}

void Lagrange::update(double ep_cost, double cost_limit) {
  if (!std::isfinite(ep_cost)) throw NumericalError("lagrange: the cost estimate is not finite");
  // lagrange.py update_lagrange_multiplier: the gradient of -lambda (J_C - d), one Adam
  // step, then the clamp to [0, upper bound].
  grad_[0] = -(ep_cost - cost_limit);
  opt_.step(lambda_, grad_);
  lambda_[0] = std::clamp(lambda_[0], 0.0, params_.upper_bound);
}

Json Lagrange::to_json() const { return Json{{"lambda", lambda_[0]}, {"adam", opt_.to_json()}}; }

void Lagrange::load_json(const Json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("lambda") || !j.contains("adam"))
    throw InputError(where, "missing field 'lambda' or 'adam'");
  const double lambda = json_get<double>(j, "lambda", where);
  if (!(lambda >= 0.0) || lambda > params_.upper_bound)
    throw InputError(where + ".lambda", "must lie in [0, lagrangian_upper_bound]");
  nn::Adam opt = nn::Adam::from_json(j.at("adam"), where + ".adam");
  if (opt.num_params() != 1) throw InputError(where + ".adam", "must hold one parameter");
  lambda_[0] = lambda;
  opt_ = std::move(opt);
}

}  // namespace mice::lagrange
