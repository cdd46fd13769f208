#include "services/arm_gateway/safety/trajectory_validator.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "common/cell/cell_config.h"

namespace exs2d::arm_gateway {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;

class TrajectoryValidatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto config = cell::LoadCellConfigFile("deploy/cells/sim_default.yaml");
    ASSERT_TRUE(config.ok()) << config.status();
    auto model = cell::CellModel::Create(*config);
    ASSERT_TRUE(model.ok()) << model.status();
    cell_ = std::move(*model);
    auto validator = TrajectoryValidator::Create(cell_);
    ASSERT_TRUE(validator.ok()) << validator.status();
    validator_ = std::move(*validator);
    for (const cell::CellArm& arm : cell_->arms()) {
      ArmStatus status;
      status.name = arm.name;
      status.joint_positions_rad = Ready();
      states_.push_back(status);
    }
  }

  // Tool pointing down in front of the arm, well inside the limits.
  static Eigen::VectorXd Ready() {
    Eigen::VectorXd q(6);
    q << 0, -90 * kDeg, 90 * kDeg, -90 * kDeg, -90 * kDeg, 0;
    return q;
  }

  static ArmMotion Move(const std::string& arm, const Eigen::VectorXd& from, const Eigen::VectorXd& to,
                        double duration_s) {
    ArmMotion motion;
    motion.arm = arm;
    motion.waypoints.push_back({0.0, from});
    motion.waypoints.push_back({duration_s, to});
    return motion;
  }

  std::shared_ptr<const cell::CellModel> cell_;
  std::unique_ptr<TrajectoryValidator> validator_;
  std::vector<ArmStatus> states_;
};

TEST_F(TrajectoryValidatorTest, SlowMotionInsideTheCellPasses) {
  Eigen::VectorXd target = Ready();
  target[0] += 20 * kDeg;
  RoundCommand command;
  command.arms.push_back(Move("left", Ready(), target, 2.0));
  EXPECT_TRUE(validator_->Validate(command, states_).ok()) << validator_->Validate(command, states_);
}

// The envelope is the cell's (CellConfig::safety_envelope, shared with the coordinator): a cell whose
// envelope ends below the ready pose's tool tip refuses a motion there, naming the bound.
TEST_F(TrajectoryValidatorTest, WaypointOutsideTheCellsSafetyEnvelopeIsRefusedNamingTheBound) {
  const double ready_tip_z =
      cell_->arms()[0].ToolPoseInWorld(Ready()).translation().z();
  cell::CellConfig config = cell_->config();
  config.safety_envelope.z_max_m = ready_tip_z - 0.05;
  auto model = cell::CellModel::Create(config);
  ASSERT_TRUE(model.ok()) << model.status();
  auto validator = TrajectoryValidator::Create(std::move(*model));
  ASSERT_TRUE(validator.ok()) << validator.status();
  Eigen::VectorXd target = Ready();
  target[0] += 10 * kDeg;
  RoundCommand command;
  command.arms.push_back(Move("left", Ready(), target, 2.0));
  absl::Status refused = (*validator)->Validate(command, states_);
  EXPECT_EQ(refused.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(refused.message()), HasSubstr("safety envelope"));
  EXPECT_THAT(std::string(refused.message()), HasSubstr("safety_envelope.z_max_m"));
  EXPECT_THAT(std::string(refused.message()), HasSubstr("arm left waypoint 0"));
  // The same motion passes the cell's own envelope.
  EXPECT_TRUE(validator_->Validate(command, states_).ok());
}

TEST_F(TrajectoryValidatorTest, JointLimitViolationNamesArmAndWaypoint) {
  Eigen::VectorXd target = Ready();
  target[2] = 160 * kDeg;  // J3 is limited to +-150 deg.
  RoundCommand command;
  command.arms.push_back(Move("right", Ready(), target, 10.0));
  absl::Status status = validator_->Validate(command, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(status.message(), HasSubstr("arm right waypoint 1"));
  EXPECT_THAT(status.message(), HasSubstr("joint limits"));
}

TEST_F(TrajectoryValidatorTest, TooFastMotionIsRefused) {
  Eigen::VectorXd target = Ready();
  target[0] += 90 * kDeg;  // 1.57 rad in 0.5 s = 3.1 rad/s > 1.885 rad/s.
  RoundCommand command;
  command.arms.push_back(Move("left", Ready(), target, 0.5));
  absl::Status status = validator_->Validate(command, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(status.message(), HasSubstr("exceeds its limit"));
}

TEST_F(TrajectoryValidatorTest, MotionThatDoesNotStartAtTheCurrentJointsIsRefused) {
  Eigen::VectorXd start = Ready();
  start[1] += 5 * kDeg;
  RoundCommand command;
  command.arms.push_back(Move("left", start, Ready(), 2.0));
  EXPECT_THAT(validator_->Validate(command, states_).message(), HasSubstr("current joints"));
}

TEST_F(TrajectoryValidatorTest, PathThroughTheOtherArmIsRefusedAsACollision) {
  // Left arm stretched horizontally and swung towards the right arm's base.
  Eigen::VectorXd stretched(6);
  stretched << -90 * kDeg, 0, 0, 0, 0, 0;
  Eigen::VectorXd start = Ready();
  RoundCommand command;
  ArmMotion motion = Move("left", start, stretched, 10.0);
  command.arms.push_back(motion);
  absl::Status status = validator_->Validate(command, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(status.message(), HasSubstr("collision"));
  EXPECT_THAT(status.message(), HasSubstr("right/"));
}

// Issue 17 point 10: an unknown arm is NOT_FOUND, as in GetArmState; a known arm twice is malformed.
TEST_F(TrajectoryValidatorTest, UnknownArmIsNotFoundNamingTheField) {
  RoundCommand unknown;
  unknown.arms.push_back(Move("middle", Ready(), Ready(), 1.0));
  absl::Status status = validator_->Validate(unknown, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(status.message(), HasSubstr("trajectory.arms[0].arm"));
  EXPECT_THAT(status.message(), HasSubstr("middle"));

  RoundCommand twice;
  twice.arms.push_back(Move("left", Ready(), Ready(), 1.0));
  twice.arms.push_back(Move("left", Ready(), Ready(), 1.0));
  status = validator_->Validate(twice, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("trajectory.arms[1].arm"));
}

TEST_F(TrajectoryValidatorTest, MalformedCommandsAreInvalidArgumentNamingTheField) {
  RoundCommand wrong_size;
  wrong_size.arms.push_back(Move("left", Ready(), Eigen::VectorXd::Zero(5), 1.0));
  absl::Status status = validator_->Validate(wrong_size, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("points[1].positions_rad"));

  RoundCommand backwards;
  backwards.arms.push_back(Move("left", Ready(), Ready(), 1.0));
  backwards.arms[0].waypoints[1].time_s = 0.0;
  EXPECT_THAT(validator_->Validate(backwards, states_).message(), HasSubstr("time_from_start_s"));
}

}  // namespace
}  // namespace exs2d::arm_gateway
