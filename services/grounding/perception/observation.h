// One top-down RGB-D observation o_t as grounding receives it, and the workspace it is projected onto.
//
// Frames and units: the camera follows the OpenCV pinhole convention (x right along image columns, y down
// along rows, z forward along the optical axis); `world_from_camera` maps camera coordinates to the world
// (cell) frame of docs/architecture.md §4 (table surface, z up). Depth is the distance along the optical axis in meters
// (not the ray length). Everything is SI.
//
// Plain data, no protobuf: the gRPC adapter converts at the edge. Thread-safety: plain values; const access
// from many threads is safe (cv::Mat headers share their pixel buffers, which grounding never writes).
#ifndef EXS2D_SERVICES_GROUNDING_PERCEPTION_OBSERVATION_H_
#define EXS2D_SERVICES_GROUNDING_PERCEPTION_OBSERVATION_H_

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "common/geometry/camera_intrinsics.h"
#include "common/geometry/workspace_bounds.h"
#include "common/observation/proto_observation.h"

namespace exs2d::grounding {

struct Observation {
  cv::Mat color;  // CV_8UC3, RGB channel order (not OpenCV's BGR), height x width.
  cv::Mat depth;  // CV_32FC1, meters along the optical axis; 0, NaN or inf mark missing pixels.
  // The images' size, the pinhole, and the valid depth range [depth_min_m, depth_max_m] (Ravens' RealSense
  // zrange): depths outside it are treated as missing.
  geometry::CameraIntrinsics intrinsics;
  Eigen::Isometry3d world_from_camera = Eigen::Isometry3d::Identity();
  absl::Time capture_time = absl::InfinitePast();
  // The simulated world that rendered it (exs2d.common.v1.Observation.world_id); empty for a hardware cell.
  // Only the oracle backend reads it (to ask the arm gateway for that world's ground truth).
  std::string world_id;
};

// Axis-aligned box in the world frame that the heightmap covers (Ravens `bounds`). Heights are measured
// from z_min.
using WorkspaceBounds = geometry::WorkspaceBounds;

// INVALID_ARGUMENT naming the field when the observation is unusable: empty or wrongly typed images, color
// and depth sizes that differ or differ from the intrinsics' size, non-finite or non-positive focal lengths,
// a principal point off the image, a camera rotation that is not orthonormal with determinant +1 (what a
// non-unit quaternion becomes), a non-finite translation, or a depth range that is not 0 < min < max.
absl::Status ValidateObservation(const Observation& observation);

// INVALID_ARGUMENT unless every bound is finite and min < max on each axis.
absl::Status ValidateWorkspaceBounds(const WorkspaceBounds& bounds);

// Builds world_from_camera from a position and a quaternion (w, x, y, z) as they come off the wire.
// INVALID_ARGUMENT when a value is not finite or the quaternion norm differs from 1 by more than 1e-3
// (it is renormalised within that tolerance).
absl::StatusOr<Eigen::Isometry3d> PoseFromPositionQuaternion(const Eigen::Vector3d& position_m, double qw,
                                                             double qx, double qy, double qz);

// Grounding's observation from a decoded one (the wire's, or a recorded demonstration's): an unset depth
// bound (0) becomes "no limit" (depth_min_m 1e-6 m, depth_max_m 1e6 m). INVALID_ARGUMENT prefixed with
// `field` when ValidateObservation refuses it.
absl::StatusOr<Observation> ObservationFromDecoded(observation::DecodedObservation decoded, absl::string_view field);

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_PERCEPTION_OBSERVATION_H_
