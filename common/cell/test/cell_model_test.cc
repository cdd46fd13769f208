#include "common/cell/cell_model.h"

#include <cmath>
#include <cstdlib>
#include <string>

#include "common/cell/reachability_map.h"
#include "common/cell/safety_envelope.h"
#include "common/cell/scene_obstacles.h"
#include "common/robot/pose_utils.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::cell {
namespace {

// Tool pointing down in front of the arm: an IK seed near the workspace (the cell's home is a park pose).
Eigen::VectorXd ReadyPose() {
  Eigen::VectorXd q(6);
  q << 0, -M_PI / 2, M_PI / 2, -M_PI / 2, -M_PI / 2, 0;
  return q;
}


std::string SourcePath(const std::string& relative) {
  const char* root = std::getenv("EXS2D_SOURCE_DIR");
  return (root != nullptr && root[0] != '\0' ? std::string(root) : std::string(".")) + "/" + relative;
}

class CellModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<CellConfig> config = LoadCellConfigFile(SourcePath("deploy/cells/sim_default.yaml"));
    ASSERT_TRUE(config.ok()) << config.status();
    config_ = *config;
    absl::StatusOr<std::unique_ptr<CellModel>> cell = CellModel::Create(config_);
    ASSERT_TRUE(cell.ok()) << cell.status();
    cell_ = std::move(cell).value();
  }

  CellConfig config_;
  std::unique_ptr<CellModel> cell_;
};

TEST_F(CellModelTest, BuildsBothArmsAtTheirBases) {
  EXPECT_EQ(cell_->total_dof(), 12);
  absl::StatusOr<const CellArm*> left = cell_->FindArm("left");
  ASSERT_TRUE(left.ok());
  EXPECT_EQ((*left)->robot->dof(), 6);
  EXPECT_EQ(cell_->FindArm("middle").status().code(), absl::StatusCode::kNotFound);
  // Upright flange at (0, 0.141, 0.835) in the base frame; the base sits at y = +0.25.
  const Eigen::VectorXd upright = (Eigen::VectorXd(6) << 0, -M_PI / 2, 0, -M_PI / 2, 0, 0).finished();
  const Eigen::Vector3d tool = (*left)->ToolPoseInWorld(upright).translation();
  EXPECT_LT((tool - Eigen::Vector3d(0.0, 0.25 + 0.141 + 0.10, 0.835)).norm(), 1e-9);
}

TEST_F(CellModelTest, WorldFrameIkRoundTrips) {
  for (const CellArm& arm : cell_->arms()) {
    const Eigen::Isometry3d target = robot::TopDownToolPose(Eigen::Vector3d(0.3, 0.0, 0.05), 0.3);
    absl::StatusOr<Eigen::VectorXd> q = arm.SolveIkInWorld(target, arm.park_joints);
    ASSERT_TRUE(q.ok()) << arm.name << ": " << q.status();
    EXPECT_LT(robot::PositionError(arm.ToolPoseInWorld(*q), target), 1e-3);
  }
}

TEST_F(CellModelTest, HomePosesLieInsideTheSafetyEnvelopeAndTheEnvelopeCheckerEnforcesIt) {
  Eigen::VectorXd home(cell_->total_dof());
  int offset = 0;
  for (const CellArm& arm : cell_->arms()) {
    const Eigen::Vector3d tip = arm.ToolPoseInWorld(arm.park_joints).translation();
    EXPECT_TRUE(ToolTipInsideEnvelope(config_, tip)) << arm.name << ": " << DescribeEnvelopeViolation(config_, tip);
    home.segment(offset, arm.robot->dof()) = arm.park_joints;
    offset += arm.robot->dof();
  }
  absl::StatusOr<std::unique_ptr<robot::CellCollisionChecker>> checker =
      cell_->MakeCollisionChecker({}, {}, cell_->WithSafetyEnvelope());
  ASSERT_TRUE(checker.ok()) << checker.status();
  EXPECT_TRUE((*checker)->IsCollisionFree(home));
  // The left arm turned to point straight back (-x): its tool tip is behind the envelope's x min.
  Eigen::VectorXd behind = home;
  behind[0] = M_PI;
  behind.segment(1, 5) = ReadyPose().segment(1, 5);
  const Eigen::Vector3d tip = cell_->arms()[0].ToolPoseInWorld(behind.head(6)).translation();
  ASSERT_FALSE(ToolTipInsideEnvelope(config_, tip)) << tip.transpose();
  EXPECT_FALSE((*checker)->IsCollisionFree(behind));
  absl::StatusOr<robot::CollisionReport> report = (*checker)->Check(behind);
  ASSERT_TRUE(report.ok());
  ASSERT_FALSE(report->contacts.empty());
  EXPECT_EQ(report->contacts[0].body_a, "left/tool_tip");
  EXPECT_EQ(report->contacts[0].body_b, "safety_envelope");
}

TEST_F(CellModelTest, CheckerCoversStaticAndSceneObstaclesAndHeldObjects) {
  domain::SceneDescription scene;
  domain::SceneObject block;
  block.id = "block_red_0";
  block.category = domain::ObjectCategory::kBlock;
  block.pose = {0.3, 0.0, 0.0};
  block.top_height_m = 0.04;
  block.size_x_m = block.size_y_m = block.size_z_m = 0.04;
  domain::SceneObject zone = block;
  zone.id = "zone_green";
  zone.category = domain::ObjectCategory::kZone;
  scene.objects = {block, zone};
  const std::vector<robot::BoxObstacle> boxes = ObstaclesFromScene(scene);
  ASSERT_EQ(boxes.size(), 1u);
  EXPECT_EQ(boxes[0].name, "block_red_0");
  EXPECT_NEAR(boxes[0].pose_in_world.translation().z(), 0.02, 1e-12);
  EXPECT_TRUE(ObstaclesFromScene(scene, {"block_red_0"}).empty());

  const CellArm& left = **cell_->FindArm("left");
  const CellArm& right = **cell_->FindArm("right");
  // Left tool tip 1 cm into the block.
  absl::StatusOr<Eigen::VectorXd> q_left =
      left.SolveIkInWorld(robot::TopDownToolPose(Eigen::Vector3d(0.3, 0.0, 0.03), 0.0), ReadyPose());
  ASSERT_TRUE(q_left.ok());
  Eigen::VectorXd state(12);
  // The right arm parked at its home (swung outward, out of the camera's view of the workspace).
  state << *q_left, right.park_joints;

  auto plain = cell_->MakeCollisionChecker();
  ASSERT_TRUE(plain.ok()) << plain.status();
  EXPECT_EQ((*plain)->environment().size(), 1u);  // The table only (no obstacles in sim_default).
  EXPECT_TRUE((*plain)->IsCollisionFree(state));

  // The cup itself may touch the block (its capsule stops 1 cm short of the tip); a held box may not.
  auto with_block = cell_->MakeCollisionChecker(boxes, {{"left", robot::HeldObject::BelowTool({0.03, 0.03, 0.03})}});
  ASSERT_TRUE(with_block.ok()) << with_block.status();
  absl::StatusOr<robot::CollisionReport> report = (*with_block)->Check(state);
  ASSERT_TRUE(report.ok());
  ASSERT_TRUE(report->in_collision());
  EXPECT_EQ(report->contacts[0].body_a, "left/held:held");

  EXPECT_EQ(cell_->MakeCollisionChecker({}, {{"middle", robot::HeldObject::BelowTool({0.03, 0.03, 0.03})}})
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(CellModelTest, HomePoseOutsideLimitsIsRejected) {
  CellConfig bad = config_;
  bad.arms[0].park_joints_rad = {0, 2.0, 0, 0, 0, 0};  // J2 upper limit is 90 deg.
  absl::StatusOr<std::unique_ptr<CellModel>> cell = CellModel::Create(bad);
  EXPECT_EQ(cell.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(cell.status().message(), ::testing::HasSubstr("park_joints_deg"));
  bad = config_;
  bad.arms[1].urdf_path = "/nonexistent/robot.urdf";
  cell = CellModel::Create(bad);
  EXPECT_EQ(cell.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(cell.status().message(), ::testing::HasSubstr("arm 'right'"));
}

// The layout requirement of the default cell (coarse grid; the tool uses 1 cm cells): every workspace cell is
// reachable top-down by at least one arm, and the band around y = 0 by both.
TEST_F(CellModelTest, DefaultCellIsCoveredAndSharesTheCentralBand) {
  ReachabilityOptions options;
  options.cell_size_m = 0.05;
  absl::StatusOr<ReachabilityMap> map = ComputeReachability(*cell_, options);
  ASSERT_TRUE(map.ok()) << map.status();
  const ReachabilitySummary summary = SummarizeReachability(*map);
  EXPECT_DOUBLE_EQ(summary.any_fraction, 1.0);
  EXPECT_GE(summary.shared_band_half_width_m, 0.05);
  EXPECT_GT(summary.arm_fraction[0], 0.5);
  EXPECT_GT(summary.arm_fraction[1], 0.5);
}

}  // namespace
}  // namespace exs2d::cell
