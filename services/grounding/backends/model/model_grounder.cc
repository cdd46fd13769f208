#include "services/grounding/backends/model/model_grounder.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/geometry/angles.h"
#include "common/status/status_macros.h"
#include "services/grounding/backends/classical/shape_library.h"
#include "services/grounding/backends/model/kserve_runtime.h"
#include "services/grounding/backends/model/model_contracts.h"
#include "services/grounding/backends/model/opencv_dnn_runtime.h"
#include "services/grounding/object_query.h"
#include "services/grounding/perception/color_palette.h"
#include "services/grounding/perception/masks.h"
#include "services/grounding/perception/model_input_adapter.h"

namespace exs2d::grounding {
namespace {

using domain::ObjectCategory;

std::vector<float> SortedHeights(const cv::Mat& height, const cv::Mat& mask) {
  std::vector<float> values;
  for (int r = 0; r < mask.rows; ++r) {
    for (int c = 0; c < mask.cols; ++c) {
      if (mask.at<uint8_t>(r, c)) values.push_back(height.at<float>(r, c));
    }
  }
  std::sort(values.begin(), values.end());
  return values;
}

float Percentile(const std::vector<float>& sorted, double q) {
  if (sorted.empty()) return 0.0f;
  return sorted[static_cast<size_t>(q * (sorted.size() - 1))];
}

// Top of the object (90th percentile inside its mask) minus the surface around it (median of a ring).
double OwnHeight(const Heightmap& map, const cv::Mat& mask) {
  cv::Mat ring;
  cv::dilate(mask, ring, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(7, 7)));
  ring &= ~mask;
  ring &= map.valid;
  const double top = Percentile(SortedHeights(map.height, mask), 0.9);
  const double support = Percentile(SortedHeights(map.height, ring), 0.5);
  return std::max(0.0, top - support);
}

std::string DetectionsSummary(const std::vector<std::string>& queries, const std::vector<double>& best) {
  std::vector<std::string> parts;
  for (size_t i = 0; i < queries.size() && i < best.size(); ++i) {
    parts.push_back(absl::StrFormat("\"%s\" best score %.3f", queries[i], best[i]));
  }
  return absl::StrJoin(parts, ", ");
}

// The part of `mask` at least `margin_px` from its boundary (less when the mask is thinner: then its most
// interior pixels). Keeps argmaxes off mask edges, where segmentation slop puts table pixels.
cv::Mat InteriorOf(const cv::Mat& mask, double margin_px) {
  if (cv::countNonZero(mask) == 0) return mask.clone();
  cv::Mat padded, distance;
  cv::copyMakeBorder(mask, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::distanceTransform(padded, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  distance = distance(cv::Rect(1, 1, mask.cols, mask.rows));
  double deepest = 0.0;
  cv::minMaxLoc(distance, nullptr, &deepest);
  return distance >= static_cast<float>(std::min(margin_px, deepest));
}

// The model-input height of a model pixel (channel 3 of the adapter's window).
double ModelHeight(const cv::Mat& model_input, cv::Point px) { return model_input.ptr<float>(px.y)[px.x * 6 + 3]; }

}  // namespace

absl::StatusOr<std::unique_ptr<ModelGrounder>> ModelGrounder::Create(const ModelBackendConfig& config) {
  std::unique_ptr<InferenceRuntime> runtime;
  const std::map<std::string, const ModelLocation*> roles = {{contract::kDetector, &config.detector},
                                                              {contract::kSegmenter, &config.segmenter},
                                                              {contract::kPick, &config.pick},
                                                              {contract::kPlace, &config.place}};
  if (config.runtime == "onnx") {
    std::map<std::string, std::string> paths;
    for (const auto& [role, location] : roles) paths[role] = location->onnx_path;
    ASSIGN_OR_RETURN(std::unique_ptr<OpenCvDnnRuntime> dnn, OpenCvDnnRuntime::Create(paths, config.onnx_instances));
    runtime = std::move(dnn);
  } else if (config.runtime == "kserve") {
    KServeOptions options;
    options.target = config.kserve_target;
    options.model_version = config.kserve_model_version;
    options.call_timeout = absl::Seconds(config.kserve_timeout_s);
    for (const auto& [role, location] : roles) options.models[role] = location->served_name;
    options.required_inputs = {{contract::kDetector, {contract::kPixelValues}},
                               {contract::kSegmenter, {contract::kImage, contract::kBox}},
                               {contract::kPick, {contract::kRgbd}},
                               {contract::kPlace, {contract::kRgbd, contract::kPickPx}}};
    ASSIGN_OR_RETURN(std::unique_ptr<KServeRuntime> remote, KServeRuntime::Create(std::move(options)));
    RETURN_IF_ERROR(remote->WaitUntilReady(absl::Now() + absl::Seconds(config.ready_timeout_s)));
    runtime = std::move(remote);
  } else {
    return absl::InvalidArgumentError(absl::StrCat("model.runtime: unknown runtime \"", config.runtime, "\""));
  }
  return Create(config, std::move(runtime));
}

absl::StatusOr<std::unique_ptr<ModelGrounder>> ModelGrounder::Create(const ModelBackendConfig& config,
                                                                     std::unique_ptr<InferenceRuntime> runtime) {
  if (runtime == nullptr) return absl::InvalidArgumentError("model backend needs a runtime");
  if (config.query_embeddings_path.empty()) {
    return absl::InvalidArgumentError("model.detector.query_embeddings: required (text embeddings of the queries)");
  }
  if (config.describe_queries.empty()) {
    return absl::InvalidArgumentError("model.describe_queries: at least one query is required for DescribeScene");
  }
  if (config.rotations < 1) return absl::InvalidArgumentError("model.place.rotations: must be >= 1");
  if (!(config.pixel_size_m > 0.0)) return absl::InvalidArgumentError("model.pixel_size_m: must be positive");
  ASSIGN_OR_RETURN(std::unique_ptr<QueryEmbeddings> embeddings, QueryEmbeddings::Load(config.query_embeddings_path));
  for (size_t i = 0; i < config.describe_queries.size(); ++i) {
    absl::StatusOr<const std::vector<float>*> found = embeddings->Find(config.describe_queries[i]);
    if (!found.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("model.describe_queries.", i, ": ", found.status().message()));
    }
  }
  return std::unique_ptr<ModelGrounder>(new ModelGrounder(config, std::move(runtime), std::move(embeddings)));
}

ModelGrounder::ModelGrounder(ModelBackendConfig config, std::unique_ptr<InferenceRuntime> runtime,
                             std::unique_ptr<QueryEmbeddings> embeddings)
    : config_(std::move(config)),
      runtime_(std::move(runtime)),
      embeddings_(std::move(embeddings)),
      detector_(runtime_.get(), embeddings_.get(), config_.detector_input_size, config_.detection_threshold,
                config_.nms_iou),
      segmenter_(runtime_.get(), config_.segmenter_input_size),
      affordance_(runtime_.get(), config_.rotations) {
  for (const NamedColor& c : RavensTableauColors()) colors_.push_back(c.name);
  for (const ShapeDefinition& s : BuiltinShapes()) labels_.push_back(s.label);
}

absl::StatusOr<Heightmap> ModelGrounder::MakeHeightmap(const Observation& observation,
                                                       const WorkspaceBounds& workspace) const {
  absl::StatusOr<HeightmapGeometry> grid = HeightmapGeometry::Create(workspace, config_.pixel_size_m);
  if (!grid.ok()) return absl::InvalidArgumentError(absl::StrCat("workspace: ", grid.status().message()));
  if (static_cast<int64_t>(grid->rows()) * grid->cols() > config_.max_grid_pixels) {
    return absl::InvalidArgumentError(absl::StrCat("workspace: a ", grid->cols(), "x", grid->rows(),
                                                   " heightmap exceeds the backend's limit of ",
                                                   config_.max_grid_pixels, " pixels"));
  }
  return ComputeHeightmap(observation, *grid, config_.heightmap);
}

absl::StatusOr<std::vector<Detection>> ModelGrounder::Detect(const Observation& observation,
                                                             const WorkspaceBounds& workspace,
                                                             const std::vector<std::string>& queries,
                                                             absl::Time deadline) const {
  if (queries.empty()) return absl::InvalidArgumentError("Detect needs at least one text query");
  RETURN_IF_ERROR(CheckDeadline(deadline, "heightmap"));
  ASSIGN_OR_RETURN(Heightmap map, MakeHeightmap(observation, workspace));
  RETURN_IF_ERROR(CheckDeadline(deadline, "detection"));
  ASSIGN_OR_RETURN(DetectorResult found, detector_.Detect(map.color, queries, deadline));
  for (Detection& d : found.detections) {
    d.center_xy_m = map.geometry
                        .PixelCenterToWorld(d.box_px.y + 0.5 * (d.box_px.height - 1),
                                            d.box_px.x + 0.5 * (d.box_px.width - 1), 0.0)
                        .head<2>();
  }
  return std::move(found.detections);
}

absl::StatusOr<SegmentResult> ModelGrounder::Segment(const Observation& observation, const WorkspaceBounds& workspace,
                                                     const cv::Rect& box_px, absl::Time deadline) const {
  RETURN_IF_ERROR(CheckDeadline(deadline, "heightmap"));
  ASSIGN_OR_RETURN(Heightmap map, MakeHeightmap(observation, workspace));
  RETURN_IF_ERROR(CheckDeadline(deadline, "segmentation"));
  ASSIGN_OR_RETURN(SegmentResult result, segmenter_.Segment(map.color, box_px, deadline));
  if (cv::countNonZero(result.mask) == 0) {
    return absl::NotFoundError(absl::StrCat("no object inside box (", box_px.x, ", ", box_px.y, ", ", box_px.width,
                                            "x", box_px.height, "): the segmenter's mask is empty"));
  }
  return result;
}

absl::StatusOr<SceneResult> ModelGrounder::DescribeScene(const Observation& observation,
                                                         const WorkspaceBounds& workspace, absl::Time deadline) const {
  RETURN_IF_ERROR(CheckDeadline(deadline, "heightmap"));
  ASSIGN_OR_RETURN(Heightmap map, MakeHeightmap(observation, workspace));
  RETURN_IF_ERROR(CheckDeadline(deadline, "detection"));
  ASSIGN_OR_RETURN(DetectorResult found, detector_.Detect(map.color, config_.describe_queries, deadline));
  struct Found {
    domain::SceneObject object;
    cv::Mat mask;
    double score;
  };
  std::vector<Found> objects;
  for (const Detection& d : found.detections) {
    RETURN_IF_ERROR(CheckDeadline(deadline, "segmentation"));
    ASSIGN_OR_RETURN(SegmentResult seg, segmenter_.Segment(map.color, d.box_px, deadline));
    if (cv::countNonZero(seg.mask) == 0) continue;
    const double score = d.score * seg.score;
    // One object per footprint: the best-scoring query names it.
    auto same = std::find_if(objects.begin(), objects.end(),
                             [&](const Found& f) { return MaskIou(f.mask, seg.mask) > 0.5; });
    if (same != objects.end()) {
      if (same->score >= score) continue;
      objects.erase(same);
    }
    const domain::ObjectRef ref = ParseObjectQuery(d.query, colors_, labels_);
    Found f;
    f.object.category = ref.category;
    f.object.color = ref.color;
    f.object.label = ref.label;
    const cv::Moments m = cv::moments(seg.mask, true);
    const Eigen::Vector3d c = map.geometry.PixelCenterToWorld(m.m01 / m.m00, m.m10 / m.m00, 0.0);
    std::vector<cv::Point> points;
    cv::findNonZero(seg.mask, points);
    const cv::RotatedRect rect = cv::minAreaRect(points);
    const double period = ref.category == ObjectCategory::kBlock ? M_PI / 2 : M_PI;
    f.object.pose = {c.x(), c.y(), geometry::WrapAngle(rect.angle * M_PI / 180.0, period)};
    f.object.size_x_m = rect.size.width * map.geometry.pixel_size_m();
    f.object.size_y_m = rect.size.height * map.geometry.pixel_size_m();
    f.object.top_height_m = Percentile(SortedHeights(map.height, seg.mask), 0.9);
    f.object.size_z_m = OwnHeight(map, seg.mask);
    f.mask = std::move(seg.mask);
    f.score = score;
    objects.push_back(std::move(f));
  }
  SceneResult result;
  std::map<std::string, int> counters;
  std::vector<std::string> sentences;
  for (Found& f : objects) {
    std::string prefix(domain::CategoryName(f.object.category));
    if (!f.object.color.empty()) absl::StrAppend(&prefix, "_", f.object.color);
    if (!f.object.label.empty()) absl::StrAppend(&prefix, "_", f.object.label);
    f.object.id = absl::StrCat(prefix, "_", counters[prefix]++);
    sentences.push_back(absl::StrFormat("a %s%s%s (%s) at x=%.3f y=%.3f m", f.object.color.empty() ? "" : f.object.color + " ",
                                        f.object.label.empty() ? "" : f.object.label + " ",
                                        domain::CategoryName(f.object.category), f.object.id, f.object.pose.x_m,
                                        f.object.pose.y_m));
    result.scene.objects.push_back(f.object);
    result.masks.push_back(std::move(f.mask));
  }
  result.scene.text = objects.empty() ? "The workspace is empty."
                                      : absl::StrCat("The workspace contains ", objects.size(),
                                                     " objects: ", absl::StrJoin(sentences, "; "), ".");
  return result;
}

absl::StatusOr<GroundingResult> ModelGrounder::GroundSubtask(const GroundSubtaskRequest& request) const {
  RETURN_IF_ERROR(ValidateGroundSubtaskRequest(request));
  RETURN_IF_ERROR(
      RequireSuctionTool(request.end_effector,
                         "the model backend's affordance network (CLIPort's pick attention) picks a "
                         "suction point"));
  RETURN_IF_ERROR(CheckDeadline(request.deadline, "heightmap"));
  ASSIGN_OR_RETURN(Heightmap map, MakeHeightmap(request.observation, request.workspace));
  const HeightmapGeometry& g = map.geometry;
  const cv::Size grid = g.size();
  const domain::ObjectRef pick_ref = CompleteObjectRef(request.subtask.pick, colors_, labels_);
  const domain::ObjectRef target_ref = CompleteObjectRef(request.subtask.target, colors_, labels_);
  const std::vector<std::string> queries = {ObjectRefToQuery(pick_ref), ObjectRefToQuery(target_ref)};

  RETURN_IF_ERROR(CheckDeadline(request.deadline, "detection"));
  ASSIGN_OR_RETURN(DetectorResult found, detector_.Detect(map.color, queries, request.deadline));
  const Detection* best[2] = {nullptr, nullptr};
  for (const Detection& d : found.detections) {
    for (int i = 0; i < 2; ++i) {
      if (best[i] == nullptr && d.query == queries[i]) best[i] = &d;
    }
  }
  for (int i = 0; i < 2; ++i) {
    if (best[i] == nullptr) {
      return absl::NotFoundError(absl::StrCat(
          "subtask \"", request.subtask.id, "\": no ", i == 0 ? "object to pick" : "place target", " matches \"",
          queries[i], "\" (detector threshold ", config_.detection_threshold, "); the detector saw: ",
          DetectionsSummary(queries, found.best_scores)));
    }
  }

  RETURN_IF_ERROR(CheckDeadline(request.deadline, "segmentation"));
  const int fixed_half = std::max(1, static_cast<int>(std::lround(0.5 * config_.fixed_mask_size_m / g.pixel_size_m())));
  double mask_scores[2] = {1.0, 1.0};
  cv::Mat masks[2];
  for (int i = 0; i < 2; ++i) {
    const cv::Rect box = best[i]->box_px;
    switch (request.mask_mode) {
      case MaskMode::kAdaptive: {
        ASSIGN_OR_RETURN(SegmentResult seg, segmenter_.Segment(map.color, box, request.deadline));
        if (cv::countNonZero(seg.mask) == 0) seg.mask = BoxMask(grid, box);  // SAM found nothing: trust the box.
        masks[i] = std::move(seg.mask);
        mask_scores[i] = seg.score;
        break;
      }
      case MaskMode::kFixed:
        masks[i] = BoxMask(grid, SquareAround((box.tl() + box.br()) / 2, fixed_half, grid));
        break;
      case MaskMode::kNone:
        masks[i] = cv::Mat(grid, CV_8UC1, cv::Scalar(255));
        break;
    }
  }

  RETURN_IF_ERROR(CheckDeadline(request.deadline, "pick"));
  ASSIGN_OR_RETURN(ModelInputAdapter adapter, ModelInputAdapter::Create(g, config_.cliport));
  ASSIGN_OR_RETURN(cv::Mat model_input, adapter.ToModelInput(map));
  const Tensor rgbd = CliportAffordance::RgbdTensor(model_input);
  // Suction needs the object's top, not its rim: stay 2 px inside the pick mask.
  ASSIGN_OR_RETURN(cv::Mat pick_model_mask, adapter.CellToModel(InteriorOf(masks[0] & map.valid, 2.0)));
  absl::StatusOr<PickChoice> pick = affordance_.Pick(rgbd, pick_model_mask, request.deadline);
  if (absl::IsNotFound(pick.status())) {
    return absl::NotFoundError(absl::StrCat("subtask \"", request.subtask.id, "\": \"", queries[0],
                                            "\" lies outside the CLIPort model window"));
  }
  RETURN_IF_ERROR(pick.status());

  // The place map should not see the picked object as a surface (it leaves), nor cells the camera never saw
  // (occlusion shadows read as height 0, the most attractive "floor" there is).
  cv::Mat place_cell_mask = masks[1] & map.valid;
  if (request.mask_mode == MaskMode::kAdaptive) place_cell_mask &= ~masks[0];
  if (cv::countNonZero(place_cell_mask) == 0) place_cell_mask = masks[1].clone();
  RETURN_IF_ERROR(CheckDeadline(request.deadline, "place"));
  // The held object must fit: its centre stays half its footprint inside the target's mask (or as deep as the
  // mask allows, e.g. stacking on an object of the same size).
  std::vector<cv::Point> pick_points;
  cv::findNonZero(masks[0], pick_points);
  const double half_footprint_px =
      request.mask_mode == MaskMode::kAdaptive && pick_points.size() >= 3
          ? 0.5 * std::min(cv::minAreaRect(pick_points).size.width, cv::minAreaRect(pick_points).size.height)
          : 0.5 * config_.fixed_mask_size_m / g.pixel_size_m() * 0.5;
  ASSIGN_OR_RETURN(cv::Mat place_model_mask, adapter.CellToModel(InteriorOf(place_cell_mask, half_footprint_px)));
  absl::StatusOr<PlaceChoice> place = affordance_.Place(rgbd, pick->model_px, place_model_mask, request.deadline);
  if (absl::IsNotFound(place.status())) {
    return absl::NotFoundError(absl::StrCat("subtask \"", request.subtask.id, "\": \"", queries[1],
                                            "\" lies outside the CLIPort model window"));
  }
  RETURN_IF_ERROR(place.status());

  GroundingResult result;
  if (request.refine && request.mask_mode == MaskMode::kAdaptive) {
    // Mask-guided refinement: re-prompt SAM on a crop around the first place estimate; a tighter target mask
    // that still holds pixels replaces the first one.
    RETURN_IF_ERROR(CheckDeadline(request.deadline, "refinement"));
    const Eigen::Vector3d first = adapter.ModelPixelToWorld(place->model_px.y, place->model_px.x, 0.0);
    const cv::Point center = g.WorldToBin(first.x(), first.y());
    const int half = std::max(1, static_cast<int>(std::lround(0.5 * config_.refine_crop_size_m / g.pixel_size_m())));
    ASSIGN_OR_RETURN(SegmentResult crop,
                     segmenter_.Segment(map.color, SquareAround(center, half, grid), request.deadline));
    const cv::Mat refined = crop.mask & place_cell_mask;
    if (cv::countNonZero(refined) > 0 && MaskIou(refined, place_cell_mask) < 0.95) {
      ASSIGN_OR_RETURN(cv::Mat refined_model_mask, adapter.CellToModel(InteriorOf(refined, half_footprint_px)));
      absl::StatusOr<PlaceChoice> again = affordance_.Place(rgbd, pick->model_px, refined_model_mask, request.deadline);
      if (again.ok()) {
        place = std::move(again);
        place_cell_mask = refined;
        result.refined = true;
      }
    }
  }

  const double pick_height = ModelHeight(model_input, pick->model_px);
  result.pick.position_m = adapter.ModelPixelToWorld(pick->model_px.y, pick->model_px.x, pick_height);
  result.pick.yaw_rad = 0.0;
  // Support under the place pixel: a high percentile over a small window, ignoring the picked object.
  const cv::Mat pick_in_model = pick_model_mask;
  std::vector<float> support;
  const int radius = 3;
  for (int r = std::max(0, place->model_px.y - radius); r <= std::min(adapter.rows() - 1, place->model_px.y + radius); ++r) {
    for (int c = std::max(0, place->model_px.x - radius); c <= std::min(adapter.cols() - 1, place->model_px.x + radius);
         ++c) {
      if (request.mask_mode == MaskMode::kAdaptive && pick_in_model.at<uint8_t>(r, c)) continue;
      support.push_back(model_input.ptr<float>(r)[c * 6 + 3]);
    }
  }
  std::sort(support.begin(), support.end());
  // Adaptive masks hold only the object (its height is top minus the ring around it); fixed and none masks hold
  // the surface around it too, whose low percentile is what it stands on.
  result.object_height_m =
      request.mask_mode == MaskMode::kAdaptive
          ? OwnHeight(map, masks[0])
          : std::max(0.0, pick_height - Percentile(SortedHeights(map.height, masks[0]), 0.1));
  result.place.position_m =
      adapter.ModelPixelToWorld(place->model_px.y, place->model_px.x, Percentile(support, 0.9) + result.object_height_m);
  result.place.yaw_rad = place->delta_yaw_rad;
  std::vector<cv::Point> points;
  cv::findNonZero(masks[0], points);
  if (points.size() >= 3) {
    const cv::RotatedRect rect = cv::minAreaRect(points);
    result.object_size_x_m = rect.size.width * g.pixel_size_m();
    result.object_size_y_m = rect.size.height * g.pixel_size_m();
  }
  result.confidence = std::clamp(best[0]->score * best[1]->score * mask_scores[0] * mask_scores[1], 0.0, 1.0);
  result.pick_mask = masks[0];
  result.place_mask = place_cell_mask;
  if (request.want_affordance_maps) {
    auto to_cell = [&](const cv::Mat& logits) -> absl::StatusOr<cv::Mat> {
      cv::Mat probability;
      cv::exp(-logits, probability);
      probability = 1.0 / (1.0 + probability);
      ASSIGN_OR_RETURN(cv::Mat cell, adapter.ModelToCell(probability));
      return MaxPoolDownsample(cell, request.affordance_downsample);
    };
    ASSIGN_OR_RETURN(result.pick_affordance, to_cell(pick->logits));
    ASSIGN_OR_RETURN(result.place_affordance, to_cell(place->logits));
  }
  return result;
}

}  // namespace exs2d::grounding
