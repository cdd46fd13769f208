// Plain value types for collision queries (common/robot): environment boxes, a held object, and what a check
// reports; and the rules for a carried object that the coordinator's planner and the arm gateway's safety
// layer must apply alike (one definition, or the gateway refuses rounds the planner found free): how a picked
// box is fixed to the tool, the clearance of its bottom from its support, and which neighbours it may touch
// at rest.
//
// Frames and units: meters, radians. BoxObstacle poses are in the WORLD frame; HeldObject poses are in the
// TOOL frame of the arm that holds it.
#ifndef EXS2D_COMMON_ROBOT_COLLISION_TYPES_H_
#define EXS2D_COMMON_ROBOT_COLLISION_TYPES_H_

#include <optional>
#include <set>
#include <string>
#include <vector>

#include "Eigen/Geometry"

namespace exs2d::robot {

// An axis-aligned-in-its-own-frame box: the table, a fixture, a scene object's bounding box.
struct BoxObstacle {
  std::string name;                                          // Used in reports, e.g. "table", "block_red_0".
  Eigen::Isometry3d pose_in_world = Eigen::Isometry3d::Identity();  // Box centre and orientation.
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();           // Full extents, each > 0.
  // Arms whose links may touch this box without a collision: an arm frozen where it stopped (faulted) with
  // the box resting against it, so that a plan can start. Every other arm still collides with it. Names of
  // arms of the checker; empty for an ordinary obstacle.
  std::vector<std::string> touching_arms;
};

// A box carried by an arm's tool (suction: hanging below the cup).
struct HeldObject {
  std::string name;                                           // e.g. "block_red_0"; may be empty.
  Eigen::Isometry3d box_in_tool = Eigen::Isometry3d::Identity();  // Box centre in the tool frame.
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();            // Full extents, each > 0.
  // When set, in (0, pi]: the tool carrying it stays within this of pointing straight down (world -z); a
  // checker counts a state beyond it as in collision ("<arm>/held:<name>" / "carry_tilt_limit"). A friction
  // grasp (a parallel gripper) keeps its object upright; common/cell sets it from the cell's end_effector.
  std::optional<double> max_tool_tilt_rad;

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

// The body name a checker reports for the object `held_name` held by arm `arm`: "<arm>/held:<held_name>".
std::string HeldBodyName(const std::string& arm, const std::string& held_name);

// True when the point's xy lies in the box's footprint (the box's own frame, z ignored).
bool CoversXy(const BoxObstacle& box, const Eigen::Vector3d& point);

// `box` fixed to a tool that is at `tool_in_world` when it grasps: the box stays where perception saw it
// relative to the tool, so an off-centre suction point or a turned grasp keeps it there.
HeldObject GraspedAsSeen(const Eigen::Isometry3d& tool_in_world, const BoxObstacle& box);

// Default clearance of a carried box's bottom from the support it rests on at its grasp and its release
// (the coordinator's motion.support_clearance_m, the gateway's safety.support_clearance_m).
inline constexpr double kDefaultSupportClearanceM = 0.005;

// `held` with its bottom raised by `clearance_m` (at most half its extent along tool z): the contact of a box
// with what it stands on, at the grasp and the release, is not a collision. The tool points down, so the
// box's bottom is its far side along tool z.
HeldObject RaisedBottom(HeldObject held, double clearance_m);

// The boxes among `candidates` that the held body `held_body` (centre `held_centre_in_world`) touches from
// the side in `report`, a find-all check with the object at rest (its grasp or its release): neighbours
// whose bounding boxes touch it where perception saw it, whose real shapes need not (an L or a triangle
// fills little of its box). A box under or over the held object's centre is never returned: that overlap is
// real. The carrying arm may touch these while the object leaves or reaches its rest.
std::set<std::string> SideTouchingBoxes(const CollisionReport& report, const std::string& held_body,
                                        const Eigen::Vector3d& held_centre_in_world,
                                        const std::vector<BoxObstacle>& candidates);

}  // namespace exs2d::robot

#endif  // EXS2D_COMMON_ROBOT_COLLISION_TYPES_H_
