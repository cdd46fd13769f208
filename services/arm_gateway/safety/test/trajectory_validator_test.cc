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

// Issue 15 point 6: with the scene the planner saw, the arms and what they carry are checked against the
// scene's objects. The left arm swings its tool 20 degrees about its base; the scene has a 4 cm block `a`
// under the tool at the start and a short block `b` on the swing's path, its top 1 cm below the tool tip.
class SceneSafetyTest : public TrajectoryValidatorTest {
 protected:
  void SetUp() override {
    TrajectoryValidatorTest::SetUp();
    swung_ = Ready();
    swung_[0] += 20 * kDeg;
    Eigen::VectorXd midway = Ready();
    midway[0] += 10 * kDeg;
    start_tip_ = cell_->arms()[0].ToolPoseInWorld(Ready()).translation();
    mid_tip_ = cell_->arms()[0].ToolPoseInWorld(midway).translation();
  }

  static domain::SceneObject Block(const std::string& id, const Eigen::Vector3d& top_centre, double size_m,
                                   double height_m) {
    domain::SceneObject object;
    object.id = id;
    object.category = domain::ObjectCategory::kBlock;
    object.pose.x_m = top_centre.x();
    object.pose.y_m = top_centre.y();
    object.top_height_m = top_centre.z();
    object.size_x_m = size_m;
    object.size_y_m = size_m;
    object.size_z_m = height_m;
    return object;
  }

  RoundCommand Swing(bool grip) const {
    RoundCommand command;
    ArmMotion motion = Move("left", Ready(), swung_, 4.0);
    if (grip) {
      motion.gripper_actions.push_back({0.0, true});
      motion.pick_object_id = "a";
    }
    command.arms.push_back(motion);
    return command;
  }

  Eigen::VectorXd swung_;
  Eigen::Vector3d start_tip_, mid_tip_;
};

TEST_F(SceneSafetyTest, ACarriedObjectThatWouldHitASceneObjectIsRefusedNamingBoth) {
  ASSERT_EQ(cell_->arms()[0].name, "left");
  ASSERT_GT(start_tip_.z(), 0.07) << "the ready pose must hold a 4 cm block clear of the table";
  ASSERT_GT((mid_tip_ - start_tip_).head<2>().norm(), 0.06) << "b must be clear of a at the start";
  RoundCommand command = Swing(/*grip=*/true);
  command.scene_objects = {Block("a", start_tip_, 0.04, 0.04),
                           Block("b", mid_tip_ - Eigen::Vector3d(0, 0, 0.01), 0.04, mid_tip_.z() - 0.01)};
  absl::Status status = validator_->Validate(command, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_THAT(status.message(), HasSubstr("left/held:a"));
  EXPECT_THAT(status.message(), HasSubstr(" b"));

  // The same swing without the block in the gripper passes 1 cm above b; without the scene nothing is
  // checked.
  RoundCommand empty_handed = Swing(/*grip=*/false);
  empty_handed.scene_objects = command.scene_objects;
  EXPECT_TRUE(validator_->Validate(empty_handed, states_).ok())
      << validator_->Validate(empty_handed, states_);
  command.scene_objects.clear();
  EXPECT_TRUE(validator_->Validate(command, states_).ok()) << validator_->Validate(command, states_);
}

TEST_F(SceneSafetyTest, AnArmThroughASceneObjectIsRefusedUnlessTheRoundTouchesIt) {
  // A tall block `b` around the swing's midway tool tip: the tool passes through it.
  RoundCommand command = Swing(/*grip=*/false);
  command.scene_objects = {Block("b", mid_tip_ + Eigen::Vector3d(0, 0, 0.03), 0.05, mid_tip_.z() + 0.03)};
  absl::Status status = validator_->Validate(command, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_THAT(status.message(), HasSubstr("left/"));
  EXPECT_THAT(status.message(), HasSubstr(" b"));
  // Placing onto b (or picking it) is touching it: allowed.
  command.arms[0].place_object_id = "b";
  EXPECT_TRUE(validator_->Validate(command, states_).ok()) << validator_->Validate(command, states_);
  // Zones are flat markings, never obstacles.
  command.arms[0].place_object_id.clear();
  command.scene_objects[0].category = domain::ObjectCategory::kZone;
  EXPECT_TRUE(validator_->Validate(command, states_).ok()) << validator_->Validate(command, states_);
}

// A wide bowl whose rim stands 2 cm above the swinging tool tip, centred on the swing: as one solid box the
// tool passes through it; with its measured opening (cell::ObstaclesFromScene, the coordinator's rule) the
// tool stays in its hollow, above its floor and inside its walls, and the round passes.
TEST_F(SceneSafetyTest, AToolThroughABowlsHollowPassesWhereItsSolidBoxIsRefused) {
  domain::SceneObject bowl;
  bowl.id = "bowl_blue_0";
  bowl.category = domain::ObjectCategory::kBowl;
  bowl.pose = {mid_tip_.x(), mid_tip_.y(), 0.0};
  bowl.top_height_m = bowl.size_z_m = mid_tip_.z() + 0.02;
  bowl.size_x_m = bowl.size_y_m = 0.30;
  ASSERT_LT((start_tip_ - mid_tip_).head<2>().norm(), 0.11) << "the swing must stay inside the hollow";
  RoundCommand command = Swing(/*grip=*/false);
  command.scene_objects = {bowl};
  absl::Status solid = validator_->Validate(command, states_);
  EXPECT_EQ(solid.code(), absl::StatusCode::kFailedPrecondition) << solid;
  EXPECT_THAT(solid.message(), HasSubstr("bowl_blue_0"));

  command.scene_objects[0].opening =
      domain::ContainerOpening{0.006, 0.003, 0.30 * 0.5 * (1.0 - std::tan(M_PI / 8))};
  EXPECT_TRUE(validator_->Validate(command, states_).ok()) << validator_->Validate(command, states_);
  // Its walls are still there: a rim 2 cm above the tool where the swing crosses it is refused.
  command.scene_objects[0].pose.x_m += 0.15;
  EXPECT_EQ(validator_->Validate(command, states_).code(), absl::StatusCode::kFailedPrecondition);
}

TEST_F(SceneSafetyTest, AGripWithoutItsObjectOrAnUnknownIdIsInvalidArgumentNamingTheField) {
  RoundCommand command = Swing(/*grip=*/true);
  command.scene_objects = {Block("a", start_tip_, 0.04, 0.04)};
  command.arms[0].pick_object_id.clear();
  absl::Status status = validator_->Validate(command, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("trajectory.arms[0].pick_object_id"));
  command.arms[0].pick_object_id = "a";
  command.arms[0].place_object_id = "bowl_7";
  status = validator_->Validate(command, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("trajectory.arms[0].place_object_id: \"bowl_7\""));
}

// The coordinator's rest rule, one definition (robot::SideTouchingBoxes): a block `a` picked from beside a
// neighbour `n` whose bounding box touches its side (2 mm of overlap, as perception sees neighbours at rest)
// may leave it; pushed sideways into it, it is refused. Before this rule the gateway refused the first kind
// of round, which the coordinator plans (integration.arm_fault with loop.gateway_scene_check).
TEST_F(SceneSafetyTest, ACarriedObjectMayLeaveANeighbourItRestsAgainstButNotBePushedIntoIt) {
  const Eigen::Vector2d swing = (mid_tip_ - start_tip_).head<2>();
  // The world axis closest to the swing's direction, pointing with it.
  const Eigen::Vector3d along = std::abs(swing.x()) >= std::abs(swing.y())
                                    ? Eigen::Vector3d(swing.x() > 0 ? 1.0 : -1.0, 0, 0)
                                    : Eigen::Vector3d(0, swing.y() > 0 ? 1.0 : -1.0, 0);
  const domain::SceneObject a = Block("a", start_tip_, 0.04, 0.04);
  RoundCommand away = Swing(/*grip=*/true);
  away.scene_objects = {a, Block("n", start_tip_ - 0.038 * along, 0.04, 0.04)};
  EXPECT_TRUE(validator_->Validate(away, states_).ok()) << validator_->Validate(away, states_);

  RoundCommand into = Swing(/*grip=*/true);
  into.scene_objects = {a, Block("n", start_tip_ + 0.038 * along, 0.04, 0.04)};
  absl::Status status = validator_->Validate(into, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_THAT(status.message(), HasSubstr("left/held:a x n"));

  // A neighbour under the block's centre is never "beside" it: that overlap is real.
  RoundCommand under = Swing(/*grip=*/true);
  under.scene_objects = {a, Block("n", start_tip_ - Eigen::Vector3d(0, 0, 0.03), 0.06, 0.03)};
  status = validator_->Validate(under, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_THAT(status.message(), HasSubstr("left/held:a x n"));
}

// An arm without a motion (a faulted arm holds where it stopped) may already touch an object, say the one it
// dropped: not this round's contact. The same arm given a motion that starts there is refused.
TEST_F(SceneSafetyTest, AnObjectTouchingAnArmThatDoesNotMoveIsNotThisRoundsCollision) {
  ASSERT_EQ(cell_->arms()[1].name, "right");
  const Eigen::Vector3d right_tip = cell_->arms()[1].ToolPoseInWorld(Ready()).translation();
  RoundCommand command = Swing(/*grip=*/false);
  command.scene_objects = {
      Block("dropped", right_tip + Eigen::Vector3d(0, 0, 0.04), 0.05, right_tip.z() + 0.04)};
  EXPECT_TRUE(validator_->Validate(command, states_).ok()) << validator_->Validate(command, states_);
  command.arms.push_back(Move("right", Ready(), Ready(), 4.0));
  absl::Status status = validator_->Validate(command, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_THAT(status.message(), HasSubstr("right/"));
  EXPECT_THAT(status.message(), HasSubstr("dropped"));
}

// Issue 17 point 10: an unknown arm is NOT_FOUND, as in GetArmState; a known arm twice is malformed.
// Issue 16: one tray held by both arms (both grip "tray" at the same time, each tool on one handle) is one
// body. Before, it was left out of the carried checks, so a tray swept through a post was accepted. Now
// each copy is checked against the scene (not against the other copy or the other holder's tool), and a
// block riding on the tray is no obstacle to it.
TEST_F(SceneSafetyTest, ATrayHeldByBothArmsIsCheckedAsOneBody) {
  const Eigen::Vector3d left_tip = cell_->arms()[0].ToolPoseInWorld(Ready()).translation();
  const Eigen::Vector3d right_tip = cell_->arms()[1].ToolPoseInWorld(Ready()).translation();
  const Eigen::Vector3d span = right_tip - left_tip;
  ASSERT_GT(span.head<2>().norm(), 0.2) << "the tools must be a tray's length apart";
  ASSERT_NEAR(left_tip.z(), right_tip.z(), 1e-6);
  ASSERT_GT(left_tip.z(), 0.08) << "the tray must hang clear of the table";
  const Eigen::Vector3d centre = 0.5 * (left_tip + right_tip);
  domain::SceneObject tray = Block("tray", centre, 0.06, 0.05);
  tray.category = domain::ObjectCategory::kKitPiece;
  tray.size_x_m = span.head<2>().norm() + 0.04;  // A handle under each tool tip.
  tray.pose.yaw_rad = std::atan2(span.y(), span.x());
  RoundCommand command;
  for (const cell::CellArm& arm : cell_->arms()) {
    ArmMotion motion = Move(arm.name, Ready(), Ready(), 2.0);
    motion.gripper_actions.push_back({0.0, true});
    motion.gripper_actions.push_back({1.5, false});
    motion.pick_object_id = "tray";
    command.arms.push_back(motion);
  }
  // A block on the tray's plate rides with it; clear otherwise: accepted.
  command.scene_objects = {tray, Block("block", centre, 0.03, 0.04)};
  EXPECT_TRUE(validator_->Validate(command, states_).ok()) << validator_->Validate(command, states_);

  // A post standing on the table through the tray's middle, clear of both arms: refused, naming a held copy
  // of the tray and the post.
  command.scene_objects = {tray,
                           Block("post", centre + Eigen::Vector3d(0, 0, 0.10), 0.03, centre.z() + 0.10)};
  const absl::Status status = validator_->Validate(command, states_);
  EXPECT_EQ(status.code(), absl::StatusCode::kFailedPrecondition) << status;
  EXPECT_THAT(status.message(), HasSubstr("/held:tray"));
  EXPECT_THAT(status.message(), HasSubstr("post"));
  // The post alone, no tray held, is clear of the arms.
  command.scene_objects = {command.scene_objects[1]};
  for (ArmMotion& motion : command.arms) {
    motion.gripper_actions.clear();
    motion.pick_object_id.clear();
  }
  EXPECT_TRUE(validator_->Validate(command, states_).ok()) << validator_->Validate(command, states_);
}

// Issue 15: a parallel gripper grasps a letter or kit piece across a line the grounder chose from its mask,
// often centimetres off the piece's box centre (the middle of an L's bar, a U's arm). The gateway modelled a
// grasp more than 3 cm from the box's top centre as the box hanging centred below the tool tip: a 2 cm piece
// grasped 1 cm deep then reached 1 cm into the table, and the round was refused ("held x table"). Any grasp
// on the box's top keeps the box where perception saw it: on the gripper cell, a grasp 4.5 cm off a piece's
// centre lifts it with no refusal, and the held box is where the piece is, so pushing the piece's far end
// into a neighbour is refused although the tool stays well clear of it.
class GripperGraspSafetyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto config = cell::LoadCellConfigFile("deploy/cells/sim_gripper.yaml");
    ASSERT_TRUE(config.ok()) << config.status();
    ASSERT_TRUE(config->arms[0].end_effector.is_parallel_gripper());
    auto model = cell::CellModel::Create(*config);
    ASSERT_TRUE(model.ok()) << model.status();
    cell_ = std::move(*model);
    auto validator = TrajectoryValidator::Create(cell_);
    ASSERT_TRUE(validator.ok()) << validator.status();
    validator_ = std::move(*validator);
    depth_ = cell_->arms()[0].end_effector.gripper.grasp_depth_m;
  }

  // The left arm's joints with its tool pointing down at `tip` (world), closing along world y.
  Eigen::VectorXd Reach(const Eigen::Vector3d& tip, const Eigen::VectorXd& seed) const {
    Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
    tool.linear() = (Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
    tool.translation() = tip;
    absl::StatusOr<Eigen::VectorXd> q = cell_->arms()[0].SolveIkInWorld(tool, seed);
    EXPECT_TRUE(q.ok()) << q.status() << " at " << tip.transpose();
    return q.ok() ? *q : seed;
  }

  // A piece lying flat on the table, 10 x 4 x 2 cm, its long side along world x.
  static domain::SceneObject Piece(const Eigen::Vector2d& centre) {
    domain::SceneObject piece;
    piece.id = "piece";
    piece.category = domain::ObjectCategory::kKitPiece;
    piece.label = "L";
    piece.pose = {centre.x(), centre.y(), 0.0};
    piece.size_x_m = 0.10;
    piece.size_y_m = 0.04;
    piece.size_z_m = piece.top_height_m = 0.02;
    return piece;
  }

  // Grasp at `tip` (gripper on at t = 0), then move the tool to `to` in 2 s.
  RoundCommand GraspAndMove(const Eigen::Vector3d& tip, const Eigen::Vector3d& to,
                            std::vector<ArmStatus>* now) {
    Eigen::VectorXd seed(6);
    seed << 0, -90 * kDeg, 90 * kDeg, -90 * kDeg, -90 * kDeg, 0;
    const Eigen::VectorXd at_grasp = Reach(tip, seed);
    const Eigen::VectorXd after = Reach(to, at_grasp);
    now->clear();
    for (const cell::CellArm& arm : cell_->arms()) {
      ArmStatus status;
      status.name = arm.name;
      status.joint_positions_rad = arm.name == "left" ? at_grasp : arm.park_joints;
      now->push_back(status);
    }
    RoundCommand command;
    ArmMotion motion;
    motion.arm = "left";
    motion.waypoints.push_back({0.0, at_grasp});
    motion.waypoints.push_back({2.0, after});
    motion.gripper_actions.push_back({0.0, true});
    motion.pick_object_id = "piece";
    command.arms.push_back(motion);
    return command;
  }

  std::shared_ptr<const cell::CellModel> cell_;
  std::unique_ptr<TrajectoryValidator> validator_;
  double depth_ = 0.0;
};

TEST_F(GripperGraspSafetyTest, AnOffCentreFingerGraspKeepsThePieceWhereItWasSeen) {
  const Eigen::Vector2d centre(0.30, 0.20);
  const double off = 0.045;  // Along the piece's long side: beyond the old 3 cm, inside its 5 cm half length.
  const Eigen::Vector3d tip(centre.x() + off, centre.y(), 0.02 - depth_);
  std::vector<ArmStatus> now;
  RoundCommand lift = GraspAndMove(tip, tip + Eigen::Vector3d(0, 0, 0.06), &now);
  ASSERT_NEAR((cell_->arms()[0].ToolPoseInWorld(now[0].joint_positions_rad).translation() - tip).norm(), 0.0,
              1e-4);
  lift.scene_objects = {Piece(centre)};
  EXPECT_TRUE(validator_->Validate(lift, now).ok()) << validator_->Validate(lift, now);

  // A block standing 5 mm beyond the piece's far end, 9.5 cm from the tool. Sliding the piece 2 cm toward it
  // at grasp height pushes the held box 1.5 cm into it: refused, naming both. A box modelled under the tool
  // (its far end 5.5 cm from the tool) would have stayed clear of it.
  domain::SceneObject block;
  block.id = "block";
  block.category = domain::ObjectCategory::kBlock;
  block.pose = {centre.x() - 0.05 - 0.005 - 0.02, centre.y(), 0.0};
  block.size_x_m = block.size_y_m = block.size_z_m = block.top_height_m = 0.04;
  RoundCommand slide = GraspAndMove(tip, tip + Eigen::Vector3d(-0.02, 0, 0.002), &now);
  slide.scene_objects = {Piece(centre), block};
  const absl::Status pushed = validator_->Validate(slide, now);
  EXPECT_EQ(pushed.code(), absl::StatusCode::kFailedPrecondition) << pushed;
  EXPECT_THAT(pushed.message(), HasSubstr("left/held:piece"));
  EXPECT_THAT(pushed.message(), HasSubstr("block"));
  // The same slide away from the block is clear.
  RoundCommand away = GraspAndMove(tip, tip + Eigen::Vector3d(0.02, 0, 0.002), &now);
  away.scene_objects = {Piece(centre), block};
  EXPECT_TRUE(validator_->Validate(away, now).ok()) << validator_->Validate(away, now);
}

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
