#include "deep/algos/multiplier.hpp"

namespace mice::deep {

namespace {

class ZeroMultiplier final : public Multiplier {
 public:
  void update(double, double) override {}
  double lambda() const override { return 0.0; }
  void log(LogRow&) const override {}
  const char* name() const override { return "none"; }
  Json state() const override { return Json::object(); }
  void load_state(const Json&, const std::string&) override {}
};

class PidMultiplier final : public Multiplier {
 public:
  explicit PidMultiplier(const lagrange::PidLagrangeParams& p) : pid_(p) {}
  void update(double ep_cost, double cost_limit) override { pid_.update(ep_cost, cost_limit); }
  double lambda() const override { return pid_.lambda(); }
  void log(LogRow& row) const override {
    row.set("Train/Lagrange", pid_.lambda());
    row.set("Train/PID_I", pid_.i_term());
    row.set("Train/PID_P", pid_.delta_p());
    row.set("Train/PID_CostEMA", pid_.cost_d());
  }
  const char* name() const override { return "pid"; }
  Json state() const override { return pid_.to_json(); }
  void load_state(const Json& j, const std::string& where) override { pid_.load_json(j, where); }

 private:
  lagrange::PidLagrange pid_;
};

class LagrangeMultiplier final : public Multiplier {
 public:
  explicit LagrangeMultiplier(const lagrange::LagrangeParams& p) : lagrange_(p) {}
  void update(double ep_cost, double cost_limit) override { lagrange_.update(ep_cost, cost_limit); }
  double lambda() const override { return lagrange_.lambda(); }
  void log(LogRow& row) const override { row.set("Train/Lagrange", lagrange_.lambda()); }
  const char* name() const override { return "lagrange"; }
  Json state() const override { return lagrange_.to_json(); }
  void load_state(const Json& j, const std::string& where) override {
    lagrange_.load_json(j, where);
  }

 private:
  lagrange::Lagrange lagrange_;
};

}  // namespace

std::unique_ptr<Multiplier> make_zero_multiplier() { return std::make_unique<ZeroMultiplier>(); }

std::unique_ptr<Multiplier> make_pid_multiplier(const lagrange::PidLagrangeParams& params) {
  return std::make_unique<PidMultiplier>(params);
}

std::unique_ptr<Multiplier> make_lagrange_multiplier(const lagrange::LagrangeParams& params) {
  return std::make_unique<LagrangeMultiplier>(params);
}

}  // namespace mice::deep
