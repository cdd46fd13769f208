#include "common/robot/robot_model.h"

#include <cmath>
#include <random>
#include <string>

#include "common/robot/pose_utils.h"
#include "common/robot/test/test_paths.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::robot {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;

std::shared_ptr<const RobotModel> LoadPro630() {
  absl::StatusOr<std::unique_ptr<RobotModel>> model =
      RobotModel::CreateFromUrdfFile(testing::Pro630UrdfPath(), RobotModelOptions{});
  EXPECT_TRUE(model.ok()) << model.status();
  return model.ok() ? std::shared_ptr<const RobotModel>(std::move(model).value()) : nullptr;
}

Eigen::VectorXd Degrees(std::initializer_list<double> values) {
  Eigen::VectorXd q(values.size());
  int i = 0;
  for (double v : values) q[i++] = v * kDeg;
  return q;
}

// R = Rz(rz) Ry(ry) Rx(rx), the controller's get_coords convention (reference §1.3).
Eigen::Matrix3d RpyDegrees(double rx, double ry, double rz) {
  return (Eigen::AngleAxisd(rz * kDeg, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ry * kDeg, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rx * kDeg, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d FlangePose(const RobotModel& model, const Eigen::VectorXd& q) {
  absl::StatusOr<Eigen::Isometry3d> pose = model.LinkPose(q, "link6");
  EXPECT_TRUE(pose.ok()) << pose.status();
  return pose.ok() ? *pose : Eigen::Isometry3d::Identity();
}

TEST(RobotModelTest, LoadsPro630ChainLimitsAndVelocities) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  EXPECT_EQ(model->robot_name(), "pro630");
  ASSERT_EQ(model->dof(), 6);
  EXPECT_EQ(model->joints()[0].name, "joint1");
  EXPECT_EQ(model->joints()[5].name, "joint6");
  EXPECT_NEAR(model->joints()[1].lower, -270 * kDeg, 1e-6);
  EXPECT_NEAR(model->joints()[1].upper, 90 * kDeg, 1e-6);
  EXPECT_NEAR(model->joints()[3].lower, -260 * kDeg, 1e-6);
  EXPECT_NEAR(model->joints()[3].upper, 80 * kDeg, 1e-6);
  EXPECT_NEAR(model->joints()[4].upper, 168 * kDeg, 1e-6);
  EXPECT_NEAR(model->joints()[5].upper, 174 * kDeg, 1e-6);
  for (const JointInfo& joint : model->joints()) EXPECT_NEAR(joint.max_velocity, 1.885, 1e-9);
}

TEST(RobotModelTest, UprightPutsFlangeAt0_141_835mm) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  const Eigen::Isometry3d flange = FlangePose(*model, Degrees({0, -90, 0, -90, 0, 0}));
  EXPECT_NEAR(flange.translation().x(), 0.0, 1e-9);
  EXPECT_NEAR(flange.translation().y(), 0.141, 1e-9);
  EXPECT_NEAR(flange.translation().z(), 0.835, 1e-9);
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.linear() = RpyDegrees(90, 0, -180);
  EXPECT_LT(OrientationError(flange, expected), 1e-9);
}

TEST(RobotModelTest, AllZeroStretchesAlongX) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  const Eigen::Isometry3d flange = FlangePose(*model, Degrees({0, 0, 0, 0, 0, 0}));
  EXPECT_NEAR(flange.translation().x(), 0.535, 1e-9);
  EXPECT_NEAR(flange.translation().y(), 0.141, 1e-9);
  EXPECT_NEAR(flange.translation().z(), 0.110, 1e-9);
}

TEST(RobotModelTest, MatchesPymycobotDemoPose) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  const Eigen::Isometry3d flange =
      FlangePose(*model, Degrees({-8.489, -102.576, 97.113, -85.259, -89.232, -31.509}));
  EXPECT_NEAR(flange.translation().x() * 1000, 311.7, 0.1);
  EXPECT_NEAR(flange.translation().y() * 1000, 43.2, 0.1);
  EXPECT_NEAR(flange.translation().z() * 1000, 441.1, 0.1);
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.linear() = RpyDegrees(178.98, -0.28, 113.03);
  EXPECT_LT(OrientationError(flange, expected), 0.02 * kDeg);
}

TEST(RobotModelTest, MatchesPro600HomePoseToolDown) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  const Eigen::Isometry3d flange = FlangePose(*model, Degrees({0, -90, 90, -90, -90, 0}));
  EXPECT_NEAR(flange.translation().x() * 1000, 361, 1.0);
  EXPECT_NEAR(flange.translation().y() * 1000, 88, 1.0);
  EXPECT_NEAR(flange.translation().z() * 1000, 421, 1.0);
  Eigen::Isometry3d expected = Eigen::Isometry3d::Identity();
  expected.linear() = RpyDegrees(180, 0, 90);
  EXPECT_LT(OrientationError(flange, expected), 1e-6);
}

TEST(RobotModelTest, ToolTipIsTenCentimetresAlongFlangeZ) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  std::mt19937 generator(7);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) {
      q[i] = std::uniform_real_distribution<double>(model->joints()[i].lower, model->joints()[i].upper)(generator);
    }
    const Eigen::Isometry3d flange = FlangePose(*model, q);
    const Eigen::Isometry3d tool = model->ToolPose(q);
    EXPECT_LT((tool.translation() - (flange.translation() + 0.10 * flange.linear().col(2))).norm(), 1e-12);
    EXPECT_LT(OrientationError(tool, flange), 1e-9);
  }
}

TEST(RobotModelTest, LinkPosesCoverChainAndFixedLinks) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  const Eigen::VectorXd q = Degrees({10, -80, 30, -40, 20, 5});
  const std::vector<Eigen::Isometry3d> poses = model->ComputeLinkPoses(q);
  ASSERT_EQ(poses.size(), model->links().size());
  std::vector<std::string> names;
  for (const LinkInfo& link : model->links()) names.push_back(link.name);
  EXPECT_THAT(names, ::testing::UnorderedElementsAre("base_link", "link1", "link2", "link3", "link4", "link5",
                                                     "link6", "suction_tool", "tool_tip"));
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i] == "tool_tip") {
      EXPECT_LT(PositionError(poses[i], model->ToolPose(q)), 1e-12);
    }
  }
}

TEST(RobotModelTest, CylindersBecomeCapsulesOnTheirBodies) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  ASSERT_EQ(model->collision_shapes().size(), 8u);
  int tool_shapes = 0;
  for (const CollisionShape& shape : model->collision_shapes()) {
    EXPECT_EQ(shape.type, ShapeType::kCapsule);
    EXPECT_GE(shape.radius, 0.02);
    EXPECT_LE(shape.radius, 0.06);
    if (shape.link_name == "suction_tool") {
      ++tool_shapes;
      EXPECT_EQ(shape.body, model->tool_body());
    }
    if (shape.link_name == "link2") {
      EXPECT_NEAR(shape.length, 0.209, 1e-12);
    }
  }
  EXPECT_EQ(tool_shapes, 1);
}

TEST(RobotModelTest, JacobianMatchesFiniteDifferences) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  std::mt19937 generator(11);
  constexpr double kStep = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) {
      q[i] = std::uniform_real_distribution<double>(model->joints()[i].lower, model->joints()[i].upper)(generator);
    }
    const Eigen::MatrixXd jacobian = model->Jacobian(q);
    const Eigen::Isometry3d pose = model->ToolPose(q);
    for (int j = 0; j < 6; ++j) {
      Eigen::VectorXd moved = q;
      moved[j] += kStep;
      const Eigen::Isometry3d next = model->ToolPose(moved);
      const Eigen::Vector3d linear = (next.translation() - pose.translation()) / kStep;
      const Eigen::AngleAxisd rotation(next.linear() * pose.linear().transpose());
      const Eigen::Vector3d angular = rotation.axis() * rotation.angle() / kStep;
      EXPECT_LT((jacobian.col(j).head<3>() - linear).norm(), 1e-5) << "joint " << j;
      EXPECT_LT((jacobian.col(j).tail<3>() - angular).norm(), 1e-5) << "joint " << j;
    }
  }
}

TEST(RobotModelTest, ToolPoseAndJacobianAgreeWithTheSeparateCalls) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  std::mt19937 generator(5);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) {
      q[i] = std::uniform_real_distribution<double>(model->joints()[i].lower, model->joints()[i].upper)(generator);
    }
    Eigen::MatrixXd jacobian(6, 6);
    Eigen::Isometry3d pose;
    model->ToolPoseAndJacobian(q.data(), &pose, jacobian);
    EXPECT_LT((pose.matrix() - model->ToolPose(q).matrix()).norm(), 1e-12);
    EXPECT_LT((jacobian - model->Jacobian(q)).norm(), 1e-12);
  }
}

// Sound: every pose the arm actually reaches passes the screen (any configuration, limits included or not);
// a top-down pose well beyond the arm's reach is ruled out, one at the workspace is not.
TEST(RobotModelTest, ReachScreenNeverRejectsAReachedPoseAndRulesOutFarOnes) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  std::mt19937 generator(9);
  std::uniform_real_distribution<double> any(-2 * M_PI, 2 * M_PI);
  for (int trial = 0; trial < 20000; ++trial) {
    Eigen::VectorXd q(6);
    for (int i = 0; i < 6; ++i) q[i] = any(generator);
    ASSERT_TRUE(model->MayReach(model->ToolPose(q), 0.0)) << q.transpose();
  }
  EXPECT_TRUE(model->MayReach(TopDownToolPose(Eigen::Vector3d(0.3, 0.0, 0.05), 0.4)));
  // The wrist centre of a top-down pose is 0.153 m above the tip; the chain from the shoulder (z = 0.205)
  // to it spans at most hypot(0.088, 0.269 + 0.266 + 0.095) = 0.636 m.
  EXPECT_TRUE(model->MayReach(TopDownToolPose(Eigen::Vector3d(0.63, 0.0, 0.052), 1.0)));
  EXPECT_FALSE(model->MayReach(TopDownToolPose(Eigen::Vector3d(0.64, 0.0, 0.052), 1.0)));
  EXPECT_FALSE(model->MayReach(TopDownToolPose(Eigen::Vector3d(0.25, -0.66, 0.14), -0.5)));
}

TEST(RobotModelTest, ValidateJointPositionsNamesTheBadJoint) {
  auto model = LoadPro630();
  ASSERT_NE(model, nullptr);
  EXPECT_TRUE(model->ValidateJointPositions(Degrees({0, -90, 0, -90, 0, 0})).ok());
  absl::Status status = model->ValidateJointPositions(Degrees({0, 100, 0, -90, 0, 0}));
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("joint2"));
  status = model->ValidateJointPositions(Eigen::VectorXd::Zero(5));
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("expected 6"));
  Eigen::VectorXd nan = Eigen::VectorXd::Zero(6);
  nan[3] = std::nan("");
  EXPECT_EQ(model->ValidateJointPositions(nan).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_FALSE(model->WithinLimits(Degrees({0, -90, 0, 81, 0, 0})));
}

constexpr char kTwoLinkUrdf[] = R"(<?xml version="1.0"?>
<robot name="two_link">
  <link name="base_link"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="VELOCITY"/>
  </joint>
  <link name="l1">
    <collision><geometry>GEOMETRY</geometry></collision>
  </link>
  <joint name="j2" type="JOINT2TYPE">
    <parent link="l1"/><child link="tip"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="0.2" effort="1" velocity="1"/>
  </joint>
  <link name="tip"/>
</robot>)";

std::string TwoLinkUrdf(const std::string& velocity, const std::string& geometry, const std::string& joint2) {
  std::string xml = kTwoLinkUrdf;
  auto replace = [&xml](const std::string& key, const std::string& value) {
    xml.replace(xml.find(key), key.size(), value);
  };
  replace("VELOCITY", velocity);
  replace("GEOMETRY", geometry);
  replace("JOINT2TYPE", joint2);
  return xml;
}

TEST(RobotModelTest, LoadsAnyPrimitiveUrdfWithConfigurableFrames) {
  RobotModelOptions options;
  options.tool_frame = "tip";
  auto model = RobotModel::CreateFromUrdfString(
      TwoLinkUrdf("2", "<box size=\"0.1 0.2 0.3\"/>", "prismatic"), options);
  ASSERT_TRUE(model.ok()) << model.status();
  ASSERT_EQ((*model)->dof(), 2);
  EXPECT_EQ((*model)->joints()[1].type, JointType::kPrismatic);
  EXPECT_EQ((*model)->collision_shapes()[0].type, ShapeType::kBox);
  Eigen::VectorXd q(2);
  q << M_PI / 2, 0.1;
  // j1 turns 90 deg about z, so l1's x (the 0.5 m link) points along base y; j2 slides 0.1 m along l1's y,
  // i.e. along base -x.
  EXPECT_LT(((*model)->ToolPose(q).translation() - Eigen::Vector3d(-0.1, 0.5, 0.1)).norm(), 1e-12);
}

TEST(RobotModelTest, RejectsBadUrdfs) {
  RobotModelOptions options;
  options.tool_frame = "tip";
  const std::string box = "<box size=\"0.1 0.2 0.3\"/>";
  auto expect_invalid = [&](const std::string& xml, const RobotModelOptions& opts, const std::string& text) {
    auto model = RobotModel::CreateFromUrdfString(xml, opts);
    ASSERT_FALSE(model.ok());
    EXPECT_EQ(model.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(model.status().message(), HasSubstr(text));
  };
  expect_invalid("this is not xml", options, "not a valid URDF");
  expect_invalid(TwoLinkUrdf("0", box, "revolute"), options, "velocity");
  expect_invalid(TwoLinkUrdf("1", "<mesh filename=\"l1.stl\"/>", "revolute"), options, "mesh");
  expect_invalid(TwoLinkUrdf("1", box, "floating"), options, "j2");
  RobotModelOptions missing_tool = options;
  missing_tool.tool_frame = "gripper";
  expect_invalid(TwoLinkUrdf("1", box, "revolute"), missing_tool, "tool_frame 'gripper'");
  RobotModelOptions inverted = options;
  inverted.base_link = "tip";
  inverted.tool_frame = "base_link";
  expect_invalid(TwoLinkUrdf("1", box, "revolute"), inverted, "not below");

  auto missing_file = RobotModel::CreateFromUrdfFile("/nonexistent/robot.urdf", options);
  EXPECT_EQ(missing_file.status().code(), absl::StatusCode::kNotFound);
}

}  // namespace
}  // namespace exs2d::robot
