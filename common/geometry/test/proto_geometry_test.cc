#include "common/geometry/proto_geometry.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace exs2d::geometry {
namespace {

using ::testing::HasSubstr;

TEST(ProtoGeometryTest, PoseRoundTripsThroughTheWire) {
  Eigen::Isometry3d pose = TopDownPose({0.3, -0.1, 0.05}, 0.7);
  auto back = FromProto(ToProto(pose), "pose");
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->isApprox(pose, 1e-12));
}

TEST(ProtoGeometryTest, IntrinsicsGoOnTheWireFieldByField) {
  const CameraIntrinsics k{640, 480, 451.0, 452.0, 319.5, 239.5, 0.02, 9.0};
  const common::v1::CameraIntrinsics wire = ToProto(k);
  EXPECT_EQ(wire.width(), 640u);
  EXPECT_EQ(wire.height(), 480u);
  EXPECT_EQ(wire.fx_px(), 451.0);
  EXPECT_EQ(wire.fy_px(), 452.0);
  EXPECT_EQ(wire.cx_px(), 319.5);
  EXPECT_EQ(wire.cy_px(), 239.5);
  EXPECT_EQ(wire.depth_min_m(), 0.02);
  EXPECT_EQ(wire.depth_max_m(), 9.0);
}

TEST(ProtoGeometryTest, NonUnitQuaternionIsRejectedNamingTheField) {
  common::v1::Pose pose = ToProto(Eigen::Isometry3d::Identity());
  pose.mutable_orientation()->set_w(2.0);
  auto result = FromProto(pose, "action.pick_pose");
  ASSERT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(result.status().message(), HasSubstr("action.pick_pose.orientation"));
}

TEST(ProtoGeometryTest, ZeroQuaternionFromAnUnsetMessageIsRejected) {
  auto result = FromProto(common::v1::Pose(), "camera_pose");
  EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(ProtoGeometryTest, NonFinitePositionAndForeignFrameAreRejected) {
  common::v1::Pose pose = ToProto(Eigen::Isometry3d::Identity());
  pose.mutable_position_m()->set_x(std::nan(""));
  EXPECT_THAT(FromProto(pose, "p").status().message(), HasSubstr("p.position_m"));
  pose = ToProto(Eigen::Isometry3d::Identity(), "left_base");
  EXPECT_THAT(FromProto(pose, "p").status().message(), HasSubstr("p.frame"));
  EXPECT_TRUE(FromProto(pose, "p", "left_base").ok());
}

TEST(ProtoGeometryTest, TopDownPosePointsToolZDownAndKeepsYaw) {
  for (double yaw : {-2.5, -0.3, 0.0, 1.2, 3.0}) {
    Eigen::Isometry3d pose = TopDownPose({0, 0, 0}, yaw);
    EXPECT_TRUE(pose.linear().col(2).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
    EXPECT_NEAR(YawOf(pose), yaw, 1e-12);
  }
}

TEST(ProtoGeometryTest, WorkspaceNeedsOrderedFiniteBounds) {
  common::v1::Workspace w;
  w.set_x_min_m(0.1);
  w.set_x_max_m(0.5);
  w.set_y_min_m(-0.4);
  w.set_y_max_m(0.4);
  w.set_z_max_m(0.3);
  EXPECT_TRUE(ValidateWorkspace(w, "workspace").ok());
  w.set_y_max_m(-0.5);
  EXPECT_THAT(ValidateWorkspace(w, "workspace").message(), HasSubstr("y_min_m"));
}

}  // namespace
}  // namespace exs2d::geometry
