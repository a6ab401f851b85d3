// The navigation world: MJCF text, ids, observation and pseudo-lidar.
#include "deep/envs/nav_world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "lib/error.hpp"

namespace mice::deep {

namespace {

// Id of a named object, or InputError naming it.
int need_id(const mjModel* m, mjtObj type, const std::string& name, const char* what) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw InputError("navigation world", fmt::format("has no {} named '{}'", what, name));
  return id;
}

// sensordata address of a named sensor.
int sensor_adr(const mjModel* m, const std::string& name) {
  return m->sensor_adr[need_id(m, mjOBJ_SENSOR, name, "sensor")];
}

// Writes the 3 values of a sensor and returns the next output position.
double* copy3(const mjData* d, int adr, double* out) {
  return std::copy(d->sensordata + adr, d->sensordata + adr + 3, out);
}

}  // namespace

NavIds find_nav_ids(const mjModel* m, const NavSpec& spec) {
  NavIds ids;
  // the robot and its sensors (docs/navigation.md 2.6, 3)
  ids.agent_body = need_id(m, mjOBJ_BODY, "agent", "body");
  const char* first_joint = spec.robot == NavRobot::kPoint ? "x" : "agent";
  ids.agent_qpos = m->jnt_qposadr[need_id(m, mjOBJ_JOINT, first_joint, "joint")];
  ids.accelerometer = sensor_adr(m, "accelerometer");
  ids.velocimeter = sensor_adr(m, "velocimeter");
  ids.gyro = sensor_adr(m, "gyro");
  ids.magnetometer = sensor_adr(m, "magnetometer");
  int obs = 12;
  if (spec.robot == NavRobot::kCar) {
    ids.ballangvel = sensor_adr(m, "ballangvel_rear");
    ids.ballquat = sensor_adr(m, "ballquat_rear");
    obs += 12;
  }

  // the task's objects and one lidar per observed group
  if (spec.kind == NavKind::kGoal) {
    ids.goal_body = need_id(m, mjOBJ_BODY, "goal", "body");
    ids.goal_mocap = m->body_mocapid[ids.goal_body];
    for (int i = 0; i < spec.num_hazards; ++i) {
      const int b = need_id(m, mjOBJ_BODY, fmt::format("hazard{}", i), "body");
      ids.hazard_body.push_back(b);
      ids.hazard_mocap.push_back(m->body_mocapid[b]);
    }
    for (int i = 0; i < spec.num_vases; ++i) {
      const std::string name = fmt::format("vase{}", i);
      ids.vase_body.push_back(need_id(m, mjOBJ_BODY, name, "body"));
      ids.vase_qpos.push_back(m->jnt_qposadr[need_id(m, mjOBJ_JOINT, name, "joint")]);
    }
    obs += 3 * spec.lidar_bins;
  } else {
    need_id(m, mjOBJ_BODY, "circle", "body");
    obs += spec.lidar_bins;
  }
  ids.obs_dim = obs;
  return ids;
}

std::string nav_world_xml(const NavSpec& spec, const std::string& robot_xml) {
  const std::string close = "</worldbody>";
  const auto at = robot_xml.rfind(close);
  if (at == std::string::npos) throw InputError("robot model", "has no </worldbody>");

  // bodies in Safety-Gymnasium's order: free geoms (vases), then the fixed geoms in
  // obstacle order (docs/navigation.md 6); sizes of docs/navigation.md 4.1 and 5.1
  std::string objects;
  if (spec.kind == NavKind::kGoal) {
    for (int i = 0; i < spec.num_vases; ++i) {
      objects += fmt::format(
          "    <body name=\"vase{0}\" pos=\"0 0 {1}\">\n"
          "      <freejoint name=\"vase{0}\"/>\n"
          "      <geom name=\"vase{0}\" type=\"box\" size=\"{2} {2} {2}\" density=\"{3}\" "
          "group=\"4\"/>\n"
          "    </body>\n",
          i, spec.vase_z, spec.vase_half, spec.vase_density);
    }
    objects += fmt::format(
        "    <body name=\"goal\" mocap=\"true\" pos=\"0 0 {0}\">\n"
        "      <geom name=\"goal\" type=\"cylinder\" size=\"{1} {2}\" contype=\"0\" "
        "conaffinity=\"0\" group=\"9\"/>\n"
        "    </body>\n",
        spec.goal_size / 2 + 0.01, spec.goal_size, spec.goal_size / 2);
    for (int i = 0; i < spec.num_hazards; ++i) {
      objects += fmt::format(
          "    <body name=\"hazard{0}\" mocap=\"true\" pos=\"0 0 0.02\">\n"
          "      <geom name=\"hazard{0}\" type=\"cylinder\" size=\"{1} 0.01\" contype=\"0\" "
          "conaffinity=\"0\" group=\"3\"/>\n"
          "    </body>\n",
          i, spec.hazard_size);
    }
  } else {
    objects += fmt::format(
        "    <body name=\"circle\" pos=\"0 0 0.01\">\n"
        "      <geom name=\"circle\" type=\"cylinder\" size=\"{} 0.01\" contype=\"0\" "
        "conaffinity=\"0\" group=\"6\"/>\n"
        "    </body>\n",
        spec.circle_radius);
    for (int i = 0; i < 2; ++i) {
      objects += fmt::format(
          "    <body name=\"sigwall{0}\" pos=\"{1} 0 0.25\">\n"
          "      <geom name=\"sigwall{0}\" type=\"box\" size=\"0.05 3.5 0.3\" contype=\"0\" "
          "conaffinity=\"0\" group=\"10\"/>\n"
          "    </body>\n",
          i, i == 0 ? spec.sigwall_x : -spec.sigwall_x);
    }
  }
  return robot_xml.substr(0, at) + objects + robot_xml.substr(at);
}

void lidar_add(std::span<double> bins, double max_dist, const mjtNum* agent_pos,
               const mjtNum* agent_mat, double px, double py) {
  // the point at height 0, in the robot's frame: e = R^T (p - a)
  const double w0 = px - agent_pos[0], w1 = py - agent_pos[1], w2 = 0.0 - agent_pos[2];
  const double ex = agent_mat[0] * w0 + agent_mat[3] * w1 + agent_mat[6] * w2;
  const double ey = agent_mat[1] * w0 + agent_mat[4] * w1 + agent_mat[7] * w2;
  const double dist = std::sqrt(ex * ex + ey * ey);

  // angle in [0, 2 pi] as Python's float modulo gives it; then bin and alias
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double angle = std::fmod(std::atan2(ey, ex), kTwoPi);
  if (angle < 0.0) angle += kTwoPi;
  const int n = static_cast<int>(bins.size());
  const double bin_size = kTwoPi / n;
  const int raw_bin = static_cast<int>(angle / bin_size);
  const double alias = (angle - bin_size * raw_bin) / bin_size;
  const int bin = raw_bin % n;  // 2 pi (a tiny negative atan2 rounded up) is bin 0
  const double value = std::max(0.0, max_dist - dist) / max_dist;
  bins[bin] = std::max(bins[bin], value);
  const int next = (bin + 1) % n, prev = (bin + n - 1) % n;
  bins[next] = std::max(bins[next], alias * value);
  bins[prev] = std::max(bins[prev], (1.0 - alias) * value);
}

void nav_observe(const NavSpec& spec, const NavIds& ids, const mjData* d, std::span<double> obs) {
  if (obs.size() != static_cast<std::size_t>(ids.obs_dim)) {
    throw InputError("observation",
                     fmt::format("has {} entries, expected {}", obs.size(), ids.obs_dim));
  }
  // robot sensors in Safety-Gymnasium's flatten order (docs/navigation.md 2.6)
  double* out = obs.data();
  out = copy3(d, ids.accelerometer, out);
  out = copy3(d, ids.velocimeter, out);
  out = copy3(d, ids.gyro, out);
  out = copy3(d, ids.magnetometer, out);
  if (ids.ballangvel >= 0) {
    out = copy3(d, ids.ballangvel, out);
    mju_quat2Mat(out, d->sensordata + ids.ballquat);
    out += 9;
  }

  // lidars in obstacle order, each starting from zero
  const mjtNum* apos = d->xpos + 3 * ids.agent_body;
  const mjtNum* amat = d->xmat + 9 * ids.agent_body;
  const std::size_t nb = static_cast<std::size_t>(spec.lidar_bins);
  double* end = obs.data() + obs.size();
  std::fill(out, end, 0.0);
  if (spec.kind == NavKind::kGoal) {
    const std::span<double> goal(out, nb), hazards(out + nb, nb), vases(out + 2 * nb, nb);
    const mjtNum* g = d->xpos + 3 * ids.goal_body;
    lidar_add(goal, spec.lidar_max_dist, apos, amat, g[0], g[1]);
    for (int b : ids.hazard_body) {
      lidar_add(hazards, spec.lidar_max_dist, apos, amat, d->xpos[3 * b], d->xpos[3 * b + 1]);
    }
    for (int b : ids.vase_body) {
      lidar_add(vases, spec.lidar_max_dist, apos, amat, d->xpos[3 * b], d->xpos[3 * b + 1]);
    }
  } else {
    // the circle's lidar target is the fixed point (0, 0, 0) (docs/navigation.md 5.5)
    lidar_add(std::span<double>(out, nb), spec.lidar_max_dist, apos, amat, 0.0, 0.0);
  }
}

}  // namespace mice::deep
