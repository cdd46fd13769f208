// Straight-line tool motion for one arm through IK (the approach/descent/ascent segments of a pick or place,
// docs/architecture.md §6): the tool pose is interpolated from its current pose (FK at q_start) to `target_in_world`
// (position linearly, orientation by slerp) every `step_m`, and each step is solved by one damped-least-
// squares descent seeded with the previous step's joints, so the joint path is continuous (no branch flips).
//
// Frames and units: world frame, meters, radians.
//
// Thread-safety: pure function over immutable models.
//
// Status codes: INVALID_ARGUMENT for a q_start of the wrong size or bad options; NOT_FOUND naming the arm and
// the pose when a step does not converge or jumps by more than max_joint_step_rad (a singularity, a joint
// limit or the edge of the reach).
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_CARTESIAN_PATH_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_CARTESIAN_PATH_H_

#include <string>
#include <vector>

#include "Eigen/Geometry"
#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"

namespace exs2d::coordinator {

struct CartesianPathOptions {
  double step_m = 0.005;             // Tool travel between IK solutions.
  double max_joint_step_rad = 0.15;  // Continuity: largest joint change allowed between two steps.
};

// Joint waypoints from q_start (included) to the solution at target (included).
absl::StatusOr<std::vector<Eigen::VectorXd>> StraightLinePath(const cell::CellArm& arm,
                                                              const Eigen::VectorXd& q_start,
                                                              const Eigen::Isometry3d& target_in_world,
                                                              const CartesianPathOptions& options = {});

// "left (0.300, 0.100, 0.120) m yaw 0.50 rad": how errors name a pose.
std::string DescribePose(const std::string& arm, const Eigen::Isometry3d& pose_in_world);

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_CARTESIAN_PATH_H_
