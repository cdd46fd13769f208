// Collision-free joint-space motion for all arms of the cell at once (dual-arm: one 12-D problem, docs/architecture.md §6),
// with OMPL 1.5.2 split the OMPL way: RealVectorStateSpace(total dof) bounded by the joint limits, a const
// thread-safe StateValidityChecker backed by robot::CellCollisionChecker (self, arm-arm, arm-table,
// arm-objects, held objects), OMPL's discrete motion validator at a fixed joint resolution, a planner chosen
// by name (PlannerRegistry), termination by deadline (timedPlannerTerminationCondition), and the planner
// status mapped to absl::Status here, at the edge. RRTConnect paths are shortcut with PathSimplifier.
// A straight start→goal segment that is already valid is returned without calling a planner.
//
// Units: rad, s. State layout: CellCollisionChecker's (arms concatenated in cell order).
//
// Thread-safety: Plan is const and may run concurrently (each call builds its own OMPL objects).
//
// Status codes (Plan): INVALID_ARGUMENT for a start/goal of the wrong size, non-finite or outside the joint
// limits, or an unknown planner name; FAILED_PRECONDITION when the start is in collision (contacts named);
// NOT_FOUND when the goal is in collision (contacts named); DEADLINE_EXCEEDED when no path was found in
// time; INTERNAL for an OMPL exception or an unexpected planner status.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_JOINT_SPACE_PLANNER_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_JOINT_SPACE_PLANNER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "common/robot/cell_collision_checker.h"

namespace exs2d::coordinator {

struct JointPlannerOptions {
  std::string planner = "rrt_connect";  // PlannerRegistry name.
  double timeout_s = 0.5;               // Planning deadline (RRT* uses all of it).
  double simplify_timeout_s = 0.05;     // Shortcutting budget (first-solution planners only).
  // Edges are checked so that the L2 joint distance between checked states is at most this (rad).
  double motion_resolution_rad = 0.01;
  double rrt_range_rad = 0.0;  // Planner step; 0 = OMPL's default (a fraction of the space extent).
};

// The planner's view of the joint limits (per joint of the concatenated state).
struct JointLimits {
  Eigen::VectorXd lower;
  Eigen::VectorXd upper;
};

class JointSpacePlanner final {
 public:
  // INVALID_ARGUMENT for limits of different sizes, empty, non-finite or inverted; non-positive timeouts or
  // resolution; an unknown planner name.
  static absl::StatusOr<std::unique_ptr<JointSpacePlanner>> Create(JointLimits limits,
                                                                   const JointPlannerOptions& options = {});

  // Waypoints from `start` to `goal` (both included), each edge collision-free at the motion resolution.
  // `frozen` (empty, or one flag per joint) names joints that must not move at all, e.g. those of a faulted
  // arm: the planner searches only the others, and every waypoint keeps the frozen joints at their start
  // values. INVALID_ARGUMENT when a frozen joint's goal differs from its start, or `frozen` has the wrong size.
  absl::StatusOr<std::vector<Eigen::VectorXd>> Plan(const robot::CellCollisionChecker& checker,
                                                    const Eigen::VectorXd& start, const Eigen::VectorXd& goal,
                                                    const std::vector<bool>& frozen = {}) const;

  const JointPlannerOptions& options() const { return options_; }
  const JointLimits& limits() const { return limits_; }

 private:
  JointSpacePlanner(JointLimits limits, const JointPlannerOptions& options);
  absl::Status ValidateState(const Eigen::VectorXd& q, const char* what) const;

  JointLimits limits_;
  JointPlannerOptions options_;
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_JOINT_SPACE_PLANNER_H_
