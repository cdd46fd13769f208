#include "services/arm_gateway/test/arm_backend_conformance.h"

#include <atomic>

#include "gmock/gmock.h"

namespace exs2d::arm_gateway::testing {
namespace {

using ::testing::HasSubstr;

const ArmRoundResult* FindResult(const RoundResult& result, const std::string& arm) {
  for (const ArmRoundResult& r : result.arms) {
    if (r.arm == arm) return &r;
  }
  return nullptr;
}

const ArmStatus* FindState(const std::vector<ArmStatus>& states, const std::string& arm) {
  for (const ArmStatus& s : states) {
    if (s.name == arm) return &s;
  }
  return nullptr;
}

double MaxError(const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return (a - b).cwiseAbs().maxCoeff(); }

}  // namespace

void PrintTo(const ArmBackendConformanceParams& params, std::ostream* os) { *os << params.name; }

std::string ConformanceParamName(const ::testing::TestParamInfo<ArmBackendConformanceParams>& info) {
  return info.param.name;
}

void ArmBackendConformanceTest::SetUp() {
  ASSERT_TRUE(GetParam().make_backend) << "make_backend is required";
  absl::StatusOr<std::unique_ptr<ArmBackend>> backend = GetParam().make_backend();
  ASSERT_TRUE(backend.ok()) << backend.status();
  backend_ = std::move(*backend);
  ASSERT_NE(backend_, nullptr);
}

std::vector<ArmStatus> ArmBackendConformanceTest::States() {
  absl::StatusOr<std::vector<ArmStatus>> states = backend_->GetArmStates();
  EXPECT_TRUE(states.ok()) << states.status();
  return states.ok() ? *states : std::vector<ArmStatus>{};
}

Eigen::VectorXd ArmBackendConformanceTest::TargetFor(const ArmStatus& state) const {
  if (GetParam().make_target) return GetParam().make_target(state);
  return state.joint_positions_rad + Eigen::VectorXd::Constant(state.joint_positions_rad.size(), 0.1);
}

ArmMotion ArmBackendConformanceTest::MoveToTarget(const ArmStatus& state) const {
  const Eigen::VectorXd start = state.joint_positions_rad;
  const Eigen::VectorXd target = TargetFor(state);
  const double duration = GetParam().round_duration_s;
  ArmMotion motion;
  motion.arm = state.name;
  motion.subtask_id = "conformance";
  motion.waypoints = {{0.0, start}, {duration / 2, (start + target) / 2}, {duration, target}};
  return motion;
}

TEST_P(ArmBackendConformanceTest, ListsEveryArmWithNamesAndJointCounts) {
  EXPECT_EQ(backend_->backend_name(), GetParam().expected_backend_name);
  const std::vector<ArmStatus> states = States();
  ASSERT_EQ(states.size(), GetParam().expected_arms.size());
  for (size_t i = 0; i < states.size(); ++i) {
    const auto& [name, dof] = GetParam().expected_arms[i];
    EXPECT_EQ(states[i].name, name);
    EXPECT_EQ(static_cast<int>(states[i].joint_names.size()), dof) << name;
    EXPECT_EQ(states[i].joint_positions_rad.size(), dof) << name;
    EXPECT_TRUE(states[i].joint_positions_rad.allFinite()) << name;
    EXPECT_FALSE(states[i].faulted) << name << ": " << states[i].fault_reason;
    EXPECT_FALSE(states[i].e_stopped) << name;
    EXPECT_FALSE(states[i].moving) << name;
    EXPECT_EQ(states[i].gripper, GripperStatus::kReleased) << name;
  }
}

TEST_P(ArmBackendConformanceTest, RoundReachesItsTargetOnEveryArm) {
  const std::vector<ArmStatus> before = States();
  RoundCommand command;
  for (const ArmStatus& state : before) command.arms.push_back(MoveToTarget(state));
  std::atomic<bool> cancel{false};
  absl::StatusOr<RoundResult> result = backend_->ExecuteRound(command, cancel, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(result->arms.size(), before.size());
  const std::vector<ArmStatus> after = States();
  for (const ArmStatus& state : before) {
    const ArmRoundResult* arm = FindResult(*result, state.name);
    ASSERT_NE(arm, nullptr) << state.name;
    EXPECT_EQ(arm->outcome, ArmOutcome::kCompleted) << state.name << ": " << arm->reason;
    const Eigen::VectorXd target = TargetFor(state);
    EXPECT_LE(MaxError(arm->final_state.joint_positions_rad, target), GetParam().position_tolerance_rad)
        << state.name;
    const ArmStatus* now = FindState(after, state.name);
    ASSERT_NE(now, nullptr);
    EXPECT_LE(MaxError(now->joint_positions_rad, target), GetParam().position_tolerance_rad) << state.name;
    EXPECT_FALSE(now->moving);
  }
}

TEST_P(ArmBackendConformanceTest, ArmsNotCommandedStayIdle) {
  const std::vector<ArmStatus> before = States();
  if (before.size() < 2) GTEST_SKIP() << "needs two arms";
  RoundCommand command;
  command.arms.push_back(MoveToTarget(before[0]));
  std::atomic<bool> cancel{false};
  absl::StatusOr<RoundResult> result = backend_->ExecuteRound(command, cancel, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  const ArmRoundResult* other = FindResult(*result, before[1].name);
  ASSERT_NE(other, nullptr);
  EXPECT_EQ(other->outcome, ArmOutcome::kIdle);
  const std::vector<ArmStatus> after = States();
  const ArmStatus* now = FindState(after, before[1].name);
  ASSERT_NE(now, nullptr);
  EXPECT_LE(MaxError(now->joint_positions_rad, before[1].joint_positions_rad),
            GetParam().position_tolerance_rad);
}

TEST_P(ArmBackendConformanceTest, SuctionEventsShowInTheGripperState) {
  const std::vector<ArmStatus> before = States();
  ASSERT_FALSE(before.empty());
  RoundCommand grasp;
  grasp.arms.push_back(MoveToTarget(before[0]));
  grasp.arms[0].gripper_actions = {{GetParam().round_duration_s, true}};
  std::atomic<bool> cancel{false};
  absl::StatusOr<RoundResult> grasped = backend_->ExecuteRound(grasp, cancel, nullptr);
  ASSERT_TRUE(grasped.ok()) << grasped.status();
  const std::vector<ArmStatus> after_grasp = States();
  const ArmStatus* on = FindState(after_grasp, before[0].name);
  ASSERT_NE(on, nullptr);
  EXPECT_NE(on->gripper, GripperStatus::kReleased);

  // Release in place: a single-waypoint trajectory with an event at its time.
  RoundCommand release;
  ArmMotion hold;
  hold.arm = on->name;
  hold.waypoints = {{0.0, on->joint_positions_rad}};
  hold.gripper_actions = {{0.0, false}};
  release.arms.push_back(hold);
  absl::StatusOr<RoundResult> released = backend_->ExecuteRound(release, cancel, nullptr);
  ASSERT_TRUE(released.ok()) << released.status();
  const std::vector<ArmStatus> after_release = States();
  const ArmStatus* off = FindState(after_release, before[0].name);
  ASSERT_NE(off, nullptr);
  EXPECT_EQ(off->gripper, GripperStatus::kReleased);
  EXPECT_TRUE(off->held_object_id.empty());
}

TEST_P(ArmBackendConformanceTest, EmergencyStopLatchesAndRefusesMotionUntilReset) {
  ASSERT_TRUE(backend_->EmergencyStop("conformance test").ok());
  std::vector<ArmStatus> states = States();
  for (const ArmStatus& state : states) EXPECT_TRUE(state.e_stopped) << state.name;
  RoundCommand command;
  command.arms.push_back(MoveToTarget(states[0]));
  std::atomic<bool> cancel{false};
  absl::StatusOr<RoundResult> refused = backend_->ExecuteRound(command, cancel, nullptr);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition) << refused.status();

  ASSERT_TRUE(backend_->ResetFault("").ok());
  states = States();
  for (const ArmStatus& state : states) {
    EXPECT_FALSE(state.e_stopped) << state.name;
    EXPECT_FALSE(state.faulted) << state.name;
  }
  command.arms = {MoveToTarget(states[0])};
  absl::StatusOr<RoundResult> moved = backend_->ExecuteRound(command, cancel, nullptr);
  ASSERT_TRUE(moved.ok()) << moved.status();
  EXPECT_EQ(FindResult(*moved, states[0].name)->outcome, ArmOutcome::kCompleted);
}

TEST_P(ArmBackendConformanceTest, CancelDuringARoundStopsIt) {
  const std::vector<ArmStatus> before = States();
  RoundCommand command;
  for (const ArmStatus& state : before) command.arms.push_back(MoveToTarget(state));
  std::atomic<bool> cancel{false};
  auto cancel_once_moving = [&](const RoundProgress& progress) {
    if (progress.elapsed_s > 0.0) cancel.store(true);
  };
  absl::StatusOr<RoundResult> result = backend_->ExecuteRound(command, cancel, cancel_once_moving);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_TRUE(cancel.load()) << "the progress callback was never called during motion";
  for (const ArmStatus& state : before) {
    const ArmRoundResult* arm = FindResult(*result, state.name);
    ASSERT_NE(arm, nullptr);
    EXPECT_EQ(arm->outcome, ArmOutcome::kStopped) << state.name;
    EXPECT_GT(MaxError(arm->final_state.joint_positions_rad, TargetFor(state)),
              GetParam().position_tolerance_rad)
        << state.name << " reached its target although the round was cancelled";
  }
  // A cancel is not an e-stop: the next round runs.
  const std::vector<ArmStatus> now = States();
  for (const ArmStatus& state : now) EXPECT_FALSE(state.e_stopped) << state.name;
  RoundCommand next;
  next.arms.push_back(MoveToTarget(now[0]));
  std::atomic<bool> no_cancel{false};
  absl::StatusOr<RoundResult> moved = backend_->ExecuteRound(next, no_cancel, nullptr);
  ASSERT_TRUE(moved.ok()) << moved.status();
  EXPECT_EQ(FindResult(*moved, now[0].name)->outcome, ArmOutcome::kCompleted);
}

TEST_P(ArmBackendConformanceTest, EmergencyStopDuringARoundStopsAndLatches) {
  const std::vector<ArmStatus> before = States();
  RoundCommand command;
  for (const ArmStatus& state : before) command.arms.push_back(MoveToTarget(state));
  std::atomic<bool> cancel{false};
  bool stopped = false;
  auto stop_once_moving = [&](const RoundProgress& progress) {
    if (progress.elapsed_s > 0.0 && !stopped) {
      stopped = true;
      EXPECT_TRUE(backend_->EmergencyStop("conformance: stop during round").ok());
    }
  };
  absl::StatusOr<RoundResult> result = backend_->ExecuteRound(command, cancel, stop_once_moving);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_TRUE(stopped);
  for (const ArmStatus& state : before) {
    const ArmRoundResult* arm = FindResult(*result, state.name);
    ASSERT_NE(arm, nullptr);
    EXPECT_EQ(arm->outcome, ArmOutcome::kStopped) << state.name;
    EXPECT_GT(MaxError(arm->final_state.joint_positions_rad, TargetFor(state)),
              GetParam().position_tolerance_rad);
  }
  for (const ArmStatus& state : States()) EXPECT_TRUE(state.e_stopped) << state.name;
  absl::StatusOr<RoundResult> refused = backend_->ExecuteRound(command, cancel, nullptr);
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kFailedPrecondition);
}

// Issue 17 point 10: an unknown arm is NOT_FOUND in every backend and RPC (GetArmState already was); a
// malformed command for a known arm stays INVALID_ARGUMENT (MalformedPointsAreInvalidArgument).
TEST_P(ArmBackendConformanceTest, UnknownArmIsNotFound) {
  const std::vector<ArmStatus> states = States();
  ArmMotion motion = MoveToTarget(states[0]);
  motion.arm = "no_such_arm";
  RoundCommand command;
  command.arms.push_back(motion);
  std::atomic<bool> cancel{false};
  absl::StatusOr<RoundResult> result = backend_->ExecuteRound(command, cancel, nullptr);
  EXPECT_EQ(result.status().code(), absl::StatusCode::kNotFound) << result.status();
  EXPECT_THAT(std::string(result.status().message()), HasSubstr("no_such_arm"));
  const absl::Status reset = backend_->ResetFault("no_such_arm");
  EXPECT_EQ(reset.code(), absl::StatusCode::kNotFound) << reset;
  EXPECT_THAT(std::string(reset.message()), HasSubstr("no_such_arm"));
  // A known arm listed twice is a malformed command, not a missing arm.
  RoundCommand twice;
  twice.arms.push_back(MoveToTarget(states[0]));
  twice.arms.push_back(MoveToTarget(states[0]));
  EXPECT_EQ(backend_->ExecuteRound(twice, cancel, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_P(ArmBackendConformanceTest, MalformedPointsAreInvalidArgument) {
  const std::vector<ArmStatus> states = States();
  std::atomic<bool> cancel{false};

  RoundCommand wrong_size;
  wrong_size.arms.push_back(MoveToTarget(states[0]));
  wrong_size.arms[0].waypoints[1].positions_rad = Eigen::VectorXd::Zero(2);
  EXPECT_EQ(backend_->ExecuteRound(wrong_size, cancel, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);

  RoundCommand unordered;
  unordered.arms.push_back(MoveToTarget(states[0]));
  unordered.arms[0].waypoints[2].time_s = unordered.arms[0].waypoints[1].time_s;
  EXPECT_EQ(backend_->ExecuteRound(unordered, cancel, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);

  RoundCommand empty;
  empty.arms.push_back(MoveToTarget(states[0]));
  empty.arms[0].waypoints.clear();
  EXPECT_EQ(backend_->ExecuteRound(empty, cancel, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);

  // Nothing moved.
  const std::vector<ArmStatus> after = States();
  const ArmStatus* now = FindState(after, states[0].name);
  ASSERT_NE(now, nullptr);
  EXPECT_LE(MaxError(now->joint_positions_rad, states[0].joint_positions_rad),
            GetParam().position_tolerance_rad);
}

TEST_P(ArmBackendConformanceTest, ProgressReportsElapsedTimeInOrder) {
  const std::vector<ArmStatus> before = States();
  RoundCommand command;
  for (const ArmStatus& state : before) command.arms.push_back(MoveToTarget(state));
  std::vector<double> elapsed;
  std::atomic<bool> cancel{false};
  absl::StatusOr<RoundResult> result =
      backend_->ExecuteRound(command, cancel, [&](const RoundProgress& progress) {
        elapsed.push_back(progress.elapsed_s);
        EXPECT_EQ(progress.arms.size(), before.size());
      });
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_GE(elapsed.size(), 2u);
  for (size_t i = 1; i < elapsed.size(); ++i) EXPECT_GE(elapsed[i], elapsed[i - 1]) << i;
  if (GetParam().takes_time) {
    EXPECT_GT(elapsed.back(), elapsed.front());
  }
}

TEST_P(ArmBackendConformanceTest, CaptureReturnsAFrameOrUnimplemented) {
  absl::StatusOr<CapturedFrame> frame = backend_->Capture();
  if (!GetParam().supports_capture) {
    EXPECT_EQ(frame.status().code(), absl::StatusCode::kUnimplemented);
    return;
  }
  ASSERT_TRUE(frame.ok()) << frame.status();
  EXPECT_EQ(frame->color_rgb8.cols, frame->intrinsics.width_px);
  EXPECT_EQ(frame->color_rgb8.rows, frame->intrinsics.height_px);
  EXPECT_EQ(frame->color_rgb8.type(), CV_8UC3);
  EXPECT_EQ(frame->depth_m.cols, frame->intrinsics.width_px);
  EXPECT_EQ(frame->depth_m.rows, frame->intrinsics.height_px);
  EXPECT_EQ(frame->depth_m.type(), CV_32FC1);
}

GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ArmBackendConformanceTest);

}  // namespace exs2d::arm_gateway::testing
