// A rendered frame (the renderer's raw buffers) as the one in-memory observation type: what the sim backend's
// Capture returns and what the grounding tests perceive from, so both see the same pixels, intrinsics and
// pose.
//
// The depth range is the camera's near and far planes; capture_time is the world's simulated time mapped onto
// the Unix epoch (a world's clock starts at 0 on every reset).
// Thread-safety: a pure function.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_FRAME_OBSERVATION_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_FRAME_OBSERVATION_H_

#include <cstring>
#include <opencv2/core.hpp>

#include "absl/time/time.h"
#include "common/observation/rgbd_observation.h"
#include "services/arm_gateway/backends/sim/sim_types.h"

namespace exs2d::arm_gateway::sim {

inline observation::RgbdObservation ObservationOf(const RgbdFrame& frame) {
  observation::RgbdObservation out;
  out.color_rgb8 = cv::Mat(frame.height_px, frame.width_px, CV_8UC3);
  std::memcpy(out.color_rgb8.data, frame.rgb.data(), frame.rgb.size());
  out.depth_m = cv::Mat(frame.height_px, frame.width_px, CV_32FC1);
  std::memcpy(out.depth_m.data, frame.depth_m.data(), frame.depth_m.size() * sizeof(float));
  out.intrinsics = frame.camera.intrinsics;
  out.camera_in_world = Eigen::Isometry3d::Identity();
  out.camera_in_world.translation() = frame.camera.pose.position_m;
  out.camera_in_world.linear() = frame.camera.pose.orientation.normalized().toRotationMatrix();
  out.capture_time = absl::UnixEpoch() + absl::Seconds(frame.sim_time_s);
  return out;
}

}  // namespace exs2d::arm_gateway::sim

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_FRAME_OBSERVATION_H_
