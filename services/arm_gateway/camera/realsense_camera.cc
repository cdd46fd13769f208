#include "services/arm_gateway/camera/realsense_camera.h"

#include <cstring>

#include "absl/strings/str_cat.h"

namespace exs2d::arm_gateway::camera {

absl::StatusOr<std::unique_ptr<RealsenseCamera>> RealsenseCamera::Create(const std::string& serial,
                                                                         const CameraModel& cell_camera) {
  std::unique_ptr<RealsenseCamera> camera(new RealsenseCamera());
  camera->device_ = serial.empty() ? std::string("RealSense (first device)") : absl::StrCat("RealSense ", serial);
  try {
    rs2::config config;
    if (!serial.empty()) config.enable_device(serial);
    config.enable_stream(RS2_STREAM_COLOR, cell_camera.intrinsics.width_px, cell_camera.intrinsics.height_px,
                         RS2_FORMAT_RGB8, 30);
    config.enable_stream(RS2_STREAM_DEPTH, cell_camera.intrinsics.width_px, cell_camera.intrinsics.height_px,
                         RS2_FORMAT_Z16, 30);
    rs2::pipeline_profile profile = camera->pipeline_.start(config);
    camera->depth_scale_m_ = profile.get_device().first<rs2::depth_sensor>().get_depth_scale();
    const rs2_intrinsics k =
        profile.get_stream(RS2_STREAM_COLOR).as<rs2::video_stream_profile>().get_intrinsics();
    camera->model_ = cell_camera;
    camera->model_.intrinsics.fx_px = k.fx;
    camera->model_.intrinsics.fy_px = k.fy;
    camera->model_.intrinsics.cx_px = k.ppx;
    camera->model_.intrinsics.cy_px = k.ppy;
  } catch (const rs2::error& e) {
    return absl::UnavailableError(absl::StrCat("camera ", camera->device_, ": ", e.what()));
  }
  return camera;
}

RealsenseCamera::~RealsenseCamera() {
  try {
    pipeline_.stop();
  } catch (const rs2::error&) {
  }
}

absl::StatusOr<CapturedFrame> RealsenseCamera::Capture() {
  absl::MutexLock lock(&mu_);
  CapturedFrame frame;
  try {
    rs2::frameset frames = pipeline_.wait_for_frames(1000);
    if (frames.get_frame_number() <= last_frame_number_) {
      return absl::UnavailableError(absl::StrCat("camera ", device_, ": no new frame"));
    }
    last_frame_number_ = frames.get_frame_number();
    frames = align_.process(frames);
    rs2::video_frame color = frames.get_color_frame();
    rs2::depth_frame depth = frames.get_depth_frame();
    if (!color || !depth || color.get_width() != model_.intrinsics.width_px ||
        color.get_height() != model_.intrinsics.height_px) {
      return absl::DataLossError(absl::StrCat("camera ", device_, ": incomplete or wrong-sized frameset"));
    }
    frame.color_rgb8 = cv::Mat(model_.intrinsics.height_px, model_.intrinsics.width_px, CV_8UC3,
                               const_cast<void*>(color.get_data()))
                           .clone();
    cv::Mat raw(model_.intrinsics.height_px, model_.intrinsics.width_px, CV_16UC1,
                const_cast<void*>(depth.get_data()));
    raw.convertTo(frame.depth_m, CV_32FC1, depth_scale_m_);
  } catch (const rs2::error& e) {
    return absl::UnavailableError(absl::StrCat("camera ", device_, ": ", e.what()));
  }
  SetCamera(model_, &frame);
  frame.capture_time = absl::Now();
  return frame;
}

}  // namespace exs2d::arm_gateway::camera
