// The v4l2 camera's pipeline with frames injected through FrameSource (no video device needed): colour order,
// depth registration and scale, temporal median, and the staleness rules (missing, repeated, old frames are
// UNAVAILABLE naming the device). OpenCvFrameSource itself, on a real device, is not exercised here.
#include "services/arm_gateway/camera/v4l2_camera.h"

#include <deque>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace exs2d::arm_gateway::camera {
namespace {

using ::testing::HasSubstr;

class ScriptedSource final : public FrameSource {
 public:
  explicit ScriptedSource(std::string device, std::deque<absl::StatusOr<TimedImage>>* script)
      : device_(std::move(device)), script_(script) {}
  const std::string& device() const override { return device_; }
  absl::StatusOr<TimedImage> Grab() override {
    if (script_->empty()) return absl::UnavailableError(absl::StrCat("camera device ", device_, ": no frame"));
    absl::StatusOr<TimedImage> next = std::move(script_->front());
    script_->pop_front();
    return next;
  }

 private:
  std::string device_;
  std::deque<absl::StatusOr<TimedImage>>* script_;
};

constexpr int kWidth = 8;
constexpr int kHeight = 6;
const absl::Time kT0 = absl::FromUnixSeconds(1'000'000);

class V4l2CameraTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.color.intrinsics = {kWidth, kHeight, 10.0, 10.0, 4.0, 3.0, 0.01, 10.0};
    options_.depth = geometry::CameraIntrinsics{kWidth, kHeight, 10.0, 10.0, 4.0, 3.0};
    options_.depth_scale_m = 0.001;
    options_.clock = [this] { return now_; };
  }

  std::unique_ptr<V4l2Camera> Make() {
    absl::StatusOr<std::unique_ptr<V4l2Camera>> camera =
        V4l2Camera::Create(options_, std::make_unique<ScriptedSource>("/dev/video4", &color_),
                           std::make_unique<ScriptedSource>("/dev/video2", &depth_));
    EXPECT_TRUE(camera.ok()) << camera.status();
    return camera.ok() ? std::move(*camera) : nullptr;
  }

  static TimedImage Color(absl::Time t) {
    TimedImage frame{cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(10, 20, 30)), t};  // BGR.
    return frame;
  }
  static TimedImage Depth(absl::Time t, uint16_t value) {
    return TimedImage{cv::Mat(kHeight, kWidth, CV_16UC1, cv::Scalar(value)), t};
  }

  V4l2CameraOptions options_;
  absl::Time now_ = kT0 + absl::Milliseconds(30);
  std::deque<absl::StatusOr<TimedImage>> color_;
  std::deque<absl::StatusOr<TimedImage>> depth_;
};

TEST_F(V4l2CameraTest, FreshFramesGiveRgbAndRegisteredDepthInMeters) {
  color_.push_back(Color(kT0 + absl::Milliseconds(20)));
  depth_.push_back(Depth(kT0 + absl::Milliseconds(10), 850));
  std::unique_ptr<V4l2Camera> camera = Make();
  absl::StatusOr<CapturedFrame> frame = camera->Capture();
  ASSERT_TRUE(frame.ok()) << frame.status();
  EXPECT_EQ(frame->color_rgb8.at<cv::Vec3b>(2, 3), cv::Vec3b(30, 20, 10)) << "RGB order";
  EXPECT_FLOAT_EQ(frame->depth_m.at<float>(2, 3), 0.85f);
  EXPECT_EQ(frame->capture_time, kT0 + absl::Milliseconds(20)) << "the colour frame's exposure time";
  EXPECT_EQ(frame->intrinsics.fx_px, 10.0);
}

TEST_F(V4l2CameraTest, MedianOverNDepthFrames) {
  options_.median_frames = 3;
  depth_.push_back(Depth(kT0 + absl::Milliseconds(1), 800));
  depth_.push_back(Depth(kT0 + absl::Milliseconds(2), 4000));
  depth_.push_back(Depth(kT0 + absl::Milliseconds(3), 810));
  color_.push_back(Color(kT0 + absl::Milliseconds(4)));
  std::unique_ptr<V4l2Camera> camera = Make();
  absl::StatusOr<CapturedFrame> frame = camera->Capture();
  ASSERT_TRUE(frame.ok()) << frame.status();
  EXPECT_FLOAT_EQ(frame->depth_m.at<float>(0, 0), 0.81f);
  EXPECT_TRUE(depth_.empty()) << "three depth frames were read";
}

TEST_F(V4l2CameraTest, RepeatedFrameIsUnavailableNotPassedOffAsNew) {
  for (int i = 0; i < 2; ++i) {
    color_.push_back(Color(kT0 + absl::Milliseconds(20)));  // A stuck device: the same buffer twice.
    depth_.push_back(Depth(kT0 + absl::Milliseconds(10 + i), 850));
  }
  std::unique_ptr<V4l2Camera> camera = Make();
  ASSERT_TRUE(camera->Capture().ok());
  absl::StatusOr<CapturedFrame> again = camera->Capture();
  EXPECT_EQ(again.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(again.status().message(), HasSubstr("/dev/video4"));
  EXPECT_THAT(again.status().message(), HasSubstr("no new frame"));
}

TEST_F(V4l2CameraTest, OldFrameIsUnavailableNamingTheDevice) {
  options_.max_frame_age = absl::Milliseconds(100);
  now_ = kT0 + absl::Seconds(2);
  color_.push_back(Color(now_ - absl::Milliseconds(5)));
  depth_.push_back(Depth(now_ - absl::Milliseconds(1500), 850));
  std::unique_ptr<V4l2Camera> camera = Make();
  absl::StatusOr<CapturedFrame> frame = camera->Capture();
  EXPECT_EQ(frame.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(frame.status().message(), HasSubstr("/dev/video2"));
  EXPECT_THAT(frame.status().message(), HasSubstr("old"));
}

TEST_F(V4l2CameraTest, MissingFrameIsUnavailableNamingTheDevice) {
  depth_.push_back(Depth(kT0, 850));
  std::unique_ptr<V4l2Camera> camera = Make();
  absl::StatusOr<CapturedFrame> frame = camera->Capture();
  EXPECT_EQ(frame.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_THAT(frame.status().message(), HasSubstr("/dev/video4"));
}

TEST_F(V4l2CameraTest, WrongFormatIsDataLoss) {
  depth_.push_back(TimedImage{cv::Mat(kHeight, kWidth, CV_8UC1, cv::Scalar(1)), kT0});
  std::unique_ptr<V4l2Camera> camera = Make();
  EXPECT_EQ(camera->Capture().status().code(), absl::StatusCode::kDataLoss);
  depth_.push_back(Depth(kT0 + absl::Milliseconds(1), 850));
  color_.push_back(TimedImage{cv::Mat(kHeight, kWidth + 2, CV_8UC3), kT0 + absl::Milliseconds(2)});
  EXPECT_EQ(camera->Capture().status().code(), absl::StatusCode::kDataLoss);
}

TEST_F(V4l2CameraTest, BadOptionsAreInvalidArgument) {
  options_.median_frames = 0;
  absl::StatusOr<std::unique_ptr<V4l2Camera>> camera =
      V4l2Camera::Create(options_, std::make_unique<ScriptedSource>("a", &color_),
                         std::make_unique<ScriptedSource>("b", &depth_));
  EXPECT_EQ(camera.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(camera.status().message(), HasSubstr("median_frames"));
}

}  // namespace
}  // namespace exs2d::arm_gateway::camera
