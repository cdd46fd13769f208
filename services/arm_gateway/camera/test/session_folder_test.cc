// Record then replay: RecordingCamera writes what it captures into a session folder, ReplayCamera plays it back.
#include <filesystem>
#include <fstream>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/arm_gateway/camera/recording_camera.h"
#include "services/arm_gateway/camera/replay_camera.h"
#include "services/arm_gateway/camera/session_folder.h"

namespace exs2d::arm_gateway::camera {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string TempFolder(const std::string& name) {
  const fs::path path = fs::path(::testing::TempDir()) / absl::StrCat("exs2d_session_", name, "_", getpid());
  fs::remove_all(path);
  return path.string();
}

CameraModel Model() {
  CameraModel model;
  model.intrinsics = {16, 12, 20.0, 20.0, 8.0, 6.0, 0.1, 5.0};
  return model;
}

// A camera whose frames differ by index: colour (i, 2i, 3i), depth 0.5 + 0.1 i m with one invalid pixel.
class CountingCamera final : public Camera {
 public:
  absl::string_view driver_name() const override { return "counting"; }
  absl::StatusOr<CapturedFrame> Capture() override {
    CapturedFrame frame;
    SetCamera(Model(), &frame);
    frame.color_rgb8 = cv::Mat(12, 16, CV_8UC3, cv::Scalar(count_, 2 * count_, 3 * count_));
    frame.color_rgb8.at<cv::Vec3b>(1, 2) = cv::Vec3b(255, 0, 0);
    frame.depth_m = cv::Mat(12, 16, CV_32FC1, cv::Scalar(0.5f + 0.1f * count_));
    frame.depth_m.at<float>(3, 4) = 0.0f;
    frame.capture_time = absl::FromUnixMillis(1000 + count_);
    ++count_;
    return frame;
  }

 private:
  int count_ = 1;
};

TEST(SessionFolderTest, RecordedFramesReplayInOrderAndLoop) {
  const std::string folder = TempFolder("roundtrip");
  {
    absl::StatusOr<std::unique_ptr<RecordingCamera>> recorder =
        RecordingCamera::Create(std::make_unique<CountingCamera>(), folder);
    ASSERT_TRUE(recorder.ok()) << recorder.status();
    ASSERT_TRUE((*recorder)->Capture().ok());
    ASSERT_TRUE((*recorder)->Capture().ok());
  }
  absl::StatusOr<Session> session = LoadSession(folder);
  ASSERT_TRUE(session.ok()) << session.status();
  ASSERT_EQ(session->frames.size(), 2u);
  EXPECT_EQ(session->frames[1].exposure_time, absl::FromUnixMillis(1002));
  EXPECT_EQ(session->intrinsics.fx_px, 20.0);

  CameraModel cell = Model();
  cell.pose_world.translation() = Eigen::Vector3d(0.3, 0.0, 0.9);
  absl::StatusOr<std::unique_ptr<ReplayCamera>> replay = ReplayCamera::Create(folder, /*loop=*/true, cell);
  ASSERT_TRUE(replay.ok()) << replay.status();
  for (int pass = 0; pass < 2; ++pass) {
    for (int i = 1; i <= 2; ++i) {
      absl::StatusOr<CapturedFrame> frame = (*replay)->Capture();
      ASSERT_TRUE(frame.ok()) << frame.status();
      EXPECT_EQ(frame->color_rgb8.at<cv::Vec3b>(5, 5), cv::Vec3b(i, 2 * i, 3 * i));
      EXPECT_EQ(frame->color_rgb8.at<cv::Vec3b>(1, 2), cv::Vec3b(255, 0, 0)) << "RGB order survives the PNG";
      EXPECT_NEAR(frame->depth_m.at<float>(5, 5), 0.5 + 0.1 * i, 0.0005) << "millimetre depth PNG";
      EXPECT_EQ(frame->depth_m.at<float>(3, 4), 0.0f) << "invalid depth stays invalid";
      EXPECT_DOUBLE_EQ(frame->camera_in_world.translation().z(), 0.9) << "pose from the cell file";
    }
  }
}

TEST(SessionFolderTest, WithoutLoopTheEndIsUnavailable) {
  const std::string folder = TempFolder("end");
  absl::StatusOr<std::unique_ptr<SessionWriter>> writer = SessionWriter::Create(folder);
  ASSERT_TRUE(writer.ok());
  CountingCamera source;
  ASSERT_TRUE((*writer)->Append(*source.Capture()).ok());
  absl::StatusOr<std::unique_ptr<ReplayCamera>> replay = ReplayCamera::Create(folder, /*loop=*/false, Model());
  ASSERT_TRUE(replay.ok()) << replay.status();
  EXPECT_TRUE((*replay)->Capture().ok());
  absl::StatusOr<CapturedFrame> after = (*replay)->Capture();
  EXPECT_EQ(after.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(after.status().message(), HasSubstr(folder));
}

TEST(SessionFolderTest, ClearErrorsForBadSessions) {
  EXPECT_EQ(LoadSession(TempFolder("missing")).status().code(), absl::StatusCode::kNotFound);

  const std::string folder = TempFolder("sized");
  absl::StatusOr<std::unique_ptr<SessionWriter>> writer = SessionWriter::Create(folder);
  ASSERT_TRUE(writer.ok());
  CountingCamera source;
  ASSERT_TRUE((*writer)->Append(*source.Capture()).ok());
  EXPECT_EQ(SessionWriter::Create(folder).status().code(), absl::StatusCode::kFailedPrecondition)
      << "a second recording must not overwrite the first";
  CameraModel other = Model();
  other.intrinsics.width_px = 640;
  EXPECT_EQ(ReplayCamera::Create(folder, true, other).status().code(), absl::StatusCode::kFailedPrecondition);

  fs::remove(fs::path(folder) / "depth_000000.png");
  absl::StatusOr<Session> broken = LoadSession(folder);
  EXPECT_EQ(broken.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(broken.status().message(), HasSubstr("depth_000000.png"));

  std::ofstream(fs::path(folder) / "session.yaml") << "format: something-else\n";
  EXPECT_EQ(LoadSession(folder).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d::arm_gateway::camera
