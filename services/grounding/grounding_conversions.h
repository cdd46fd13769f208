// exs2d.grounding.v1 / exs2d.common.v1 messages <-> the grounder's plain types (grounder.h). The one place the
// grounding service touches generated protobuf types besides the service adapter itself.
//
// Conventions on the wire (proto/exs2d/grounding/v1/grounding.proto, services/grounding/README.md):
//   - Boxes are heightmap pixels, [u_min, u_max) x [v_min, v_max) with u = column (+x), v = row (+y);
//     fractional bounds are widened to whole pixels.
//   - Masks and affordances are RAW_MONO8, heightmap-sized (masks 0/255; affordances scaled to 0..255 by
//     their maximum).
//   - GroundedAction: pick_pose / place_pose are top-down tool poses (tool z along world -z, yaw about world
//     z) in the world frame; place_pose.z is the tool tip at release = support surface + object height.
//
// Every FromProto returns INVALID_ARGUMENT naming the field. Thread-safety: free functions, no state.
#ifndef EXS2D_SERVICES_GROUNDING_GROUNDING_CONVERSIONS_H_
#define EXS2D_SERVICES_GROUNDING_GROUNDING_CONVERSIONS_H_

#include <opencv2/core.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "common/image/encoded_image.h"
#include "exs2d/common/v1/end_effector.pb.h"
#include "exs2d/common/v1/geometry.pb.h"
#include "exs2d/common/v1/image.pb.h"
#include "exs2d/common/v1/subtask.pb.h"
#include "exs2d/grounding/v1/grounding.pb.h"
#include "services/grounding/grounder.h"
#include "services/grounding/perception/heightmap.h"

namespace exs2d::grounding {

// Decodes (common/observation) and converts. A depth range of 0 on the wire means "no limit" on that side
// (the observation decoder's convention); it becomes [1e-6, 1e6] m here.
absl::StatusOr<Observation> ObservationFromProto(const common::v1::Observation& observation, absl::string_view field,
                                                 const ImageLimits& limits = {});

// The id of an observation as the wire carries it (DescribeSceneResponse.observation_id): "o" + 32 hex digits,
// a 128-bit hash of the colour and depth bytes and encodings, the intrinsics, the camera pose, the capture
// time, the cell and the world. Stable across processes and builds (its own word-wise hash, no per-process
// seed), so replicas name one observation alike. Costs about a memory pass over the ~2 MB frame.
std::string ObservationIdOf(const common::v1::Observation& observation);

// Checked with geometry::ValidateWorkspace (an absent workspace is all zeros and fails there).
absl::StatusOr<WorkspaceBounds> WorkspaceFromProto(const common::v1::Workspace& workspace, absl::string_view field);
common::v1::Workspace WorkspaceToProto(const WorkspaceBounds& workspace);

// UNSPECIFIED is ADAPTIVE (the proto's documented default); unknown values are INVALID_ARGUMENT.
absl::StatusOr<MaskMode> MaskModeFromProto(v1::MaskMode mode, absl::string_view field);

// UNSPECIFIED (or absent) is kUnspecified; a parallel gripper needs every length finite and > 0
// (INVALID_ARGUMENT naming `<field>.<length>`); unknown types are INVALID_ARGUMENT.
absl::StatusOr<EndEffector> EndEffectorFromProto(const common::v1::EndEffector& effector,
                                                 absl::string_view field);

// Finite, u_min < u_max, v_min < v_max; the box may extend past the grid (the backend clips or rejects).
absl::StatusOr<cv::Rect> BoxFromProto(const v1::BoundingBox& box, absl::string_view field);
v1::BoundingBox BoxToProto(const cv::Rect& box);

// RAW_MONO8 image of a CV_8UC1 mask and its tight box.
v1::ObjectMask MaskToProto(const cv::Mat& mask, const std::string& object_id);
// RAW_MONO8 of a CV_32F map scaled by its maximum (all zero when the map is <= 0 everywhere).
common::v1::Image AffordanceToProto(const cv::Mat& map);

// Heightmap (RAW_DEPTH_F32, meters above z_min) and colormap (RAW_RGB8).
absl::StatusOr<v1::ComputeHeightmapResponse> HeightmapToProto(const Heightmap& heightmap);

// The GroundSubtask request without its observation and workspace (converted first, separately, so that a
// missing observation is reported before anything else).
absl::StatusOr<GroundSubtaskRequest> GroundSubtaskFromProto(const v1::GroundSubtaskRequest& request,
                                                            Observation observation, WorkspaceBounds workspace,
                                                            absl::Time deadline);
common::v1::GroundedAction ActionToProto(const GroundingResult& result, const std::string& subtask_id);
v1::GroundSubtaskResponse GroundSubtaskToProto(const GroundingResult& result, const std::string& subtask_id,
                                               absl::string_view backend_name);

v1::Detection DetectionToProto(const Detection& detection);

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_GROUNDING_CONVERSIONS_H_
