#include "services/grounding/grounding_conversions.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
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

// A stable 128-bit hash in one pass: two word-wise multiply-rotate lanes (murmur3-style mixing) with a
// murmur finaliser each. Not cryptographic; a collision would need two frames equal in every other field too.
class StableHasher {
 public:
  void Add(absl::string_view bytes) {
    AddWord(bytes.size());
    size_t i = 0;
    for (; i + 8 <= bytes.size(); i += 8) {
      uint64_t word;
      std::memcpy(&word, bytes.data() + i, 8);
      AddWord(word);
    }
    uint64_t tail = 0;
    std::memcpy(&tail, bytes.data() + i, bytes.size() - i);
    AddWord(tail);
  }
  void AddDouble(double value) {
    uint64_t word;
    std::memcpy(&word, &value, 8);
    AddWord(word);
  }
  void AddWord(uint64_t word) {
    uint64_t k1 = word * 0x87c37b91114253d5ull;
    k1 = Rotate(k1, 31) * 0x4cf5ad432745937full;
    h1_ = (Rotate(h1_ ^ k1, 27) + h2_) * 5 + 0x52dce729;
    uint64_t k2 = word * 0x4cf5ad432745937full;
    k2 = Rotate(k2, 33) * 0x87c37b91114253d5ull;
    h2_ = (Rotate(h2_ ^ k2, 31) + h1_) * 5 + 0x38495ab5;
  }
  std::string HexDigest() const {
    return absl::StrCat(absl::Hex(Finalize(h1_ + h2_), absl::kZeroPad16),
                        absl::Hex(Finalize(h2_ + 2 * h1_), absl::kZeroPad16));
  }

 private:
  static uint64_t Rotate(uint64_t x, int r) { return (x << r) | (x >> (64 - r)); }
  static uint64_t Finalize(uint64_t h) {
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    h ^= h >> 33;
    return h;
  }

  uint64_t h1_ = 0x9e3779b97f4a7c15ull;
  uint64_t h2_ = 0xc2b2ae3d27d4eb4full;
};

}  // namespace

std::string ObservationIdOf(const common::v1::Observation& o) {
  StableHasher h;
  for (const common::v1::Image* image : {&o.color(), &o.depth()}) {
    h.AddWord(image->width());
    h.AddWord(image->height());
    h.AddWord(static_cast<uint64_t>(image->encoding()));
    h.Add(image->data());
  }
  const common::v1::CameraIntrinsics& k = o.intrinsics();
  h.AddWord(k.width());
  h.AddWord(k.height());
  for (double v : {k.fx_px(), k.fy_px(), k.cx_px(), k.cy_px(), k.depth_min_m(), k.depth_max_m()}) h.AddDouble(v);
  const common::v1::Pose& pose = o.camera_pose();
  for (double v : {pose.position_m().x(), pose.position_m().y(), pose.position_m().z(), pose.orientation().w(),
                   pose.orientation().x(), pose.orientation().y(), pose.orientation().z()}) {
    h.AddDouble(v);
  }
  h.Add(pose.frame());
  h.AddWord(static_cast<uint64_t>(o.capture_time().seconds()));
  h.AddWord(static_cast<uint64_t>(o.capture_time().nanos()));
  h.Add(o.cell_id());
  h.Add(o.world_id());
  return absl::StrCat("o", h.HexDigest());
}

absl::StatusOr<Observation> ObservationFromProto(const common::v1::Observation& observation, absl::string_view field,
                                                 const ImageLimits& limits) {
  ASSIGN_OR_RETURN(observation::RgbdObservation decoded, observation::Decode(observation, field, limits));
  return ObservationFromDecoded(std::move(decoded), field);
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

absl::StatusOr<EndEffector> EndEffectorFromProto(const common::v1::EndEffector& effector,
                                                 absl::string_view field) {
  EndEffector out;
  switch (effector.type()) {
    case common::v1::END_EFFECTOR_TYPE_UNSPECIFIED:
      return out;
    case common::v1::END_EFFECTOR_TYPE_SUCTION:
      out.kind = EndEffectorKind::kSuction;
      return out;
    case common::v1::END_EFFECTOR_TYPE_PARALLEL_GRIPPER:
      out.kind = EndEffectorKind::kParallelGripper;
      break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".type: unknown end effector type ", static_cast<int>(effector.type())));
  }
  const std::pair<const char*, double> lengths[] = {{"stroke_m", effector.stroke_m()},
                                                    {"finger_width_m", effector.finger_width_m()},
                                                    {"finger_thickness_m", effector.finger_thickness_m()},
                                                    {"grasp_depth_m", effector.grasp_depth_m()}};
  for (const auto& [name, value] : lengths) {
    if (!(std::isfinite(value) && value > 0)) {
      return absl::InvalidArgumentError(
          absl::StrCat(field, ".", name, ": ", value, " must be > 0 for a parallel gripper"));
    }
  }
  out.stroke_m = effector.stroke_m();
  out.finger_width_m = effector.finger_width_m();
  out.finger_thickness_m = effector.finger_thickness_m();
  out.grasp_depth_m = effector.grasp_depth_m();
  return out;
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
  ASSIGN_OR_RETURN(out.end_effector, EndEffectorFromProto(request.end_effector(), "end_effector"));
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
