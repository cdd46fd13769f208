#include "services/arm_gateway/backends/elephant/elephant_backend.h"

#include <algorithm>
#include <atomic>
#include <memory>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/backends/elephant/pro630_wire.h"
#include "services/arm_gateway/backends/elephant/test/fake_pro630_controller.h"

namespace exs2d::arm_gateway::elephant {
namespace {

using ::testing::ElementsAre;
using testing::FakePro630Controller;
using testing::FakePro630Options;
using testing::FaultKind;
using ::testing::HasSubstr;
using testing::RecordedCommand;

Eigen::VectorXd Degrees(std::initializer_list<double> values) {
  Eigen::VectorXd q(values.size());
  int i = 0;
  for (double v : values) q[i++] = DegreesToRadians(v);
  return q;
}

const Eigen::VectorXd kUpright = Degrees({0, -90, 0, -90, 0, 0});

// Command texts of one controller, without the trailing newline, optionally only those named.
std::vector<std::string> Texts(const FakePro630Controller& controller, const std::string& only = "") {
  std::vector<std::string> texts;
  for (const RecordedCommand& command : controller.commands()) {
    if (!only.empty() && command.name != only) continue;
    std::string text = command.text;
    if (!text.empty() && text.back() == '\n') text.pop_back();
    texts.push_back(text);
  }
  return texts;
}

class ElephantBackendTest : public ::testing::Test {
 protected:
  void StartControllers(double time_scale = 10.0,
                        testing::FakeGripperMode gripper_mode = testing::FakeGripperMode::kIo) {
    FakePro630Options options;
    options.time_scale = time_scale;
    options.gripper_mode = gripper_mode;
    for (int i = 0; i < 2; ++i) {
      auto controller = FakePro630Controller::Create(options);
      ASSERT_TRUE(controller.ok()) << controller.status();
      controllers_.push_back(std::move(*controller));
    }
  }

  ElephantBackendOptions Options() const {
    ElephantBackendOptions options;
    const char* names[] = {"left", "right"};
    for (int i = 0; i < 2; ++i) {
      ElephantArmOptions arm;
      arm.name = names[i];
      arm.base_in_world.translation() = Eigen::Vector3d(0.0, i == 0 ? 0.25 : -0.25, 0.0);
      arm.controller.host = "127.0.0.1";
      arm.controller.port = controllers_[i]->port();
      arm.controller.command_timeout = absl::Seconds(5);
      arm.suction_pin = i == 0 ? 0 : 2;
      options.arms.push_back(arm);
    }
    options.poll_interval = absl::Milliseconds(2);
    return options;
  }

  void Create(const ElephantBackendOptions& options) {
    auto backend = ElephantBackend::Create(options);
    ASSERT_TRUE(backend.ok()) << backend.status();
    backend_ = std::move(*backend);
    for (auto& controller : controllers_) controller->ClearRecords();
  }

  static ArmMotion Move(const std::string& arm, std::vector<std::pair<double, Eigen::VectorXd>> points) {
    ArmMotion motion;
    motion.arm = arm;
    for (auto& [t, q] : points) motion.waypoints.push_back({t, q});
    return motion;
  }

  std::vector<std::unique_ptr<FakePro630Controller>> controllers_;
  std::unique_ptr<ElephantBackend> backend_;
  std::atomic<bool> no_cancel_{false};
};

TEST_F(ElephantBackendTest, StartupChecksStateAndPowersOnOnlyWhenNeeded) {
  StartControllers();
  controllers_[1]->SetPowered(false);
  auto backend = ElephantBackend::Create(Options());
  ASSERT_TRUE(backend.ok()) << backend.status();
  EXPECT_THAT(Texts(*controllers_[0]), ElementsAre("state_check()", "get_angles()", "get_coords()"));
  EXPECT_THAT(Texts(*controllers_[1]), ElementsAre("state_check()", "power_on()", "state_on()",
                                                   "state_check()", "get_angles()", "get_coords()"));
  EXPECT_TRUE(controllers_[1]->enabled());
}

TEST_F(ElephantBackendTest, StatesUseGetCoordsWithoutFkAndTheModelWithIt) {
  StartControllers();
  ElephantBackendOptions options = Options();
  Eigen::Isometry3d tool_in_flange = Eigen::Isometry3d::Identity();
  tool_in_flange.translation() = Eigen::Vector3d(0.0, 0.0, 0.1);
  options.arms[0].tool_in_flange = tool_in_flange;
  Eigen::Isometry3d fixed = Eigen::Isometry3d::Identity();
  fixed.translation() = Eigen::Vector3d(0.3, 0.0, 0.2);
  options.arms[1].tool_pose_in_base = [fixed](const Eigen::VectorXd&) { return fixed; };
  Create(options);
  auto states = backend_->GetArmStates();
  ASSERT_TRUE(states.ok()) << states.status();
  ASSERT_EQ(states->size(), 2u);
  EXPECT_EQ((*states)[0].name, "left");
  EXPECT_THAT((*states)[0].joint_names,
              ElementsAre("joint1", "joint2", "joint3", "joint4", "joint5", "joint6"));
  EXPECT_TRUE((*states)[0].joint_positions_rad.isApprox(kUpright, 1e-9));
  // Upright flange (0, 0.141, 0.835) in the base, its z axis... expressed in world via the base at y = +0.25.
  const Eigen::Isometry3d flange =
      WireCoordsToPose(FakePro630Controller::ForwardKinematicsMmDeg({0, -90, 0, -90, 0, 0}));
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.translation() = Eigen::Vector3d(0.0, 0.25, 0.0);
  expected = expected * flange * tool_in_flange;
  EXPECT_TRUE((*states)[0].tool_pose_world.isApprox(expected, 1e-6));
  EXPECT_TRUE((*states)[1].tool_pose_world.translation().isApprox(Eigen::Vector3d(0.3, -0.25, 0.2)));
  EXPECT_THAT(Texts(*controllers_[0]), ElementsAre("get_angles()", "get_coords()"));
  EXPECT_THAT(Texts(*controllers_[1]), ElementsAre("get_angles()"));
}

// A camera double (the camera is outside this backend: services/arm_gateway/camera/ tests the real ones).
class ScriptedCamera final : public camera::Camera {
 public:
  absl::string_view driver_name() const override { return "scripted"; }
  absl::StatusOr<CapturedFrame> Capture() override {
    if (!next_status.ok()) return next_status;
    CapturedFrame frame;
    frame.color_rgb8 = cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3));
    frame.depth_m = cv::Mat(3, 4, CV_32FC1, cv::Scalar(0.8f));
    frame.intrinsics.width_px = 4;
    frame.intrinsics.height_px = 3;
    return frame;
  }
  absl::Status next_status;
};

TEST_F(ElephantBackendTest, CaptureGoesThroughTheConfiguredCameraAndPassesItsErrorsOn) {
  StartControllers();
  ElephantBackendOptions options = Options();
  options.no_camera_reason = "camera.driver: the cell file names no camera driver";
  Create(options);
  absl::StatusOr<CapturedFrame> none = backend_->Capture();
  EXPECT_EQ(none.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(none.status().message(), HasSubstr("camera.driver"));

  auto camera = std::make_shared<ScriptedCamera>();
  options.camera = camera;
  Create(options);
  absl::StatusOr<CapturedFrame> frame = backend_->Capture();
  ASSERT_TRUE(frame.ok()) << frame.status();
  EXPECT_FLOAT_EQ(frame->depth_m.at<float>(1, 1), 0.8f);
  camera->next_status = absl::UnavailableError("camera device /dev/video4: no new frame");
  EXPECT_EQ(backend_->Capture().status().code(), absl::StatusCode::kUnavailable);
}

TEST_F(ElephantBackendTest, RoundSendsSetAnglesWithMappedSpeedAndWaitsForArrival) {
  StartControllers();
  Create(Options());
  RoundCommand command;
  // J1 +5.73 deg (0.1 rad) in 0.5 s: 0.2 rad/s of 1.885 full scale -> ceil(212.2) = 213.
  Eigen::VectorXd target = kUpright;
  target[0] += 0.1;
  command.arms = {Move("left", {{0.0, kUpright}, {0.5, target}})};
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[0].outcome, ArmOutcome::kCompleted);
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kIdle);
  EXPECT_THAT(Texts(*controllers_[0], "set_angles"),
              ElementsAre("set_angles(5.73,-90.0,0.0,-90.0,0.0,0.0,213)"));
  const std::vector<std::string> texts = Texts(*controllers_[0]);
  EXPECT_EQ(texts.front(), "get_angles()");
  EXPECT_EQ(texts[1], "set_angles(5.73,-90.0,0.0,-90.0,0.0,0.0,213)");
  EXPECT_NE(std::find(texts.begin(), texts.end(), "check_running()"), texts.end());
  EXPECT_TRUE(Texts(*controllers_[1]).empty()) << "an arm not in the round got commands";
  EXPECT_NEAR(controllers_[0]->angles_deg()[0], 5.73, 1e-3);
  EXPECT_NEAR(result->arms[0].final_state.joint_positions_rad[0], DegreesToRadians(5.73), 1e-6);
}

TEST_F(ElephantBackendTest, BarrierNoArmStartsTheNextWaypointBeforeBothFinished) {
  StartControllers(/*time_scale=*/5.0);
  Create(Options());
  // Different joint distances per arm so the arms finish at different times on every step.
  std::vector<std::pair<double, Eigen::VectorXd>> left, right;
  for (int k = 0; k <= 4; ++k) {
    Eigen::VectorXd l = kUpright, r = kUpright;
    l[0] += 0.04 * k;
    r[0] -= (k % 2 == 0 ? 0.01 : 0.06) * (k == 0 ? 0 : 1);
    left.push_back({0.2 * k, l});
    right.push_back({0.2 * k, r});
  }
  RoundCommand command;
  command.arms = {Move("left", left), Move("right", right)};
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  const auto left_motions = controllers_[0]->motions();
  const auto right_motions = controllers_[1]->motions();
  ASSERT_EQ(left_motions.size(), 4u);
  ASSERT_EQ(right_motions.size(), 4u);
  for (size_t k = 0; k + 1 < 4; ++k) {
    const absl::Time both_finished = std::max(left_motions[k].end, right_motions[k].end);
    EXPECT_GE(left_motions[k + 1].received, both_finished) << "left started step " << k + 1 << " early";
    EXPECT_GE(right_motions[k + 1].received, both_finished) << "right started step " << k + 1 << " early";
    EXPECT_FALSE(left_motions[k].stopped);
    EXPECT_FALSE(right_motions[k].stopped);
  }
}

TEST_F(ElephantBackendTest, SuctionEventFiresAtItsWaypointBetweenMoves) {
  StartControllers();
  Create(Options());
  Eigen::VectorXd down = kUpright, up = kUpright;
  down[1] += 0.05;
  RoundCommand command;
  command.arms = {Move("right", {{0.0, kUpright}, {0.3, down}, {0.6, up}})};
  command.arms[0].gripper_actions = {{0.3, true}};
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  std::vector<std::string> relevant;
  for (const std::string& text : Texts(*controllers_[1])) {
    if (text.rfind("set_", 0) == 0) relevant.push_back(text);
  }
  ASSERT_EQ(relevant.size(), 3u);
  EXPECT_THAT(relevant[0], HasSubstr("set_angles(0.0,-87.135"));
  EXPECT_EQ(relevant[1], "set_digital_out(2,1)");
  EXPECT_THAT(relevant[2], HasSubstr("set_angles(0.0,-90.0"));
  EXPECT_TRUE(controllers_[1]->digital_out(2));
  EXPECT_EQ(result->arms[1].final_state.gripper, GripperStatus::kSuctionOn);
  EXPECT_FALSE(result->arms[1].holding_object);
}

// A move of about 90 deg at speed argument 1: far longer than any test, so only a stop ends it.
RoundCommand LongMove() {
  Eigen::VectorXd far = kUpright;
  far[0] += M_PI / 2;
  RoundCommand command;
  ArmMotion left;
  left.arm = "left";
  left.waypoints = {{0.0, kUpright}, {100000.0, far}};
  ArmMotion right = left;
  right.arm = "right";
  command.arms = {left, right};
  return command;
}

TEST_F(ElephantBackendTest, EmergencyStopDuringALongPolledMoveReachesTheControllerPromptly) {
  StartControllers(/*time_scale=*/1.0);
  Create(Options());
  absl::StatusOr<RoundResult> result;
  std::thread round([&] { result = backend_->ExecuteRound(LongMove(), no_cancel_, nullptr); });
  ASSERT_TRUE(controllers_[0]->WaitForCommand("check_running", 1, absl::Seconds(10)));
  ASSERT_TRUE(controllers_[1]->WaitForCommand("check_running", 1, absl::Seconds(10)));
  EXPECT_TRUE(backend_->EmergencyStop("operator").ok());
  round.join();
  ASSERT_TRUE(result.ok()) << result.status();
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(result->arms[i].outcome, ArmOutcome::kStopped);
    EXPECT_THAT(result->arms[i].reason, HasSubstr("operator"));
    const auto motions = controllers_[i]->motions();
    ASSERT_EQ(motions.size(), 1u);
    EXPECT_TRUE(motions[0].stopped) << "the move ran to its end instead of being stopped";
    const std::vector<std::string> texts = Texts(*controllers_[i]);
    const auto set = std::find(texts.begin(), texts.end(), "set_angles(90.0,-90.0,0.0,-90.0,0.0,0.0,1)");
    const auto stop = std::find(texts.begin(), texts.end(), "task_stop()");
    ASSERT_NE(set, texts.end());
    ASSERT_NE(stop, texts.end());
    EXPECT_LT(set, stop);
    EXPECT_EQ(std::count(stop, texts.end(), "set_angles(90.0,-90.0,0.0,-90.0,0.0,0.0,1)"), 0);
  }
  EXPECT_TRUE((*backend_->GetArmStates())[0].e_stopped);
}

TEST_F(ElephantBackendTest, StopIsNotQueuedBehindWaitCommandDone) {
  StartControllers(/*time_scale=*/1.0);
  ElephantBackendOptions options = Options();
  options.completion = MotionCompletion::kWaitCommandDone;
  options.separate_stop_connection = true;
  Create(options);
  absl::StatusOr<RoundResult> result;
  std::thread round([&] { result = backend_->ExecuteRound(LongMove(), no_cancel_, nullptr); });
  // The round thread is now blocked inside wait_command_done() on the motion connection.
  ASSERT_TRUE(controllers_[0]->WaitForCommand("wait_command_done", 1, absl::Seconds(10)));
  EXPECT_TRUE(backend_->EmergencyStop("operator").ok());
  round.join();
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[0].outcome, ArmOutcome::kStopped);
  const auto commands = controllers_[0]->commands();
  int wait_connection = 0;
  int stop_connection = 0;
  for (const RecordedCommand& command : commands) {
    if (command.name == "wait_command_done" && wait_connection == 0) wait_connection = command.connection;
    if (command.name == "task_stop" && stop_connection == 0) stop_connection = command.connection;
  }
  EXPECT_NE(stop_connection, 0);
  EXPECT_NE(stop_connection, wait_connection) << "task_stop went over the blocked connection";
  const auto motions = controllers_[0]->motions();
  ASSERT_EQ(motions.size(), 1u);
  EXPECT_TRUE(motions[0].stopped);
}

TEST_F(ElephantBackendTest, CancelWhileBlockedInWaitCommandDoneStopsTheArms) {
  StartControllers(/*time_scale=*/1.0);
  ElephantBackendOptions options = Options();
  options.completion = MotionCompletion::kWaitCommandDone;
  options.separate_stop_connection = true;
  Create(options);
  std::atomic<bool> cancel{false};
  absl::StatusOr<RoundResult> result;
  std::thread round([&] { result = backend_->ExecuteRound(LongMove(), cancel, nullptr); });
  ASSERT_TRUE(controllers_[0]->WaitForCommand("wait_command_done", 1, absl::Seconds(10)));
  cancel.store(true);
  round.join();
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[0].outcome, ArmOutcome::kStopped);
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kStopped);
  EXPECT_TRUE(controllers_[0]->motions()[0].stopped);
  EXPECT_TRUE(controllers_[1]->motions()[0].stopped);
  EXPECT_FALSE((*backend_->GetArmStates())[0].e_stopped) << "a cancel must not latch an e-stop";
}

TEST_F(ElephantBackendTest, ControllerRefusalFaultsThatArmAndStopsTheOther) {
  StartControllers();
  Create(Options());
  controllers_[1]->InjectFault(
      {"set_angles", FaultKind::kReplaceReply, "set_angles:error collision detected"});
  Eigen::VectorXd target = kUpright;
  target[0] += 0.05;
  RoundCommand command;
  command.arms = {Move("left", {{0.0, kUpright}, {0.3, target}}),
                  Move("right", {{0.0, kUpright}, {0.3, target}})};
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kFaulted);
  EXPECT_THAT(result->arms[1].reason, HasSubstr("collision detected"));
  EXPECT_EQ(result->arms[0].outcome, ArmOutcome::kStopped);
  EXPECT_THAT(Texts(*controllers_[0]), ::testing::Contains("task_stop()"));
  auto states = *backend_->GetArmStates();
  EXPECT_TRUE(states[1].faulted);
  EXPECT_FALSE(states[0].faulted);
  // Refuses motion until ResetFault, which re-runs the start-up check.
  command.arms = {Move("right", {{0.0, kUpright}})};
  EXPECT_EQ(backend_->ExecuteRound(command, no_cancel_, nullptr).status().code(),
            absl::StatusCode::kFailedPrecondition);
  controllers_[1]->ClearRecords();
  ASSERT_TRUE(backend_->ResetFault("right").ok());
  EXPECT_EQ(Texts(*controllers_[1]).front(), "state_check()");
  EXPECT_FALSE((*backend_->GetArmStates())[1].faulted);
}

TEST_F(ElephantBackendTest, MissingReplyMidRoundFaultsThatArmAndStopsTheOtherWithPerArmResults) {
  StartControllers();
  ElephantBackendOptions options = Options();
  options.arms[0].controller.liveness_timeout = absl::Milliseconds(200);
  Create(options);
  controllers_[0]->InjectFault({"check_running", FaultKind::kNoReply, ""});
  Eigen::VectorXd target = kUpright;
  target[0] += 0.05;
  RoundCommand command;
  command.arms = {Move("left", {{0.0, kUpright}, {0.3, target}}),
                  Move("right", {{0.0, kUpright}, {0.3, target}})};
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[0].outcome, ArmOutcome::kFaulted);
  EXPECT_THAT(result->arms[0].reason, HasSubstr("not responding"));
  EXPECT_THAT(result->arms[0].reason, HasSubstr("check_running"));
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kStopped);
  EXPECT_THAT(result->arms[1].reason, HasSubstr("'left' faulted"));
  auto states = *backend_->GetArmStates();
  EXPECT_TRUE(states[0].faulted);
  EXPECT_THAT(states[0].fault_reason, HasSubstr("check_running"));
  EXPECT_THAT(Texts(*controllers_[1]), ::testing::Contains("task_stop()"));
  EXPECT_TRUE(backend_->ResetFault("").ok());
}

// Issue 15 point 7: a controller that stops answering mid-round (frozen, off the network, or answering garbage)
// is noticed within the liveness deadline, not the long command timeout; the other arm is stopped mid-move and
// the round is per-arm results (that arm FAULTED, the other STOPPED), not an RPC error.
class ElephantLivenessTest : public ElephantBackendTest,
                             public ::testing::WithParamInterface<testing::Responsiveness> {};

TEST_P(ElephantLivenessTest, UnresponsiveControllerMidRoundFaultsItAndStopsTheOtherArmAtOnce) {
  StartControllers(/*time_scale=*/1.0);
  ElephantBackendOptions options = Options();
  for (ElephantArmOptions& arm : options.arms) {
    arm.controller.command_timeout = absl::Seconds(20);  // The long timeout must not be what notices it.
    arm.controller.liveness_timeout = absl::Milliseconds(250);
  }
  Create(options);
  Eigen::VectorXd target = kUpright;
  target[0] += 0.4;  // About 2 s of motion for both arms.
  RoundCommand command;
  command.arms = {Move("left", {{0.0, kUpright}, {2.0, target}}),
                  Move("right", {{0.0, kUpright}, {2.0, target}})};
  absl::Time failed_at;
  std::thread saboteur([&] {
    // Both arms are moving once the right arm has its set_angles.
    ASSERT_TRUE(controllers_[1]->WaitForCommand("set_angles", 1, absl::Seconds(10)));
    failed_at = absl::Now();
    controllers_[0]->SetResponsiveness(GetParam());
  });
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  const absl::Time returned_at = absl::Now();
  saboteur.join();
  ASSERT_TRUE(result.ok()) << "an unresponsive controller is a per-arm result, not an RPC error: "
                           << result.status();
  ASSERT_EQ(result->arms.size(), 2u);
  EXPECT_EQ(result->arms[0].outcome, ArmOutcome::kFaulted);
  EXPECT_THAT(result->arms[0].reason, HasSubstr("not responding"));
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kStopped);
  // The right arm was told to stop, and stopped short of its target.
  const std::vector<RecordedCommand> right = controllers_[1]->commands();
  auto stop = std::find_if(right.begin(), right.end(),
                           [](const RecordedCommand& c) { return c.name == "task_stop"; });
  ASSERT_NE(stop, right.end());
  EXPECT_LT(stop->received - failed_at, absl::Seconds(5)) << "noticed by the liveness deadline (250 ms), far "
                                                             "below the 20 s command timeout";
  EXPECT_LT(returned_at - failed_at, absl::Seconds(5));
  ASSERT_FALSE(controllers_[1]->motions().empty());
  EXPECT_TRUE(controllers_[1]->motions().back().stopped);
  EXPECT_LT(controllers_[1]->angles_deg()[0], RadiansToDegrees(target[0]) - 1.0);
  // ListArms answers promptly too (the faulted arm is asked with the liveness deadline) and shows the fault.
  const absl::Time before_states = absl::Now();
  auto states = backend_->GetArmStates();
  ASSERT_TRUE(states.ok());
  EXPECT_LT(absl::Now() - before_states, absl::Seconds(5));
  EXPECT_TRUE((*states)[0].faulted);
  EXPECT_FALSE((*states)[1].faulted);
  // Once the controller answers again, ResetFault clears the fault.
  controllers_[0]->SetResponsiveness(testing::Responsiveness::kNormal);
  EXPECT_TRUE(backend_->ResetFault("left").ok());
}

INSTANTIATE_TEST_SUITE_P(Freeze_Drop_Garbage, ElephantLivenessTest,
                         ::testing::Values(testing::Responsiveness::kFrozen, testing::Responsiveness::kDisconnected,
                                           testing::Responsiveness::kGarbage));

TEST_F(ElephantBackendTest, ControllerSilentAtTheStartOfARoundIsAFaultedResultAndNothingMoves) {
  StartControllers();
  ElephantBackendOptions options = Options();
  options.arms[1].controller.liveness_timeout = absl::Milliseconds(100);
  Create(options);
  controllers_[1]->SetResponsiveness(testing::Responsiveness::kFrozen);
  Eigen::VectorXd target = kUpright;
  target[0] += 0.05;
  RoundCommand command;
  command.arms = {Move("left", {{0.0, kUpright}, {0.3, target}}),
                  Move("right", {{0.0, kUpright}, {0.3, target}})};
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kFaulted);
  EXPECT_EQ(result->arms[0].outcome, ArmOutcome::kStopped);
  EXPECT_THAT(Texts(*controllers_[0], "set_angles"), ::testing::IsEmpty());
  controllers_[1]->SetResponsiveness(testing::Responsiveness::kNormal);
}

TEST_F(ElephantBackendTest, DroppedConnectionMidRoundReconnectsAndCompletes) {
  StartControllers();
  Create(Options());
  controllers_[0]->InjectFault({"check_running", FaultKind::kDropConnection, ""});
  Eigen::VectorXd target = kUpright;
  target[0] += 0.05;
  RoundCommand command;
  command.arms = {Move("left", {{0.0, kUpright}, {0.3, target}})};
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[0].outcome, ArmOutcome::kCompleted);
  EXPECT_EQ(controllers_[0]->connections_accepted(), 2);
}

TEST_F(ElephantBackendTest, UnreachableControllerAtStartup) {
  StartControllers();
  ElephantBackendOptions options = Options();
  controllers_[1].reset();  // Port now closed.
  auto strict = ElephantBackend::Create(options);
  EXPECT_EQ(strict.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(std::string(strict.status().message()), HasSubstr("right"));
  options.require_all_arms = false;
  auto lenient = ElephantBackend::Create(options);
  ASSERT_TRUE(lenient.ok()) << lenient.status();
  auto states = (*lenient)->GetArmStates();
  ASSERT_TRUE(states.ok());
  EXPECT_FALSE((*states)[0].faulted);
  EXPECT_TRUE((*states)[1].faulted);
  EXPECT_EQ((*lenient)->ResetFault("right").code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(ElephantBackendTest, RefusesBadInputBeforeSendingAnything) {
  StartControllers();
  Create(Options());
  RoundCommand command;
  Eigen::VectorXd beyond = kUpright;
  beyond[1] = DegreesToRadians(95.0);  // J2 max is 90 deg.
  command.arms = {Move("left", {{0.0, kUpright}, {1.0, beyond}})};
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(result.status().message()), HasSubstr("arms[0].waypoints[1].positions_rad[1]"));
  command.arms = {Move("left", {{0.0, kUpright}}), Move("left", {{0.0, kUpright}})};
  EXPECT_EQ(backend_->ExecuteRound(command, no_cancel_, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(Texts(*controllers_[0]).empty());

  // Not starting at the measured joints.
  Eigen::VectorXd elsewhere = kUpright;
  elsewhere[0] = 0.5;
  command.arms = {Move("left", {{0.0, elsewhere}, {1.0, kUpright}})};
  EXPECT_EQ(backend_->ExecuteRound(command, no_cancel_, nullptr).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(Texts(*controllers_[0]), ElementsAre("get_angles()"));
}

// Issue 15 point 3. The "set_" commands a controller received, in order, with set_angles reduced to its name.
std::vector<std::string> ToolAndMoveCommands(const FakePro630Controller& controller) {
  std::vector<std::string> texts;
  for (const std::string& text : Texts(controller)) {
    if (text.rfind("set_angles(", 0) == 0) {
      texts.push_back("set_angles");
    } else if (text.rfind("set_", 0) == 0) {
      texts.push_back(text);
    }
  }
  return texts;
}

// Pick (down, grasp, up) then place (down, release, up) on the right arm.
RoundCommand PickAndPlace() {
  Eigen::VectorXd down = kUpright;
  down[1] += 0.05;
  RoundCommand command;
  ArmMotion motion;
  motion.arm = "right";
  motion.waypoints = {{0.0, kUpright}, {0.3, down}, {0.6, kUpright}, {0.9, down}, {1.2, kUpright}};
  motion.gripper_actions = {{0.3, true}, {0.9, false}};
  command.arms = {motion};
  return command;
}

ElephantBackendOptions WithGripper(ElephantBackendOptions options, GripperDrive drive) {
  options.arms[1].tool = ArmTool::kParallelGripper;
  options.arms[1].gripper.drive = drive;
  options.arms[1].gripper.settle = absl::Milliseconds(100);  // The fake's jaws travel 50 ms (0.5 s / 10).
  options.arms[1].gripper.speed_percent = 80;
  options.arms[1].controller.liveness_timeout = absl::Milliseconds(200);
  return options;
}

TEST_F(ElephantBackendTest,
       ParallelGripperInIoModeOpensBeforeTheDescentClosesAtTheGraspAndOpensAtTheRelease) {
  StartControllers();
  Create(WithGripper(Options(), GripperDrive::kToolIo));
  std::vector<GripperStatus> seen;
  auto result = backend_->ExecuteRound(PickAndPlace(), no_cancel_,
                                       [&](const RoundProgress& p) { seen.push_back(p.arms[1].gripper); });
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kCompleted) << result->arms[1].reason;
  // Reference §1.6, IO mode: close = 16 on / 17 off, open = 16 off / 17 on, the driven pin back to 0 after.
  EXPECT_THAT(ToolAndMoveCommands(*controllers_[1]),
              ElementsAre("set_digital_out(16,0)", "set_digital_out(17,1)", "set_digital_out(17,0)",  // open
                          "set_angles",  // descend
                          "set_digital_out(17,0)", "set_digital_out(16,1)", "set_digital_out(16,0)",  // close
                          "set_angles", "set_angles",                                                 // carry
                          "set_digital_out(16,0)", "set_digital_out(17,1)", "set_digital_out(17,0)",  // open
                          "set_angles"));
  EXPECT_EQ(controllers_[1]->gripper_jaw(), testing::GripperJaw::kOpen);
  EXPECT_EQ(controllers_[1]->gripper_pin_conflicts(), 0);
  // The driver waited for the jaws every time: no move arrived while they travelled.
  EXPECT_EQ(controllers_[1]->moves_during_gripper_travel(), 0);
  absl::Time closed_at = absl::InfinitePast();
  absl::Time lifted_at = absl::InfinitePast();
  for (const RecordedCommand& command : controllers_[1]->commands()) {
    if (command.text.rfind("set_digital_out(16,1)", 0) == 0) closed_at = command.received;
    if (command.name == "set_angles" && closed_at != absl::InfinitePast() &&
        lifted_at == absl::InfinitePast()) {
      lifted_at = command.received;
    }
  }
  EXPECT_GE(lifted_at - closed_at, absl::Milliseconds(100));
  EXPECT_THAT(seen, ::testing::Contains(GripperStatus::kSuctionOn));
  EXPECT_EQ(result->arms[1].final_state.gripper, GripperStatus::kReleased);
  EXPECT_TRUE(ToolAndMoveCommands(*controllers_[0]).empty());

  // The gripper is known open now: the next pick does not open it again first.
  controllers_[1]->ClearRecords();
  ASSERT_TRUE(backend_->ExecuteRound(PickAndPlace(), no_cancel_, nullptr).ok());
  EXPECT_EQ(ToolAndMoveCommands(*controllers_[1]).front(), "set_angles");
}

TEST_F(ElephantBackendTest, ParallelGripperIn485ModeUsesSetGripperState) {
  StartControllers(10.0, testing::FakeGripperMode::kRs485);
  Create(WithGripper(Options(), GripperDrive::kRs485));
  auto result = backend_->ExecuteRound(PickAndPlace(), no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kCompleted) << result->arms[1].reason;
  EXPECT_THAT(ToolAndMoveCommands(*controllers_[1]),
              ElementsAre("set_gripper_state(0,80)", "set_angles", "set_gripper_state(1,80)", "set_angles",
                          "set_angles", "set_gripper_state(0,80)", "set_angles"));
  EXPECT_EQ(controllers_[1]->gripper_jaw(), testing::GripperJaw::kOpen);
  EXPECT_EQ(controllers_[1]->moves_during_gripper_travel(), 0);
}

TEST_F(ElephantBackendTest, GripperInTheWrongModeFaultsThatArmNamingItBeforeItMoves) {
  StartControllers();  // The controllers' grippers are in IO mode; the cell says 485.
  Create(WithGripper(Options(), GripperDrive::kRs485));
  RoundCommand command = PickAndPlace();
  command.arms.push_back(Move("left", {{0.0, kUpright}, {0.3, Degrees({3, -90, 0, -90, 0, 0})}}));
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kFaulted);
  EXPECT_THAT(result->arms[1].reason, HasSubstr("arm 'right': parallel gripper open"));
  EXPECT_THAT(result->arms[1].reason, HasSubstr("IO mode"));
  EXPECT_EQ(result->arms[0].outcome, ArmOutcome::kStopped);
  EXPECT_THAT(Texts(*controllers_[1], "set_angles"), ::testing::IsEmpty());
  EXPECT_THAT(Texts(*controllers_[0], "set_angles"), ::testing::IsEmpty());
}

TEST_F(ElephantBackendTest, GripperCommandWithoutAReplyIsAFaultNamingTheArmWithinTheLivenessDeadline) {
  StartControllers();
  Create(WithGripper(Options(), GripperDrive::kToolIo));
  controllers_[1]->InjectFault({"set_digital_out", FaultKind::kNoReply, ""});
  const absl::Time start = absl::Now();
  auto result = backend_->ExecuteRound(PickAndPlace(), no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_LT(absl::Now() - start, absl::Seconds(3));  // Not the 5 s command timeout.
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kFaulted);
  EXPECT_THAT(result->arms[1].reason, HasSubstr("not responding"));
  EXPECT_THAT(result->arms[1].reason, HasSubstr("arm 'right': parallel gripper open"));
  EXPECT_THAT(result->arms[1].reason, HasSubstr("set_digital_out"));
  EXPECT_TRUE((*backend_->GetArmStates())[1].faulted);
}

TEST(ElephantBackendOptionsTest, RejectsBadGripperOptionsNamingTheField) {
  ElephantBackendOptions options;
  ElephantArmOptions arm;
  arm.name = "left";
  arm.controller.host = "127.0.0.1";
  arm.tool = ArmTool::kParallelGripper;
  options.arms = {arm};
  options.start_arms_on_create = false;
  EXPECT_TRUE(ElephantBackend::Create(options).ok());
  options.arms[0].gripper.settle = absl::ZeroDuration();
  EXPECT_THAT(std::string(ElephantBackend::Create(options).status().message()),
              HasSubstr("arms[0].gripper.settle"));
  options.arms[0].gripper.settle = absl::Seconds(1);
  options.arms[0].gripper.speed_percent = 0;
  EXPECT_THAT(std::string(ElephantBackend::Create(options).status().message()),
              HasSubstr("arms[0].gripper.speed_percent"));
}

TEST(ElephantBackendOptionsTest, RejectsInconsistentOptions) {
  ElephantBackendOptions options;
  EXPECT_EQ(ElephantBackend::Create(options).status().code(), absl::StatusCode::kInvalidArgument);
  ElephantArmOptions arm;
  arm.name = "left";
  arm.controller.host = "127.0.0.1";
  options.arms = {arm};
  options.start_arms_on_create = false;
  options.completion = MotionCompletion::kWaitCommandDone;
  EXPECT_EQ(ElephantBackend::Create(options).status().code(), absl::StatusCode::kInvalidArgument);
  options.completion = MotionCompletion::kPollCheckRunning;
  options.arms[0].suction_pin = 64;
  EXPECT_EQ(ElephantBackend::Create(options).status().code(), absl::StatusCode::kInvalidArgument);
  options.arms[0].suction_pin = 0;
  options.arms[0].joint_names = {"a", "b"};
  EXPECT_EQ(ElephantBackend::Create(options).status().code(), absl::StatusCode::kInvalidArgument);
  options.arms[0].joint_names.clear();
  options.arms.push_back(options.arms[0]);
  EXPECT_EQ(ElephantBackend::Create(options).status().code(), absl::StatusCode::kInvalidArgument);
  options.arms.pop_back();
  EXPECT_TRUE(ElephantBackend::Create(options).ok());
}

}  // namespace
}  // namespace exs2d::arm_gateway::elephant
