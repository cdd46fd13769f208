#include "services/grounding/backends/oracle/oracle_grounder.h"

#include <grpcpp/client_context.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/client/channel_factory.h"
#include "common/domain_proto/proto_domain.h"
#include "common/grpc_status/grpc_status.h"
#include "common/status/status_macros.h"
#include "services/grounding/object_query.h"
#include "services/grounding/perception/heightmap_geometry.h"
#include "sim/tasks/object_factory.h"

namespace exs2d::grounding {
namespace {

// The opening of a bowl the sim built (sim/tasks object_factory MakeBowl: an octagon kBowlAcrossFlatsM
// across its flats, kBowlHeightM tall, kBowlWallThicknessM walls on a kBowlFloorThicknessM floor), so the
// planners see its floor and walls as the classical grounder measures them; a bowl of any other size is left
// solid. The octagon's corner chamfer along each side: (across - side) / 2, side = across x tan(22.5°).
void AddSimBowlOpening(domain::SceneObject& object) {
  namespace tasks = ::exs2d::sim::tasks;
  constexpr double kToleranceM = 0.002;
  if (object.category != domain::ObjectCategory::kBowl || object.opening.has_value()) return;
  if (std::abs(object.size_x_m - tasks::kBowlAcrossFlatsM) > kToleranceM ||
      std::abs(object.size_y_m - tasks::kBowlAcrossFlatsM) > kToleranceM ||
      std::abs(object.size_z_m - tasks::kBowlHeightM) > kToleranceM) {
    return;
  }
  domain::ContainerOpening opening;
  opening.wall_thickness_m = tasks::kBowlWallThicknessM;
  opening.floor_height_m = tasks::kBowlFloorThicknessM;
  opening.corner_cut_m = 0.5 * (object.size_x_m - object.size_x_m * std::tan(M_PI / 8.0));
  object.opening = opening;
}

// The footprint of an object on the grid: its rotated rectangle, filled (255 inside).
cv::Mat FootprintMask(const HeightmapGeometry& grid, const domain::SceneObject& object) {
  cv::Mat mask = cv::Mat::zeros(grid.size(), CV_8UC1);
  const double c = std::cos(object.pose.yaw_rad), s = std::sin(object.pose.yaw_rad);
  const double hx = std::max(object.size_x_m, grid.pixel_size_m()) / 2;
  const double hy = std::max(object.size_y_m, grid.pixel_size_m()) / 2;
  std::vector<cv::Point> corners;
  for (const auto& [u, v] : {std::pair{hx, hy}, std::pair{-hx, hy}, std::pair{-hx, -hy}, std::pair{hx, -hy}}) {
    corners.push_back(grid.WorldToPixel(object.pose.x_m + c * u - s * v, object.pose.y_m + s * u + c * v));
  }
  cv::fillConvexPoly(mask, corners, cv::Scalar(255));
  if (cv::countNonZero(mask) == 0) {
    const cv::Point centre = grid.WorldToPixel(object.pose.x_m, object.pose.y_m);
    if (grid.Contains(centre)) mask.at<uint8_t>(centre) = 255;
  }
  return mask;
}

bool Matches(const domain::ObjectRef& query, const domain::SceneObject& object) {
  if (query.category != domain::ObjectCategory::kUnknown && query.category != object.category) return false;
  if (!query.color.empty() && query.color != object.color) return false;
  if (!query.label.empty() && absl::AsciiStrToLower(query.label) != absl::AsciiStrToLower(object.label)) return false;
  return query.category != domain::ObjectCategory::kUnknown || !query.color.empty() || !query.label.empty();
}

// A point affordance map (CV_32F, max-pooled size) with 1 at the chosen pixel.
cv::Mat PointMap(const HeightmapGeometry& grid, const Eigen::Vector3d& position, int downsample) {
  const int rows = (grid.rows() + downsample - 1) / downsample, cols = (grid.cols() + downsample - 1) / downsample;
  cv::Mat map = cv::Mat::zeros(rows, cols, CV_32F);
  const cv::Point p = grid.WorldToPixel(position.x(), position.y());
  if (grid.Contains(p)) map.at<float>(p.y / downsample, p.x / downsample) = 1.0f;
  return map;
}

}  // namespace

absl::StatusOr<std::unique_ptr<OracleGrounder>> OracleGrounder::Create(const OracleConfig& config) {
  if (config.arm_gateway_target.empty()) {
    return absl::InvalidArgumentError(
        "oracle.arm_gateway_target: required (the arm gateway holding the simulated worlds; tools/stack.sh "
        "--grounder oracle sets EXS2D_GROUNDING_ORACLE_ARM_GATEWAY_TARGET)");
  }
  if (!(config.timeout_s > 0)) return absl::InvalidArgumentError("oracle.timeout_s: must be positive");
  if (!(config.pixel_size_m > 0)) return absl::InvalidArgumentError("oracle.pixel_size_m: must be positive");
  ChannelOptions options;
  options.target = config.arm_gateway_target;
  options.idempotent_methods = {"exs2d.arm.v1.ArmGatewayService/GetWorldTruth"};
  options.tls = config.tls;
  options.token_file = config.token_file;
  absl::StatusOr<std::shared_ptr<grpc::Channel>> channel = ChannelFactory::Create(options);
  if (!channel.ok()) {
    return absl::Status(channel.status().code(), absl::StrCat("oracle: ", channel.status().message()));
  }
  return std::unique_ptr<OracleGrounder>(
      new OracleGrounder(config, arm::v1::ArmGatewayService::NewStub(*channel)));
}

absl::StatusOr<arm::v1::GetWorldTruthResponse> OracleGrounder::Truth(const Observation& observation,
                                                                     const domain::Subtask* subtask,
                                                                     absl::Time deadline) const {
  if (observation.world_id.empty()) {
    return absl::FailedPreconditionError(
        "observation.world_id: empty: the oracle grounder reads a simulated world's ground truth and this "
        "observation comes from a hardware cell (use the classical, model or learned backend there)");
  }
  RETURN_IF_ERROR(CheckDeadline(deadline, "ground truth"));
  arm::v1::GetWorldTruthRequest request;
  request.set_world_id(observation.world_id);
  if (subtask != nullptr) *request.mutable_subtask() = domain::ToProto(*subtask);
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(std::min(deadline, absl::Now() + absl::Seconds(config_.timeout_s))));
  arm::v1::GetWorldTruthResponse response;
  const grpc::Status status = stub_->GetWorldTruth(&context, request, &response);
  if (!status.ok()) {
    const absl::Status s = FromGrpcStatus(status);
    return absl::Status(s.code(), absl::StrCat("arm gateway GetWorldTruth (world ", observation.world_id, "): ",
                                               s.message()));
  }
  return response;
}

absl::StatusOr<SceneResult> OracleGrounder::SceneOf(const Observation& observation, const WorkspaceBounds& workspace,
                                                    const domain::Subtask* subtask, absl::Time deadline,
                                                    arm::v1::GetWorldTruthResponse* truth) const {
  RETURN_IF_ERROR(ValidateObservation(observation));
  if (absl::Status valid = ValidateWorkspaceBounds(workspace); !valid.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("workspace: ", valid.message()));
  }
  ASSIGN_OR_RETURN(HeightmapGeometry grid, HeightmapGeometry::Create(workspace, config_.pixel_size_m));
  ASSIGN_OR_RETURN(*truth, Truth(observation, subtask, deadline));
  SceneResult result;
  absl::StatusOr<domain::SceneDescription> scene = domain::FromProto(truth->scene(), "scene");
  if (!scene.ok()) {
    return absl::InternalError(absl::StrCat("arm gateway GetWorldTruth returned a bad scene: ", scene.status().message()));
  }
  result.scene = *std::move(scene);
  for (size_t i = 0; i < result.scene.objects.size(); ++i) {
    AddSimBowlOpening(result.scene.objects[i]);
    RETURN_IF_ERROR(domain::ValidateOpening(result.scene.objects[i], absl::StrCat("scene.objects[", i, "]")));
  }
  for (const domain::SceneObject& object : result.scene.objects) result.masks.push_back(FootprintMask(grid, object));
  return result;
}

absl::StatusOr<SceneResult> OracleGrounder::DescribeScene(const Observation& observation,
                                                          const WorkspaceBounds& workspace, absl::Time deadline) const {
  arm::v1::GetWorldTruthResponse truth;
  return SceneOf(observation, workspace, nullptr, deadline, &truth);
}

absl::StatusOr<std::vector<Detection>> OracleGrounder::Detect(const Observation& observation,
                                                              const WorkspaceBounds& workspace,
                                                              const std::vector<std::string>& queries,
                                                              absl::Time deadline) const {
  if (queries.empty()) return absl::InvalidArgumentError("queries: empty");
  arm::v1::GetWorldTruthResponse truth;
  ASSIGN_OR_RETURN(SceneResult scene, SceneOf(observation, workspace, nullptr, deadline, &truth));
  std::vector<std::string> colors, labels;
  for (const domain::SceneObject& o : scene.scene.objects) {
    if (!o.color.empty()) colors.push_back(o.color);
    if (!o.label.empty()) labels.push_back(o.label);
  }
  std::vector<Detection> detections;
  for (const std::string& query : queries) {
    const domain::ObjectRef ref = ParseObjectQuery(query, colors, labels);
    for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
      const domain::SceneObject& object = scene.scene.objects[i];
      if (!Matches(ref, object)) continue;
      const cv::Rect box = cv::boundingRect(scene.masks[i]);
      if (box.area() == 0) continue;
      Detection d;
      d.query = query;
      d.box_px = box;
      d.score = 1.0;
      d.center_xy_m = Eigen::Vector2d(object.pose.x_m, object.pose.y_m);
      d.object_id = object.id;
      detections.push_back(std::move(d));
    }
  }
  return detections;
}

absl::StatusOr<SegmentResult> OracleGrounder::Segment(const Observation& observation, const WorkspaceBounds& workspace,
                                                      const cv::Rect& box_px, absl::Time deadline) const {
  arm::v1::GetWorldTruthResponse truth;
  ASSIGN_OR_RETURN(SceneResult scene, SceneOf(observation, workspace, nullptr, deadline, &truth));
  const cv::Rect grid_rect(0, 0, scene.masks.empty() ? 0 : scene.masks[0].cols,
                           scene.masks.empty() ? 0 : scene.masks[0].rows);
  if (box_px.area() <= 0 || (box_px & grid_rect) != box_px) {
    return absl::InvalidArgumentError("box: empty or off the heightmap grid");
  }
  // The object covering most of the box; ties to the smaller object (the one the box was drawn around).
  int best = -1, best_overlap = 0, best_area = 0;
  for (size_t i = 0; i < scene.masks.size(); ++i) {
    const int overlap = cv::countNonZero(scene.masks[i](box_px));
    const int area = cv::countNonZero(scene.masks[i]);
    if (overlap > best_overlap || (overlap == best_overlap && overlap > 0 && area < best_area)) {
      best = static_cast<int>(i);
      best_overlap = overlap;
      best_area = area;
    }
  }
  if (best < 0) return absl::NotFoundError("box: no ground-truth object under it");
  SegmentResult result;
  result.mask = scene.masks[best];
  result.score = 1.0;
  result.object_id = scene.scene.objects[best].id;
  return result;
}

absl::StatusOr<GroundingResult> OracleGrounder::GroundSubtask(const GroundSubtaskRequest& request) const {
  RETURN_IF_ERROR(ValidateGroundSubtaskRequest(request));
  arm::v1::GetWorldTruthResponse truth;
  ASSIGN_OR_RETURN(SceneResult scene,
                   SceneOf(request.observation, request.workspace, &request.subtask, request.deadline, &truth));
  if (!truth.has_action()) return absl::InternalError("arm gateway GetWorldTruth returned no action for the subtask");
  const arm::v1::OracleAction& action = truth.action();
  GroundingResult result;
  result.pick.position_m = Eigen::Vector3d(action.pick_position_m().x(), action.pick_position_m().y(),
                                           action.pick_position_m().z());
  result.pick.yaw_rad = action.pick_yaw_rad();
  result.place.position_m = Eigen::Vector3d(action.place_position_m().x(), action.place_position_m().y(),
                                            action.place_position_m().z());
  result.place.yaw_rad = action.place_yaw_rad();
  result.confidence = 1.0;
  result.pick_object_id = action.object_id();
  result.place_object_id = action.target_object_id();
  ASSIGN_OR_RETURN(HeightmapGeometry grid, HeightmapGeometry::Create(request.workspace, config_.pixel_size_m));
  bool found_pick = false;
  for (size_t i = 0; i < scene.scene.objects.size(); ++i) {
    const domain::SceneObject& object = scene.scene.objects[i];
    if (object.id == action.object_id()) {
      found_pick = true;
      result.pick_mask = scene.masks[i];
      result.object_height_m = object.size_z_m;
      result.object_size_x_m = object.size_x_m;
      result.object_size_y_m = object.size_y_m;
    }
    if (object.id == action.target_object_id()) result.place_mask = scene.masks[i];
  }
  if (!found_pick) {
    return absl::InternalError(absl::StrCat("arm gateway GetWorldTruth: action picks \"", action.object_id(),
                                            "\", which its scene does not list"));
  }
  if (result.place_mask.empty()) result.place_mask = cv::Mat::zeros(grid.size(), CV_8UC1);
  if (request.want_affordance_maps) {
    result.pick_affordance = PointMap(grid, result.pick.position_m, request.affordance_downsample);
    result.place_affordance = PointMap(grid, result.place.position_m, request.affordance_downsample);
  }
  return result;
}

}  // namespace exs2d::grounding
