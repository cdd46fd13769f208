// Relay (handoff) points for subtasks no single arm can do end to end (docs/architecture.md §6): the pick is reached only
// by one arm (the giver) and the place only by the other (the taker), so the giver puts the object down on a
// free spot of the table that both arms reach, and the taker finishes the subtask from there in a later
// round.
//
// A relay point is a tool-tip position on the table: the object, kept at its pick yaw (the tool releases at
// the pick yaw, so the object is not rotated), rests on the table top with the tool tip at its top
// (z = table top + held height). It is accepted when
//   * the object's footprint grown by `clearance_m` overlaps no obstacle box (scene objects except the picked
//     one, the cell's static obstacles, spots other actions of the round release at) and the footprint lies
//     inside the cell's workspace (perception must see it there);
//   * both arms reach the top-down tool pose at the release height and at the hover `approach_height_m` above
//     it, joined by a straight vertical tool path (collision-free IK with the caller's filter; any
//     quarter-turn yaw, a suction cup grips at any angle);
//   * the caller's `verify` (if any) accepts it (the round planner solves the giver's whole relay leg there).
// Candidates lie on a grid of `grid_step_m` over the workspace and are tried in order of total travel
// |pick - r| + |r - place| (xy, rounded to 1 mm), then distance to the midpoint of pick and place, then grid
// order: the result is deterministic and close to the straight segment pick -> place.
//
// Frames and units: world frame, meters, radians.
// Thread-safety: pure functions of their arguments (the IK filters must be safe to call from the caller's
// thread).
// Status codes: INVALID_ARGUMENT for a bad request (field named: arm index, non-finite pose, non-positive
// size, bad options); NOT_FOUND when no grid point qualifies within `max_ik_candidates` IK-checked candidates
// (the message says how many spots were free and how many of them the arms reached).
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_RELAY_POINT_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_RELAY_POINT_H_

#include <functional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/robot/collision_types.h"
#include "common/robot/inverse_kinematics.h"
#include "services/coordinator/motion/cartesian_path.h"

namespace exs2d::coordinator {

struct RelayPointRequest {
  Eigen::Vector3d pick_position_m = Eigen::Vector3d::Zero();   // Tool tip at the grasp.
  double pick_yaw_rad = 0.0;                                   // Tool yaw at the grasp (kept at the relay).
  Eigen::Vector3d place_position_m = Eigen::Vector3d::Zero();  // Tool tip at the final release.
  // The object below the tool: footprint x/y along the tool's x/y at the pick yaw, height z. When
  // `pick_object_id` names a box of `obstacles`, that box's footprint, yaw and offset from the tool tip are
  // used instead (an off-centre grasp keeps its offset at the relay), and it is not an obstacle.
  Eigen::Vector3d held_size_m = Eigen::Vector3d(0.04, 0.04, 0.04);
  std::string pick_object_id;
  std::vector<robot::BoxObstacle> obstacles;  // Scene boxes and spots to keep free (world frame).
  int giver_arm = 0;                          // Cell arm indices.
  int taker_arm = 1;
  std::vector<Eigen::VectorXd> seeds;     // Per cell arm: IK seed (e.g. the current joints).
  std::vector<robot::IkAcceptFn> accept;  // Per cell arm: IK filter (may be empty: accept every solution).
};

struct RelayPointOptions {
  double approach_height_m = 0.10;  // Hover above the release, as in the round planner.
  double clearance_m = 0.02;        // Free margin around the object's footprint.
  double grid_step_m = 0.01;
  int max_ik_candidates = 40;  // Free spots IK-checked before giving up.
  // Spots both arms reach that `verify` rejected before giving up: when the relay leg fails for a reason
  // the spot does not change (its pick side), trying more spots only costs time.
  int max_verify_failures = 4;
  CartesianPathOptions cartesian;  // Straight descents, as in the round planner.
};

struct RelayPoint {
  Eigen::Vector3d release_position_m = Eigen::Vector3d::Zero();  // Tool tip at the relay release.
  double yaw_rad = 0.0;                                          // Tool yaw there (= the pick yaw).
  double travel_m = 0.0;                                         // |pick - r| + |r - place| in xy.
  int candidates_checked = 0;                                    // IK-checked spots (for statistics).
};

using RelayVerifyFn = std::function<bool(const RelayPoint&)>;

absl::StatusOr<RelayPoint> FindRelayPoint(const cell::CellModel& cell, const RelayPointRequest& request,
                                          const RelayPointOptions& options = {},
                                          const RelayVerifyFn& verify = nullptr);

// True when `arm` reaches the top-down tool pose at `position` and at the hover `approach_height_m` above
// it, at `yaw_rad` or a quarter turn from it (the same yaw at both), joined by a straight vertical path
// (down from the hover solution, or up from a solution at `position`), with IK solutions `accept` takes.
bool ReachesTopDown(const cell::CellArm& arm, const Eigen::Vector3d& position, double yaw_rad,
                    double approach_height_m, const Eigen::VectorXd& seed, const robot::IkAcceptFn& accept,
                    const CartesianPathOptions& cartesian = {});

// Table top height (world z) of the cell.
double TableTopZ(const cell::CellModel& cell);

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_RELAY_POINT_H_
