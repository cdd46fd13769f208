// Closed-form inverse kinematics of the Elephant Robotics Pro 630: every joint solution of a tool pose, from
// the arm's modified (Craig) DH table (/work/shared/reference/pro630-protocol-and-kinematics.md §2.1; the
// URDF in deploy/robots/pro630.urdf is that chain):
//
//   j | a_{j-1} (m) | alpha_{j-1} (rad) | d_j (m)
//   1 | 0           | 0                 | d1 = 0.205
//   2 | 0           | -pi/2             | 0
//   3 | a2 = 0.269  | 0                 | 0
//   4 | a3 = 0.266  | 0                 | d4 = 0.088
//   5 | 0           | -pi/2             | d5 = 0.095
//   6 | 0           | +pi/2             | d6 = 0.053
//
// The geometry is UR-like (joints 2, 3 and 4 parallel; a lateral offset d4 between the shoulder and the
// wrist; wrist offsets d5 and d6), so it has a closed form with up to 8 solutions: shoulder left/right (q1),
// wrist up/down (q5), elbow up/down (q3); q6 and q2, q4 follow. Derivation: with p5 = p_flange - d6 z_flange
// and n = (-sin q1, cos q1, 0) the normal of the arm plane, p5 . n = d4 gives q1; z_flange . n = cos q5;
// n in the flange frame = (-sin q5 cos q6, sin q5 sin q6, cos q5) gives q6; removing joints 5 and 6 leaves
// a planar 2R problem for q2, q3 and the sum q2 + q3 + q4.
//
// Frames and units: the target is the TOOL frame pose in the robot's BASE frame (as InverseKinematics);
// the tool transform is taken from the RobotModel (RobotModel::tool_in_last_body). Radians.
// Joint limits: each solution's joints are shifted by multiples of 2 pi into the model's limits; a solution
// with a joint that no shift brings inside is dropped (so fewer than 8 may come back). Where q5 = 0 (wrist
// singular: joints 4 and 6 aligned) q6 is set to 0 and q4 takes the whole rotation.
//
// Thread-safety: immutable after Create; Solve is const and safe to call concurrently. No allocation beyond
// the returned vector.
// Status codes: Create: INVALID_ARGUMENT for a null model, a model that is not 6 revolute joints, or one
// whose forward kinematics differ from the MDH table by more than 1e-6 m / 1e-6 rad at test configurations
// (its message gives the error). Solve returns an empty list for an unreachable pose (never an error).
#ifndef EXS2D_COMMON_ROBOT_ANALYTIC_IK_H_
#define EXS2D_COMMON_ROBOT_ANALYTIC_IK_H_

#include <memory>
#include <vector>

#include "Eigen/Geometry"
#include "absl/status/statusor.h"
#include "common/robot/robot_model.h"

namespace exs2d::robot {

// The modified-DH lengths of a UR-like 6R arm with the Pro 630's axis layout (meters).
struct Pro630Geometry {
  double d1 = 0.205;
  double a2 = 0.269;
  double a3 = 0.266;
  double d4 = 0.088;
  double d5 = 0.095;
  double d6 = 0.053;
};

class AnalyticIk final {
 public:
  static absl::StatusOr<std::unique_ptr<AnalyticIk>> Create(std::shared_ptr<const RobotModel> model,
                                                             const Pro630Geometry& geometry = {});

  // Every joint solution within the model's limits (each checked by forward kinematics to 1e-6 m), in no
  // particular order; duplicates (closer than 1e-9 rad) removed.
  std::vector<Eigen::Matrix<double, 6, 1>> Solve(const Eigen::Isometry3d& tool_in_base) const;

  // The same without the joint limits and without the 2 pi shifts: the raw closed-form branches (up to 8),
  // each joint in (-pi, pi].
  std::vector<Eigen::Matrix<double, 6, 1>> SolveUnlimited(const Eigen::Isometry3d& tool_in_base) const;

  // True when Solve would return at least one solution (stops at the first).
  bool Reaches(const Eigen::Isometry3d& tool_in_base) const;

  // Flange pose of the MDH chain (without the tool), for tests.
  Eigen::Isometry3d FlangePose(const Eigen::Matrix<double, 6, 1>& q) const;

  const RobotModel& model() const { return *model_; }
  const Pro630Geometry& geometry() const { return geometry_; }

 private:
  AnalyticIk(std::shared_ptr<const RobotModel> model, const Pro630Geometry& geometry);
  // Shifts q into the limits; false when some joint cannot be.
  bool IntoLimits(Eigen::Matrix<double, 6, 1>* q) const;

  std::shared_ptr<const RobotModel> model_;
  Pro630Geometry geometry_;
  Eigen::Isometry3d last_body_in_tool_;
  Eigen::Matrix<double, 6, 1> lower_, upper_;
};

}  // namespace exs2d::robot

#endif  // EXS2D_COMMON_ROBOT_ANALYTIC_IK_H_
