#include "services/coordinator/motion/cartesian_path.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"

namespace exs2d::coordinator {

std::string DescribePose(const std::string& arm, const Eigen::Isometry3d& pose_in_world) {
  const Eigen::Vector3d p = pose_in_world.translation();
  const Eigen::Vector3d x_axis = pose_in_world.linear().col(0);
  return absl::StrFormat("%s (%.3f, %.3f, %.3f) m yaw %.2f rad", arm, p.x(), p.y(), p.z(),
                         std::atan2(x_axis.y(), x_axis.x()));
}

absl::StatusOr<std::vector<Eigen::VectorXd>> StraightLinePath(const cell::CellArm& arm,
                                                              const Eigen::VectorXd& q_start,
                                                              const Eigen::Isometry3d& target_in_world,
                                                              const CartesianPathOptions& options) {
  if (q_start.size() != arm.robot->dof() || !q_start.allFinite()) {
    return absl::InvalidArgumentError(
        absl::StrFormat("q_start of arm %s: expected %d finite joints", arm.name, arm.robot->dof()));
  }
  if (!(options.step_m > 0.0) || !(options.max_joint_step_rad > 0.0)) {
    return absl::InvalidArgumentError("cartesian options: step_m and max_joint_step_rad must be > 0");
  }
  const Eigen::Isometry3d world_to_base = arm.base_in_world.inverse();
  const Eigen::Isometry3d start = arm.ToolPoseInWorld(q_start);
  const Eigen::Quaterniond from(start.linear());
  const Eigen::Quaterniond to(target_in_world.linear());
  const double length = (target_in_world.translation() - start.translation()).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length / options.step_m)));
  std::vector<Eigen::VectorXd> path{q_start};
  Eigen::VectorXd solution;
  for (int i = 1; i <= steps; ++i) {
    const double s = static_cast<double>(i) / steps;
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = from.slerp(s, to).toRotationMatrix();
    pose.translation() = start.translation() + s * (target_in_world.translation() - start.translation());
    if (!arm.ik->SolveFromSeed(world_to_base * pose, path.back(), &solution)) {
      return absl::NotFoundError(
          absl::StrCat("no IK solution on the straight segment for ", DescribePose(arm.name, pose)));
    }
    if ((solution - path.back()).cwiseAbs().maxCoeff() > options.max_joint_step_rad) {
      return absl::NotFoundError(absl::StrCat("straight segment is not continuous in joint space at ",
                                              DescribePose(arm.name, pose)));
    }
    path.push_back(solution);
  }
  return path;
}

}  // namespace exs2d::coordinator
