#include "services/grounding/grounding_conversions.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "common/domain_proto/proto_domain.h"
#include "common/geometry/proto_geometry.h"
#include "common/image/image_codec.h"
#include "common/observation/proto_observation.h"
#include "common/status/status_macros.h"

namespace exs2d::grounding {
namespace {

// The wire's "no limit" depth bounds.
constexpr double kNoMinDepthM = 1e-6;
constexpr double kNoMaxDepthM = 1e6;

common::v1::Image Mono8(const cv::Mat& image) {
  common::v1::Image out;
  out.set_width(static_cast<uint32_t>(image.cols));
  out.set_height(static_cast<uint32_t>(image.rows));
  out.set_encoding(common::v1::IMAGE_ENCODING_RAW_MONO8);
  std::string* data = out.mutable_data();
  data->resize(static_cast<size_t>(image.cols) * image.rows);
  for (int r = 0; r < image.rows; ++r) {
    std::copy_n(image.ptr<uint8_t>(r), image.cols, data->data() + static_cast<size_t>(r) * image.cols);
  }
  return out;
}

common::v1::Image ToProtoImage(EncodedImage image) {
  common::v1::Image out;
  out.set_width(static_cast<uint32_t>(image.width));
  out.set_height(static_cast<uint32_t>(image.height));
  out.set_encoding(observation::ToProto(image.encoding));
  out.set_data(std::move(image.data));
  return out;
}

}  // namespace

absl::StatusOr<Observation> ObservationFromProto(const common::v1::Observation& observation, absl::string_view field,
                                                 const ImageLimits& limits) {
  ASSIGN_OR_RETURN(observation::DecodedObservation decoded, observation::Decode(observation, field, limits));
  Observation out;
  out.color = std::move(decoded.color_rgb8);
  out.depth = std::move(decoded.depth_m);
  out.intrinsics = {decoded.intrinsics.fx_px, decoded.intrinsics.fy_px, decoded.intrinsics.cx_px,
                    decoded.intrinsics.cy_px};
  out.world_from_camera = decoded.camera_in_world;
  out.capture_time = decoded.capture_time;
  out.min_depth_m = decoded.intrinsics.depth_min_m > 0 ? decoded.intrinsics.depth_min_m : kNoMinDepthM;
  out.max_depth_m = decoded.intrinsics.depth_max_m > 0 ? decoded.intrinsics.depth_max_m : kNoMaxDepthM;
  if (absl::Status valid = ValidateObservation(out); !valid.ok()) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": ", valid.message()));
  }
  return out;
}

absl::StatusOr<WorkspaceBounds> WorkspaceFromProto(const common::v1::Workspace& workspace, absl::string_view field) {
  RETURN_IF_ERROR(geometry::ValidateWorkspace(workspace, field));
  return WorkspaceBounds{workspace.x_min_m(), workspace.x_max_m(), workspace.y_min_m(),
                         workspace.y_max_m(), workspace.z_min_m(), workspace.z_max_m()};
}

common::v1::Workspace WorkspaceToProto(const WorkspaceBounds& workspace) {
  common::v1::Workspace out;
  out.set_x_min_m(workspace.x_min_m);
  out.set_x_max_m(workspace.x_max_m);
  out.set_y_min_m(workspace.y_min_m);
  out.set_y_max_m(workspace.y_max_m);
  out.set_z_min_m(workspace.z_min_m);
  out.set_z_max_m(workspace.z_max_m);
  return out;
}

absl::StatusOr<MaskMode> MaskModeFromProto(v1::MaskMode mode, absl::string_view field) {
  switch (mode) {
    case v1::MASK_MODE_UNSPECIFIED:
    case v1::MASK_MODE_ADAPTIVE:
      return MaskMode::kAdaptive;
    case v1::MASK_MODE_FIXED:
      return MaskMode::kFixed;
    case v1::MASK_MODE_NONE:
      return MaskMode::kNone;
    default:
      return absl::InvalidArgumentError(absl::StrCat(field, ": unknown mask mode ", static_cast<int>(mode)));
  }
}

absl::StatusOr<cv::Rect> BoxFromProto(const v1::BoundingBox& box, absl::string_view field) {
  const double values[] = {box.u_min_px(), box.v_min_px(), box.u_max_px(), box.v_max_px()};
  for (double v : values) {
    if (!std::isfinite(v) || std::abs(v) > 1e6) {
      return absl::InvalidArgumentError(absl::StrCat(field, ": bounds must be finite pixel coordinates"));
    }
  }
  if (!(box.u_min_px() < box.u_max_px() && box.v_min_px() < box.v_max_px())) {
    return absl::InvalidArgumentError(absl::StrCat(field, ": needs u_min_px < u_max_px and v_min_px < v_max_px"));
  }
  const int u0 = static_cast<int>(std::floor(box.u_min_px()));
  const int v0 = static_cast<int>(std::floor(box.v_min_px()));
  const int u1 = static_cast<int>(std::ceil(box.u_max_px()));
  const int v1 = static_cast<int>(std::ceil(box.v_max_px()));
  return cv::Rect(u0, v0, u1 - u0, v1 - v0);
}

v1::BoundingBox BoxToProto(const cv::Rect& box) {
  v1::BoundingBox out;
  out.set_u_min_px(box.x);
  out.set_v_min_px(box.y);
  out.set_u_max_px(box.x + box.width);
  out.set_v_max_px(box.y + box.height);
  return out;
}

v1::ObjectMask MaskToProto(const cv::Mat& mask, const std::string& object_id) {
  v1::ObjectMask out;
  out.set_object_id(object_id);
  if (mask.empty()) return out;
  *out.mutable_mask() = Mono8(mask);
  std::vector<cv::Point> points;
  cv::findNonZero(mask, points);
  if (!points.empty()) *out.mutable_box() = BoxToProto(cv::boundingRect(points));
  return out;
}

common::v1::Image AffordanceToProto(const cv::Mat& map) {
  cv::Mat scaled(map.size(), CV_8UC1, cv::Scalar(0));
  double max_value = 0.0;
  if (!map.empty()) cv::minMaxLoc(map, nullptr, &max_value);
  if (max_value > 0.0) {
    cv::Mat clipped = cv::max(map, 0.0);
    clipped.convertTo(scaled, CV_8UC1, 255.0 / max_value);
  }
  return Mono8(scaled);
}

absl::StatusOr<v1::ComputeHeightmapResponse> HeightmapToProto(const Heightmap& heightmap) {
  v1::ComputeHeightmapResponse out;
  ASSIGN_OR_RETURN(EncodedImage height, EncodeDepthImage(heightmap.height, ImageEncoding::kRawDepthF32));
  ASSIGN_OR_RETURN(EncodedImage color, EncodeColorImage(heightmap.color, ImageEncoding::kRawRgb8));
  *out.mutable_heightmap() = ToProtoImage(std::move(height));
  *out.mutable_colormap() = ToProtoImage(std::move(color));
  out.set_pixel_size_m(heightmap.geometry.pixel_size_m());
  *out.mutable_workspace() = WorkspaceToProto(heightmap.geometry.bounds());
  return out;
}

absl::StatusOr<GroundSubtaskRequest> GroundSubtaskFromProto(const v1::GroundSubtaskRequest& request,
                                                            Observation observation, WorkspaceBounds workspace,
                                                            absl::Time deadline) {
  if (!request.has_subtask()) return absl::InvalidArgumentError("subtask: required");
  GroundSubtaskRequest out;
  out.observation = std::move(observation);
  out.workspace = workspace;
  ASSIGN_OR_RETURN(out.subtask, domain::FromProto(request.subtask(), "subtask"));
  out.instruction = request.instruction();
  ASSIGN_OR_RETURN(out.mask_mode, MaskModeFromProto(request.mask_mode(), "mask_mode"));
  // The proto's ablation: FIXED and NONE run without the mask-guided refinement.
  out.refine = out.mask_mode == MaskMode::kAdaptive;
  out.want_affordance_maps = request.include_affordance_maps();
  out.deadline = deadline;
  return out;
}

common::v1::GroundedAction ActionToProto(const GroundingResult& result, const std::string& subtask_id) {
  common::v1::GroundedAction out;
  out.set_subtask_id(subtask_id);
  *out.mutable_pick_pose() = geometry::ToProto(geometry::TopDownPose(result.pick.position_m, result.pick.yaw_rad));
  *out.mutable_place_pose() =
      geometry::ToProto(geometry::TopDownPose(result.place.position_m, result.place.yaw_rad));
  out.set_place_yaw_rad(std::remainder(result.place.yaw_rad, 2.0 * M_PI));
  out.set_confidence(std::clamp(result.confidence, 0.0, 1.0));
  out.set_object_height_m(result.object_height_m);
  out.set_object_size_x_m(result.object_size_x_m);
  out.set_object_size_y_m(result.object_size_y_m);
  return out;
}

v1::GroundSubtaskResponse GroundSubtaskToProto(const GroundingResult& result, const std::string& subtask_id,
                                               absl::string_view backend_name) {
  v1::GroundSubtaskResponse out;
  *out.mutable_action() = ActionToProto(result, subtask_id);
  *out.mutable_pick_mask() = MaskToProto(result.pick_mask, result.pick_object_id);
  *out.mutable_place_mask() = MaskToProto(result.place_mask, result.place_object_id);
  if (!result.pick_affordance.empty()) *out.mutable_pick_affordance() = AffordanceToProto(result.pick_affordance);
  if (!result.place_affordance.empty()) *out.mutable_place_affordance() = AffordanceToProto(result.place_affordance);
  out.set_backend(std::string(backend_name));
  return out;
}

v1::Detection DetectionToProto(const Detection& detection) {
  v1::Detection out;
  out.set_query(detection.query);
  *out.mutable_box() = BoxToProto(detection.box_px);
  out.set_score(detection.score);
  out.set_object_id(detection.object_id);
  return out;
}

}  // namespace exs2d::grounding
