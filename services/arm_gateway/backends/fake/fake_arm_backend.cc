#include "services/arm_gateway/backends/fake/fake_arm_backend.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <set>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace exs2d::arm_gateway::fake {
namespace {

constexpr double kTimeEpsilonS = 1e-6;

// Depth along the optical axis of the plane z = height, seen by a pinhole camera; 0 where invalid.
cv::Mat RenderFlatTableDepth(const CameraModel& camera, double height) {
  const geometry::CameraIntrinsics& k = camera.intrinsics;
  cv::Mat depth(k.height_px, k.width_px, CV_32FC1, cv::Scalar(0.0f));
  const Eigen::Matrix3d rotation = camera.pose_world.linear();
  const Eigen::Vector3d origin = camera.pose_world.translation();
  for (int v = 0; v < k.height_px; ++v) {
    float* row = depth.ptr<float>(v);
    for (int u = 0; u < k.width_px; ++u) {
      const Eigen::Vector3d ray_camera((u - k.cx_px) / k.fx_px, (v - k.cy_px) / k.fy_px, 1.0);
      const double ray_z_world = (rotation * ray_camera).z();
      if (std::abs(ray_z_world) < 1e-12) continue;
      const double s =
          (height - origin.z()) / ray_z_world;  // Depth: the ray has unit optical-axis component.
      if (s >= k.depth_min_m && s <= k.depth_max_m) row[u] = static_cast<float>(s);
    }
  }
  return depth;
}

}  // namespace

absl::StatusOr<std::unique_ptr<FakeArmBackend>> FakeArmBackend::Create(const FakeArmBackendOptions& options) {
  if (options.arms.empty()) return absl::InvalidArgumentError("arms: at least one arm is required");
  const geometry::CameraIntrinsics& camera = options.camera.intrinsics;
  if (camera.width_px <= 0 || camera.height_px <= 0 || !(camera.fx_px > 0.0) || !(camera.fy_px > 0.0) ||
      !(camera.depth_min_m < camera.depth_max_m)) {
    return absl::InvalidArgumentError(
        "camera: size, focal lengths and depth range must be positive and ordered");
  }
  if (!(options.start_tolerance_rad > 0.0)) {
    return absl::InvalidArgumentError("start_tolerance_rad: must be positive");
  }
  std::unique_ptr<FakeArmBackend> backend(new FakeArmBackend(options));
  std::set<std::string> names;
  absl::MutexLock lock(&backend->mu_);
  for (size_t i = 0; i < options.arms.size(); ++i) {
    const FakeArmOptions& arm_options = options.arms[i];
    const std::string field = absl::StrCat("arms[", i, "]");
    if (arm_options.name.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".name: empty"));
    if (!names.insert(arm_options.name).second) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".name: '", arm_options.name, "' is used twice"));
    }
    const int dof = static_cast<int>(arm_options.joint_names.size());
    if (dof == 0) return absl::InvalidArgumentError(absl::StrCat(field, ".joint_names: empty"));
    Arm arm;
    arm.options = arm_options;
    arm.joints = arm_options.initial_joints_rad.size() == 0 ? Eigen::VectorXd::Zero(dof)
                                                            : arm_options.initial_joints_rad;
    if (arm.joints.size() != dof || !arm.joints.allFinite()) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".initial_joints_rad: expected ", dof, " finite values"));
    }
    const bool limited = arm_options.lower_limits_rad.size() != 0 || arm_options.upper_limits_rad.size() != 0;
    if (limited) {
      if (arm_options.lower_limits_rad.size() != dof || arm_options.upper_limits_rad.size() != dof ||
          !(arm_options.lower_limits_rad.array() <= arm_options.upper_limits_rad.array()).all()) {
        return absl::InvalidArgumentError(absl::StrCat(field, ".lower_limits_rad/upper_limits_rad: expected ",
                                                       dof, " values with lower <= upper"));
      }
      if ((arm.joints.array() < arm_options.lower_limits_rad.array()).any() ||
          (arm.joints.array() > arm_options.upper_limits_rad.array()).any()) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".initial_joints_rad: outside the joint limits"));
      }
    }
    backend->arms_.push_back(std::move(arm));
  }
  backend->object_under_tool_ = options.object_under_tool;
  return backend;
}

FakeArmBackendOptions FakeArmBackend::TwoArmTestCellOptions() {
  FakeArmBackendOptions options;
  options.camera.intrinsics = {640, 480, 450.0, 450.0, 320.0, 240.0, 0.01, 10.0};
  for (const auto& [name, y] : {std::pair<const char*, double>{"left", 0.25}, {"right", -0.25}}) {
    FakeArmOptions arm;
    arm.name = name;
    for (int j = 1; j <= 6; ++j) arm.joint_names.push_back(absl::StrCat("joint", j));
    arm.initial_joints_rad = Eigen::VectorXd::Zero(6);
    arm.initial_joints_rad << 0.0, -M_PI / 2, 0.0, -M_PI / 2, 0.0, 0.0;
    arm.base_in_world = Eigen::Isometry3d::Identity();
    arm.base_in_world.translation() = Eigen::Vector3d(0.0, y, 0.0);
    options.arms.push_back(arm);
  }
  options.camera.pose_world = Eigen::Isometry3d::Identity();
  options.camera.pose_world.translation() = Eigen::Vector3d(0.315, 0.0, 0.90);
  options.camera.pose_world.linear() =
      Eigen::Quaterniond(0.0, 0.7071067811865476, -0.7071067811865476, 0.0).normalized().toRotationMatrix();
  return options;
}

absl::StatusOr<int> FakeArmBackend::ArmIndexLocked(absl::string_view name) const {
  for (size_t i = 0; i < arms_.size(); ++i) {
    if (arms_[i].options.name == name) return static_cast<int>(i);
  }
  return absl::NotFoundError(absl::StrCat("unknown arm '", name, "'"));
}

ArmStatus FakeArmBackend::SnapshotLocked(const Arm& arm) const {
  ArmStatus status;
  status.name = arm.options.name;
  status.joint_names = arm.options.joint_names;
  status.joint_positions_rad = arm.joints;
  status.joint_velocities_rad_per_s = Eigen::VectorXd::Zero(arm.joints.size());
  status.tool_pose_world = arm.options.tool_pose_in_base
                               ? arm.options.base_in_world * arm.options.tool_pose_in_base(arm.joints)
                               : arm.options.base_in_world;
  status.gripper = arm.gripper;
  status.held_object_id = arm.held_object_id;
  status.moving = arm.moving;
  status.faulted = arm.faulted;
  status.e_stopped = arm.e_stopped;
  if (arm.faulted) {
    status.fault_reason = arm.fault_reason;
  } else if (arm.e_stopped) {
    status.fault_reason = absl::StrCat("emergency stop: ", arm.e_stop_reason);
  }
  return status;
}

std::vector<ArmStatus> FakeArmBackend::SnapshotAllLocked() const {
  std::vector<ArmStatus> states;
  for (const Arm& arm : arms_) states.push_back(SnapshotLocked(arm));
  return states;
}

std::optional<absl::Status> FakeArmBackend::TakeInjectedFailureLocked() {
  std::optional<absl::Status> failure;
  failure.swap(fail_next_call_);
  return failure;
}

absl::StatusOr<std::vector<ArmStatus>> FakeArmBackend::GetArmStates() {
  absl::MutexLock lock(&mu_);
  if (auto failure = TakeInjectedFailureLocked()) return *failure;
  return SnapshotAllLocked();
}

absl::StatusOr<CapturedFrame> FakeArmBackend::Capture() {
  {
    absl::MutexLock lock(&mu_);
    if (auto failure = TakeInjectedFailureLocked()) return *failure;
  }
  CapturedFrame frame;
  SetCamera(options_.camera, &frame);
  frame.depth_m = RenderFlatTableDepth(options_.camera, options_.table_height_m);
  frame.color_rgb8 = cv::Mat(
      options_.camera.intrinsics.height_px, options_.camera.intrinsics.width_px, CV_8UC3,
      cv::Scalar(options_.table_color_rgb[0], options_.table_color_rgb[1], options_.table_color_rgb[2]));
  frame.capture_time = options_.clock ? options_.clock() : absl::Now();
  return frame;
}

absl::Status FakeArmBackend::ValidateLocked(const RoundCommand& command, std::vector<int>* indices) const {
  for (size_t k = 0; k < command.arms.size(); ++k) {
    const ArmMotion& motion = command.arms[k];
    const std::string field = absl::StrCat("arms[", k, "]");
    absl::StatusOr<int> index = ArmIndexLocked(motion.arm);
    if (!index.ok()) return absl::NotFoundError(absl::StrCat(field, ".arm: ", index.status().message()));
    if (std::find(indices->begin(), indices->end(), *index) != indices->end()) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".arm: '", motion.arm, "' is listed twice"));
    }
    indices->push_back(*index);
    const FakeArmOptions& arm = arms_[*index].options;
    const int dof = static_cast<int>(arm.joint_names.size());
    if (motion.waypoints.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".waypoints: empty"));
    for (size_t w = 0; w < motion.waypoints.size(); ++w) {
      const TrajectoryWaypoint& point = motion.waypoints[w];
      const std::string where = absl::StrCat(field, ".waypoints[", w, "]");
      if (!std::isfinite(point.time_s) || (w > 0 && !(point.time_s > motion.waypoints[w - 1].time_s))) {
        return absl::InvalidArgumentError(absl::StrCat(where, ".time_s: not finite or not increasing"));
      }
      if (point.positions_rad.size() != dof || !point.positions_rad.allFinite()) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ".positions_rad: expected ", dof, " finite values"));
      }
      if (arm.lower_limits_rad.size() == dof) {
        for (int j = 0; j < dof; ++j) {
          if (point.positions_rad[j] < arm.lower_limits_rad[j] ||
              point.positions_rad[j] > arm.upper_limits_rad[j]) {
            return absl::InvalidArgumentError(
                absl::StrCat(where, ".positions_rad[", j, "]: outside the limits of ", arm.joint_names[j]));
          }
        }
      }
    }
    for (size_t g = 0; g < motion.gripper_actions.size(); ++g) {
      const double t = motion.gripper_actions[g].time_s;
      if (!std::isfinite(t) || (g > 0 && t < motion.gripper_actions[g - 1].time_s)) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".gripper_actions[", g, "].time_s: not finite or out of order"));
      }
    }
  }
  return absl::OkStatus();
}

void FakeArmBackend::ApplySuctionLocked(Arm& arm, bool on) {
  if (!on) {
    arm.gripper = GripperStatus::kReleased;
    arm.held_object_id.clear();
    return;
  }
  if (arm.gripper == GripperStatus::kHolding) return;
  std::string object;
  if (object_under_tool_) {
    const Eigen::Isometry3d tool = SnapshotLocked(arm).tool_pose_world;
    object = object_under_tool_(arm.options.name, tool);
  } else {
    object = absl::StrCat("object_", next_synthetic_object_++);
  }
  arm.gripper = object.empty() ? GripperStatus::kSuctionOn : GripperStatus::kHolding;
  arm.held_object_id = object;
}

absl::StatusOr<RoundResult> FakeArmBackend::ExecuteRound(const RoundCommand& command,
                                                         const std::atomic<bool>& cancel,
                                                         const ProgressCallback& progress) {
  std::vector<int> indices;
  std::vector<bool> failing;
  std::vector<std::string> fail_reasons;
  std::vector<double> times;
  {
    absl::MutexLock lock(&mu_);
    if (auto failure = TakeInjectedFailureLocked()) return *failure;
    if (round_active_) return absl::FailedPreconditionError("another round is executing on this cell");
    if (absl::Status valid = ValidateLocked(command, &indices); !valid.ok()) return valid;
    for (size_t k = 0; k < indices.size(); ++k) {
      const Arm& arm = arms_[indices[k]];
      if (arm.e_stopped) {
        return absl::FailedPreconditionError(absl::StrCat("arm '", arm.options.name, "' is e-stopped (",
                                                          arm.e_stop_reason, "); call ResetFault"));
      }
      if (arm.faulted) {
        return absl::FailedPreconditionError(absl::StrCat("arm '", arm.options.name, "' is faulted (",
                                                          arm.fault_reason, "); call ResetFault"));
      }
      const double offset =
          (command.arms[k].waypoints.front().positions_rad - arm.joints).cwiseAbs().maxCoeff();
      if (offset > options_.start_tolerance_rad) {
        return absl::FailedPreconditionError(
            absl::StrFormat("arms[%d]: the first waypoint is %.4f rad from the current joints of '%s'", k,
                            offset, arm.options.name));
      }
    }
    executed_rounds_.push_back(command);
    round_active_ = true;
    stop_requested_.store(false);
    for (size_t k = 0; k < indices.size(); ++k) {
      Arm& arm = arms_[indices[k]];
      failing.push_back(arm.fail_next_round.has_value());
      fail_reasons.push_back(arm.fail_next_round.value_or(""));
      arm.fail_next_round.reset();
      if (failing.back()) {
        arm.faulted = true;
        arm.fault_reason = fail_reasons.back();
      } else {
        arm.moving = true;
      }
      for (const TrajectoryWaypoint& point : command.arms[k].waypoints) times.push_back(point.time_s);
      for (const GripperAction& action : command.arms[k].gripper_actions) times.push_back(action.time_s);
    }
  }
  std::sort(times.begin(), times.end());
  std::vector<double> merged;
  for (double t : times) {
    if (merged.empty() || t > merged.back() + kTimeEpsilonS) merged.push_back(t);
  }

  bool stopped = false;
  std::vector<size_t> next_action(indices.size(), 0);
  const double start_time = merged.empty() ? 0.0 : merged.front();
  double elapsed = 0.0;
  for (double t : merged) {
    RoundProgress report;
    {
      absl::MutexLock lock(&mu_);
      for (size_t k = 0; k < indices.size(); ++k) {
        if (failing[k]) continue;
        Arm& arm = arms_[indices[k]];
        arm.joints = command.arms[k].PositionAt(t);
        const auto& actions = command.arms[k].gripper_actions;
        while (next_action[k] < actions.size() && actions[next_action[k]].time_s <= t + kTimeEpsilonS) {
          ApplySuctionLocked(arm, actions[next_action[k]].suction_on);
          ++next_action[k];
        }
      }
      elapsed = t - start_time;
      report.elapsed_s = elapsed;
      report.arms = SnapshotAllLocked();
    }
    if (progress) progress(report);
    // A stop at the last instant comes too late to change anything: the round completed.
    if ((cancel.load() || stop_requested_.load()) && t < merged.back() - kTimeEpsilonS) {
      stopped = true;
      break;
    }
  }

  absl::MutexLock lock(&mu_);
  round_active_ = false;
  std::string stop_reason = "cancelled";
  RoundResult result;
  result.motion_time_s = elapsed;
  for (size_t i = 0; i < arms_.size(); ++i) {
    Arm& arm = arms_[i];
    arm.moving = false;
    ArmRoundResult arm_result;
    arm_result.arm = arm.options.name;
    const auto listed = std::find(indices.begin(), indices.end(), static_cast<int>(i));
    if (listed == indices.end()) {
      arm_result.outcome = ArmOutcome::kIdle;
    } else if (failing[listed - indices.begin()]) {
      arm_result.outcome = ArmOutcome::kFaulted;
      arm_result.reason = fail_reasons[listed - indices.begin()];
    } else if (stopped) {
      arm_result.outcome = ArmOutcome::kStopped;
      arm_result.reason = arm.e_stopped ? absl::StrCat("emergency stop: ", arm.e_stop_reason) : stop_reason;
    } else {
      arm_result.outcome = ArmOutcome::kCompleted;
    }
    arm_result.holding_object = arm.gripper == GripperStatus::kHolding;
    arm_result.held_object_id = arm.held_object_id;
    arm_result.final_state = SnapshotLocked(arm);
    result.arms.push_back(std::move(arm_result));
  }
  return result;
}

absl::Status FakeArmBackend::EmergencyStop(absl::string_view reason) {
  absl::MutexLock lock(&mu_);
  for (Arm& arm : arms_) {
    arm.e_stopped = true;
    arm.e_stop_reason = std::string(reason);
  }
  stop_requested_.store(true);
  return absl::OkStatus();
}

absl::Status FakeArmBackend::ResetFault(absl::string_view arm_name) {
  absl::MutexLock lock(&mu_);
  std::vector<int> indices;
  if (arm_name.empty()) {
    for (size_t i = 0; i < arms_.size(); ++i) indices.push_back(static_cast<int>(i));
  } else {
    absl::StatusOr<int> index = ArmIndexLocked(arm_name);
    if (!index.ok()) return index.status();
    indices.push_back(*index);
  }
  std::vector<std::string> persisting;
  for (int index : indices) {
    Arm& arm = arms_[index];
    arm.e_stopped = false;
    arm.e_stop_reason.clear();
    if (arm.faulted && arm.fault_persists) {
      persisting.push_back(arm.options.name);
      continue;
    }
    arm.faulted = false;
    arm.fault_reason.clear();
  }
  if (!persisting.empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("fault persists on arm(s): ", absl::StrJoin(persisting, ", ")));
  }
  return absl::OkStatus();
}

absl::Status FakeArmBackend::FailNextRound(absl::string_view arm, absl::string_view reason) {
  absl::MutexLock lock(&mu_);
  absl::StatusOr<int> index = ArmIndexLocked(arm);
  if (!index.ok()) return index.status();
  arms_[*index].fail_next_round = std::string(reason);
  return absl::OkStatus();
}

absl::Status FakeArmBackend::SetArmFaulted(absl::string_view arm, absl::string_view reason) {
  absl::MutexLock lock(&mu_);
  absl::StatusOr<int> index = ArmIndexLocked(arm);
  if (!index.ok()) return index.status();
  arms_[*index].faulted = true;
  arms_[*index].fault_reason = std::string(reason);
  return absl::OkStatus();
}

absl::Status FakeArmBackend::SetFaultPersists(absl::string_view arm, bool persists) {
  absl::MutexLock lock(&mu_);
  absl::StatusOr<int> index = ArmIndexLocked(arm);
  if (!index.ok()) return index.status();
  arms_[*index].fault_persists = persists;
  return absl::OkStatus();
}

void FakeArmBackend::FailNextCall(const absl::Status& status) {
  absl::MutexLock lock(&mu_);
  fail_next_call_ = status;
}

absl::Status FakeArmBackend::SetJointPositions(absl::string_view arm, const Eigen::VectorXd& joints_rad) {
  absl::MutexLock lock(&mu_);
  absl::StatusOr<int> index = ArmIndexLocked(arm);
  if (!index.ok()) return index.status();
  if (joints_rad.size() != arms_[*index].joints.size() || !joints_rad.allFinite()) {
    return absl::InvalidArgumentError(
        absl::StrCat("joints_rad: expected ", arms_[*index].joints.size(), " finite values"));
  }
  arms_[*index].joints = joints_rad;
  return absl::OkStatus();
}

void FakeArmBackend::SetObjectUnderTool(ObjectUnderToolFn object_under_tool) {
  absl::MutexLock lock(&mu_);
  object_under_tool_ = std::move(object_under_tool);
}

std::vector<RoundCommand> FakeArmBackend::executed_rounds() const {
  absl::MutexLock lock(&mu_);
  return executed_rounds_;
}

}  // namespace exs2d::arm_gateway::fake
