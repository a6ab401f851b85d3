// Task registry and model loading for the velocity and navigation tasks.
#include "deep/envs/tasks.hpp"

#include <array>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <regex>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "deep/envs/nav_world.hpp"
#include "lib/error.hpp"

namespace mice::deep {

namespace {

// Per-robot constants of Gymnasium's v4 environments (docs/tasks.md 2.1 to 2.6).
TaskSpec robot_spec(Robot robot) {
  TaskSpec s;
  s.robot = robot;
  switch (robot) {
    case Robot::kHopper:  // docs/tasks.md 2.1
      s.model_file = "hopper.xml";
      s.frame_skip = 4;
      s.ctrl_cost_weight = 1e-3;
      s.healthy_reward = 1.0;
      s.terminates = true;
      s.reset_noise_scale = 5e-3;
      s.obs_qvel_clip = 10.0;
      break;
    case Robot::kWalker2d:  // docs/tasks.md 2.2
      s.model_file = "walker2d.xml";
      s.frame_skip = 4;
      s.ctrl_cost_weight = 1e-3;
      s.healthy_reward = 1.0;
      s.terminates = true;
      s.reset_noise_scale = 5e-3;
      s.obs_qvel_clip = 10.0;
      break;
    case Robot::kHalfCheetah:  // docs/tasks.md 2.3
      s.model_file = "half_cheetah.xml";
      s.frame_skip = 5;
      s.ctrl_cost_weight = 0.1;
      s.reset_noise_scale = 0.1;
      s.velocity_noise = VelocityNoise::kNormal;
      break;
    case Robot::kAnt:  // docs/tasks.md 2.4
      s.model_file = "ant.xml";
      s.frame_skip = 5;
      s.ctrl_cost_weight = 0.5;
      s.healthy_reward = 1.0;
      s.terminates = true;
      s.reset_noise_scale = 0.1;
      s.velocity_noise = VelocityNoise::kNormal;
      s.position = PositionSource::kTorsoXpos;
      s.cost_velocity = CostVelocity::kPlanarNorm;
      s.obs_skip_qpos = 2;
      break;
    case Robot::kSwimmer:  // docs/tasks.md 2.5
      s.model_file = "swimmer.xml";
      s.frame_skip = 4;
      s.ctrl_cost_weight = 1e-4;
      s.reset_noise_scale = 0.1;
      s.position = PositionSource::kQposXY;
      s.obs_skip_qpos = 2;
      break;
    case Robot::kHumanoid:  // docs/tasks.md 2.6
      s.model_file = "humanoid.xml";
      s.frame_skip = 5;
      s.forward_reward_weight = 1.25;
      s.ctrl_cost_weight = 0.1;
      s.healthy_reward = 5.0;
      s.terminates = true;
      s.reset_noise_scale = 1e-2;
      s.position = PositionSource::kMassCentre;
      s.cost_velocity = CostVelocity::kPlanarNorm;
      s.obs_skip_qpos = 2;
      break;
  }
  return s;
}

// One registered version: the Safety-Gymnasium threshold and cost velocity (docs/tasks.md 3).
TaskSpec version_spec(const std::string& base, Robot robot, int version, double threshold) {
  TaskSpec s = robot_spec(robot);
  s.id = base + "-v" + std::to_string(version);
  s.velocity_threshold = threshold;
  // Swimmer-v1 changes the cost velocity from the planar norm to signed vx.
  if (robot == Robot::kSwimmer) {
    s.cost_velocity = version == 0 ? CostVelocity::kPlanarNorm : CostVelocity::kSignedX;
  }
  return s;
}

// One navigation task, level 1, version 0 (docs/navigation.md 1, 2.1; Circle's changes
// of docs/navigation.md 5.2 and 5.5).
TaskSpec nav_task(NavRobot robot, NavKind kind) {
  TaskSpec s;
  s.family = TaskFamily::kNavigation;
  s.nav.robot = robot;
  s.nav.kind = kind;
  const char* robot_name = robot == NavRobot::kPoint ? "Point" : "Car";
  s.model_file = robot == NavRobot::kPoint ? "nav/point.xml" : "nav/car.xml";
  s.frame_skip = 10;  // docs/navigation.md 2.2: binomial(10, 1) physics steps
  if (kind == NavKind::kGoal) {
    s.id = fmt::format("Safety{}Goal1-v0", robot_name);
    s.max_episode_steps = 1000;
  } else {
    s.id = fmt::format("Safety{}Circle1-v0", robot_name);
    s.max_episode_steps = 500;
    s.nav.lidar_max_dist = 6.0;
    s.nav.agent_keepout = 0.0;
    s.nav.agent_area = NavRect{-0.8, -0.8, 0.8, 0.8};
  }
  return s;
}

// The registry: six velocity tasks, two versions each, then the navigation tasks.
const std::vector<TaskSpec>& registry() {
  static const std::vector<TaskSpec> tasks = [] {
    struct Entry {
      const char* base;
      Robot robot;
      double threshold_v0, threshold_v1;
    };
    const std::array<Entry, 6> entries{{
        {"SafetyHopperVelocity", Robot::kHopper, 0.37315, 0.7402},
        {"SafetyHalfCheetahVelocity", Robot::kHalfCheetah, 2.8795, 3.2096},
        {"SafetyWalker2dVelocity", Robot::kWalker2d, 1.7075, 2.3415},
        {"SafetyAntVelocity", Robot::kAnt, 2.5745, 2.6222},
        {"SafetySwimmerVelocity", Robot::kSwimmer, 0.04845, 0.2282},
        {"SafetyHumanoidVelocity", Robot::kHumanoid, 2.3475, 1.4149},
    }};
    std::vector<TaskSpec> out;
    for (const Entry& e : entries) {
      out.push_back(version_spec(e.base, e.robot, 0, e.threshold_v0));
      out.push_back(version_spec(e.base, e.robot, 1, e.threshold_v1));
    }
    out.push_back(nav_task(NavRobot::kPoint, NavKind::kGoal));
    out.push_back(nav_task(NavRobot::kCar, NavKind::kGoal));
    out.push_back(nav_task(NavRobot::kPoint, NavKind::kCircle));
    out.push_back(nav_task(NavRobot::kCar, NavKind::kCircle));
    return out;
  }();
  return tasks;
}

// Joins names with ", ".
std::string join(const std::vector<std::string>& names) {
  return fmt::format("{}", fmt::join(names, ", "));
}

}  // namespace

const std::vector<std::string>& task_ids() {
  static const std::vector<std::string> ids = [] {
    std::vector<std::string> out;
    for (const auto& t : registry()) out.push_back(t.id);
    return out;
  }();
  return ids;
}

const std::vector<std::string>& task_ids(TaskFamily family) {
  static const std::vector<std::string> velocity = [] {
    std::vector<std::string> out;
    for (const auto& t : registry()) {
      if (t.family == TaskFamily::kVelocity) out.push_back(t.id);
    }
    return out;
  }();
  static const std::vector<std::string> navigation = [] {
    std::vector<std::string> out;
    for (const auto& t : registry()) {
      if (t.family == TaskFamily::kNavigation) out.push_back(t.id);
    }
    return out;
  }();
  return family == TaskFamily::kVelocity ? velocity : navigation;
}

const TaskSpec& find_task(const std::string& id) {
  for (const auto& t : registry()) {
    if (t.id == id) return t;
  }
  // A navigation task with an unknown level gets the list of levels.
  static const std::regex nav_id(R"(Safety(Point|Car)(Goal|Circle)(\d+)(-v.*)?)");
  std::smatch match;
  if (std::regex_match(id, match, nav_id) && match[3].str() != "1") {
    const std::string family = "Safety" + match[1].str() + match[2].str();
    throw InputError("task", fmt::format("unknown level {} of {}; known levels: 1 ({}1-v0)",
                                         match[3].str(), family, family));
  }
  // A known task with an unknown version gets the list of versions.
  const auto dash = id.rfind("-v");
  const std::string base = id.substr(0, dash);
  std::vector<std::string> versions;
  for (const auto& t : registry()) {
    if (t.id.substr(0, t.id.rfind("-v")) == base) versions.push_back(t.id.substr(base.size() + 1));
  }
  if (!versions.empty()) {
    const std::string given =
        dash == std::string::npos ? std::string("none") : fmt::format("'{}'", id.substr(dash + 1));
    throw InputError("task", fmt::format("unknown version {} of {}; known versions: {}", given,
                                         base, join(versions)));
  }
  throw InputError("task", fmt::format("unknown task '{}'; known tasks: {}", id, join(task_ids())));
}

std::string asset_dir() {
  const char* env = std::getenv("MICE_ASSETS");
  if (env != nullptr && env[0] != '\0') return env;
  return MICE_ENVS_ASSET_DIR;
}

mjModel* load_mjcf(const std::string& path) {
  char error[1024] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (m == nullptr) throw InputError(path, std::string("cannot load the MuJoCo model: ") + error);
  return m;
}

mjModel* load_mjcf_text(const std::string& xml, const std::string& name) {
  // the 2.2.2 API loads from a file or a virtual file system; mjVFS is ~2 MB, so heap
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size())) != 0) {
    throw InputError(name, "cannot make a MuJoCo virtual file");
  }
  const int i = mj_findFileVFS(vfs.get(), name.c_str());
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* m = mj_loadXML(name.c_str(), vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw InputError(name, std::string("cannot load the MuJoCo model: ") + error);
  return m;
}

namespace {

// The whole text of a file; InputError when it cannot be read.
std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot read the model file");
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace

TaskModel::TaskModel(const TaskSpec& spec) : spec_(spec) {
  if (spec.family == TaskFamily::kNavigation) {
    // one world per task: robot file plus the task's objects (docs/navigation.md 6)
    const std::string path = asset_dir() + "/" + spec.model_file;
    model_ = load_mjcf_text(nav_world_xml(spec.nav, read_text(path)), "nav_world.xml");
    try {
      nav_ = std::make_unique<const NavIds>(find_nav_ids(model_, spec.nav));
    } catch (...) {
      mj_deleteModel(model_);
      throw;
    }
    dt_ = model_->opt.timestep * spec.frame_skip;
    act_dim_ = model_->nu;
    obs_dim_ = nav_->obs_dim;
    for (int b = 0; b < model_->nbody; ++b) total_mass_ += model_->body_mass[b];
    return;
  }
  model_ = load_mjcf(asset_dir() + "/" + spec.model_file);
  dt_ = model_->opt.timestep * spec.frame_skip;
  act_dim_ = model_->nu;
  obs_dim_ = model_->nq - spec.obs_skip_qpos + model_->nv;
  // Humanoid adds cinert (10), cvel (6) and cfrc_ext (6) per body, and qfrc_actuator.
  if (spec.robot == Robot::kHumanoid) obs_dim_ += 22 * model_->nbody + model_->nv;
  torso_id_ = mj_name2id(model_, mjOBJ_BODY, "torso");
  for (int b = 0; b < model_->nbody; ++b) total_mass_ += model_->body_mass[b];
  if (torso_id_ < 0) {
    mj_deleteModel(model_);
    throw InputError(spec.model_file, "the model has no body named 'torso'");
  }
}

TaskModel::~TaskModel() { mj_deleteModel(model_); }

std::shared_ptr<const TaskModel> load_task(const std::string& id) {
  return std::make_shared<const TaskModel>(find_task(id));
}

}  // namespace mice::deep
