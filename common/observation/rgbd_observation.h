// One top-down RGB-D observation in memory: the one type a camera captures into (the arm gateway's
// CapturedFrame), the observation codec decodes into and grounding perceives from (grounding::Observation).
// The wire form is exs2d.common.v1.Observation (common/observation/proto_observation.h converts); the
// simulator's renderer writes its own raw buffers (sim::RgbdFrame), which the gateway turns into this.
//
// Frames and units: the camera follows the OpenCV pinhole convention (x right along image columns, y down
// along rows, z forward along the optical axis); `camera_in_world` maps camera coordinates to the world
// (cell) frame of docs/architecture.md §4 (table surface, z up). Depth is the distance along the optical axis
// in meters (not the ray length); 0 marks a missing pixel. Everything is SI.
//
// Thread-safety: a plain value; const access from many threads is safe (cv::Mat headers share their pixel
// buffers, which no reader writes).
#ifndef EXS2D_COMMON_OBSERVATION_RGBD_OBSERVATION_H_
#define EXS2D_COMMON_OBSERVATION_RGBD_OBSERVATION_H_

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

#include "absl/time/time.h"
#include "common/geometry/camera_intrinsics.h"

namespace exs2d::observation {

struct RgbdObservation {
  cv::Mat color_rgb8;  // CV_8UC3, RGB channel order (not OpenCV's BGR), height x width.
  cv::Mat depth_m;     // CV_32FC1, meters along the optical axis; 0 = invalid.
  // The images' size, the pinhole and the valid depth range; depth_max_m 0: no upper bound given.
  geometry::CameraIntrinsics intrinsics;
  Eigen::Isometry3d camera_in_world = Eigen::Isometry3d::Identity();  // Optical frame in the world frame.
  absl::Time capture_time = absl::UnixEpoch();
  std::string cell_id;
  // The simulated world that rendered it (exs2d.common.v1.Observation.world_id); empty for a hardware cell.
  std::string world_id;
};

}  // namespace exs2d::observation

#endif  // EXS2D_COMMON_OBSERVATION_RGBD_OBSERVATION_H_
