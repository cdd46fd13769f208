// Registers a depth image into the colour camera's image (the "align depth to colour" of RGB-D SDKs), for
// cameras whose depth and colour streams come from different imagers (a D455 over V4L2).
//
// Each valid depth pixel is back-projected with the depth intrinsics, moved into the colour optical frame by
// `depth_in_color` (the depth optical frame's pose in the colour optical frame), and its footprint (the
// projections of the pixel's corners) is filled in the colour image, keeping the nearest depth where
// footprints overlap (so an edge never shows the background through the foreground). Colour pixels no depth
// pixel lands on stay 0.
//
// Units: raw depth is CV_16UC1 in units of `depth_scale_m`; the result is CV_32FC1 meters along the colour
// optical axis (z in the colour frame), colour-image size. Pixel centres at integer coordinates. Only the
// pinhole of each CameraIntrinsics is used, not its depth range.
//
// Thread-safety: immutable after Create; Register is const and thread-safe.
// Status codes: Create: INVALID_ARGUMENT for non-positive sizes, focal lengths or scale. Register: DATA_LOSS
// for a depth image that is not CV_16UC1 of the depth stream's size.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_CAMERA_DEPTH_REGISTRATION_H_
#define EXS2D_SERVICES_ARM_GATEWAY_CAMERA_DEPTH_REGISTRATION_H_

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "common/geometry/camera_intrinsics.h"

namespace exs2d::arm_gateway::camera {

class DepthRegistration final {
 public:
  static absl::StatusOr<DepthRegistration> Create(const geometry::CameraIntrinsics& depth,
                                                  const geometry::CameraIntrinsics& color,
                                                  const Eigen::Isometry3d& depth_in_color,
                                                  double depth_scale_m);

  absl::StatusOr<cv::Mat> Register(const cv::Mat& depth_raw) const;

 private:
  DepthRegistration(const geometry::CameraIntrinsics& depth, const geometry::CameraIntrinsics& color,
                    const Eigen::Isometry3d& depth_in_color, double depth_scale_m)
      : depth_(depth), color_(color), depth_in_color_(depth_in_color), depth_scale_m_(depth_scale_m) {}

  geometry::CameraIntrinsics depth_;
  geometry::CameraIntrinsics color_;
  Eigen::Isometry3d depth_in_color_;
  double depth_scale_m_;
};

}  // namespace exs2d::arm_gateway::camera

#endif  // EXS2D_SERVICES_ARM_GATEWAY_CAMERA_DEPTH_REGISTRATION_H_
