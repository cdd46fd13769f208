// One top-down RGB-D observation o_t as grounding receives it, and the workspace it is projected onto.
//
// The observation is the one in-memory type (common/observation/rgbd_observation.h: frames, units, the
// camera pose `camera_in_world`); grounding asks more of it than the codec does: a valid depth range
// 0 < depth_min_m < depth_max_m (Ravens' RealSense zrange), outside which depths are treated as missing.
// ObservationFromDecoded gives an observation that carries no range an unbounded one.
//
// Plain data, no protobuf: the gRPC adapter converts at the edge. Thread-safety: plain values; const access
// from many threads is safe.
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

// Only the oracle backend reads world_id (to ask the arm gateway for that world's ground truth).
using Observation = observation::RgbdObservation;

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

// Builds a camera pose (camera_in_world) from a position and a quaternion (w, x, y, z) as they come off the
// wire. INVALID_ARGUMENT when a value is not finite or the quaternion norm differs from 1 by more than 1e-3
// (it is renormalised within that tolerance).
absl::StatusOr<Eigen::Isometry3d> PoseFromPositionQuaternion(const Eigen::Vector3d& position_m, double qw,
                                                             double qx, double qy, double qz);

// Grounding's observation from a decoded one (the wire's, or a recorded demonstration's): an unset depth
// bound (0) becomes "no limit" (depth_min_m 1e-6 m, depth_max_m 1e6 m). INVALID_ARGUMENT prefixed with
// `field` when ValidateObservation refuses it.
absl::StatusOr<Observation> ObservationFromDecoded(Observation decoded, absl::string_view field);

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_PERCEPTION_OBSERVATION_H_
