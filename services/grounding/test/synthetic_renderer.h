// Test-only RGB-D renderer: ray-casts yawed boxes standing on a table plane into a pinhole camera, so the
// heightmap and the grounders are exercised on real camera geometry (perspective, occlusion, side faces)
// before the MuJoCo renderer exists.
//
// Conventions match perception/observation.h: pixel (u, v) looks along ((u - cx)/fx, (v - cy)/fy, 1) in the
// camera frame (Ravens `get_pointcloud` uses integer pixel coordinates the same way); depth is the distance
// along the optical axis. Top faces keep their colour, side faces are darkened (a crude light), optional
// Gaussian colour/depth noise and dropped-depth pixels (0, NaN, inf) are seeded.
//
// Thread-safety: pure function.
#ifndef EXS2D_SERVICES_GROUNDING_TEST_SYNTHETIC_RENDERER_H_
#define EXS2D_SERVICES_GROUNDING_TEST_SYNTHETIC_RENDERER_H_

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "services/grounding/perception/observation.h"

namespace exs2d::grounding::testing {

struct RenderBox {
  Eigen::Vector3d center_m;  // World frame.
  Eigen::Vector3d size_m;    // Along the box's own x, y, z.
  double yaw_rad = 0.0;      // About world z.
  cv::Vec3b rgb{255, 255, 255};
};

struct RenderOptions {
  cv::Vec3b table_rgb{60, 60, 60};
  double side_shade = 0.75;          // Colour factor on vertical faces.
  double color_noise_sigma = 0.0;    // In 8-bit levels.
  double depth_noise_sigma_m = 0.0;
  double dropped_depth_fraction = 0.0;  // Share of pixels whose depth is 0, NaN or inf.
  uint32_t seed = 1;
};

struct CameraSetup {
  geometry::CameraIntrinsics intrinsics{640, 480, 450.0, 450.0, 320.0, 240.0, 0.01, 10.0};
  Eigen::Isometry3d camera_in_world = Eigen::Isometry3d::Identity();
};

// The /tmp/cell.md default: at (0.315, 0, 0.90) looking straight down, image columns along world -y and
// rows along world -x.
CameraSetup DefaultCellCamera();

// The cell workspace of /tmp/cell.md: x 0.14..0.49, y -0.45..0.45, z 0..0.28.
WorkspaceBounds DefaultCellWorkspace();

Observation RenderScene(const std::vector<RenderBox>& boxes, const CameraSetup& camera,
                        const RenderOptions& options = {});

}  // namespace exs2d::grounding::testing

#endif  // EXS2D_SERVICES_GROUNDING_TEST_SYNTHETIC_RENDERER_H_
