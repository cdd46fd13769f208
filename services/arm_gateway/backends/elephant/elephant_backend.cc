#include "services/arm_gateway/backends/elephant/elephant_backend.h"

#include <algorithm>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/backends/elephant/pro630_wire.h"
#include "spdlog/spdlog.h"

namespace exs2d::arm_gateway::elephant {
namespace {

constexpr double kSoftLowerDeg[kPro630JointCount] = {-180.0, -270.0, -150.0, -260.0, -168.0, -174.0};
constexpr double kSoftUpperDeg[kPro630JointCount] = {180.0, 90.0, 150.0, 80.0, 168.0, 174.0};

// Failures of the link to the controller (as opposed to the controller refusing something).
bool IsTransportError(const absl::Status& status) {
  return absl::IsUnavailable(status) || absl::IsDeadlineExceeded(status) || absl::IsDataLoss(status);
}

absl::Status WithArm(absl::string_view arm, const absl::Status& status) {
  return absl::Status(status.code(), absl::StrCat("arm '", arm, "': ", status.message()));
}

double MaxAbsDifference(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

}  // namespace

struct ElephantBackend::Arm {
  ElephantArmOptions options;
  std::unique_ptr<Pro630Client> motion;
  std::unique_ptr<Pro630Client> stop;  // Null: stops share the motion connection.

  // Cached state, guarded by ElephantBackend::state_mu_.
  Eigen::VectorXd joints = Eigen::VectorXd::Zero(kPro630JointCount);
  Eigen::Isometry3d tool_pose_world = Eigen::Isometry3d::Identity();
  GripperStatus gripper = GripperStatus::kReleased;
  // Parallel gripper: known open (this backend opened it last). Unknown at start-up and after a failed
  // command.
  bool jaws_known_open = false;
  bool moving = false;
  bool faulted = false;
  std::string fault_reason;
  bool e_stopped = false;
  std::string e_stop_reason;
};

ElephantBackend::ElephantBackend(const ElephantBackendOptions& options) : options_(options) {}

ElephantBackend::~ElephantBackend() = default;

absl::StatusOr<std::unique_ptr<ElephantBackend>> ElephantBackend::Create(
    const ElephantBackendOptions& input) {
  ElephantBackendOptions options = input;
  if (options.arms.empty()) return absl::InvalidArgumentError("arms: at least one arm is required");
  if (options.completion == MotionCompletion::kWaitCommandDone && !options.separate_stop_connection) {
    return absl::InvalidArgumentError(
        "separate_stop_connection: must be true with completion kWaitCommandDone (a stop must not wait "
        "behind "
        "wait_command_done)");
  }
  if (options.poll_interval <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("poll_interval: must be positive");
  }
  if (!(options.speed.full_scale_joint_speed_rad_per_s > 0.0)) {
    return absl::InvalidArgumentError("speed.full_scale_joint_speed_rad_per_s: must be positive");
  }
  if (options.speed.min_speed_arg < 1 || options.speed.min_speed_arg > kPro630MaxSpeedArg) {
    return absl::InvalidArgumentError("speed.min_speed_arg: must be in 1..2000");
  }
  if (!(options.arrival_tolerance_rad > 0.0) || !(options.start_tolerance_rad > 0.0)) {
    return absl::InvalidArgumentError("arrival_tolerance_rad / start_tolerance_rad: must be positive");
  }
  if (!(options.motion_timeout_factor >= 1.0) || options.motion_timeout_margin < absl::ZeroDuration() ||
      options.arrival_grace < absl::ZeroDuration()) {
    return absl::InvalidArgumentError(
        "motion_timeout_factor must be >= 1; motion_timeout_margin and arrival_grace must be >= 0");
  }
  std::set<std::string> names;
  for (size_t i = 0; i < options.arms.size(); ++i) {
    ElephantArmOptions& arm = options.arms[i];
    const std::string field = absl::StrCat("arms[", i, "]");
    if (arm.name.empty()) return absl::InvalidArgumentError(absl::StrCat(field, ".name: empty"));
    if (!names.insert(arm.name).second) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".name: '", arm.name, "' is used twice"));
    }
    if (arm.joint_names.empty()) {
      for (int j = 1; j <= kPro630JointCount; ++j) arm.joint_names.push_back(absl::StrCat("joint", j));
    }
    if (static_cast<int>(arm.joint_names.size()) != kPro630JointCount) {
      return absl::InvalidArgumentError(absl::StrCat(field, ".joint_names: expected 6 names"));
    }
    if (arm.lower_limits_rad.size() == 0 && arm.upper_limits_rad.size() == 0) {
      arm.lower_limits_rad.resize(kPro630JointCount);
      arm.upper_limits_rad.resize(kPro630JointCount);
      for (int j = 0; j < kPro630JointCount; ++j) {
        arm.lower_limits_rad[j] = DegreesToRadians(kSoftLowerDeg[j]);
        arm.upper_limits_rad[j] = DegreesToRadians(kSoftUpperDeg[j]);
      }
    }
    if (arm.lower_limits_rad.size() != kPro630JointCount ||
        arm.upper_limits_rad.size() != kPro630JointCount ||
        !(arm.lower_limits_rad.array() < arm.upper_limits_rad.array()).all()) {
      return absl::InvalidArgumentError(absl::StrCat(
          field, ".lower_limits_rad/upper_limits_rad: expected 6 values each with lower < upper"));
    }
    if (arm.suction_pin < 0 || arm.suction_pin > 63) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".suction_pin: ", arm.suction_pin, " is outside 0..63"));
    }
    if (arm.tool == ArmTool::kParallelGripper) {
      if (arm.gripper.settle <= absl::ZeroDuration() || arm.gripper.settle > absl::Seconds(10)) {
        return absl::InvalidArgumentError(absl::StrCat(
            field, ".gripper.settle: ", absl::FormatDuration(arm.gripper.settle), " is outside (0, 10s]"));
      }
      if (arm.gripper.speed_percent < 1 || arm.gripper.speed_percent > 100) {
        return absl::InvalidArgumentError(
            absl::StrCat(field, ".gripper.speed_percent: ", arm.gripper.speed_percent, " is outside 1..100"));
      }
    }
  }

  std::unique_ptr<ElephantBackend> backend(new ElephantBackend(options));
  for (size_t i = 0; i < options.arms.size(); ++i) {
    auto arm = std::make_unique<Arm>();
    arm->options = options.arms[i];
    absl::StatusOr<std::unique_ptr<Pro630Client>> motion = Pro630Client::Create(arm->options.controller);
    if (!motion.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("arms[", i, "].controller.", motion.status().message()));
    }
    arm->motion = std::move(*motion);
    if (options.separate_stop_connection) {
      ASSIGN_OR_RETURN(arm->stop, Pro630Client::Create(arm->options.controller));
    }
    arm->tool_pose_world = arm->options.base_in_world;
    backend->arms_.push_back(std::move(arm));
  }
  if (options.start_arms_on_create) {
    for (auto& arm : backend->arms_) {
      absl::Status started = backend->StartArm(*arm);
      if (started.ok()) continue;
      backend->MarkFaulted(*arm, started);
      if (options.require_all_arms) return WithArm(arm->options.name, started);
      spdlog::error("elephant: arm '{}' did not start: {}", arm->options.name,
                    std::string(started.message()));
    }
  }
  return backend;
}

absl::StatusOr<int> ElephantBackend::ArmIndex(absl::string_view name) const {
  for (size_t i = 0; i < arms_.size(); ++i) {
    if (arms_[i]->options.name == name) return static_cast<int>(i);
  }
  return absl::NotFoundError(absl::StrCat("unknown arm '", name, "'"));
}

absl::Status ElephantBackend::StartArm(Arm& arm) {
  ASSIGN_OR_RETURN(bool enabled, arm.motion->StateCheck());
  if (!enabled) {
    spdlog::info("elephant: arm '{}' not enabled; power_on() + state_on()", arm.options.name);
    RETURN_IF_ERROR(arm.motion->PowerOn());
    RETURN_IF_ERROR(arm.motion->StateOn());
    ASSIGN_OR_RETURN(enabled, arm.motion->StateCheck());
    if (!enabled) {
      return absl::FailedPreconditionError(
          absl::StrCat("controller ", arm.motion->endpoint(), " still reports state_check 0 after state_on"));
    }
  }
  return RefreshArm(arm, /*with_tool_pose=*/true);
}

absl::Status ElephantBackend::RefreshArm(Arm& arm, bool with_tool_pose, ReplyDeadline deadline) {
  absl::StatusOr<Eigen::VectorXd> joints = arm.motion->GetAngles(deadline);
  if (!joints.ok()) {
    MarkFaulted(arm, joints.status());
    return joints.status();
  }
  std::optional<Eigen::Isometry3d> tool_in_world;
  if (arm.options.tool_pose_in_base) {
    tool_in_world = arm.options.base_in_world * arm.options.tool_pose_in_base(*joints);
  } else if (with_tool_pose) {
    absl::StatusOr<Eigen::Isometry3d> flange = arm.motion->GetCoords(deadline);
    if (!flange.ok()) {
      MarkFaulted(arm, flange.status());
      return flange.status();
    }
    tool_in_world = arm.options.base_in_world * *flange * arm.options.tool_in_flange;
  }
  absl::MutexLock lock(&state_mu_);
  arm.joints = *joints;
  if (tool_in_world) arm.tool_pose_world = *tool_in_world;
  return absl::OkStatus();
}

void ElephantBackend::MarkFaulted(Arm& arm, const absl::Status& cause) {
  absl::MutexLock lock(&state_mu_);
  if (arm.faulted) return;  // Keep the first cause.
  arm.faulted = true;
  arm.fault_reason = std::string(cause.message());
  spdlog::error("elephant: arm '{}' faulted: {}", arm.options.name, arm.fault_reason);
}

ArmStatus ElephantBackend::Snapshot(const Arm& arm) const {
  ArmStatus status;
  status.name = arm.options.name;
  status.joint_names = arm.options.joint_names;
  status.joint_positions_rad = arm.joints;
  status.tool_pose_world = arm.tool_pose_world;
  status.gripper = arm.gripper;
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

std::vector<ArmStatus> ElephantBackend::SnapshotAll() const {
  absl::MutexLock lock(&state_mu_);
  std::vector<ArmStatus> states;
  for (const auto& arm : arms_) states.push_back(Snapshot(*arm));
  return states;
}

absl::StatusOr<std::vector<ArmStatus>> ElephantBackend::GetArmStates() {
  for (auto& arm : arms_) {
    bool faulted = false;
    {
      absl::MutexLock lock(&state_mu_);
      faulted = arm->faulted;
    }
    // A faulted controller may be the one that stopped answering: ask it with the short liveness deadline.
    absl::Status refreshed =
        RefreshArm(*arm, /*with_tool_pose=*/true, faulted ? ReplyDeadline::kLiveness : ReplyDeadline::kCommand);
    if (!refreshed.ok()) {
      spdlog::warn("elephant: arm '{}' state not refreshed: {}", arm->options.name,
                   std::string(refreshed.message()));
    }
  }
  return SnapshotAll();
}

absl::StatusOr<CapturedFrame> ElephantBackend::Capture() {
  if (options_.camera == nullptr) return absl::FailedPreconditionError(options_.no_camera_reason);
  return options_.camera->Capture();
}

Pro630Client& ElephantBackend::StopClient(Arm& arm) { return arm.stop ? *arm.stop : *arm.motion; }

absl::Status ElephantBackend::StopArms(const std::vector<int>& arm_indices, ReplyDeadline deadline) {
  std::vector<absl::Status> results(arm_indices.size());
  std::vector<std::thread> threads;
  // In parallel: one hung controller must not delay stopping the other arm.
  for (size_t i = 0; i < arm_indices.size(); ++i) {
    threads.emplace_back([this, &results, i, deadline, index = arm_indices[i]] {
      results[i] = WithArm(arms_[index]->options.name, StopClient(*arms_[index]).TaskStop(deadline));
    });
  }
  for (std::thread& thread : threads) thread.join();
  for (const absl::Status& result : results) {
    if (!result.ok()) return result;
  }
  return absl::OkStatus();
}

bool ElephantBackend::StopRequested(const std::atomic<bool>& cancel) const {
  return stop_requested_.load() || cancel.load();
}

void ElephantBackend::WaitForStopOr(absl::Duration duration) {
  absl::MutexLock lock(&wake_mu_);
  const absl::Time deadline = absl::Now() + duration;
  while (!stop_requested_.load() && absl::Now() < deadline) wake_cv_.WaitWithDeadline(&wake_mu_, deadline);
}

absl::Status ElephantBackend::EmergencyStop(absl::string_view reason) {
  {
    absl::MutexLock lock(&state_mu_);
    for (auto& arm : arms_) {
      arm->e_stopped = true;
      arm->e_stop_reason = std::string(reason);
    }
  }
  {
    absl::MutexLock lock(&wake_mu_);
    stop_requested_.store(true);
    wake_cv_.SignalAll();
  }
  spdlog::warn("elephant: emergency stop: {}", std::string(reason));
  std::vector<int> all(arms_.size());
  for (size_t i = 0; i < arms_.size(); ++i) all[i] = static_cast<int>(i);
  return StopArms(all);
}

absl::Status ElephantBackend::ResetFault(absl::string_view arm_name) {
  std::vector<int> indices;
  if (arm_name.empty()) {
    for (size_t i = 0; i < arms_.size(); ++i) indices.push_back(static_cast<int>(i));
  } else {
    ASSIGN_OR_RETURN(int index, ArmIndex(arm_name));
    indices.push_back(index);
  }
  if (round_active_.load()) return absl::FailedPreconditionError("a round is executing");
  std::vector<std::string> errors;
  for (int index : indices) {
    Arm& arm = *arms_[index];
    absl::Status started = StartArm(arm);
    if (!started.ok()) {
      errors.push_back(absl::StrCat("arm '", arm.options.name, "': ", started.message()));
      continue;
    }
    absl::MutexLock lock(&state_mu_);
    arm.faulted = false;
    arm.fault_reason.clear();
    arm.e_stopped = false;
    arm.e_stop_reason.clear();
  }
  if (!errors.empty()) {
    return absl::FailedPreconditionError(absl::StrCat("fault persists: ", absl::StrJoin(errors, "; ")));
  }
  return absl::OkStatus();
}

// Where a round ended early because of one arm.
struct ElephantBackend::StepFailure {
  int command_arm = -1;  // Index into the command's arms.
  absl::Status status;
};

absl::StatusOr<RoundResult> ElephantBackend::ExecuteRound(const RoundCommand& command,
                                                          const std::atomic<bool>& cancel,
                                                          const ProgressCallback& progress) {
  bool idle = false;
  if (!round_active_.compare_exchange_strong(idle, true)) {
    return absl::FailedPreconditionError("another round is executing on this cell");
  }
  struct ClearActive {
    std::atomic<bool>* flag;
    ~ClearActive() { flag->store(false); }
  } clear_active{&round_active_};
  stop_requested_.store(false);

  // Validate the command.
  std::vector<int> indices;
  for (size_t i = 0; i < command.arms.size(); ++i) {
    absl::StatusOr<int> index = ArmIndex(command.arms[i].arm);
    if (!index.ok()) {
      return absl::NotFoundError(absl::StrCat("arms[", i, "].arm: ", index.status().message()));
    }
    if (std::find(indices.begin(), indices.end(), *index) != indices.end()) {
      return absl::InvalidArgumentError(
          absl::StrCat("arms[", i, "].arm: '", command.arms[i].arm, "' is listed twice"));
    }
    indices.push_back(*index);
  }
  ASSIGN_OR_RETURN(RoundTimeline timeline,
                   RoundTimeline::Build(command.arms, kPro630JointCount, options_.speed));
  for (size_t k = 0; k < command.arms.size(); ++k) {
    const ElephantArmOptions& arm = arms_[indices[k]]->options;
    for (size_t w = 0; w < command.arms[k].waypoints.size(); ++w) {
      const Eigen::VectorXd& q = command.arms[k].waypoints[w].positions_rad;
      for (int j = 0; j < kPro630JointCount; ++j) {
        if (q[j] < arm.lower_limits_rad[j] || q[j] > arm.upper_limits_rad[j]) {
          return absl::InvalidArgumentError(absl::StrFormat(
              "arms[%d].waypoints[%d].positions_rad[%d]: %.4f rad is outside [%.4f, %.4f] of %s", k, w, j,
              q[j], arm.lower_limits_rad[j], arm.upper_limits_rad[j], arm.joint_names[j]));
        }
      }
    }
  }
  {
    absl::MutexLock lock(&state_mu_);
    for (int index : indices) {
      const Arm& arm = *arms_[index];
      if (arm.e_stopped) {
        return absl::FailedPreconditionError(absl::StrCat("arm '", arm.options.name, "' is e-stopped (",
                                                          arm.e_stop_reason, "); call ResetFault"));
      }
      if (arm.faulted) {
        return absl::FailedPreconditionError(absl::StrCat("arm '", arm.options.name, "' is faulted (",
                                                          arm.fault_reason, "); call ResetFault"));
      }
    }
  }
  bool stopped = false;
  std::optional<StepFailure> failure;
  auto fail = [&](size_t k, const absl::Status& status) {
    if (!failure) failure = StepFailure{static_cast<int>(k), status};
  };

  for (size_t k = 0; k < indices.size() && !failure; ++k) {
    Arm& arm = *arms_[indices[k]];
    absl::Status refreshed = RefreshArm(arm, /*with_tool_pose=*/false, ReplyDeadline::kLiveness);
    if (!refreshed.ok()) {
      // An unreachable or silent controller: the round is reported per arm (that arm FAULTED), not as an error.
      if (IsTransportError(refreshed)) {
        fail(k, refreshed);
        break;
      }
      return WithArm(arm.options.name, refreshed);
    }
    absl::MutexLock lock(&state_mu_);
    const double offset = MaxAbsDifference(arm.joints, timeline.start_joints()[k]);
    if (offset > options_.start_tolerance_rad) {
      return absl::FailedPreconditionError(absl::StrFormat(
          "arms[%d]: the first waypoint is %.4f rad from the measured joints of '%s' (tolerance %.4f)", k,
          offset, arm.options.name, options_.start_tolerance_rad));
    }
  }

  // A parallel gripper whose first event this round is a grasp opens before the descent, unless known open.
  std::vector<std::pair<size_t, bool>> open_first;
  for (size_t k = 0; k < indices.size() && !failure; ++k) {
    Arm& arm = *arms_[indices[k]];
    if (arm.options.tool != ArmTool::kParallelGripper || command.arms[k].gripper_actions.empty() ||
        !command.arms[k].gripper_actions.front().suction_on) {
      continue;
    }
    absl::MutexLock lock(&state_mu_);
    if (!arm.jaws_known_open) open_first.push_back({k, false});
  }
  if (!failure && !open_first.empty()) {
    size_t failed_arm = 0;
    absl::Status opened = ToolEvents(indices, open_first, &failed_arm);
    if (!opened.ok()) fail(failed_arm, opened);
  }

  {
    absl::MutexLock lock(&state_mu_);
    for (int index : indices) arms_[index]->moving = true;
  }
  const absl::Time start = absl::Now();
  auto report = [&] {
    if (progress) progress(RoundProgress{absl::ToDoubleSeconds(absl::Now() - start), SnapshotAll()});
  };
  report();

  // kWaitCommandDone blocks the round thread inside wait_command_done(): a watcher turns `cancel` into stops.
  std::atomic<bool> round_done{false};
  std::thread watcher;
  if (options_.completion == MotionCompletion::kWaitCommandDone) {
    watcher = std::thread([&] {
      while (!round_done.load() && !stop_requested_.load()) {
        if (cancel.load()) {
          {
            absl::MutexLock lock(&wake_mu_);
            stop_requested_.store(true);
            wake_cv_.SignalAll();
          }
          absl::Status stopped = StopArms(indices);
          if (!stopped.ok()) spdlog::error("elephant: stop on cancel: {}", std::string(stopped.message()));
          return;
        }
        WaitForStopOr(options_.poll_interval);
      }
    });
  }

  for (const TimelineStep& step : timeline.steps()) {
    if (failure) break;
    if (StopRequested(cancel)) {
      stopped = true;
      break;
    }
    for (size_t k = 0; k < indices.size() && !failure; ++k) {
      if (!step.moves[k]) continue;
      absl::Status sent =
          arms_[indices[k]]->motion->SetAngles(step.targets[k], step.speed_args[k], ReplyDeadline::kLiveness);
      if (!sent.ok()) fail(k, sent);
    }
    if (failure) break;

    // Barrier: every moving arm idle at its target.
    std::vector<size_t> pending;
    double expected_s = 0.0;
    for (size_t k = 0; k < indices.size(); ++k) {
      if (!step.moves[k]) continue;
      pending.push_back(k);
      expected_s = std::max(expected_s, step.expected_duration_s[k]);
    }
    const absl::Time step_started = absl::Now();
    const absl::Time motion_deadline = step_started +
                                       absl::Seconds(options_.motion_timeout_factor * expected_s) +
                                       options_.motion_timeout_margin;
    std::vector<absl::Time> idle_since(indices.size(), absl::InfiniteFuture());
    while (!pending.empty() && !failure && !stopped) {
      if (StopRequested(cancel)) {
        stopped = true;
        break;
      }
      std::vector<size_t> still_pending;
      for (size_t k : pending) {
        Arm& arm = *arms_[indices[k]];
        bool running = false;
        if (options_.completion == MotionCompletion::kPollCheckRunning) {
          absl::StatusOr<bool> check = arm.motion->CheckRunning(ReplyDeadline::kLiveness);
          if (!check.ok()) {
            fail(k, check.status());
            break;
          }
          running = *check;
        } else {
          absl::Status done = arm.motion->WaitCommandDone();
          if (!done.ok()) {
            fail(k, done);
            break;
          }
        }
        if (running) {
          idle_since[k] = absl::InfiniteFuture();
          still_pending.push_back(k);
          continue;
        }
        absl::Status refreshed = RefreshArm(arm, /*with_tool_pose=*/false, ReplyDeadline::kLiveness);
        if (!refreshed.ok()) {
          fail(k, refreshed);
          break;
        }
        double distance = 0.0;
        {
          absl::MutexLock lock(&state_mu_);
          distance = MaxAbsDifference(arm.joints, step.targets[k]);
        }
        if (distance <= options_.arrival_tolerance_rad) continue;
        const absl::Time now = absl::Now();
        if (idle_since[k] == absl::InfiniteFuture()) idle_since[k] = now;
        if (now - idle_since[k] > options_.arrival_grace && !StopRequested(cancel)) {
          fail(k, absl::FailedPreconditionError(
                      absl::StrFormat("idle %.2f deg away from the waypoint at t=%.3f s",
                                      RadiansToDegrees(distance), step.time_s)));
          break;
        }
        still_pending.push_back(k);
      }
      if (failure) break;
      pending.swap(still_pending);
      if (pending.empty()) break;
      if (absl::Now() > motion_deadline) {
        fail(pending.front(),
             absl::DeadlineExceededError(absl::StrFormat(
                 "still moving %.1f s after the step to t=%.3f s began (expected %.2f s)",
                 absl::ToDoubleSeconds(absl::Now() - step_started), step.time_s, expected_s)));
        break;
      }
      WaitForStopOr(options_.poll_interval);
    }
    if (failure || stopped) break;

    // The step's tool events, the i-th event of every arm together (arms acting at once share a settle wait).
    size_t most_events = 0;
    for (const std::vector<bool>& events : step.suction) most_events = std::max(most_events, events.size());
    for (size_t e = 0; e < most_events && !failure; ++e) {
      std::vector<std::pair<size_t, bool>> events;
      for (size_t k = 0; k < indices.size(); ++k) {
        if (e < step.suction[k].size()) events.push_back({k, step.suction[k][e]});
      }
      size_t failed_arm = 0;
      absl::Status done = ToolEvents(indices, events, &failed_arm);
      if (!done.ok()) fail(failed_arm, done);
    }
    if (failure) break;
    report();
  }
  if (!failure && !stopped && StopRequested(cancel)) stopped = true;

  round_done.store(true);
  {
    absl::MutexLock lock(&wake_mu_);
    wake_cv_.SignalAll();
  }
  if (watcher.joinable()) watcher.join();

  // Stop after the last set_angles this thread sent, so a move that crossed a concurrent stop is stopped too.
  // With the short deadline: a controller that stopped answering must not hold up the round's end (the others'
  // task_stop goes out in parallel at once).
  if (stopped || failure) {
    absl::Status halted = StopArms(indices, ReplyDeadline::kLiveness);
    if (!halted.ok()) spdlog::error("elephant: stopping the round's arms: {}", std::string(halted.message()));
  }
  if (failure) MarkFaulted(*arms_[indices[failure->command_arm]], failure->status);
  {
    absl::MutexLock lock(&state_mu_);
    for (int index : indices) arms_[index]->moving = false;
  }
  for (size_t k = 0; k < indices.size(); ++k) {
    if (failure && failure->command_arm == static_cast<int>(k) && IsTransportError(failure->status)) continue;
    absl::Status refreshed = RefreshArm(*arms_[indices[k]], /*with_tool_pose=*/true, ReplyDeadline::kLiveness);
    if (!refreshed.ok())
      spdlog::warn("elephant: final state of '{}': {}", arms_[indices[k]]->options.name,
                   std::string(refreshed.message()));
  }

  RoundResult result;
  result.motion_time_s = absl::ToDoubleSeconds(absl::Now() - start);
  std::string stop_reason = "cancelled";
  {
    absl::MutexLock lock(&state_mu_);
    for (int index : indices) {
      if (arms_[index]->e_stopped)
        stop_reason = absl::StrCat("emergency stop: ", arms_[index]->e_stop_reason);
    }
  }
  const std::vector<ArmStatus> states = SnapshotAll();
  for (size_t i = 0; i < arms_.size(); ++i) {
    ArmRoundResult arm_result;
    arm_result.arm = arms_[i]->options.name;
    arm_result.final_state = states[i];
    const auto listed = std::find(indices.begin(), indices.end(), static_cast<int>(i));
    if (listed == indices.end()) {
      arm_result.outcome = ArmOutcome::kIdle;
    } else if (failure && failure->command_arm == listed - indices.begin()) {
      arm_result.outcome = ArmOutcome::kFaulted;
      arm_result.reason = IsTransportError(failure->status)
                              ? absl::StrCat("controller not responding: ", failure->status.message())
                              : std::string(failure->status.message());
    } else if (failure) {
      arm_result.outcome = ArmOutcome::kStopped;
      arm_result.reason =
          absl::StrCat("stopped because arm '", command.arms[failure->command_arm].arm, "' faulted");
    } else if (stopped) {
      arm_result.outcome = ArmOutcome::kStopped;
      arm_result.reason = stop_reason;
    } else {
      arm_result.outcome = ArmOutcome::kCompleted;
    }
    result.arms.push_back(std::move(arm_result));
  }
  return result;
}

absl::Status ElephantBackend::ToolEvents(const std::vector<int>& indices,
                                         const std::vector<std::pair<size_t, bool>>& events,
                                         size_t* failed_arm) {
  absl::Duration settle = absl::ZeroDuration();
  std::vector<std::pair<size_t, int>> pins_to_clear;  // IO mode: the pin driven, back to 0 after the settle.
  for (const auto& [k, grasp] : events) {
    Arm& arm = *arms_[indices[k]];
    *failed_arm = k;
    const ElephantArmOptions& options = arm.options;
    if (options.tool == ArmTool::kSuction) {
      absl::Status set = arm.motion->SetDigitalOut(options.suction_pin, grasp, ReplyDeadline::kLiveness);
      if (!set.ok()) return set;
      absl::MutexLock lock(&state_mu_);
      arm.gripper = grasp ? GripperStatus::kSuctionOn : GripperStatus::kReleased;
      continue;
    }
    {
      absl::MutexLock lock(&state_mu_);
      arm.jaws_known_open = false;  // Until this command has settled.
    }
    // A structured binding cannot be captured in C++17: name the command first.
    const char* const command = grasp ? "close" : "open";
    auto named = [&](const absl::Status& status) {
      return absl::Status(status.code(), absl::StrCat("arm '", options.name, "': parallel gripper ", command,
                                                      ": ", status.message()));
    };
    if (options.gripper.drive == GripperDrive::kToolIo) {
      // The other pin first, so the two are never on together.
      const int driven = grasp ? kGripperClosePin : kGripperOpenPin;
      const int other = grasp ? kGripperOpenPin : kGripperClosePin;
      absl::Status set = arm.motion->SetDigitalOut(other, false, ReplyDeadline::kLiveness);
      if (set.ok()) set = arm.motion->SetDigitalOut(driven, true, ReplyDeadline::kLiveness);
      if (!set.ok()) return named(set);
      pins_to_clear.push_back({k, driven});
    } else {
      absl::Status set =
          arm.motion->SetGripperState(grasp, options.gripper.speed_percent, ReplyDeadline::kLiveness);
      if (!set.ok()) return named(set);
    }
    settle = std::max(settle, options.gripper.settle);
  }
  if (settle > absl::ZeroDuration()) WaitForStopOr(settle);
  for (const auto& [k, pin] : pins_to_clear) {
    *failed_arm = k;
    Arm& arm = *arms_[indices[k]];
    absl::Status cleared = arm.motion->SetDigitalOut(pin, false, ReplyDeadline::kLiveness);
    if (!cleared.ok()) {
      return absl::Status(cleared.code(), absl::StrCat("arm '", arm.options.name,
                                                       "': parallel gripper: returning tool output ", pin,
                                                       " to 0: ", cleared.message()));
    }
  }
  for (const auto& [k, grasp] : events) {
    Arm& arm = *arms_[indices[k]];
    if (arm.options.tool != ArmTool::kParallelGripper) continue;
    absl::MutexLock lock(&state_mu_);
    arm.gripper = grasp ? GripperStatus::kSuctionOn : GripperStatus::kReleased;
    // A stop cut the settle wait short: the jaws may still be travelling.
    arm.jaws_known_open = !grasp && !stop_requested_.load();
  }
  return absl::OkStatus();
}

}  // namespace exs2d::arm_gateway::elephant
