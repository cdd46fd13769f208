#include "services/arm_gateway/safety/trajectory_validator.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/cell/safety_envelope.h"
#include "common/status/status_macros.h"

namespace exs2d::arm_gateway {
namespace {

// Joints of one arm at shared-clock time t: linear interpolation between waypoints, held before the first
// and after the last.
Eigen::VectorXd JointsAt(const ArmMotion& motion, double t) {
  const auto& w = motion.waypoints;
  if (t <= w.front().time_s) return w.front().positions_rad;
  if (t >= w.back().time_s) return w.back().positions_rad;
  auto upper = std::upper_bound(w.begin(), w.end(), t,
                                [](double time, const TrajectoryWaypoint& p) { return time < p.time_s; });
  const TrajectoryWaypoint& b = *upper;
  const TrajectoryWaypoint& a = *(upper - 1);
  const double s = (t - a.time_s) / (b.time_s - a.time_s);
  return a.positions_rad + s * (b.positions_rad - a.positions_rad);
}

}  // namespace

absl::StatusOr<std::unique_ptr<TrajectoryValidator>> TrajectoryValidator::Create(
    std::shared_ptr<const cell::CellModel> cell, const SafetyOptions& options) {
  if (cell == nullptr) return absl::InvalidArgumentError("safety: no cell model");
  if (!(options.check_resolution_rad > 0) || !(options.start_tolerance_rad > 0) || options.speed_tolerance < 0) {
    return absl::InvalidArgumentError("safety: resolutions and tolerances must be positive");
  }
  ASSIGN_OR_RETURN(std::unique_ptr<robot::CellCollisionChecker> checker, cell->MakeCollisionChecker());
  return std::unique_ptr<TrajectoryValidator>(new TrajectoryValidator(std::move(cell), options, std::move(checker)));
}

absl::Status TrajectoryValidator::Validate(const RoundCommand& command, const std::vector<ArmStatus>& current) const {
  const auto& arms = cell_->arms();
  std::map<std::string, int> arm_index;
  for (int i = 0; i < static_cast<int>(arms.size()); ++i) arm_index[arms[i].name] = i;
  std::map<std::string, const ArmStatus*> status_of;
  for (const ArmStatus& status : current) status_of[status.name] = &status;

  std::vector<const ArmMotion*> motion_of(arms.size(), nullptr);
  for (size_t m = 0; m < command.arms.size(); ++m) {
    const ArmMotion& motion = command.arms[m];
    const std::string field = absl::StrCat("trajectory.arms[", m, "]");
    auto index = arm_index.find(motion.arm);
    if (index == arm_index.end()) {
      return absl::NotFoundError(absl::StrCat(field, ".arm: unknown arm \"", motion.arm, "\""));
    }
    if (motion_of[index->second] != nullptr) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".arm: arm \"", motion.arm, "\" listed twice"));
    }
    motion_of[index->second] = &motion;
    const cell::CellArm& arm = arms[index->second];
    const robot::RobotModel& robot = *arm.robot;
    if (motion.waypoints.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".points: empty"));
    }
    for (size_t k = 0; k < motion.waypoints.size(); ++k) {
      const TrajectoryWaypoint& p = motion.waypoints[k];
      if (!std::isfinite(p.time_s) || p.time_s < 0 || (k > 0 && !(p.time_s > motion.waypoints[k - 1].time_s))) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".points[", k, "].time_from_start_s: times must be finite, >= 0, increasing"));
      }
      if (p.positions_rad.size() != robot.dof()) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".points[", k, "].positions_rad: expected ",
                                                       robot.dof(), " joints, got ", p.positions_rad.size()));
      }
      if (!p.positions_rad.allFinite()) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".points[", k, "].positions_rad: non-finite"));
      }
      if (absl::Status limits = robot.ValidateJointPositions(p.positions_rad, 1e-6); !limits.ok()) {
        return absl::FailedPreconditionError(absl::StrCat("safety: arm ", motion.arm, " waypoint ", k,
                                                          " violates joint limits: ", limits.message()));
      }
      if (k > 0) {
        const TrajectoryWaypoint& prev = motion.waypoints[k - 1];
        const double dt = p.time_s - prev.time_s;
        const Eigen::VectorXd limit = robot.max_velocities() * (1.0 + options_.speed_tolerance);
        for (int j = 0; j < robot.dof(); ++j) {
          const double speed = std::abs(p.positions_rad[j] - prev.positions_rad[j]) / dt;
          if (speed > limit[j]) {
            return absl::FailedPreconditionError(absl::StrFormat(
                "safety: arm %s waypoint %d: joint %s at %.3f rad/s exceeds its limit %.3f rad/s", motion.arm, k,
                robot.joints()[j].name, speed, robot.max_velocities()[j]));
          }
        }
      }
      const Eigen::Vector3d tip = arm.ToolPoseInWorld(p.positions_rad).translation();
      if (!cell::ToolTipInsideEnvelope(cell_->config(), tip)) {
        return absl::FailedPreconditionError(absl::StrFormat(
            "safety: arm %s waypoint %d: tool tip (%.3f, %.3f, %.3f) m leaves the safety envelope: %s", motion.arm, k,
            tip.x(), tip.y(), tip.z(), cell::DescribeEnvelopeViolation(cell_->config(), tip)));
      }
    }
    for (size_t g = 0; g < motion.gripper_actions.size(); ++g) {
      const double t = motion.gripper_actions[g].time_s;
      if (!std::isfinite(t) || t < 0 || (g > 0 && t < motion.gripper_actions[g - 1].time_s)) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".gripper_events[", g, "].time_from_start_s: finite, >= 0 and in order"));
      }
    }
    auto status = status_of.find(motion.arm);
    if (status == status_of.end()) {
      return absl::FailedPreconditionError(absl::StrCat("safety: no state for arm ", motion.arm));
    }
    const Eigen::VectorXd& now = status->second->joint_positions_rad;
    if (now.size() != robot.dof() ||
        (motion.waypoints.front().positions_rad - now).cwiseAbs().maxCoeff() > options_.start_tolerance_rad) {
      return absl::FailedPreconditionError(absl::StrCat("safety: arm ", motion.arm,
                                                        " waypoint 0 does not start at the arm's current joints"));
    }
  }

  // Dense collision check on the shared clock. Sample times: every waypoint time of every arm, plus enough
  // intermediate times that no joint moves more than the resolution between two samples.
  std::vector<double> times = {0.0};
  for (const ArmMotion* motion : motion_of) {
    if (motion == nullptr) continue;
    for (size_t k = 1; k < motion->waypoints.size(); ++k) {
      const TrajectoryWaypoint& a = motion->waypoints[k - 1];
      const TrajectoryWaypoint& b = motion->waypoints[k];
      const double step = (b.positions_rad - a.positions_rad).cwiseAbs().maxCoeff();
      const int n = std::max(1, static_cast<int>(std::ceil(step / options_.check_resolution_rad)));
      for (int i = 0; i <= n; ++i) times.push_back(a.time_s + (b.time_s - a.time_s) * i / n);
    }
  }
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());

  Eigen::VectorXd state(checker_->total_dof());
  for (double t : times) {
    int offset = 0;
    for (size_t a = 0; a < arms.size(); ++a) {
      const int dof = arms[a].robot->dof();
      if (motion_of[a] != nullptr) {
        state.segment(offset, dof) = JointsAt(*motion_of[a], t);
      } else {
        auto status = status_of.find(arms[a].name);
        if (status == status_of.end() || status->second->joint_positions_rad.size() != dof) {
          return absl::FailedPreconditionError(absl::StrCat("safety: no state for arm ", arms[a].name));
        }
        state.segment(offset, dof) = status->second->joint_positions_rad;
      }
      offset += dof;
    }
    if (checker_->IsCollisionFree(state.data())) continue;
    ASSIGN_OR_RETURN(robot::CollisionReport report, checker_->Check(state, /*find_all=*/false));
    std::vector<std::string> pairs;
    for (const robot::CollisionContact& c : report.contacts) pairs.push_back(absl::StrCat(c.body_a, " x ", c.body_b));
    return absl::FailedPreconditionError(absl::StrFormat(
        "safety: collision at t = %.3f s of the round (%s); nothing moved", t, absl::StrJoin(pairs, ", ")));
  }
  return absl::OkStatus();
}

}  // namespace exs2d::arm_gateway
