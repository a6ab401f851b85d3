// The compiled world of a navigation task: the MJCF text of the world (robot file plus
// the task's objects), the ids and addresses the environment reads and writes, and the
// observation (robot sensors, then one pseudo-lidar per observed object group).
// docs/navigation.md 2.6, 2.7 and 6.
#pragma once

#include <mujoco/mujoco.h>

#include <span>
#include <string>
#include <vector>

#include "deep/envs/nav_spec.hpp"

namespace mice::deep {

/// Ids and addresses of one compiled navigation world (immutable after construction).
/// Found by name, so the same struct describes the project's world and a world written
/// the way Safety-Gymnasium writes it (objects as plain bodies): the `*_mocap` entries
/// are then -1.
struct NavIds {
  int agent_body = -1;  ///< body "agent"
  int agent_qpos = -1;  ///< qpos address of the robot's first joint (Point "x", Car "agent")
  int accelerometer = -1, velocimeter = -1, gyro = -1, magnetometer = -1;  ///< sensordata
  int ballangvel = -1, ballquat = -1;  ///< Car's caster sensors (-1 for the Point)
  int goal_body = -1, goal_mocap = -1;
  std::vector<int> hazard_body, hazard_mocap;
  std::vector<int> vase_body, vase_qpos;  ///< vases: bodies and free-joint qpos addresses
  int obs_dim = 0;                        ///< observation size
};

/// Finds the ids of `spec`'s objects in `m`. Throws InputError naming a missing body,
/// joint or sensor.
NavIds find_nav_ids(const mjModel* m, const NavSpec& spec);

/// The world MJCF of `spec`: `robot_xml` (the robot file's text) with the task's objects
/// added at the end of its worldbody, in Safety-Gymnasium's body order (vases, then the
/// fixed geoms in obstacle order). Goal and hazards are mocap bodies, placed per
/// environment (docs/navigation.md 6). Throws InputError when the text has no worldbody.
std::string nav_world_xml(const NavSpec& spec, const std::string& robot_xml);

/// Adds one pseudo-lidar reading of the point (px, py) to `bins` (docs/navigation.md 2.7):
/// the point is taken at height 0 in the frame of the robot body (position `agent_pos`,
/// orientation `agent_mat`, row-major body-to-world), binned by angle from local +x,
/// counter-clockwise, with the linear reading max(0, D - d) / D and the alias into both
/// neighbours; bins keep the maximum. An angle that rounds up to 2 pi falls in bin 0.
void lidar_add(std::span<double> bins, double max_dist, const mjtNum* agent_pos,
               const mjtNum* agent_mat, double px, double py);

/// Writes the observation of `d` (docs/navigation.md 2.6): accelerometer, velocimeter,
/// gyro, magnetometer, for the Car the caster's angular velocity and its orientation as
/// a row-major 3 x 3 matrix, then the lidars (Goal: goal, hazards, vases; Circle: the
/// circle's centre). `obs` has ids.obs_dim entries. Reads only mjData; call it after
/// mj_forward.
void nav_observe(const NavSpec& spec, const NavIds& ids, const mjData* d, std::span<double> obs);

}  // namespace mice::deep
