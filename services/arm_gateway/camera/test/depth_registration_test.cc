#include "services/arm_gateway/camera/depth_registration.h"

#include "gtest/gtest.h"

namespace exs2d::arm_gateway::camera {
namespace {

constexpr geometry::CameraIntrinsics kPinhole{64, 48, 40.0, 40.0, 32.0, 24.0};

TEST(DepthRegistrationTest, IdentityExtrinsicKeepsEveryPixelAndScalesToMeters) {
  absl::StatusOr<DepthRegistration> registration =
      DepthRegistration::Create(kPinhole, kPinhole, Eigen::Isometry3d::Identity(), 0.001);
  ASSERT_TRUE(registration.ok()) << registration.status();
  cv::Mat raw(48, 64, CV_16UC1, cv::Scalar(1500));
  raw.at<uint16_t>(10, 20) = 0;
  absl::StatusOr<cv::Mat> depth = registration->Register(raw);
  ASSERT_TRUE(depth.ok()) << depth.status();
  EXPECT_EQ(depth->type(), CV_32FC1);
  EXPECT_FLOAT_EQ(depth->at<float>(5, 5), 1.5f);
  EXPECT_FLOAT_EQ(depth->at<float>(47, 63), 1.5f);
  EXPECT_FLOAT_EQ(depth->at<float>(10, 20), 0.0f) << "a pixel without depth stays without depth";
}

// Depth imager 5 cm to the colour imager's left (colour frame x): a point at z shifts by fx * 0.05 / z pixels.
TEST(DepthRegistrationTest, BaselineShiftsByDisparityAndTheNearerSurfaceWins) {
  Eigen::Isometry3d depth_in_color = Eigen::Isometry3d::Identity();
  depth_in_color.translation() = Eigen::Vector3d(0.05, 0.0, 0.0);
  absl::StatusOr<DepthRegistration> registration = DepthRegistration::Create(kPinhole, kPinhole, depth_in_color, 0.001);
  ASSERT_TRUE(registration.ok());
  cv::Mat raw(48, 64, CV_16UC1, cv::Scalar(2000));  // Background at 2 m: shift 1 px.
  raw.at<uint16_t>(24, 30) = 500;                   // A foreground point at 0.5 m: shift 4 px.
  absl::StatusOr<cv::Mat> depth = registration->Register(raw);
  ASSERT_TRUE(depth.ok());
  EXPECT_FLOAT_EQ(depth->at<float>(24, 34), 0.5f) << "foreground lands 4 px right and hides the background";
  EXPECT_FLOAT_EQ(depth->at<float>(24, 10), 2.0f) << "background shifts by 1 px";
  EXPECT_FLOAT_EQ(depth->at<float>(24, 0), 0.0f) << "no depth pixel lands on the first column";
  EXPECT_FLOAT_EQ(depth->at<float>(24, 31), 0.0f)
      << "the foreground's occlusion shadow: no depth pixel saw that background, so no depth (not a guess)";
}

TEST(DepthRegistrationTest, UpsamplingFillsTheFootprintWithoutHoles) {
  const geometry::CameraIntrinsics depth{32,   24,  20.0, 20.0,
                                         16.0, 12.0};  // Half the colour resolution, same field of view.
  absl::StatusOr<DepthRegistration> registration =
      DepthRegistration::Create(depth, kPinhole, Eigen::Isometry3d::Identity(), 0.001);
  ASSERT_TRUE(registration.ok());
  absl::StatusOr<cv::Mat> out = registration->Register(cv::Mat(24, 32, CV_16UC1, cv::Scalar(1000)));
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(cv::countNonZero(*out), 64 * 48);
}

TEST(DepthRegistrationTest, RejectsWrongFramesAndBadOptions) {
  absl::StatusOr<DepthRegistration> registration =
      DepthRegistration::Create(kPinhole, kPinhole, Eigen::Isometry3d::Identity(), 0.001);
  ASSERT_TRUE(registration.ok());
  EXPECT_EQ(registration->Register(cv::Mat(48, 64, CV_8UC1)).status().code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(registration->Register(cv::Mat(24, 64, CV_16UC1)).status().code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(DepthRegistration::Create(kPinhole, kPinhole, Eigen::Isometry3d::Identity(), 0.0).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(
      DepthRegistration::Create(geometry::CameraIntrinsics{}, kPinhole, Eigen::Isometry3d::Identity(), 0.001)
          .status()
          .code(),
      absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::arm_gateway::camera
