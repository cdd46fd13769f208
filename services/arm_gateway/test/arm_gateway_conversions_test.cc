// The Capture encoding: the one-copy RAW_RGB8 + RAW_DEPTH_F32 path builds exactly the message the common
// observation encoder builds.
#include "services/arm_gateway/arm_gateway_conversions.h"

#include <gtest/gtest.h>

#include <cstring>
#include <opencv2/core.hpp>

#include "common/cell/cell_config.h"
#include "common/observation/proto_observation.h"
#include "google/protobuf/util/message_differencer.h"

namespace exs2d::arm_gateway {
namespace {

CapturedFrame Frame(bool continuous) {
  CapturedFrame frame;
  cv::RNG rng(7);
  cv::Mat color(490, 650, CV_8UC3);
  cv::Mat depth(490, 650, CV_32FC1);
  rng.fill(color, cv::RNG::UNIFORM, 0, 256);
  rng.fill(depth, cv::RNG::UNIFORM, 0.3, 1.2);
  const cv::Rect view(5, 5, 640, 480);
  frame.color_rgb8 = continuous ? color(view).clone() : color(view);
  frame.depth_m = continuous ? depth(view).clone() : depth(view);
  frame.intrinsics = {640, 480, 450.0, 450.0, 319.5, 239.5, 0.01, 10.0};
  frame.camera_in_world = Eigen::Isometry3d::Identity();
  frame.camera_in_world.translation() = Eigen::Vector3d(0.3, 0.0, 0.9);
  frame.camera_in_world.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  frame.capture_time = absl::UnixEpoch() + absl::Seconds(12.25);
  return frame;
}

common::v1::Observation ViaCommonEncoder(const CapturedFrame& frame) {
  observation::RgbdObservation decoded = frame;
  decoded.cell_id = "cell";
  decoded.world_id = "w1";
  return observation::Encode(decoded, ImageEncoding::kRawRgb8, ImageEncoding::kRawDepthF32).value();
}

TEST(CaptureEncodingTest, RawFramesMatchTheCommonEncoder) {
  for (bool continuous : {true, false}) {
    const CapturedFrame frame = Frame(continuous);
    absl::StatusOr<common::v1::Observation> fast = ToProto(
        frame, common::v1::IMAGE_ENCODING_RAW_RGB8, common::v1::IMAGE_ENCODING_RAW_DEPTH_F32, "cell", "w1");
    ASSERT_TRUE(fast.ok()) << fast.status();
    EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(*fast, ViaCommonEncoder(frame)))
        << "continuous=" << continuous;
    EXPECT_EQ(fast->color().data().size(), 640u * 480u * 3u);
    EXPECT_EQ(fast->depth().data().size(), 640u * 480u * 4u);
  }
}

// Issue 20: a client calling Capture with default encodings got JPEG, whose colour shifts misread zones; the
// default is the orchestrator's lossless RAW_RGB8, so every client sees the colours grounding sees.
TEST(CaptureEncodingTest, UnspecifiedColourEncodingIsLosslessRawLikeTheOrchestratorAsks) {
  const CapturedFrame frame = Frame(true);
  absl::StatusOr<common::v1::Observation> defaults = ToProto(
      frame, common::v1::IMAGE_ENCODING_UNSPECIFIED, common::v1::IMAGE_ENCODING_UNSPECIFIED, "cell", "w1");
  ASSERT_TRUE(defaults.ok()) << defaults.status();
  EXPECT_EQ(defaults->color().encoding(), common::v1::IMAGE_ENCODING_RAW_RGB8);
  EXPECT_EQ(defaults->depth().encoding(), common::v1::IMAGE_ENCODING_RAW_DEPTH_F32);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(*defaults, ViaCommonEncoder(frame)));
  // Every pixel comes back exactly (a JPEG round trip of this noise image would not).
  const std::string& data = defaults->color().data();
  ASSERT_EQ(data.size(), 640u * 480u * 3u);
  EXPECT_EQ(0, std::memcmp(data.data(), frame.color_rgb8.data, data.size()));
}

TEST(CaptureEncodingTest, AFrameOfTheWrongTypeIsStillRefused) {
  CapturedFrame frame = Frame(true);
  frame.depth_m = cv::Mat(480, 640, CV_16UC1, cv::Scalar(500));
  absl::StatusOr<common::v1::Observation> encoded = ToProto(
      frame, common::v1::IMAGE_ENCODING_RAW_RGB8, common::v1::IMAGE_ENCODING_RAW_DEPTH_F32, "cell", "w1");
  EXPECT_TRUE(absl::IsInvalidArgument(encoded.status())) << encoded.status();
}

// Issue 15: GetCellModel reports each arm's end effector, so the orchestrator can ask grounding for grasps
// made for it (a gripper cell's letters grasped across, not at a suction point) with no other setting.
TEST(EndEffectorTest, TheCellFilesEndEffectorsAreReportedWithTheGrippersGeometry) {
  absl::StatusOr<cell::CellConfig> suction = cell::LoadCellConfigFile("deploy/cells/sim_default.yaml");
  absl::StatusOr<cell::CellConfig> gripper = cell::LoadCellConfigFile("deploy/cells/sim_gripper.yaml");
  ASSERT_TRUE(suction.ok()) << suction.status();
  ASSERT_TRUE(gripper.ok()) << gripper.status();
  const common::v1::EndEffector cup = ToProto(suction->arms[0].end_effector);
  EXPECT_EQ(cup.type(), common::v1::END_EFFECTOR_TYPE_SUCTION);
  EXPECT_EQ(cup.stroke_m(), 0.0);
  const common::v1::EndEffector fingers = ToProto(gripper->arms[1].end_effector);
  EXPECT_EQ(fingers.type(), common::v1::END_EFFECTOR_TYPE_PARALLEL_GRIPPER);
  EXPECT_DOUBLE_EQ(fingers.stroke_m(), 0.07);
  EXPECT_DOUBLE_EQ(fingers.finger_length_m(), 0.04);
  EXPECT_DOUBLE_EQ(fingers.finger_width_m(), 0.02);
  EXPECT_DOUBLE_EQ(fingers.finger_thickness_m(), 0.008);  // The file leaves it at its default.
  EXPECT_DOUBLE_EQ(fingers.grasp_depth_m(), 0.015);
}

}  // namespace
}  // namespace exs2d::arm_gateway
