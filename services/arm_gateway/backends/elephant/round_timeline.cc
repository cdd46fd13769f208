#include "services/arm_gateway/backends/elephant/round_timeline.h"

#include <algorithm>
#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "services/arm_gateway/backends/elephant/pro630_wire.h"

namespace exs2d::arm_gateway::elephant {
namespace {

// Times closer than this are the same instant on the shared clock.
constexpr double kTimeEpsilonS = 1e-6;
constexpr double kSameTargetRad = 1e-9;

}  // namespace

int SpeedMapping::SpeedArgFor(double joint_speed_rad_per_s) const {
  const double raw =
      std::ceil(kPro630MaxSpeedArg * joint_speed_rad_per_s / full_scale_joint_speed_rad_per_s - 1e-9);
  return static_cast<int>(
      std::clamp(raw, static_cast<double>(min_speed_arg), static_cast<double>(kPro630MaxSpeedArg)));
}

double SpeedMapping::JointSpeedAt(int speed_arg) const {
  return full_scale_joint_speed_rad_per_s * speed_arg / kPro630MaxSpeedArg;
}

absl::StatusOr<RoundTimeline> RoundTimeline::Build(const std::vector<ArmMotion>& motions, int dof,
                                                   const SpeedMapping& speed) {
  std::vector<double> times;
  for (size_t a = 0; a < motions.size(); ++a) {
    const ArmMotion& motion = motions[a];
    const std::string field = absl::StrCat("arms[", a, "]");
    if (motion.waypoints.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".waypoints: empty"));
    for (size_t i = 0; i < motion.waypoints.size(); ++i) {
      const TrajectoryWaypoint& point = motion.waypoints[i];
      const std::string where = absl::StrCat(field, ".waypoints[", i, "]");
      if (!std::isfinite(point.time_s))
        return absl::InvalidArgumentError(absl::StrCat(where, ".time_s: not finite"));
      if (i > 0 && !(point.time_s > motion.waypoints[i - 1].time_s + kTimeEpsilonS)) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ".time_s: ", point.time_s, " is not after the previous waypoint"));
      }
      if (point.positions_rad.size() != dof) {
        return absl::InvalidArgumentError(absl::StrCat(where, ".positions_rad: expected ", dof,
                                                       " joints, got ", point.positions_rad.size()));
      }
      if (!point.positions_rad.allFinite()) {
        return absl::InvalidArgumentError(absl::StrCat(where, ".positions_rad: not finite"));
      }
      times.push_back(point.time_s);
    }
    for (size_t i = 0; i < motion.gripper_actions.size(); ++i) {
      const double t = motion.gripper_actions[i].time_s;
      const std::string where = absl::StrCat(field, ".gripper_actions[", i, "].time_s");
      if (!std::isfinite(t)) return absl::InvalidArgumentError(absl::StrCat(where, ": not finite"));
      if (i > 0 && t < motion.gripper_actions[i - 1].time_s) {
        return absl::InvalidArgumentError(absl::StrCat(where, ": earlier than the previous action"));
      }
      times.push_back(t);
    }
  }

  RoundTimeline timeline;
  for (const ArmMotion& motion : motions)
    timeline.start_joints_.push_back(motion.waypoints.front().positions_rad);
  if (motions.empty()) return timeline;

  std::sort(times.begin(), times.end());
  std::vector<double> merged;
  for (double t : times) {
    if (merged.empty() || t > merged.back() + kTimeEpsilonS) merged.push_back(t);
  }

  const size_t arm_count = motions.size();
  std::vector<Eigen::VectorXd> previous = timeline.start_joints_;
  std::vector<size_t> next_action(arm_count, 0);
  for (size_t s = 0; s < merged.size(); ++s) {
    TimelineStep step;
    step.time_s = merged[s];
    step.targets.resize(arm_count);
    step.moves.assign(arm_count, false);
    step.speed_args.assign(arm_count, 0);
    step.expected_duration_s.assign(arm_count, 0.0);
    step.suction.resize(arm_count);
    const double dt = s == 0 ? 0.0 : merged[s] - merged[s - 1];
    for (size_t a = 0; a < arm_count; ++a) {
      step.targets[a] = s == 0 ? previous[a] : motions[a].PositionAt(merged[s]);
      const double largest = (step.targets[a] - previous[a]).cwiseAbs().maxCoeff();
      if (s > 0 && largest > kSameTargetRad) {
        step.moves[a] = true;
        step.speed_args[a] = speed.SpeedArgFor(largest / dt);
        step.expected_duration_s[a] = largest / speed.JointSpeedAt(step.speed_args[a]);
      }
      previous[a] = step.targets[a];
      const auto& actions = motions[a].gripper_actions;
      while (next_action[a] < actions.size() && actions[next_action[a]].time_s <= merged[s] + kTimeEpsilonS) {
        step.suction[a].push_back(actions[next_action[a]].suction_on);
        ++next_action[a];
      }
    }
    timeline.steps_.push_back(std::move(step));
  }
  return timeline;
}

}  // namespace exs2d::arm_gateway::elephant
