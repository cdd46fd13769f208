// The arm gateway's safety layer (docs/architecture.md §9): ONE implementation in front of every backend. A
// RoundCommand is checked completely BEFORE anything moves:
//   - every arm exists, has waypoints with strictly increasing finite times and the arm's joint count;
//   - the first waypoint matches the arm's current joints (within start_tolerance_rad);
//   - joint limits at every waypoint;
//   - speed limits between waypoints (|dq|/dt <= max velocity x (1 + speed_tolerance));
//   - the tool tip stays inside the cell's safety envelope (CellConfig::safety_envelope, the cell YAML's
//     `safety_envelope:`; one definition with the coordinator's planner: common/cell/safety_envelope.h);
//   - no collision — arm-arm, arm-table and arm-static obstacles, and self — along the synchronized path,
//     sampled on the shared clock so that no joint moves more than check_resolution_rad between samples (arms
//     without a motion hold their current joints).
// A violation is FAILED_PRECONDITION naming the arm, the waypoint (or time) and the reason; an unknown arm is
// NOT_FOUND and any other malformed command INVALID_ARGUMENT, naming the field.
//
//   - with RoundCommand::scene_objects (the scene the planner saw): every arm against every scene object but
//     flat markings (zones, kit holes) and the objects this round picks or places onto (ArmMotion::
//     pick_object_id / place_object_id: those it may touch), with cell::ObstaclesFromScene, the coordinator's
//     rule (a bowl whose hollow perception measured is its floor and walls, so fingers over its hollow
//     pass); and each carried object (pick_object_id as its one enclosing box, cell::EnclosingBox; from the
//     arm's first grip-on to the next grip-off, fixed to the tool as grasped, its bottom 5 mm raised as the
//     coordinator's support clearance) against the other arm, its own arm's links but the tool, the table and
//     every obstacle. One object carried by two arms at once (both grip the same pick_object_id, a tray by
//     its two handles) is one body held by both tools: each arm's copy is checked as above except against
//     the other copy and the other holder's tool (robot::CellCollisionChecker's rule), and while both hold
//     it the objects riding on it (cell::RidingOn: the block on the tray) are no obstacles, the
//     coordinator's rule. An arm that grips without naming its pick_object_id, or an id that is not a scene
//     object, is INVALID_ARGUMENT naming the field. Without scene objects, objects are not checked (the sim's
//     own tests; any caller that does not know them).
//
// Thread-safety: immutable after Create; Validate is const and thread-safe.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_SAFETY_TRAJECTORY_VALIDATOR_H_
#define EXS2D_SERVICES_ARM_GATEWAY_SAFETY_TRAJECTORY_VALIDATOR_H_

#include <memory>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/robot/cell_collision_checker.h"
#include "common/robot/collision_types.h"
#include "services/arm_gateway/arm_backend.h"

namespace exs2d::arm_gateway {

struct SafetyOptions {
  double start_tolerance_rad = 0.01;
  double speed_tolerance = 0.05;
  double check_resolution_rad = 0.02;
  double collision_padding_m = 0.0;
  // A carried box's bottom is raised by this much (robot::RaisedBottom): the coordinator's
  // motion.support_clearance_m, which must not exceed it, or rounds the planner found free are refused.
  double support_clearance_m = robot::kDefaultSupportClearanceM;
};

class TrajectoryValidator final {
 public:
  // INVALID_ARGUMENT for non-positive resolutions or tolerances.
  static absl::StatusOr<std::unique_ptr<TrajectoryValidator>> Create(std::shared_ptr<const cell::CellModel> cell,
                                                                    const SafetyOptions& options = {});

  // Checks `command` against the arms' current states (every arm of the cell, by name).
  absl::Status Validate(const RoundCommand& command, const std::vector<ArmStatus>& current) const;

 private:
  TrajectoryValidator(std::shared_ptr<const cell::CellModel> cell, SafetyOptions options,
                      std::unique_ptr<robot::CellCollisionChecker> checker)
      : cell_(std::move(cell)), options_(options), checker_(std::move(checker)) {}

  std::shared_ptr<const cell::CellModel> cell_;
  SafetyOptions options_;
  std::unique_ptr<robot::CellCollisionChecker> checker_;
};

}  // namespace exs2d::arm_gateway

#endif  // EXS2D_SERVICES_ARM_GATEWAY_SAFETY_TRAJECTORY_VALIDATOR_H_
