// Plain value types for collision queries (common/robot): environment boxes, a held object, and what a check
// reports.
//
// Frames and units: meters, radians. BoxObstacle poses are in the WORLD frame; HeldObject poses are in the
// TOOL frame of the arm that holds it.
#ifndef EXS2D_COMMON_ROBOT_COLLISION_TYPES_H_
#define EXS2D_COMMON_ROBOT_COLLISION_TYPES_H_

#include <string>
#include <vector>

#include "Eigen/Geometry"

namespace exs2d::robot {

// An axis-aligned-in-its-own-frame box: the table, a fixture, a scene object's bounding box.
struct BoxObstacle {
  std::string name;                                          // Used in reports, e.g. "table", "block_red_0".
  Eigen::Isometry3d pose_in_world = Eigen::Isometry3d::Identity();  // Box centre and orientation.
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();           // Full extents, each > 0.
};

// A box carried by an arm's tool (suction: hanging below the cup).
struct HeldObject {
  std::string name;                                           // e.g. "block_red_0"; may be empty.
  Eigen::Isometry3d box_in_tool = Eigen::Isometry3d::Identity();  // Box centre in the tool frame.
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();            // Full extents, each > 0.

  // Box of `size_m` whose top face touches the tool tip, centred on the tool z axis (tool z points down
  // into the object for a top-down grasp), rotated by yaw_in_tool_rad about tool z.
  static HeldObject BelowTool(const Eigen::Vector3d& size_m, double yaw_in_tool_rad = 0.0,
                              std::string name = "held");
};

// One colliding pair. Body names: "<arm>/<link>" for arm geometry (e.g. "left/link3"), "<arm>/held:<name>"
// for a held object, and the obstacle name for environment boxes.
struct CollisionContact {
  std::string body_a;
  std::string body_b;
};

struct CollisionReport {
  std::vector<CollisionContact> contacts;  // Empty when the state is collision-free.
  bool in_collision() const { return !contacts.empty(); }
};

}  // namespace exs2d::robot

#endif  // EXS2D_COMMON_ROBOT_COLLISION_TYPES_H_
