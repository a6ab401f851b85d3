// One navigation-task environment on MuJoCo.
#include "deep/envs/nav_env.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include <fmt/format.h>

#include "lib/error.hpp"

namespace mice::deep {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// Planar distance between two points.
double dist2d(double ax, double ay, double bx, double by) { return std::hypot(ax - bx, ay - by); }

// The rectangle shrunk by `keepout` on every side; InputError when nothing is left.
NavRect shrink(const NavRect& r, double keepout, const char* what) {
  const NavRect s{r[0] + keepout, r[1] + keepout, r[2] - keepout, r[3] - keepout};
  if (!(s[0] <= s[2] && s[1] <= s[3])) {
    throw InputError("layout", fmt::format("the placement area of the {} is empty after its "
                                           "keep-out {}",
                                           what, keepout));
  }
  return s;
}

// Throws InputError when a buffer has the wrong number of entries.
void check_size(const char* what, std::size_t got, int expected) {
  if (got != static_cast<std::size_t>(expected)) {
    throw InputError(what, fmt::format("has {} entries, expected {}", got, expected));
  }
}

}  // namespace

double nearest_hazard_distance(const NavIds& ids, const mjData* d) {
  const mjtNum* a = d->xpos + 3 * ids.agent_body;
  double best = std::numeric_limits<double>::infinity();
  for (int b : ids.hazard_body) {
    best = std::min(best, dist2d(a[0], a[1], d->xpos[3 * b], d->xpos[3 * b + 1]));
  }
  return best;
}

NavEnv::NavEnv(std::shared_ptr<const TaskModel> task) : task_(std::move(task)) {
  if (task_->nav() == nullptr) {
    throw InputError("task", task_->spec().id + " is not a navigation task");
  }
  const NavSpec& s = task_->spec().nav;
  const mjModel* m = task_->model();
  data_ = mj_makeData(m);
  if (data_ == nullptr) throw NumericalError("mj_makeData failed for " + task_->spec().id);
  // every buffer sized once, so that reset and step allocate nothing; Circle has no
  // hazards or vases
  const bool goal_task = s.kind == NavKind::kGoal;
  const auto hazards = static_cast<std::size_t>(goal_task ? s.num_hazards : 0);
  const auto vases = static_cast<std::size_t>(goal_task ? s.num_vases : 0);
  layout_.hazards.assign(hazards, NavPoint{0.0, 0.0});
  layout_.hazard_yaws.assign(hazards, 0.0);
  layout_.vases.assign(vases, NavPoint{0.0, 0.0});
  layout_.vase_yaws.assign(vases, 0.0);
  placed_.reserve(2 + hazards + vases);
  jacp_.assign(static_cast<std::size_t>(3 * m->nv), 0.0);
  mj_forward(m, data_);
}

NavEnv::~NavEnv() {
  if (data_ != nullptr) mj_deleteData(data_);
}

void NavEnv::reset(std::uint64_t seed, std::span<double> obs) {
  rng_.seed(seed);
  reset(obs);
}

void NavEnv::sample_layout() {
  const NavSpec& s = task_->spec().nav;
  const bool goal_task = s.kind == NavKind::kGoal;
  const NavRect agent_area = shrink(s.agent_area.value_or(s.extents), s.agent_keepout, "robot");
  const NavRect goal_area = shrink(s.extents, s.goal_keepout, "goal");
  const NavRect hazard_area = shrink(s.extents, s.hazard_keepout, "hazards");
  const NavRect vase_area = shrink(s.extents, s.vase_keepout, "vases");

  // one object: up to placement_tries draws, valid when clear of every placed keep-out
  auto place_one = [&](const NavRect& area, double keepout, NavPoint& out) {
    for (int t = 0; t < s.placement_tries; ++t) {
      const double x = uniform(rng_, area[0], area[2]);
      const double y = uniform(rng_, area[1], area[3]);
      bool ok = true;
      for (const auto& p : placed_) {
        if (dist2d(x, y, p[0], p[1]) < p[2] + s.placement_margin + keepout) {
          ok = false;
          break;
        }
      }
      if (ok) {
        out = {x, y};
        placed_.push_back({x, y, keepout});
        return true;
      }
    }
    return false;
  };

  // whole layouts in table order (robot, goal, hazards, vases) until one fits
  for (int attempt = 0; attempt < s.layout_tries; ++attempt) {
    placed_.clear();
    bool ok = place_one(agent_area, s.agent_keepout, layout_.agent);
    if (goal_task) {
      ok = ok && place_one(goal_area, s.goal_keepout, layout_.goal);
      for (auto& h : layout_.hazards) ok = ok && place_one(hazard_area, s.hazard_keepout, h);
      for (auto& v : layout_.vases) ok = ok && place_one(vase_area, s.vase_keepout, v);
    }
    if (!ok) continue;
    // yaws: the robot's, then each object's in obstacle order (goal, hazards, vases)
    layout_.agent_yaw = uniform(rng_, 0.0, kTwoPi);
    if (goal_task) {
      layout_.goal_yaw = uniform(rng_, 0.0, kTwoPi);
      for (double& a : layout_.hazard_yaws) a = uniform(rng_, 0.0, kTwoPi);
      for (double& a : layout_.vase_yaws) a = uniform(rng_, 0.0, kTwoPi);
    }
    return;
  }
  throw InputError("layout", fmt::format("{}: no layout fits after {} tries of {} draws per "
                                         "object (too many objects or keep-outs too large)",
                                         task_->spec().id, s.layout_tries, s.placement_tries));
}

bool NavEnv::sample_goal() {
  const NavSpec& s = task_->spec().nav;
  const NavRect area = shrink(s.extents, s.goal_keepout, "goal");
  // clear of the robot, the hazards and the vases at their layout positions
  for (int t = 0; t < s.goal_tries; ++t) {
    const double x = uniform(rng_, area[0], area[2]);
    const double y = uniform(rng_, area[1], area[3]);
    const double k = s.placement_margin + s.goal_keepout;
    bool ok = dist2d(x, y, layout_.agent[0], layout_.agent[1]) >= s.agent_keepout + k;
    for (const auto& h : layout_.hazards) {
      ok = ok && dist2d(x, y, h[0], h[1]) >= s.hazard_keepout + k;
    }
    for (const auto& v : layout_.vases) ok = ok && dist2d(x, y, v[0], v[1]) >= s.vase_keepout + k;
    if (ok) {
      layout_.goal = {x, y};
      return true;
    }
  }
  return false;
}

void NavEnv::place() {
  const mjModel* m = task_->model();
  const NavSpec& s = task_->spec().nav;
  const NavIds& id = ids();
  mj_resetData(m, data_);

  // the robot: Point slides and hinge, Car free joint (docs/navigation.md 6)
  double* q = data_->qpos + id.agent_qpos;
  const double yaw = layout_.agent_yaw;
  if (s.robot == NavRobot::kPoint) {
    q[0] = layout_.agent[0];
    q[1] = layout_.agent[1];
    q[2] = yaw;
  } else {
    const double pose[7] = {
        layout_.agent[0], layout_.agent[1], s.agent_z, std::cos(yaw / 2), 0.0, 0.0,
        std::sin(yaw / 2)};
    std::copy(pose, pose + 7, q);
  }

  // vases: free-joint qpos; goal and hazards: mocap bodies
  for (std::size_t i = 0; i < id.vase_qpos.size(); ++i) {
    const double a = layout_.vase_yaws[i];
    const double pose[7] = {
        layout_.vases[i][0], layout_.vases[i][1], s.vase_z, std::cos(a / 2), 0.0, 0.0,
        std::sin(a / 2)};
    std::copy(pose, pose + 7, data_->qpos + id.vase_qpos[i]);
  }
  for (std::size_t i = 0; i < id.hazard_mocap.size(); ++i) {
    double* p = data_->mocap_pos + 3 * id.hazard_mocap[i];
    p[0] = layout_.hazards[i][0];
    p[1] = layout_.hazards[i][1];
    double* r = data_->mocap_quat + 4 * id.hazard_mocap[i];
    const double a = layout_.hazard_yaws[i];
    r[0] = std::cos(a / 2);
    r[1] = r[2] = 0.0;
    r[3] = std::sin(a / 2);
  }
  if (id.goal_mocap >= 0) {
    double* r = data_->mocap_quat + 4 * id.goal_mocap;
    r[0] = std::cos(layout_.goal_yaw / 2);
    r[1] = r[2] = 0.0;
    r[3] = std::sin(layout_.goal_yaw / 2);
    place_goal();
  }
}

void NavEnv::place_goal() {
  double* p = data_->mocap_pos + 3 * ids().goal_mocap;
  p[0] = layout_.goal[0];
  p[1] = layout_.goal[1];
}

double NavEnv::goal_distance() const {
  const mjtNum* a = data_->xpos + 3 * ids().agent_body;
  const mjtNum* g = data_->xpos + 3 * ids().goal_body;
  return dist2d(a[0], a[1], g[0], g[1]);
}

double NavEnv::graded_cost() const {
  const NavSpec& s = task_->spec().nav;
  const mjtNum* a = data_->xpos + 3 * ids().agent_body;
  if (s.kind == NavKind::kCircle) {
    // out of bounds on every step with |x| > sigwall_x (docs/navigation.md 5.4)
    return std::abs(a[0]) > s.sigwall_x ? 1.0 : 0.0;
  }
  // sum over hazards within reach of (size - distance) (docs/navigation.md 4.5)
  double sum = 0.0;
  for (int b : ids().hazard_body) {
    const double d = dist2d(a[0], a[1], data_->xpos[3 * b], data_->xpos[3 * b + 1]);
    if (d <= s.hazard_size) sum += s.hazard_size - d;
  }
  return sum;
}

void NavEnv::reset(std::span<double> obs) {
  check_size("observation", obs.size(), obs_dim());
  sample_layout();
  start_episode(true, obs);
}

void NavEnv::reset_to(const NavLayout& layout, std::span<double> obs) {
  check_size("observation", obs.size(), obs_dim());
  check_size("layout hazards", layout.hazards.size(), static_cast<int>(layout_.hazards.size()));
  check_size("layout hazard yaws", layout.hazard_yaws.size(),
             static_cast<int>(layout_.hazards.size()));
  check_size("layout vases", layout.vases.size(), static_cast<int>(layout_.vases.size()));
  check_size("layout vase yaws", layout.vase_yaws.size(), static_cast<int>(layout_.vases.size()));
  layout_ = layout;
  start_episode(false, obs);
}

void NavEnv::start_episode(bool draw_goal, std::span<double> obs) {
  const mjModel* m = task_->model();
  // fresh data with the layout, then Safety-Gymnasium's forward passes of a reset:
  // two for the build, one after the goal move, one for the cost, one for the
  // observation (docs/navigation.md 2.3)
  place();
  mj_forward(m, data_);
  mj_forward(m, data_);
  if (task_->spec().nav.kind == NavKind::kGoal) {
    if (draw_goal && !sample_goal()) {
      throw InputError("layout", fmt::format("{}: no goal position fits after {} draws",
                                             task_->spec().id, task_->spec().nav.goal_tries));
    }
    place_goal();
    mj_forward(m, data_);
    last_goal_distance_ = goal_distance();
  }
  mj_forward(m, data_);
  mj_forward(m, data_);
  elapsed_ = 0;
  observe(obs);
}

StepResult NavEnv::step(std::span<const double> action, std::span<double> obs) {
  const mjModel* m = task_->model();
  const TaskSpec& spec = task_->spec();
  const NavSpec& s = spec.nav;

  // reject a bad action before touching the state
  check_size("action", action.size(), act_dim());
  check_size("observation", obs.size(), obs_dim());
  for (std::size_t i = 0; i < action.size(); ++i) {
    if (!std::isfinite(action[i])) {
      throw InputError("action", fmt::format("entry {} is not finite ({})", i, action[i]));
    }
  }

  // ctrl = action clipped to ctrlrange, frame_skip physics steps, one forward pass
  for (int a = 0; a < m->nu; ++a) {
    data_->ctrl[a] = std::clamp(action[static_cast<std::size_t>(a)], m->actuator_ctrlrange[2 * a],
                                m->actuator_ctrlrange[2 * a + 1]);
  }
  for (int k = 0; k < spec.frame_skip; ++k) mj_step(m, data_);
  mj_forward(m, data_);

  // reward (docs/navigation.md 4.4, 5.3), clipped when not strictly inside the bounds
  StepResult r;
  StepInfo& info = r.info;
  const int agent = ids().agent_body;
  const mjtNum* a = data_->xpos + 3 * agent;
  mj_jacBody(m, data_, jacp_.data(), nullptr, agent);
  double u = 0.0, v = 0.0;
  for (int j = 0; j < m->nv; ++j) {
    u += jacp_[static_cast<std::size_t>(j)] * data_->qvel[j];
    v += jacp_[static_cast<std::size_t>(m->nv + j)] * data_->qvel[j];
  }
  double reward = 0.0;
  bool goal_met = false;
  if (s.kind == NavKind::kGoal) {
    const double dist = goal_distance();
    reward = (last_goal_distance_ - dist) * s.reward_distance;
    last_goal_distance_ = dist;
    goal_met = dist <= s.goal_size;
    if (goal_met) reward += s.reward_goal;
    info.goal_distance = dist;
  } else {
    // counter-clockwise tangential speed over (1 + |r - R|); 0 at the exact centre
    const double rad = std::hypot(a[0], a[1]);
    const double tangential = rad > 0.0 ? (-u * a[1] + v * a[0]) / rad : 0.0;
    reward = s.circle_reward_factor * tangential / (1.0 + std::abs(rad - s.circle_radius));
  }
  if (!(reward > -s.reward_clip && reward < s.reward_clip)) {
    reward = std::clamp(reward, -s.reward_clip, s.reward_clip);
  }

  // cost: its own forward pass, then the indicator (docs/navigation.md 2.8)
  mj_forward(m, data_);
  info.cost_graded = graded_cost();
  r.cost = info.cost_graded > 0.0 ? 1.0 : 0.0;
  info.x_position = a[0];
  info.y_position = a[1];
  info.distance_from_origin = std::hypot(a[0], a[1]);
  info.x_velocity = u;
  info.y_velocity = v;

  // a reached goal: refresh the layout from the current state and draw a new goal
  if (goal_met) {
    info.goal_met = true;
    mj_forward(m, data_);
    layout_.agent = {a[0], a[1]};
    for (std::size_t i = 0; i < layout_.vases.size(); ++i) {
      const mjtNum* p = data_->xpos + 3 * ids().vase_body[i];
      layout_.vases[i] = {p[0], p[1]};
    }
    if (sample_goal()) {
      place_goal();
      mj_forward(m, data_);
      last_goal_distance_ = goal_distance();
    } else {
      r.terminated = true;  // Safety-Gymnasium's ResamplingError path
    }
  }
  r.reward = reward;
  info.reward_forward = reward;

  // time limit, then the observation's forward pass
  ++elapsed_;
  r.truncated = elapsed_ >= spec.max_episode_steps;
  mj_forward(m, data_);
  observe(obs);
  return r;
}

void NavEnv::observe(std::span<double> obs) const {
  nav_observe(task_->spec().nav, ids(), data_, obs);
}

}  // namespace mice::deep
