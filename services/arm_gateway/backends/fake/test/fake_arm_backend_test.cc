#include "services/arm_gateway/backends/fake/fake_arm_backend.h"

#include <atomic>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::arm_gateway::fake {
namespace {

using ::testing::HasSubstr;

class FakeArmBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto backend = FakeArmBackend::Create(FakeArmBackend::TwoArmTestCellOptions());
    ASSERT_TRUE(backend.ok()) << backend.status();
    backend_ = std::move(*backend);
  }

  ArmMotion Move(const std::string& arm, double delta) {
    const auto states = *backend_->GetArmStates();
    const ArmStatus& state = states[arm == "left" ? 0 : 1];
    ArmMotion motion;
    motion.arm = arm;
    motion.waypoints = {{0.0, state.joint_positions_rad},
                        {1.0, state.joint_positions_rad + Eigen::VectorXd::Constant(6, delta)}};
    return motion;
  }

  std::unique_ptr<FakeArmBackend> backend_;
  std::atomic<bool> no_cancel_{false};
};

TEST_F(FakeArmBackendTest, JointsJumpToTheFinalWaypoint) {
  RoundCommand command;
  command.arms = {Move("left", 0.2)};
  const Eigen::VectorXd target = command.arms[0].waypoints.back().positions_rad;
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[0].outcome, ArmOutcome::kCompleted);
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kIdle);
  EXPECT_TRUE(result->arms[0].final_state.joint_positions_rad.isApprox(target));
  EXPECT_DOUBLE_EQ(result->motion_time_s, 1.0);
  EXPECT_EQ(backend_->executed_rounds().size(), 1u);
}

TEST_F(FakeArmBackendTest, SuctionHoldsSyntheticObjectsByDefault) {
  RoundCommand command;
  command.arms = {Move("left", 0.1), Move("right", 0.1)};
  command.arms[0].gripper_actions = {{1.0, true}};
  command.arms[1].gripper_actions = {{0.5, true}};
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  // Deterministic ids in event order: right's action at 0.5 s comes first.
  EXPECT_EQ(result->arms[1].held_object_id, "object_1");
  EXPECT_EQ(result->arms[0].held_object_id, "object_2");
  EXPECT_TRUE(result->arms[0].holding_object);
  EXPECT_EQ(result->arms[0].final_state.gripper, GripperStatus::kHolding);
}

TEST_F(FakeArmBackendTest, ObjectUnderToolPredicateDecidesHolding) {
  backend_->SetObjectUnderTool([](absl::string_view arm, const Eigen::Isometry3d&) {
    return arm == "left" ? std::string("red_block") : std::string();
  });
  RoundCommand command;
  command.arms = {Move("left", 0.1), Move("right", 0.1)};
  command.arms[0].gripper_actions = {{1.0, true}};
  command.arms[1].gripper_actions = {{1.0, true}};
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[0].held_object_id, "red_block");
  EXPECT_EQ(result->arms[1].final_state.gripper, GripperStatus::kSuctionOn);
  EXPECT_FALSE(result->arms[1].holding_object);
}

TEST_F(FakeArmBackendTest, FailNextRoundFaultsOnlyThatArm) {
  ASSERT_TRUE(backend_->FailNextRound("right", "injected: vacuum lost").ok());
  RoundCommand command;
  command.arms = {Move("left", 0.1), Move("right", 0.1)};
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->arms[0].outcome, ArmOutcome::kCompleted);
  EXPECT_EQ(result->arms[1].outcome, ArmOutcome::kFaulted);
  EXPECT_EQ(result->arms[1].reason, "injected: vacuum lost");
  const auto states = *backend_->GetArmStates();
  EXPECT_TRUE(states[1].faulted);
  EXPECT_EQ(states[1].fault_reason, "injected: vacuum lost");
  // Faulted arms refuse motion until reset.
  command.arms = {Move("right", 0.0)};
  EXPECT_EQ(backend_->ExecuteRound(command, no_cancel_, nullptr).status().code(),
            absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(backend_->ResetFault("right").ok());
  EXPECT_TRUE(backend_->ExecuteRound(command, no_cancel_, nullptr).ok());
}

TEST_F(FakeArmBackendTest, PersistentFaultFailsReset) {
  ASSERT_TRUE(backend_->SetArmFaulted("left", "encoder error").ok());
  ASSERT_TRUE(backend_->SetFaultPersists("left", true).ok());
  absl::Status reset = backend_->ResetFault("");
  EXPECT_EQ(reset.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(reset.message()), HasSubstr("left"));
  ASSERT_TRUE(backend_->SetFaultPersists("left", false).ok());
  EXPECT_TRUE(backend_->ResetFault("left").ok());
  EXPECT_EQ(backend_->SetArmFaulted("middle", "x").code(),
            absl::StatusCode::kNotFound);  // As every unknown arm.
}

TEST_F(FakeArmBackendTest, FailNextCallReturnsTheStatusOnce) {
  backend_->FailNextCall(absl::UnavailableError("controller down"));
  EXPECT_EQ(backend_->GetArmStates().status().code(), absl::StatusCode::kUnavailable);
  EXPECT_TRUE(backend_->GetArmStates().ok());
}

TEST_F(FakeArmBackendTest, TrajectoryMustStartAtTheCurrentJoints) {
  RoundCommand command;
  command.arms = {Move("left", 0.1)};
  command.arms[0].waypoints[0].positions_rad[0] += 0.5;
  auto result = backend_->ExecuteRound(command, no_cancel_, nullptr);
  EXPECT_EQ(result.status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(FakeArmBackendTest, CaptureRendersAFlatTableFromTheCameraModel) {
  auto frame = backend_->Capture();
  ASSERT_TRUE(frame.ok()) << frame.status();
  // Camera 0.90 m above the table looking straight down: depth 0.90 everywhere.
  EXPECT_NEAR(frame->depth_m.at<float>(240, 320), 0.90f, 1e-5);
  EXPECT_NEAR(frame->depth_m.at<float>(0, 0), 0.90f, 1e-5);
  EXPECT_EQ(frame->color_rgb8.at<cv::Vec3b>(10, 10), cv::Vec3b(128, 128, 128));
}

TEST(FakeArmBackendCaptureTest, TiltedCameraSeesIncreasingDepth) {
  FakeArmBackendOptions options = FakeArmBackend::TwoArmTestCellOptions();
  options.camera.pose_world.linear() = options.camera.pose_world.linear() *
                                       Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix();
  auto backend = FakeArmBackend::Create(options);
  ASSERT_TRUE(backend.ok());
  auto frame = (*backend)->Capture();
  ASSERT_TRUE(frame.ok());
  const float top = frame->depth_m.at<float>(0, 320);
  const float bottom = frame->depth_m.at<float>(479, 320);
  EXPECT_GT(top, 0.0f);
  EXPECT_GT(bottom, 0.0f);
  EXPECT_NE(top, bottom);
}

TEST(FakeArmBackendCreateTest, RejectsBadOptions) {
  FakeArmBackendOptions options = FakeArmBackend::TwoArmTestCellOptions();
  options.arms[1].name = "left";
  EXPECT_EQ(FakeArmBackend::Create(options).status().code(), absl::StatusCode::kInvalidArgument);
  options = FakeArmBackend::TwoArmTestCellOptions();
  options.arms[0].initial_joints_rad = Eigen::VectorXd::Zero(3);
  EXPECT_EQ(FakeArmBackend::Create(options).status().code(), absl::StatusCode::kInvalidArgument);
  options = FakeArmBackend::TwoArmTestCellOptions();
  options.arms.clear();
  EXPECT_EQ(FakeArmBackend::Create(options).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::arm_gateway::fake
