#include "services/grounding/backends/classical/classical_grounder.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "common/geometry/angles.h"
#include "common/status/status_macros.h"
#include "services/grounding/object_query.h"
#include "services/grounding/perception/masks.h"

namespace exs2d::grounding {
namespace {

using domain::ObjectCategory;
using domain::ObjectRef;

bool IsPiece(ObjectCategory c) { return c == ObjectCategory::kLetter || c == ObjectCategory::kKitPiece; }

bool Matches(const ParsedObject& o, const ObjectRef& ref) {
  if (ref.category != ObjectCategory::kUnknown && ref.category != o.object.category &&
      !(IsPiece(ref.category) && IsPiece(o.object.category))) {
    return false;
  }
  if (!ref.color.empty() && ref.color != o.object.color) return false;
  if (!ref.label.empty() && !absl::EqualsIgnoreCase(ref.label, o.object.label)) return false;
  if (ref.category == ObjectCategory::kUnknown && ref.color.empty() && ref.label.empty()) {
    return !ref.object_id.empty() && ref.object_id == o.object.id;
  }
  return true;
}

std::string RefSummary(const ObjectRef& ref) {
  std::vector<std::string> parts;
  if (ref.category != ObjectCategory::kUnknown) parts.push_back(absl::StrCat("category=", domain::CategoryName(ref.category)));
  if (!ref.color.empty()) parts.push_back(absl::StrCat("color=", ref.color));
  if (!ref.label.empty()) parts.push_back(absl::StrCat("label=", ref.label));
  if (!ref.object_id.empty()) parts.push_back(absl::StrCat("id=", ref.object_id));
  if (!ref.description.empty()) parts.push_back(absl::StrCat("\"", ref.description, "\""));
  return absl::StrJoin(parts, " ");
}

std::string SeenSummary(const std::vector<ParsedObject>& objects) {
  if (objects.empty()) return "nothing";
  std::vector<std::string> ids;
  for (const ParsedObject& o : objects) ids.push_back(o.object.id);
  return absl::StrJoin(ids, ", ");
}

Eigen::Vector2d Rotate(double yaw, const Eigen::Vector2d& v) {
  return {std::cos(yaw) * v.x() - std::sin(yaw) * v.y(), std::sin(yaw) * v.x() + std::cos(yaw) * v.y()};
}

// Yaw of an octagon's flats, modulo an eighth turn, from its footprint: the turn at which its widths across
// four directions an eighth turn apart add up least (a regular octagon's are then all its width across the
// flats). All eight sides count, so pixel steps along one side barely move it; the least-area rectangle
// (two sides) was off by up to 4 degrees on MuJoCo renders.
double OctagonFlatsYaw(const cv::Mat& footprint) {
  std::vector<cv::Point> points, hull;
  cv::findNonZero(footprint, points);
  if (points.size() < 3) return 0.0;
  cv::convexHull(points, hull);
  constexpr int kSteps = 180;  // A quarter of a degree.
  double best_yaw = 0.0;
  double best_sum = std::numeric_limits<double>::infinity();
  for (int step = 0; step < kSteps; ++step) {
    const double yaw = step * (M_PI / 4) / kSteps;
    double sum = 0.0;
    for (int k = 0; k < 4; ++k) {
      const double c = std::cos(yaw + k * M_PI / 4);
      const double s = std::sin(yaw + k * M_PI / 4);
      double low = std::numeric_limits<double>::infinity();
      double high = -low;
      for (const cv::Point& p : hull) {
        const double projection = c * p.x + s * p.y;
        low = std::min(low, projection);
        high = std::max(high, projection);
      }
      sum += high - low;
    }
    if (sum < best_sum) best_sum = sum, best_yaw = yaw;
  }
  return geometry::WrapAngle(best_yaw, M_PI / 4);
}

// Location words among same-attribute candidates ("left E hole"), as the task families name duplicate holes
// seen from the arms (which sit at x = 0 facing +x): left = largest y, right = smallest y, top = largest x
// (far from the arms), bottom = smallest x, middle = the median along the axis they spread most on. (Ravens'
// "top" is the smaller x.)
int PickByLocation(const std::vector<int>& candidates, const std::vector<ParsedObject>& objects,
                   const std::string& description) {
  const std::string text = absl::AsciiStrToLower(description);
  auto key = [&](int i) { return Eigen::Vector2d(objects[i].object.pose.x_m, objects[i].object.pose.y_m); };
  auto best_by = [&](auto score) {
    int best = candidates.front();
    for (int i : candidates) {
      if (score(key(i)) > score(key(best))) best = i;
    }
    return best;
  };
  if (absl::StrContains(text, "left")) return best_by([](const Eigen::Vector2d& p) { return p.y(); });
  if (absl::StrContains(text, "right")) return best_by([](const Eigen::Vector2d& p) { return -p.y(); });
  if (absl::StrContains(text, "top")) return best_by([](const Eigen::Vector2d& p) { return p.x(); });
  if (absl::StrContains(text, "bottom")) return best_by([](const Eigen::Vector2d& p) { return -p.x(); });
  if (absl::StrContains(text, "middle")) {
    // The families order same-shape holes along the axis they spread most on and call the median one
    // "middle"; the point nearest their mean is another hole when they do not lie on a line.
    Eigen::Vector2d lo = key(candidates.front()), hi = lo;
    for (int i : candidates) lo = lo.cwiseMin(key(i)), hi = hi.cwiseMax(key(i));
    const int axis = (hi.y() - lo.y()) >= (hi.x() - lo.x()) ? 1 : 0;
    std::vector<int> sorted = candidates;
    std::sort(sorted.begin(), sorted.end(), [&](int a, int b) { return key(a)[axis] < key(b)[axis]; });
    return sorted[sorted.size() / 2];
  }
  return -1;
}

// Height of the surface an object will rest on around `p`: a high percentile over a window, ignoring the
// picked object's own pixels (it leaves) and unseen cells.
float SupportHeight(const Heightmap& map, const cv::Mat& exclude, cv::Point p, int radius) {
  std::vector<float> values;
  for (int r = std::max(0, p.y - radius); r <= std::min(map.height.rows - 1, p.y + radius); ++r) {
    for (int c = std::max(0, p.x - radius); c <= std::min(map.height.cols - 1, p.x + radius); ++c) {
      if (!map.valid.at<uint8_t>(r, c) || (!exclude.empty() && exclude.at<uint8_t>(r, c))) continue;
      values.push_back(map.height.at<float>(r, c));
    }
  }
  if (values.empty()) return 0.0f;
  std::sort(values.begin(), values.end());
  return values[static_cast<size_t>(0.9 * (values.size() - 1))];
}

cv::Mat GaussianBump(cv::Size size, cv::Point2d center, double sigma_px) {
  cv::Mat out(size, CV_32FC1);
  for (int r = 0; r < size.height; ++r) {
    float* o = out.ptr<float>(r);
    for (int c = 0; c < size.width; ++c) {
      const double d2 = (c - center.x) * (c - center.x) + (r - center.y) * (r - center.y);
      o[c] = static_cast<float>(std::exp(-0.5 * d2 / (sigma_px * sigma_px)));
    }
  }
  return out;
}

// The object's own height (top minus what it stands on); its top above the table when that is unknown.
double ObjectHeight(const ParsedObject& o) {
  return o.object.size_z_m > 0.0 ? o.object.size_z_m : o.object.top_height_m;
}

// Pixels where `mask` (the object's footprint), moved so that the pixel `anchor_px` lands there and grown by
// one pixel of clearance, lies entirely inside `free_space`.
cv::Mat FootprintFits(const cv::Mat& free_space, const cv::Mat& mask, cv::Point2d anchor_px) {
  cv::Rect box = MaskBoundingBox(mask);
  cv::Mat fits(free_space.size(), CV_8UC1, cv::Scalar(0));
  if (box.area() <= 0) return fits;
  // The anchor may lie outside the footprint (a gripper's tool centre between its two fingers).
  const cv::Point anchor_cell(static_cast<int>(std::lround(anchor_px.x)),
                              static_cast<int>(std::lround(anchor_px.y)));
  box |= cv::Rect(anchor_cell, cv::Size(1, 1)) & cv::Rect(0, 0, mask.cols, mask.rows);
  const cv::Rect padded(box.x - 1, box.y - 1, box.width + 2, box.height + 2);
  cv::Mat kernel(padded.size(), CV_8UC1, cv::Scalar(0));
  const cv::Rect inside = padded & cv::Rect(0, 0, mask.cols, mask.rows);
  mask(inside).copyTo(kernel(inside - padded.tl()));
  cv::dilate(kernel, kernel, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  const cv::Point anchor(std::clamp(static_cast<int>(std::lround(anchor_px.x)) - padded.x, 0, padded.width - 1),
                         std::clamp(static_cast<int>(std::lround(anchor_px.y)) - padded.y, 0, padded.height - 1));
  // Only the free area's bounding box can hold a fit; an arbitrary kernel costs its size per pixel.
  const cv::Rect roi = MaskBoundingBox(free_space);
  if (roi.area() <= 0) return fits;
  cv::Mat eroded;
  cv::erode(free_space(roi), eroded, kernel, anchor, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  eroded.copyTo(fits(roi));
  return fits;
}

// The described objects but `skip`, as the boxes a motion planner sees (footprint rectangle, top height).
std::vector<GraspObstacle> ObstaclesExcept(const std::vector<ParsedObject>& objects, int skip) {
  std::vector<GraspObstacle> out;
  for (size_t i = 0; i < objects.size(); ++i) {
    if (static_cast<int>(i) == skip) continue;
    const domain::SceneObject& o = objects[i].object;
    GraspObstacle obstacle;
    obstacle.center_m = Eigen::Vector2d(o.pose.x_m, o.pose.y_m);
    obstacle.yaw_rad = o.pose.yaw_rad;
    obstacle.size_m = Eigen::Vector2d(o.size_x_m, o.size_y_m);
    obstacle.top_m = o.top_height_m;
    out.push_back(obstacle);
  }
  return out;
}

// World xy of the mask's pixel centres.
std::vector<Eigen::Vector2d> MaskPoints(const cv::Mat& mask, const HeightmapGeometry& g) {
  std::vector<Eigen::Vector2d> points;
  for (int r = 0; r < mask.rows; ++r) {
    const uint8_t* row = mask.ptr<uint8_t>(r);
    for (int c = 0; c < mask.cols; ++c) {
      if (row[c]) points.push_back(g.PixelCenterToWorld(r, c, 0.0).head<2>());
    }
  }
  return points;
}

// Fills world-frame polygons on the grid (sub-pixel corners).
void FillPolygons(const std::vector<std::vector<Eigen::Vector2d>>& polygons, const HeightmapGeometry& g,
                  cv::Mat& mask) {
  constexpr int kShift = 4;
  for (const std::vector<Eigen::Vector2d>& polygon : polygons) {
    std::vector<cv::Point> corners;
    for (const Eigen::Vector2d& w : polygon) {
      const cv::Point2d px = g.WorldToPixelCenter(w.x(), w.y());
      corners.emplace_back(static_cast<int>(std::lround(px.x * (1 << kShift))),
                           static_cast<int>(std::lround(px.y * (1 << kShift))));
    }
    cv::fillConvexPoly(mask, corners, cv::Scalar(255), cv::LINE_8, kShift);
  }
}

// The obstacles taller than `tip_height_m`, as a grid mask.
cv::Mat ObstacleMask(const std::vector<GraspObstacle>& obstacles, double tip_height_m,
                     const HeightmapGeometry& g) {
  cv::Mat mask(g.size(), CV_8UC1, cv::Scalar(0));
  std::vector<std::vector<Eigen::Vector2d>> boxes;
  for (const GraspObstacle& o : obstacles) {
    if (!(o.top_m > tip_height_m)) continue;
    const Eigen::Vector2d u(std::cos(o.yaw_rad), std::sin(o.yaw_rad));
    const Eigen::Vector2d v(-u.y(), u.x());
    const Eigen::Vector2d hx = 0.5 * o.size_m.x() * u, hy = 0.5 * o.size_m.y() * v;
    boxes.push_back({o.center_m + hx + hy, o.center_m - hx + hy, o.center_m - hx - hy, o.center_m + hx - hy});
  }
  FillPolygons(boxes, g, mask);
  return mask;
}

cv::Point ArgMax(const cv::Mat& map) {
  cv::Point best;
  cv::minMaxLoc(map, nullptr, nullptr, nullptr, &best);
  return best;
}

// A corner of a cloth as a subtask names it: near (the arms' side) or far, left or right.
struct ClothCorner {
  bool far = false;
  bool left = false;
};

// The corner `phrase` (a part of `text`) names: its first "near" or "far" and the side word after it.
// INVALID_ARGUMENT naming subtask.text when it names none or the side is neither left nor right.
absl::StatusOr<ClothCorner> NamedCorner(absl::string_view phrase, absl::string_view text) {
  const std::vector<std::string> words = absl::StrSplit(phrase, absl::ByAnyChar(" ,.;:"), absl::SkipEmpty());
  for (size_t i = 0; i < words.size(); ++i) {
    if (words[i] != "near" && words[i] != "far") continue;
    const std::string side = i + 1 < words.size() ? words[i + 1] : "";
    if (side != "left" && side != "right") {
      return absl::InvalidArgumentError(absl::StrCat("subtask.text: \"", text, "\" folds a cloth: \"",
                                                     words[i], " ", side,
                                                     "\" names no corner (left or right)"));
    }
    return ClothCorner{words[i] == "far", side == "left"};
  }
  return absl::InvalidArgumentError(absl::StrCat("subtask.text: \"", text, "\" folds a cloth: \"", phrase,
                                                 "\" names no near or far corner"));
}

// The corners a fold's text names: the one it picks (before "onto") and the one it lays it on (after).
absl::StatusOr<std::pair<ClothCorner, ClothCorner>> FoldCorners(absl::string_view text) {
  const std::string lower = absl::AsciiStrToLower(text);
  const std::vector<std::string> parts = absl::StrSplit(lower, absl::MaxSplits(" onto ", 1));
  if (parts.size() != 2) {
    return absl::InvalidArgumentError(
        absl::StrCat("subtask.text: \"", text,
                     "\" folds a cloth: it must say onto which corner (\"... onto its far left corner\")"));
  }
  ASSIGN_OR_RETURN(const ClothCorner pick, NamedCorner(parts[0], text));
  ASSIGN_OR_RETURN(const ClothCorner place, NamedCorner(parts[1], text));
  return std::make_pair(pick, place);
}

// The fold of a cloth onto itself (family fold-cloth, classical_grounder.h): the pick at the corner the text
// names first, the place one cloth height above the one it names after "onto", both cloth_corner_inset_m
// inside the cloth's rectangle along both edges. Near is the arms' side (smaller world x: the arms face +x),
// left the larger world y, as in the family (sim/tasks/fold_cloth.cc) and for the tray's handles.
absl::StatusOr<GroundingResult> GroundFold(const GroundSubtaskRequest& request, const ParsedScene& scene,
                                           const ParsedObject& cloth, const ClassicalConfig& config) {
  ASSIGN_OR_RETURN(const auto named, FoldCorners(request.subtask.text));
  const HeightmapGeometry& g = scene.heightmap.geometry;
  const Eigen::Vector2d centre(cloth.object.pose.x_m, cloth.object.pose.y_m);
  const double half_x = 0.5 * cloth.object.size_x_m - config.cloth_corner_inset_m;
  const double half_y = 0.5 * cloth.object.size_y_m - config.cloth_corner_inset_m;
  std::vector<Eigen::Vector2d> corners;
  for (const Eigen::Vector2d& offset :
       {Eigen::Vector2d(half_x, half_y), Eigen::Vector2d(-half_x, half_y), Eigen::Vector2d(half_x, -half_y),
        Eigen::Vector2d(-half_x, -half_y)}) {
    corners.push_back(centre + Rotate(cloth.object.pose.yaw_rad, offset));
  }
  std::sort(corners.begin(), corners.end(),
            [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() < b.x(); });
  // corners[0..1] near, [2..3] far; of each pair the one at the larger y is the left.
  auto corner = [&](const ClothCorner& named_corner) {
    const Eigen::Vector2d& a = corners[named_corner.far ? 2 : 0];
    const Eigen::Vector2d& b = corners[named_corner.far ? 3 : 1];
    return (a.y() > b.y()) == named_corner.left ? a : b;
  };
  const double top = g.bounds().z_min_m + cloth.object.top_height_m;
  GroundingResult result;
  result.pick.position_m << corner(named.first), top;
  result.pick.yaw_rad = cloth.object.pose.yaw_rad;
  result.place.position_m << corner(named.second), top + ObjectHeight(cloth);
  result.place.yaw_rad = cloth.object.pose.yaw_rad;
  result.confidence = std::clamp(cloth.score, 0.0, 1.0);
  result.pick_object_id = cloth.object.id;
  result.place_object_id = cloth.object.id;
  result.pick_mask = cloth.mask.clone();
  result.place_mask = cloth.mask.clone();
  result.object_height_m = ObjectHeight(cloth);
  result.object_size_x_m = cloth.object.size_x_m;
  result.object_size_y_m = cloth.object.size_y_m;
  if (request.want_affordance_maps) {
    const double sigma_px = std::max(1.0, 0.01 / g.pixel_size_m());
    auto bump_at = [&](const Eigen::Vector3d& position) {
      return GaussianBump(cloth.mask.size(), g.WorldToPixelCenter(position.x(), position.y()), sigma_px);
    };
    result.pick_affordance =
        MaxPoolDownsample(bump_at(result.pick.position_m), request.affordance_downsample);
    result.place_affordance =
        MaxPoolDownsample(bump_at(result.place.position_m), request.affordance_downsample);
  }
  return result;
}

}  // namespace

absl::StatusOr<std::unique_ptr<ClassicalGrounder>> ClassicalGrounder::Create(const ClassicalConfig& config) {
  ASSIGN_OR_RETURN(std::unique_ptr<SceneParser> parser, SceneParser::Create(config));
  std::optional<GripperGraspPlanner> gripper;
  if (config.gripper_grasps) {
    absl::StatusOr<GripperGraspPlanner> planner = GripperGraspPlanner::Create(config.gripper);
    if (!planner.ok())
      return absl::InvalidArgumentError(absl::StrCat("classical.", planner.status().message()));
    gripper = *planner;
  }
  return std::unique_ptr<ClassicalGrounder>(new ClassicalGrounder(std::move(parser), gripper));
}

ClassicalGrounder::ClassicalGrounder(std::unique_ptr<SceneParser> parser,
                                     std::optional<GripperGraspPlanner> gripper)
    : parser_(std::move(parser)),
      cache_(std::make_unique<SceneCache>(parser_->config().scene_cache_capacity)),
      colors_(parser_->ColorNames()),
      labels_(parser_->matcher().Labels()),
      gripper_(gripper) {}

absl::StatusOr<std::optional<GripperGraspPlanner>> ClassicalGrounder::GripperFor(
    const EndEffector& end_effector) const {
  switch (end_effector.kind) {
    case EndEffectorKind::kUnspecified:
      return gripper_;
    case EndEffectorKind::kSuction:
      if (gripper_.has_value()) {
        // Gripper grasps put the tool between two contacts, which may be off the piece (an L, a U): never
        // a suction cup's point.
        return absl::FailedPreconditionError(
            "end_effector: the cell's arms hold with suction, but classical.gripper.enabled is true "
            "(EXS2D_GROUNDING_CLASSICAL_GRIPPER_ENABLED), which forces grasps for a parallel gripper; set it "
            "false (the default): grasps then follow the cell's end effector");
      }
      return std::nullopt;
    case EndEffectorKind::kParallelGripper: {
      GripperGeometry geometry = parser_->config().gripper;
      geometry.stroke_m = end_effector.stroke_m;
      geometry.finger_width_m = end_effector.finger_width_m;
      geometry.finger_thickness_m = end_effector.finger_thickness_m;
      geometry.grasp_depth_m = end_effector.grasp_depth_m;
      absl::StatusOr<GripperGraspPlanner> planner = GripperGraspPlanner::Create(geometry);
      if (!planner.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat("end_effector.", absl::StripPrefix(planner.status().message(), "gripper.")));
      }
      return std::optional<GripperGraspPlanner>(*planner);
    }
  }
  return absl::InvalidArgumentError("end_effector: unknown kind");
}

absl::StatusOr<HeightmapGeometry> ClassicalGrounder::GridFor(const WorkspaceBounds& workspace) const {
  absl::StatusOr<HeightmapGeometry> grid = HeightmapGeometry::Create(workspace, pixel_size_m());
  if (!grid.ok()) return absl::InvalidArgumentError(absl::StrCat("workspace: ", grid.status().message()));
  const int64_t pixels = static_cast<int64_t>(grid->rows()) * grid->cols();
  if (pixels > parser_->config().max_grid_pixels) {
    return absl::InvalidArgumentError(absl::StrCat("workspace: a ", grid->cols(), "x", grid->rows(),
                                                   " heightmap exceeds the backend's limit of ",
                                                   parser_->config().max_grid_pixels, " pixels"));
  }
  return grid;
}

absl::StatusOr<std::shared_ptr<const ParsedScene>> ClassicalGrounder::ParseScene(
    const Observation& observation, const WorkspaceBounds& workspace) const {
  ASSIGN_OR_RETURN(HeightmapGeometry grid, GridFor(workspace));
  RETURN_IF_ERROR(ValidateObservation(observation));
  const SceneKey key = MakeSceneKey(observation, workspace, pixel_size_m());
  return cache_->GetOrParse(key, [&]() { return parser_->Parse(observation, grid); });
}

absl::StatusOr<SceneResult> ClassicalGrounder::DescribeScene(const Observation& observation,
                                                             const WorkspaceBounds& workspace,
                                                             absl::Time deadline) const {
  RETURN_IF_ERROR(CheckDeadline(deadline, "heightmap"));
  ASSIGN_OR_RETURN(std::shared_ptr<const ParsedScene> scene, ParseScene(observation, workspace));
  SceneResult result;
  for (const ParsedObject& o : scene->objects) {
    result.scene.objects.push_back(o.object);
    // The symmetry is told where it was measured: kit holes and pieces matched to a shape template (they
    // have its label; the orchestrator checks a piece's turn in its hole with it). Elsewhere the parser's
    // value is a default, so 0 ("unknown") goes out.
    const bool shape_matched =
        (o.object.category == ObjectCategory::kKitHole || o.object.category == ObjectCategory::kKitPiece) &&
        !o.object.label.empty();
    result.scene.objects.back().yaw_symmetry_rad = shape_matched ? o.symmetry_period_rad : 0.0;
    result.masks.push_back(o.mask.clone());
  }
  result.scene.text = parser_->Describe(scene->objects);
  return result;
}

absl::StatusOr<std::vector<Detection>> ClassicalGrounder::Detect(const Observation& observation,
                                                                 const WorkspaceBounds& workspace,
                                                                 const std::vector<std::string>& queries,
                                                                 absl::Time deadline) const {
  if (queries.empty()) return absl::InvalidArgumentError("Detect needs at least one text query");
  for (size_t i = 0; i < queries.size(); ++i) {
    if (queries[i].empty()) return absl::InvalidArgumentError(absl::StrCat("queries[", i, "] is empty"));
  }
  RETURN_IF_ERROR(CheckDeadline(deadline, "heightmap"));
  ASSIGN_OR_RETURN(std::shared_ptr<const ParsedScene> scene, ParseScene(observation, workspace));
  RETURN_IF_ERROR(CheckDeadline(deadline, "detection"));
  const HeightmapGeometry& g = scene->heightmap.geometry;
  std::vector<Detection> out;
  for (const std::string& query : queries) {
    const ObjectRef ref = ParseObjectQuery(query, colors_, labels_);
    std::vector<Detection> found;
    for (const ParsedObject& o : scene->objects) {
      if (ref.category == ObjectCategory::kUnknown && ref.color.empty() && ref.label.empty()) break;
      if (!Matches(o, ref)) continue;
      Detection d;
      d.query = query;
      d.box_px = o.box;
      d.score = o.score;
      d.center_xy_m = g.PixelCenterToWorld(o.box.y + 0.5 * (o.box.height - 1), o.box.x + 0.5 * (o.box.width - 1),
                                                    0.0).head<2>();
      d.object_id = o.object.id;
      found.push_back(std::move(d));
    }
    std::stable_sort(found.begin(), found.end(), [](const Detection& a, const Detection& b) { return a.score > b.score; });
    out.insert(out.end(), found.begin(), found.end());
  }
  return out;
}

absl::StatusOr<SegmentResult> ClassicalGrounder::Segment(const Observation& observation,
                                                         const WorkspaceBounds& workspace, const cv::Rect& box_px,
                                                         absl::Time deadline) const {
  ASSIGN_OR_RETURN(HeightmapGeometry g, GridFor(workspace));
  const cv::Rect grid(0, 0, g.cols(), g.rows());
  if (box_px.width <= 0 || box_px.height <= 0 || (box_px & grid).area() == 0) {
    return absl::InvalidArgumentError(absl::StrCat("box: (", box_px.x, ", ", box_px.y, ", ", box_px.width, "x",
                                                   box_px.height, ") does not overlap the ", grid.width, "x",
                                                   grid.height, " heightmap"));
  }
  RETURN_IF_ERROR(CheckDeadline(deadline, "heightmap"));
  ASSIGN_OR_RETURN(std::shared_ptr<const ParsedScene> scene, ParseScene(observation, workspace));
  const cv::Rect box = box_px & grid;
  double best_score = 0.0;
  const ParsedObject* best = nullptr;
  for (const ParsedObject& o : scene->objects) {
    // Prefer the object the box frames (IoU of boxes), not merely one it overlaps; the kit plate under a
    // hole box loses to the hole.
    const double inter = (o.box & box).area();
    if (inter <= 0) continue;
    const double iou = inter / (o.box.area() + box.area() - inter);
    const double score = o.object.category == ObjectCategory::kKit ? 0.5 * iou : iou;
    if (score > best_score) best_score = score, best = &o;
  }
  if (best == nullptr) {
    return absl::NotFoundError(absl::StrCat("no object inside box (", box.x, ", ", box.y, ", ", box.width, "x",
                                            box.height, "); the scene has: ", SeenSummary(scene->objects)));
  }
  SegmentResult result;
  result.mask = best->mask.clone();
  result.score = std::clamp(best->score * std::min(1.0, 2.0 * best_score), 0.0, 1.0);
  result.object_id = best->object.id;
  return result;
}

absl::StatusOr<GroundingResult> ClassicalGrounder::GroundSubtask(const GroundSubtaskRequest& request) const {
  RETURN_IF_ERROR(ValidateGroundSubtaskRequest(request));
  std::optional<GripperGraspPlanner> gripper;
  ASSIGN_OR_RETURN(gripper, GripperFor(request.end_effector));
  RETURN_IF_ERROR(CheckDeadline(request.deadline, "heightmap"));
  ASSIGN_OR_RETURN(std::shared_ptr<const ParsedScene> parsed, ParseScene(request.observation, request.workspace));
  RETURN_IF_ERROR(CheckDeadline(request.deadline, "matching"));
  const ParsedScene& scene = *parsed;
  const std::vector<ParsedObject>& objects = scene.objects;
  const ClassicalConfig& config = parser_->config();
  const HeightmapGeometry& g = scene.heightmap.geometry;
  const double pixel = g.pixel_size_m();

  const ObjectRef pick_ref = CompleteObjectRef(request.subtask.pick, colors_, labels_);
  ObjectRef target_ref = CompleteObjectRef(request.subtask.target, colors_, labels_);

  std::vector<int> picks;
  for (size_t i = 0; i < objects.size(); ++i) {
    if (Matches(objects[i], pick_ref)) picks.push_back(static_cast<int>(i));
  }
  if (picks.empty()) {
    return absl::NotFoundError(absl::StrCat("subtask \"", request.subtask.id, "\": no object to pick matches ",
                                            RefSummary(pick_ref), "; the scene has: ", SeenSummary(objects)));
  }
  std::vector<int> targets;
  for (size_t i = 0; i < objects.size(); ++i) {
    if (Matches(objects[i], target_ref)) targets.push_back(static_cast<int>(i));
  }
  // A hole named without its shape is the hole for the picked piece's shape.
  if (target_ref.category == ObjectCategory::kKitHole && target_ref.label.empty()) {
    std::vector<int> same_shape;
    for (int t : targets) {
      for (int p : picks) {
        if (absl::EqualsIgnoreCase(objects[t].object.label, objects[p].object.label)) {
          same_shape.push_back(t);
          break;
        }
      }
    }
    if (!same_shape.empty()) targets = same_shape;
  }
  auto is_target = [&](const std::string& id) {
    for (int t : targets) {
      if (objects[t].object.id == id) return true;
    }
    return false;
  };
  // An object already in a matching target is done; prefer the others (then the named id, then score).
  auto pick_rank = [&](int i) {
    const bool done = is_target(parser_->ContainerOf(objects[i], objects));
    const bool named = !pick_ref.object_id.empty() && objects[i].object.id == pick_ref.object_id;
    return std::make_tuple(done ? 1 : 0, named ? 0 : 1, -objects[i].score);
  };
  std::stable_sort(picks.begin(), picks.end(), [&](int a, int b) { return pick_rank(a) < pick_rank(b); });
  int pick_index = picks.front();
  // A cloth laid onto itself (family fold-cloth): its own corners are the pick and the place.
  if (objects[pick_index].object.label == "cloth" &&
      std::find(targets.begin(), targets.end(), pick_index) != targets.end()) {
    return GroundFold(request, scene, objects[pick_index], config);
  }
  targets.erase(std::remove(targets.begin(), targets.end(), pick_index), targets.end());
  if (targets.empty()) {
    return absl::NotFoundError(absl::StrCat("subtask \"", request.subtask.id, "\": no place target matches ",
                                            RefSummary(target_ref), "; the scene has: ", SeenSummary(objects)));
  }
  // Prefer an empty bowl or hole, then the location word, then the named id.
  int target_index = -1;
  if (targets.size() > 1) target_index = PickByLocation(targets, objects, target_ref.description);
  if (target_index < 0) {
    auto occupied = [&](int t) {
      for (size_t i = 0; i < objects.size(); ++i) {
        if (static_cast<int>(i) != pick_index && parser_->ContainerOf(objects[i], objects) == objects[t].object.id &&
            objects[t].object.category != ObjectCategory::kZone) {
          return true;
        }
      }
      return false;
    };
    auto target_rank = [&](int t) {
      const bool named = !target_ref.object_id.empty() && objects[t].object.id == target_ref.object_id;
      return std::make_tuple(occupied(t) ? 1 : 0, named ? 0 : 1, -objects[t].score);
    };
    std::stable_sort(targets.begin(), targets.end(), [&](int a, int b) { return target_rank(a) < target_rank(b); });
    target_index = targets.front();
  }

  RETURN_IF_ERROR(CheckDeadline(request.deadline, "pick"));
  const cv::Size grid = g.size();
  const int fixed_half = std::max(1, static_cast<int>(std::lround(0.5 * config.fixed_mask_size_m / pixel)));
  auto mask_for = [&](const ParsedObject& o) -> cv::Mat {
    switch (request.mask_mode) {
      case MaskMode::kAdaptive:
        return o.mask.clone();
      case MaskMode::kFixed:
        return BoxMask(grid, SquareAround((o.box.tl() + o.box.br()) / 2, fixed_half, grid));
      case MaskMode::kNone:
        break;
    }
    return cv::Mat(grid, CV_8UC1, cv::Scalar(255));
  };

  // Pick: most interior point of the mask-focused candidates.
  GroundingResult result;
  result.pick_mask = mask_for(objects[pick_index]);
  cv::Mat candidates(grid, CV_8UC1, cv::Scalar(0));
  if (request.mask_mode == MaskMode::kAdaptive) {
    candidates = objects[pick_index].mask.clone();
  } else {
    for (int p : picks) candidates |= objects[p].mask;
  }
  const cv::Mat pick_region = candidates & result.pick_mask;
  InteriorPoint pick_point = MostInteriorPoint(pick_region);
  if (pick_point.pixel.x < 0) pick_point = MostInteriorPoint(objects[pick_index].mask);
  for (int p : picks) {
    if (objects[p].mask.at<uint8_t>(pick_point.pixel)) {
      pick_index = p;
      break;
    }
  }
  const ParsedObject* pick = &objects[pick_index];
  const ParsedObject* target = &objects[target_index];
  // A tray is carried by both arms, one per handle, and each subtask names its own ("put the left handle of
  // the blue tray on the gray stand"). Left is the handle at the larger world y (the arms face +x).
  const ParsedObject::Handle* handle = nullptr;
  if (pick->object.label == "tray") {
    const std::string text = absl::AsciiStrToLower(request.subtask.text);
    const bool left = absl::StrContains(text, "left handle");
    const bool right = absl::StrContains(text, "right handle");
    if (left == right) {
      return absl::InvalidArgumentError(
          absl::StrCat("subtask.text: \"", request.subtask.text,
                       "\" picks a tray: it must name its left or right handle"));
    }
    if (pick->handles.size() != 2) {
      return absl::NotFoundError(absl::StrCat("subtask \"", request.subtask.id, "\": ", pick->object.id,
                                              " shows ", pick->handles.size(), " handles, not 2"));
    }
    const double y0 = g.PixelCenterToWorld(pick->handles[0].pixel.y, pick->handles[0].pixel.x, 0.0).y();
    const double y1 = g.PixelCenterToWorld(pick->handles[1].pixel.y, pick->handles[1].pixel.x, 0.0).y();
    handle = &pick->handles[(y0 > y1) == left ? 0 : 1];
  }

  struct Estimate {
    cv::Point pick_px;
    ToolPose pick;
    ToolPose place;
    cv::Point2d place_px;
    cv::Mat place_map;  // CV_32F on the grid.
  };
  // A gripper's grasp (a gripper cell, a letter or a kit piece): the neighbours its fingers must clear and
  // how deep its tips go (grasp_depth_m, at most half the object's height, as the coordinator grasps).
  const bool gripper_grasp = gripper.has_value() && handle == nullptr && IsPiece(pick->object.category);
  const std::vector<GraspObstacle> neighbours =
      gripper_grasp ? ObstaclesExcept(objects, pick_index) : std::vector<GraspObstacle>{};
  const double tip_depth_m =
      gripper_grasp ? std::min(gripper->geometry().grasp_depth_m, 0.5 * ObjectHeight(*pick)) : 0.0;

  auto estimate = [&](const ParsedObject& p, cv::Point pick_px, const ParsedObject& t,
                      const GripperGrasp* grasp) {
    Estimate e;
    e.pick_px = pick_px;
    const double pick_height = MedianAround(scene.heightmap.height, p.mask, pick_px, 1);
    e.pick.position_m = g.PixelCenterToWorld(pick_px.y, pick_px.x, pick_height);
    e.pick.yaw_rad = p.object.pose.yaw_rad;
    if (grasp != nullptr) {
      // Between the two contacts, level with the top; tool x along the closing direction.
      const cv::Point2d c = g.WorldToPixelCenter(grasp->center_m.x(), grasp->center_m.y());
      e.pick_px = cv::Point(std::clamp(static_cast<int>(std::lround(c.x)), 0, grid.width - 1),
                            std::clamp(static_cast<int>(std::lround(c.y)), 0, grid.height - 1));
      e.pick.position_m = Eigen::Vector3d(grasp->center_m.x(), grasp->center_m.y(),
                                          g.bounds().z_min_m + p.object.top_height_m);
      e.pick.yaw_rad = grasp->yaw_rad;
    }
    if (handle != nullptr) {
      // The top of the named handle.
      e.pick_px = handle->pixel;
      e.pick.position_m = g.PixelCenterToWorld(handle->pixel.y, handle->pixel.x, handle->top_height_m);
    }
    const Eigen::Vector2d suction = e.pick.position_m.head<2>();
    Eigen::Vector2d place_xy(t.object.pose.x_m, t.object.pose.y_m);
    double place_yaw = e.pick.yaw_rad;
    double support_override = -1.0;  // A support height known from the target (a bowl's rim for its lid).
    const double radius_m = 0.5 * std::max({p.object.size_x_m, p.object.size_y_m, config.block_size_m});
    switch (t.object.category) {
      case ObjectCategory::kZone: {
        if (handle != nullptr && t.object.label == "stand") {
          // The tray turns onto the stand's line (modulo its half turn) about the stand's centre: each handle
          // over the pedestal on its side, the tray's bottom on the pedestals' tops. Both subtasks agree on
          // this one rigid motion of the tray.
          const double turn = geometry::WrapAngle(t.object.pose.yaw_rad - p.object.pose.yaw_rad, M_PI);
          place_xy = Eigen::Vector2d(t.object.pose.x_m, t.object.pose.y_m) +
                     Rotate(turn, suction - Eigen::Vector2d(p.object.pose.x_m, p.object.pose.y_m));
          place_yaw = e.pick.yaw_rad + turn;
          support_override = t.object.top_height_m;
          break;
        }
        // Free spot inside the zone nearest its centre: stacking the first block at the centre, letters
        // side by side.
        cv::Mat inner;
        cv::erode(t.mask, inner, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
        cv::Mat occupied = (scene.heightmap.height > config.zone_max_height_m) & ~p.mask;
        cv::Mat free_space = inner & ~occupied;
        cv::Mat distance;
        cv::distanceTransform(free_space, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
        const cv::Point2d center = g.WorldToPixelCenter(t.object.pose.x_m, t.object.pose.y_m);
        const double need_px = radius_m / pixel + 1.0;
        cv::Mat score(grid, CV_32FC1);
        for (int r = 0; r < grid.height; ++r) {
          for (int c = 0; c < grid.width; ++c) {
            const double d = distance.at<float>(r, c);
            const double off = std::hypot(c - center.x, r - center.y);
            score.at<float>(r, c) = d <= 0 ? 0.0f : static_cast<float>(std::min(d, need_px) * 100.0 - off);
          }
        }
        cv::Point best = ArgMax(score);
        // Prefer the spots where the object's whole footprint (its own mask as it lies now, 1 px clearance)
        // fits in the free zone: the disc of the distance test above is too small for a long letter turned
        // diagonally and too big for a compact one, so letters ended a few millimetres over the border.
        const cv::Point2d centroid_px = g.WorldToPixelCenter(p.centroid_xy_m.x(), p.centroid_xy_m.y());
        cv::Mat fits = FootprintFits(free_space, p.mask, centroid_px);
        if (grasp != nullptr) {
          // Both open fingers, where they come down beside the object at the release, clear of every
          // neighbour above their tips (they may reach past the zone's border: it is flat).
          cv::Mat fingers(grid, CV_8UC1, cv::Scalar(0));
          FillPolygons(
              gripper->FingerFootprints(grasp->center_m, grasp->yaw_rad, gripper->geometry().clearance_m), g,
              fingers);
          const cv::Mat finger_free = ~ObstacleMask(neighbours, ObjectHeight(p) - tip_depth_m, g);
          const cv::Mat both = fits & FootprintFits(finger_free, fingers, centroid_px);
          if (cv::countNonZero(both) > 0) fits = both;
        }
        // A block goes to the centre (the stack's base). Letters and pieces share the zone: each goes to the
        // free quadrant centre nearest it, so the first one does not take the middle and leave only a ring
        // too narrow for the next.
        std::vector<cv::Point2d> anchors = {center};
        if (IsPiece(p.object.category)) {
          anchors.clear();
          const double q = 0.25 * std::min(t.object.size_x_m, t.object.size_y_m);
          for (const Eigen::Vector2d& corner : {Eigen::Vector2d(q, q), Eigen::Vector2d(-q, q),
                                                Eigen::Vector2d(q, -q), Eigen::Vector2d(-q, -q)}) {
            const Eigen::Vector2d w = Eigen::Vector2d(t.object.pose.x_m, t.object.pose.y_m) +
                                      Rotate(t.object.pose.yaw_rad, corner);
            anchors.push_back(g.WorldToPixelCenter(w.x(), w.y()));
          }
        }
        if (cv::countNonZero(fits) > 0) {
          double best_off = std::numeric_limits<double>::infinity();
          for (int r = 0; r < grid.height; ++r) {
            const uint8_t* f = fits.ptr<uint8_t>(r);
            for (int c = 0; c < grid.width; ++c) {
              if (!f[c]) continue;
              double off = std::numeric_limits<double>::infinity();
              for (const cv::Point2d& a : anchors) off = std::min(off, std::hypot(c - a.x, r - a.y));
              if (off < best_off) best_off = off, best = cv::Point(c, r);
            }
          }
          place_xy = g.PixelCenterToWorld(best.y, best.x, 0.0).head<2>();
        } else if (distance.at<float>(best) > 0) {
          place_xy = g.PixelCenterToWorld(best.y, best.x, 0.0).head<2>();
        }
        if (p.symmetry_period_rad > 0 && p.symmetry_period_rad <= M_PI / 2 + 1e-6) {
          place_yaw = e.pick.yaw_rad + geometry::WrapAngle(t.object.pose.yaw_rad - p.object.pose.yaw_rad,
                                                           p.symmetry_period_rad);
        }
        place_xy += suction - p.centroid_xy_m;  // The suction point sits off the centroid by this much.
        break;
      }
      case ObjectCategory::kBowl:
        // A lid rests on the bowl's rim, centred on the bowl (not on the free spot nearest the pick).
        if (p.object.label == "lid") {
          // Both are octagons: the lid turns its flats onto the bowl's (modulo an eighth turn), so its
          // colliding bands end over the walls' full thickness. Kept at its own yaw, a lid across the bowl's
          // corners rests on 3.5 mm of wall, and a few millimetres off centre tipped it into the bowl
          // (issue 16, seed 1006).
          const double turn =
              geometry::WrapAngle(OctagonFlatsYaw(t.mask) - OctagonFlatsYaw(p.mask), M_PI / 4);
          place_yaw = e.pick.yaw_rad + turn;
          place_xy =
              Eigen::Vector2d(t.object.pose.x_m, t.object.pose.y_m) + Rotate(turn, suction - p.centroid_xy_m);
          support_override = t.object.top_height_m;
          break;
        }
        place_xy += suction - p.centroid_xy_m;
        break;
      case ObjectCategory::kKit:
        place_xy += suction - p.centroid_xy_m;
        break;
      case ObjectCategory::kKitHole: {
        const double period = p.symmetry_period_rad;
        const double delta = geometry::WrapAngle(t.object.pose.yaw_rad - p.object.pose.yaw_rad,
                                                 period > 0 ? period : 2 * M_PI);
        place_yaw = e.pick.yaw_rad + delta;
        place_xy = Eigen::Vector2d(t.object.pose.x_m, t.object.pose.y_m) +
                   Rotate(delta, suction - Eigen::Vector2d(p.object.pose.x_m, p.object.pose.y_m));
        break;
      }
      default: {
        // Stack on a block (or a piece): centre on its visible top, yaw aligned when both are square.
        place_xy = t.centroid_xy_m + (suction - p.centroid_xy_m);
        if (t.object.category == ObjectCategory::kBlock && p.object.category == ObjectCategory::kBlock) {
          place_yaw = e.pick.yaw_rad + geometry::WrapAngle(t.object.pose.yaw_rad - e.pick.yaw_rad, M_PI / 2);
        }
      }
    }
    const cv::Point2d place_px = g.WorldToPixelCenter(place_xy.x(), place_xy.y());
    const cv::Point place_cell(std::clamp(static_cast<int>(std::lround(place_px.x)), 0, grid.width - 1),
                               std::clamp(static_cast<int>(std::lround(place_px.y)), 0, grid.height - 1));
    const int support_radius = std::max(1, static_cast<int>(std::lround(0.4 * radius_m / pixel)));
    const double support = support_override >= 0.0
                               ? support_override
                               : SupportHeight(scene.heightmap, p.mask, place_cell, support_radius);
    // Tool tip at release: the support surface plus the held object's own height (grounder.h).
    e.place.position_m = Eigen::Vector3d(place_xy.x(), place_xy.y(), g.bounds().z_min_m + support + ObjectHeight(p));
    e.place.yaw_rad = place_yaw;
    e.place_px = place_px;
    return e;
  };

  // The gripper's grasp: the planner's candidates, best first, until both open fingers clear the neighbours
  // at the release too (else the one that clears them most there).
  std::vector<GripperGrasp> grasps;
  const GripperGrasp* grasp = nullptr;
  if (gripper_grasp) {
    grasps = gripper->Candidates(MaskPoints(pick->mask, g), pixel, pick->object.top_height_m - tip_depth_m,
                                 neighbours);
    constexpr int kMaxTried = 8;
    std::vector<const GripperGrasp*> distinct;
    for (const GripperGrasp& candidate : grasps) {
      bool seen = false;
      for (const GripperGrasp* d : distinct) {
        const double turn = std::abs(geometry::WrapAngle(candidate.yaw_rad - d->yaw_rad, M_PI));
        seen = seen || (turn < 10.0 * M_PI / 180 && (candidate.center_m - d->center_m).norm() < 0.005);
      }
      if (!seen) distinct.push_back(&candidate);
      if (static_cast<int>(distinct.size()) == kMaxTried) break;
    }
    double best_clearance = -std::numeric_limits<double>::infinity();
    for (const GripperGrasp* candidate : distinct) {
      const Estimate trial = estimate(*pick, pick_point.pixel, *target, candidate);
      const double tip_m = trial.place.position_m.z() - g.bounds().z_min_m - tip_depth_m;
      const double clearance =
          gripper->FingerClearance(trial.place.position_m.head<2>(), trial.place.yaw_rad, tip_m, neighbours);
      if (clearance > best_clearance) best_clearance = clearance, grasp = candidate;
      if (clearance >= gripper->geometry().clearance_m) break;
    }
  }
  Estimate first = estimate(*pick, pick_point.pixel, *target, grasp);
  result.place_mask = mask_for(*target);
  Estimate final_estimate = first;
  double refine_factor = 1.0;

  if (request.refine) {
    RETURN_IF_ERROR(CheckDeadline(request.deadline, "refinement"));
    // Crop around both estimates, re-segment each named object inside its crop only, and ground again on the
    // masked view. Objects of the same colour that touch are separated here; a changed estimate means the
    // first view was ambiguous, which lowers the confidence.
    auto refine_mask = [&](const ParsedObject& o, cv::Point2d center) -> cv::Mat {
      const int half = std::max(static_cast<int>(std::lround(0.5 * config.refine_crop_size_m / pixel)),
                                static_cast<int>(0.65 * std::max(o.box.width, o.box.height)));
      const cv::Point c(static_cast<int>(std::lround(center.x)), static_cast<int>(std::lround(center.y)));
      const cv::Rect crop = SquareAround(c, half, grid);
      cv::Mat view(grid, CV_8UC1, cv::Scalar(0));
      view(crop).setTo(255);
      return o.mask & view;
    };
    const cv::Mat pick_refined = refine_mask(*pick, cv::Point2d(first.pick_px.x, first.pick_px.y));
    const cv::Mat target_refined = refine_mask(*target, first.place_px);
    const InteriorPoint refined_pick = MostInteriorPoint(pick_refined & result.pick_mask);
    if (refined_pick.pixel.x >= 0 && cv::countNonZero(target_refined) > 0) {
      ParsedObject refined_target = *target;
      refined_target.mask = target_refined;
      const cv::Moments m = cv::moments(target_refined, true);
      refined_target.centroid_xy_m = g.PixelCenterToWorld(m.m01 / m.m00, m.m10 / m.m00, 0.0).head<2>();
      final_estimate = estimate(*pick, refined_pick.pixel, refined_target, grasp);
      result.refined = true;
      const double moved = (final_estimate.place.position_m - first.place.position_m).head<2>().norm() +
                           (final_estimate.pick.position_m - first.pick.position_m).head<2>().norm();
      refine_factor = moved > 0.01 ? 0.8 : 1.0;
    }
  }

  result.pick = final_estimate.pick;
  result.place = final_estimate.place;
  result.object_height_m = ObjectHeight(*pick);
  result.object_size_x_m = pick->object.size_x_m;
  result.object_size_y_m = pick->object.size_y_m;
  if (grasp != nullptr) {
    result.object_size_x_m = grasp->width_m;
    result.object_size_y_m = std::max(grasp->across_m, grasp->width_m);
  }
  result.pick_object_id = pick->object.id;
  result.place_object_id = target->object.id;
  double ambiguity = 1.0;
  if (picks.size() > 1 && request.mask_mode == MaskMode::kNone) ambiguity = 0.7;
  result.confidence = std::clamp(pick->score * target->score * refine_factor * ambiguity, 0.0, 1.0);

  if (request.want_affordance_maps) {
    cv::Mat pick_map;
    cv::Mat padded;
    cv::copyMakeBorder(pick_region, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    cv::distanceTransform(padded, pick_map, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    pick_map = pick_map(cv::Rect(1, 1, grid.width, grid.height)).clone();
    double max_value = 0;
    cv::minMaxLoc(pick_map, nullptr, &max_value);
    if (max_value > 0) pick_map /= max_value;
    cv::Mat place_map = GaussianBump(grid, final_estimate.place_px, std::max(1.0, 0.01 / pixel));
    place_map.setTo(0.0f, result.place_mask == 0);
    result.pick_affordance = MaxPoolDownsample(pick_map, request.affordance_downsample);
    result.place_affordance = MaxPoolDownsample(place_map, request.affordance_downsample);
  }
  return result;
}

}  // namespace exs2d::grounding
