// Conversions between the exs2d.common.v1 geometry messages and Eigen, with validation. This is the one place
// services turn wire poses into Eigen types; every check names the field it found wrong.
//
// Frames: poses are the pose of a child frame in the message's `frame` ("" = world). Units: meters, radians.
// Thread-safety: free functions, no state.
#ifndef EXS2D_COMMON_GEOMETRY_PROTO_GEOMETRY_H_
#define EXS2D_COMMON_GEOMETRY_PROTO_GEOMETRY_H_

#include <Eigen/Geometry>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/domain/scene.h"
#include "common/geometry/camera_intrinsics.h"
#include "exs2d/common/v1/geometry.pb.h"
#include "exs2d/common/v1/image.pb.h"

namespace exs2d::geometry {

// Largest accepted deviation of a wire quaternion's norm from 1.
inline constexpr double kQuaternionNormTolerance = 1e-3;

Eigen::Vector3d FromProto(const common::v1::Vector3& v);
common::v1::Vector3 ToProto(const Eigen::Vector3d& v);

// INVALID_ARGUMENT "<field>: ..." for a non-finite component or a norm off by more than the tolerance. The
// returned quaternion is normalized.
absl::StatusOr<Eigen::Quaterniond> FromProto(const common::v1::Quaternion& q, absl::string_view field);
common::v1::Quaternion ToProto(const Eigen::Quaterniond& q);

// INVALID_ARGUMENT when the pose is not finite, its quaternion is not unit, or its frame is neither empty nor
// `expected_frame`.
absl::StatusOr<Eigen::Isometry3d> FromProto(const common::v1::Pose& pose, absl::string_view field,
                                            absl::string_view expected_frame = "world");
common::v1::Pose ToProto(const Eigen::Isometry3d& pose, absl::string_view frame = "world");

domain::Se2Pose FromProto(const common::v1::Se2Pose& pose);
common::v1::Se2Pose ToProto(const domain::Se2Pose& pose);

// The wire form of camera intrinsics (its size fields are `width` / `height`). Not validated: the readers
// check what they receive (common/observation/proto_observation.h).
common::v1::CameraIntrinsics ToProto(const CameraIntrinsics& intrinsics);

// Yaw (rotation about world z) of a pose's orientation, radians in (-pi, pi].
double YawOf(const Eigen::Isometry3d& pose);
// A pose with the tool z axis pointing down (world -z) and the given yaw about world z.
Eigen::Isometry3d TopDownPose(const Eigen::Vector3d& position_m, double yaw_rad);

// INVALID_ARGUMENT "<field>: ..." unless the workspace is finite with min < max on every axis.
absl::Status ValidateWorkspace(const common::v1::Workspace& workspace, absl::string_view field);

}  // namespace exs2d::geometry

#endif  // EXS2D_COMMON_GEOMETRY_PROTO_GEOMETRY_H_
