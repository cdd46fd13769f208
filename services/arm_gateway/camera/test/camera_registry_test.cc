#include "services/arm_gateway/camera/camera_registry.h"

#include <filesystem>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/camera/session_folder.h"

namespace exs2d::arm_gateway::camera {
namespace {

using ::testing::HasSubstr;

cell::CameraConfig CellCamera() {
  cell::CameraConfig config;
  config.position_m = Eigen::Vector3d(0.315, 0.0, 0.9);
  config.intrinsics = geometry::CameraIntrinsics{4, 3, 5.0, 5.0, 2.0, 1.5, 0.01, 10.0};
  return config;
}

TEST(CameraRegistryTest, NoDriverIsFailedPreconditionNamingTheKey) {
  absl::StatusOr<std::unique_ptr<Camera>> camera = MakeCamera(CellCamera());
  EXPECT_EQ(camera.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(camera.status().message(), HasSubstr("camera.driver"));
}

TEST(CameraRegistryTest, DriverNotBuiltIsInvalidArgumentListingTheBuiltOnes) {
  cell::CameraConfig config = CellCamera();
  config.driver.type = "kinect";
  absl::StatusOr<std::unique_ptr<Camera>> camera = MakeCamera(config);
  EXPECT_EQ(camera.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(
      camera.status().message(),
      HasSubstr("config key 'camera.driver.type': unknown camera driver 'kinect' (known: v4l2, replay"));
}

#ifndef EXS2D_HAVE_LIBREALSENSE
TEST(CameraRegistryTest, LibrealsenseInABuildWithoutItSaysWhy) {
  cell::CameraConfig config = CellCamera();
  config.driver.type = "librealsense";
  absl::StatusOr<std::unique_ptr<Camera>> camera = MakeCamera(config);
  EXPECT_EQ(camera.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(camera.status().message(),
              HasSubstr("unknown camera driver 'librealsense' (known: v4l2, replay)"));
  EXPECT_THAT(camera.status().message(), HasSubstr("built without librealsense2"));
}
#endif

TEST(CameraRegistryTest, V4l2OnAMissingDeviceIsUnavailableNamingIt) {
  cell::CameraConfig config = CellCamera();
  config.driver.type = "v4l2";
  config.driver.color_device = "/dev/exs2d-no-such-video";
  config.driver.depth_device = "/dev/exs2d-no-such-depth";
  config.driver.depth_intrinsics = config.intrinsics;
  absl::StatusOr<std::unique_ptr<Camera>> camera = MakeCamera(config);
  EXPECT_EQ(camera.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(camera.status().message(), HasSubstr("/dev/exs2d-no-such-video"));
}

TEST(CameraRegistryTest, ReplayWithRecordFolderRecordsWhatItReplays) {
  const std::filesystem::path root =
      std::filesystem::path(::testing::TempDir()) / absl::StrCat("exs2d_registry_", getpid());
  std::filesystem::remove_all(root);
  {
    absl::StatusOr<std::unique_ptr<SessionWriter>> writer = SessionWriter::Create((root / "in").string());
    ASSERT_TRUE(writer.ok());
    CapturedFrame frame;
    SetCamera(CameraModelFromCell(CellCamera()), &frame);
    frame.color_rgb8 = cv::Mat(3, 4, CV_8UC3, cv::Scalar(1, 2, 3));
    frame.depth_m = cv::Mat(3, 4, CV_32FC1, cv::Scalar(0.7f));
    ASSERT_TRUE((*writer)->Append(frame).ok());
  }
  cell::CameraConfig config = CellCamera();
  config.driver.type = "replay";
  config.driver.replay_folder = (root / "in").string();
  config.driver.record_folder = (root / "out").string();
  absl::StatusOr<std::unique_ptr<Camera>> camera = MakeCamera(config);
  ASSERT_TRUE(camera.ok()) << camera.status();
  EXPECT_EQ((*camera)->driver_name(), "replay");
  absl::StatusOr<CapturedFrame> frame = (*camera)->Capture();
  ASSERT_TRUE(frame.ok()) << frame.status();
  EXPECT_DOUBLE_EQ(frame->camera_in_world.translation().x(), 0.315);
  absl::StatusOr<Session> recorded = LoadSession((root / "out").string());
  ASSERT_TRUE(recorded.ok()) << recorded.status();
  EXPECT_EQ(recorded->frames.size(), 1u);
}

}  // namespace
}  // namespace exs2d::arm_gateway::camera
