#include "services/grounding/backends/classical/scene_parser.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <tuple>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/geometry/angles.h"
#include "common/status/status_macros.h"
#include "services/grounding/object_query.h"
#include "services/grounding/perception/container_opening.h"
#include "services/grounding/perception/masks.h"

namespace exs2d::grounding {
namespace {

using domain::ObjectCategory;

constexpr int kLutBits = 5;
constexpr int kLutSize = 1 << kLutBits;

int LutIndex(const cv::Vec3b& rgb) {
  return ((rgb[0] >> (8 - kLutBits)) << (2 * kLutBits)) | ((rgb[1] >> (8 - kLutBits)) << kLutBits) |
         (rgb[2] >> (8 - kLutBits));
}

// Heights at the mask pixels, sorted.
std::vector<float> MaskHeights(const cv::Mat& height, const cv::Mat& mask) {
  std::vector<float> values;
  for (int r = 0; r < mask.rows; ++r) {
    const uint8_t* m = mask.ptr<uint8_t>(r);
    const float* h = height.ptr<float>(r);
    for (int c = 0; c < mask.cols; ++c) {
      if (m[c]) values.push_back(h[c]);
    }
  }
  std::sort(values.begin(), values.end());
  return values;
}

float Percentile(const std::vector<float>& sorted, double q) {
  if (sorted.empty()) return 0.0f;
  const size_t i = std::min(sorted.size() - 1, static_cast<size_t>(q * (sorted.size() - 1) + 0.5));
  return sorted[i];
}

cv::RotatedRect MaskRect(const cv::Mat& mask) {
  std::vector<cv::Point> points;
  cv::findNonZero(mask, points);
  if (points.empty()) return {};
  return cv::minAreaRect(points);
}

// Rotated rect's yaw in the world (angle of its first side, heightmap x = world x, y = world y) and the
// lengths along that yaw (size_x) and across (size_y).
void RectYawAndSize(const cv::RotatedRect& rect, double pixel, double* yaw, double* size_x, double* size_y) {
  *yaw = rect.angle * M_PI / 180.0;
  *size_x = rect.size.width * pixel;
  *size_y = rect.size.height * pixel;
}

cv::Mat FilledRect(cv::Size size, const cv::RotatedRect& rect) {
  cv::Mat out(size, CV_8UC1, cv::Scalar(0));
  cv::Point2f corners[4];
  rect.points(corners);
  std::vector<cv::Point> poly;
  for (const cv::Point2f& p : corners) poly.emplace_back(cvRound(p.x), cvRound(p.y));
  cv::fillConvexPoly(out, poly, cv::Scalar(255));
  return out;
}

cv::Mat ConvexFill(const cv::Mat& mask) {
  std::vector<cv::Point> points, hull;
  cv::findNonZero(mask, points);
  cv::Mat out(mask.size(), CV_8UC1, cv::Scalar(0));
  if (points.size() < 3) return out;
  cv::convexHull(points, hull);
  cv::fillConvexPoly(out, hull, cv::Scalar(255));
  return out;
}

int CategoryOrder(ObjectCategory c) { return static_cast<int>(c); }

// A zone marking is a thin square outline: its pixels lie along the border of their rotated rectangle, in a
// band a few pixels wide, and they go most of the way round (blocks on the border hide some). Sparse
// same-colour pixels grouped by the dilation (shaded side faces of a toppled block, a bowl's floor around
// the block in it) are not.
bool LooksLikeFrame(const cv::Mat& frame, const cv::RotatedRect& rect) {
  const double long_px = std::max(rect.size.width, rect.size.height);
  const double short_px = std::min(rect.size.width, rect.size.height);
  if (short_px <= 8 || long_px > 1.4 * short_px) return false;
  constexpr float kBandPx = 4.0f;
  const cv::RotatedRect inner(rect.center, cv::Size2f(rect.size.width - 2 * kBandPx, rect.size.height - 2 * kBandPx),
                              rect.angle);
  const cv::Mat band = FilledRect(frame.size(), rect) & ~FilledRect(frame.size(), inner);
  const double count = cv::countNonZero(frame);
  const double on_band = cv::countNonZero(frame & band);
  const double band_px = std::max(1, cv::countNonZero(band));
  const double perimeter_px = 2.0 * (rect.size.width + rect.size.height);
  return on_band >= 0.85 * count && on_band >= 0.3 * band_px && count / perimeter_px <= kBandPx;
}

// Splits a region that is several touching markings: erodes until it falls apart into `min_area_px`-sized
// cores, then grows the cores back inside the region (nearest core wins). One part when it never splits.
std::vector<cv::Mat> SplitTouching(const cv::Mat& region, double min_area_px) {
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3));
  cv::Mat eroded = region.clone();
  for (int step = 0; step < 4; ++step) {
    cv::erode(eroded, eroded, kernel);
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(eroded, labels, stats, centroids, 8, CV_32S);
    std::vector<int> cores;
    for (int i = 1; i < n; ++i) {
      if (stats.at<int>(i, cv::CC_STAT_AREA) >= 0.25 * min_area_px) cores.push_back(i);
    }
    if (cores.size() < 2) continue;
    std::vector<cv::Mat> parts;
    for (int i : cores) parts.push_back(labels == i);
    cv::Mat assigned(region.size(), CV_8UC1, cv::Scalar(0));
    for (const cv::Mat& p : parts) assigned |= p;
    for (int grow = 0; grow < 2 * (step + 1) + 2; ++grow) {
      std::vector<cv::Mat> grown;
      for (const cv::Mat& p : parts) {
        cv::Mat g;
        cv::dilate(p, g, kernel);
        grown.push_back(g & region & ~assigned);
      }
      // A pixel two cores reach in the same step stays with the first; the rest are disjoint by construction.
      for (size_t k = 0; k < parts.size(); ++k) {
        const cv::Mat fresh = grown[k] & ~assigned;
        parts[k] |= fresh;
        assigned |= fresh;
      }
    }
    std::vector<cv::Mat> kept;
    for (const cv::Mat& p : parts) {
      if (cv::countNonZero(p) >= min_area_px) kept.push_back(p);
    }
    if (kept.size() >= 2) return kept;
  }
  return {region};
}

}  // namespace

absl::StatusOr<std::unique_ptr<SceneParser>> SceneParser::Create(const ClassicalConfig& config) {
  if (!(config.pixel_size_m > 0.0) || !std::isfinite(config.pixel_size_m)) {
    return absl::InvalidArgumentError("classical config pixel_size_m must be finite and positive");
  }
  ASSIGN_OR_RETURN(ColorPalette palette, ColorPalette::Create(config.palette, config.lightness_weight));
  if (!(config.max_color_distance > 0.0)) {
    return absl::InvalidArgumentError("classical config max_color_distance must be positive");
  }
  std::vector<cv::Vec3f> background;
  for (const NamedColor& c : config.background) background.push_back(RgbToLab(c.rgb));
  ASSIGN_OR_RETURN(std::unique_ptr<ShapeMatcher> matcher, ShapeMatcher::Create(config.shapes, config.pixel_size_m, config.kit_hole_inflate_m));
  std::vector<int16_t> lut(kLutSize * kLutSize * kLutSize);
  for (int r = 0; r < kLutSize; ++r) {
    for (int g = 0; g < kLutSize; ++g) {
      for (int b = 0; b < kLutSize; ++b) {
        const int step = 256 / kLutSize;
        const cv::Vec3b rgb(r * step + step / 2, g * step + step / 2, b * step + step / 2);
        const cv::Vec3f lab = RgbToLab(rgb);
        const ColorPalette::Match match = palette.Nearest(lab);
        int16_t cls = match.distance <= config.max_color_distance ? static_cast<int16_t>(match.index) : kNoMatch;
        for (const cv::Vec3f& bg : background) {
          const double dl = config.lightness_weight * (lab[0] - bg[0]);
          const double d = std::sqrt(dl * dl + (lab[1] - bg[1]) * (lab[1] - bg[1]) + (lab[2] - bg[2]) * (lab[2] - bg[2]));
          if (d < match.distance) {
            cls = kBackground;
            break;
          }
        }
        lut[LutIndex(rgb)] = cls;
      }
    }
  }
  return std::unique_ptr<SceneParser>(
      new SceneParser(config, std::move(palette), std::move(background), std::move(matcher), std::move(lut)));
}

std::vector<std::string> SceneParser::ColorNames() const {
  std::vector<std::string> names;
  for (const NamedColor& c : palette_.colors()) names.push_back(c.name);
  return names;
}

cv::Mat SceneParser::ClassifyColors(const Heightmap& heightmap) const {
  cv::Mat out(heightmap.color.size(), CV_16SC1);
  for (int r = 0; r < out.rows; ++r) {
    const cv::Vec3b* rgb = heightmap.color.ptr<cv::Vec3b>(r);
    const uint8_t* valid = heightmap.valid.ptr<uint8_t>(r);
    int16_t* o = out.ptr<int16_t>(r);
    for (int c = 0; c < out.cols; ++c) o[c] = valid[c] ? lut_[LutIndex(rgb[c])] : kUnseen;
  }
  return out;
}

absl::StatusOr<ParsedScene> SceneParser::Parse(const Observation& observation,
                                               const HeightmapGeometry& geometry) const {
  ASSIGN_OR_RETURN(Heightmap heightmap, ComputeHeightmap(observation, geometry, config_.heightmap));
  return ParseHeightmap(std::move(heightmap));
}

ParsedScene SceneParser::ParseHeightmap(Heightmap heightmap) const {
  ParsedScene scene{std::move(heightmap), cv::Mat(), {}};
  scene.color_class = ClassifyColors(scene.heightmap);
  cv::Mat used(scene.color_class.size(), CV_8UC1, cv::Scalar(0));
  FindKits(scene, used);
  const bool kit_present = std::any_of(scene.objects.begin(), scene.objects.end(), [](const ParsedObject& o) {
    return o.object.category == ObjectCategory::kKit;
  });
  FindZones(scene, used);
  if (!kit_present)
    FindStands(scene, used);  // A kit's rectangle pieces stand 2.5 cm, near a pedestal's shape.
  FindSolids(scene, used, kit_present);
  for (ParsedObject& o : scene.objects) FinishObject(scene, o);
  AssignIds(scene.objects);
  return scene;
}

void SceneParser::FindKits(ParsedScene& scene, cv::Mat& used) const {
  const int brown = palette_.IndexOf("brown");
  if (brown < 0) return;
  const HeightmapGeometry& geometry = scene.heightmap.geometry;
  const double pixel = geometry.pixel_size_m();
  const cv::Mat& height = scene.heightmap.height;
  cv::Mat flat_brown = (scene.color_class == brown) & (height < config_.kit_max_height_m);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(flat_brown, labels, stats, centroids, 8, CV_32S);
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) * pixel * pixel < config_.kit_min_area_m2) continue;
    const cv::Mat plate = labels == i;
    const cv::Mat footprint = ConvexFill(plate);
    const cv::RotatedRect rect = MaskRect(plate);
    ParsedObject kit;
    kit.object.category = ObjectCategory::kKit;
    kit.object.color = "brown";
    kit.color_index = brown;
    kit.mask = footprint;
    double yaw, sx, sy;
    RectYawAndSize(rect, pixel, &yaw, &sx, &sy);
    if (sy > sx) std::swap(sx, sy), yaw += M_PI / 2;  // Kit x along its long side.
    const Eigen::Vector3d c = geometry.PixelCenterToWorld(rect.center.y, rect.center.x, 0.0);
    kit.object.pose = {c.x(), c.y(), geometry::WrapAngle(yaw, M_PI)};
    kit.object.size_x_m = sx;
    kit.object.size_y_m = sy;
    kit.object.top_height_m = kit.object.size_z_m = Percentile(MaskHeights(height, plate), 0.5);
    kit.symmetry_period_rad = M_PI;
    used |= plate;

    // Hole markings: dark, non-palette, flat regions on the plate.
    cv::Mat inner;
    cv::erode(footprint, inner, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
    const cv::Mat dark = ((scene.color_class == kBackground) | (scene.color_class == kNoMatch)) &
                         (height < kit.object.top_height_m + 0.004) & inner;
    cv::Mat hole_labels, hole_stats, hole_centroids;
    const int holes = cv::connectedComponentsWithStats(dark, hole_labels, hole_stats, hole_centroids, 8, CV_32S);
    const double min_area_px = config_.min_object_area_m2 / (pixel * pixel);
    const double largest_hole_px = matcher_->MaxArea(ShapeKind::kKitHole);
    // A piece on the plate sits in or across a hole and hides most of its marking: only a crescent or a few
    // corners stay dark, or nothing. The marking fragments touching one piece, together with that piece's
    // pixels, are the hole when that union fits a hole template better than the fragments alone (a retried
    // subtask needs the hole its piece now half covers). Only the dark pixels are used up: the piece is still
    // found as a piece.
    std::vector<bool> claimed(holes, false);
    const cv::Mat raised = (scene.color_class >= 0) & (height >= kit.object.top_height_m + 0.004) & footprint;
    cv::Mat piece_labels;
    const int pieces = cv::connectedComponents(raised, piece_labels, 8, CV_32S);
    const cv::Mat grow = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
    for (int r = 1; r < pieces; ++r) {
      const cv::Mat piece = piece_labels == r;
      if (cv::countNonZero(piece) < min_area_px) continue;
      cv::Mat halo;
      cv::dilate(piece, halo, grow);
      std::vector<int> touching;
      for (int h = 1; h < holes; ++h) {
        if (claimed[h] || hole_stats.at<int>(h, cv::CC_STAT_AREA) < 3) continue;
        const cv::Rect hb(hole_stats.at<int>(h, cv::CC_STAT_LEFT), hole_stats.at<int>(h, cv::CC_STAT_TOP),
                          hole_stats.at<int>(h, cv::CC_STAT_WIDTH), hole_stats.at<int>(h, cv::CC_STAT_HEIGHT));
        if (cv::countNonZero(halo(hb) & (hole_labels(hb) == h)) > 0) touching.push_back(h);
      }
      // With no fragment at all the piece sits squarely in its hole; the hole is still there, and location
      // words ("the middle stairs hole") count it.
      cv::Mat fragments(dark.size(), CV_8UC1, cv::Scalar(0));
      for (int h : touching) fragments |= hole_labels == h;
      const cv::Mat together = fragments | piece;
      const double fragments_score =
          cv::countNonZero(fragments) >= min_area_px
              ? matcher_->Match(fragments, ShapeKind::kKitHole, Eigen::Vector2d::Zero()).score
              : 0.0;
      // Pieces go into holes of their own shape: the union is read as that hole (matched against any hole
      // it reads as a blob, e.g. a U turned in its hole plus the uncovered corners looks like a ring).
      const ShapeMatch piece_shape = matcher_->Match(piece, ShapeKind::kKitShape, Eigen::Vector2d::Zero());
      if (piece_shape.score < config_.min_shape_score) continue;
      const cv::Moments tm = cv::moments(together, true);
      const Eigen::Vector2d together_xy = geometry.PixelCenterToWorld(tm.m01 / tm.m00, tm.m10 / tm.m00, 0.0).head<2>();
      const ShapeMatch hole_shape = matcher_->Match(together, ShapeKind::kKitHole, together_xy, piece_shape.label);
      const double together_score = hole_shape.score;
      if (together_score < config_.min_shape_score || together_score <= fragments_score) continue;
      for (int h : touching) claimed[h] = true;
      ParsedObject hole;
      hole.object.category = ObjectCategory::kKitHole;
      hole.mask = together;
      hole.object.label = hole_shape.label;
      hole.object.pose = {hole_shape.origin_xy_m.x(), hole_shape.origin_xy_m.y(), hole_shape.yaw_rad};
      hole.symmetry_period_rad = hole_shape.symmetry_period_rad;
      const cv::Rect hole_box = MaskBoundingBox(together);
      hole.object.size_x_m = hole_box.width * pixel;
      hole.object.size_y_m = hole_box.height * pixel;
      hole.object.top_height_m = kit.object.top_height_m;
      hole.object.size_z_m = 0.0;
      hole.score = 0.8 * together_score;  // Partly inferred from the piece that covers it.
      used |= fragments;
      scene.objects.push_back(std::move(hole));
    }
    for (int h = 1; h < holes; ++h) {
      const int area = hole_stats.at<int>(h, cv::CC_STAT_AREA);
      if (claimed[h] || area < min_area_px) continue;
      const cv::Mat marking = hole_labels == h;
      // Markings of neighbouring holes can touch: a region too big for one hole, or one no hole template
      // fits, is split where it is thinnest.
      std::vector<cv::Mat> parts = {marking};
      if (area > 1.25 * largest_hole_px ||
          matcher_->Match(marking, ShapeKind::kKitHole, Eigen::Vector2d::Zero()).score < config_.min_shape_score) {
        parts = SplitTouching(marking, std::max(min_area_px, 0.3 * largest_hole_px));
      }
      for (cv::Mat& part : parts) {
        ParsedObject hole;
        hole.object.category = ObjectCategory::kKitHole;
        hole.mask = std::move(part);  // Not hole-filled: a ring's marking is an outline.
        hole.object.top_height_m = Percentile(MaskHeights(height, hole.mask), 0.5);
        hole.object.size_z_m = std::max(0.0, hole.object.top_height_m - kit.object.top_height_m);
        used |= hole.mask;
        scene.objects.push_back(std::move(hole));
      }
    }
    scene.objects.push_back(std::move(kit));
  }
}

void SceneParser::FindZones(ParsedScene& scene, cv::Mat& used) const {
  const HeightmapGeometry& geometry = scene.heightmap.geometry;
  const double pixel = geometry.pixel_size_m();
  // The shaded side faces of a standing object are low cells at its rim, in a darker shade of its colour that
  // can read as another palette colour (a yellow letter's as brown). They are never part of a flat marking:
  // grouped with a zone's outline of that colour they bent its rectangle, and the zone was lost (issue 20,
  // symmetric-letters train seeds 335 and 1168). Cells within 2 px of anything taller than a marking are left
  // out; a zone's outline loses at most that much where an object stands on it.
  cv::Mat near_standing;
  cv::dilate(scene.heightmap.height >= config_.zone_max_height_m, near_standing,
             cv::getStructuringElement(cv::MORPH_RECT, cv::Size(5, 5)));
  const cv::Mat thin = (scene.heightmap.height < config_.zone_max_height_m) & (used == 0) & ~near_standing;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(9, 9));
  for (int color = 0; color < palette_.size(); ++color) {
    const cv::Mat pixels = (scene.color_class == color) & thin;
    if (cv::countNonZero(pixels) * pixel * pixel < config_.min_object_area_m2) continue;
    cv::Mat grouped;
    cv::dilate(pixels, grouped, kernel);
    cv::Mat labels;
    const int n = cv::connectedComponents(grouped, labels, 8, CV_32S);
    for (int i = 1; i < n; ++i) {
      const cv::Mat frame = pixels & (labels == i);
      const int count = cv::countNonZero(frame);
      if (count * pixel * pixel < config_.min_object_area_m2) continue;
      const cv::RotatedRect rect = MaskRect(frame);
      double yaw, sx, sy;
      RectYawAndSize(rect, pixel, &yaw, &sx, &sy);
      const double rect_area_px = static_cast<double>(rect.size.width) * rect.size.height;
      if (std::min(sx, sy) < config_.zone_min_size_m || count > 0.6 * rect_area_px) continue;
      if (!LooksLikeFrame(frame, rect)) continue;
      ParsedObject zone;
      zone.object.category = ObjectCategory::kZone;
      zone.object.color = palette_.colors()[color].name;
      zone.color_index = color;
      zone.mask = FilledRect(frame.size(), rect);
      const Eigen::Vector3d c = geometry.PixelCenterToWorld(rect.center.y, rect.center.x, 0.0);
      zone.object.pose = {c.x(), c.y(), geometry::WrapAngle(yaw, M_PI / 2)};
      zone.object.size_x_m = sx;
      zone.object.size_y_m = sy;
      zone.object.top_height_m = zone.object.size_z_m = Percentile(MaskHeights(scene.heightmap.height, frame), 0.5);
      zone.symmetry_period_rad = M_PI / 2;
      used |= frame;
      scene.objects.push_back(std::move(zone));
    }
  }
}

void SceneParser::FindStands(ParsedScene& scene, cv::Mat& used) const {
  const HeightmapGeometry& geometry = scene.heightmap.geometry;
  const double pixel = geometry.pixel_size_m();
  const cv::Mat& height = scene.heightmap.height;
  const double block = config_.block_size_m;
  const cv::Mat solid = (height >= config_.zone_max_height_m) & (used == 0);
  // A pedestal: a flat-topped bar, block-wide and about twice as long (a block is square, a roll is square
  // and 2.8 cm tall, a letter 2 cm), its top at 3 to 6 cm.
  struct Pedestal {
    cv::Mat mask;
    Eigen::Vector2d center;
    Eigen::Vector2d along;  // Unit vector along its length.
    double length = 0.0;
    double width = 0.0;
    double top = 0.0;
  };
  const double kMaxTurn = 15.0 * M_PI / 180.0;
  for (int color = 0; color < palette_.size(); ++color) {
    const cv::Mat pixels = (scene.color_class == color) & solid;
    if (cv::countNonZero(pixels) * pixel * pixel < 2 * config_.min_object_area_m2) continue;
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(pixels, labels, stats, centroids, 8, CV_32S);
    std::vector<Pedestal> pedestals;
    for (int i = 1; i < n; ++i) {
      if (stats.at<int>(i, cv::CC_STAT_AREA) * pixel * pixel < config_.min_object_area_m2) continue;
      const cv::Mat region = labels == i;
      const cv::Mat filled = FillHoles(region);
      const cv::RotatedRect rect = MaskRect(filled);
      double yaw, sx, sy;
      RectYawAndSize(rect, pixel, &yaw, &sx, &sy);
      if (sy > sx) std::swap(sx, sy), yaw += M_PI / 2;
      const double fill = cv::countNonZero(filled) / std::max(1.0, static_cast<double>(rect.size.area()));
      const std::vector<float> heights = MaskHeights(height, region);
      const double top = Percentile(heights, 0.5);
      const double flat_fraction =
          static_cast<double>(std::count_if(heights.begin(), heights.end(),
                                            [top](float h) { return std::abs(h - top) <= 0.005; })) /
          std::max<size_t>(1, heights.size());
      if (sy < 0.75 * block || sy > 1.75 * block || sx < 1.75 * block || sx > 3.0 * block || fill < 0.85 ||
          flat_fraction < 0.8 || top < 0.75 * block || top > 1.5 * block) {
        continue;
      }
      const cv::Moments m = cv::moments(filled, true);
      Pedestal pedestal;
      pedestal.mask = filled;
      pedestal.center = geometry.PixelCenterToWorld(m.m01 / m.m00, m.m10 / m.m00, 0.0).head<2>();
      pedestal.along = Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
      pedestal.length = sx;
      pedestal.width = sy;
      pedestal.top = top;
      pedestals.push_back(std::move(pedestal));
    }
    // Pairs side by side: parallel, the line between them across both, at a stand's span.
    std::vector<bool> paired(pedestals.size(), false);
    for (size_t i = 0; i < pedestals.size(); ++i) {
      for (size_t j = i + 1; j < pedestals.size() && !paired[i]; ++j) {
        if (paired[j]) continue;
        const Pedestal& a = pedestals[i];
        const Pedestal& b = pedestals[j];
        const Eigen::Vector2d d = b.center - a.center;
        const double span = d.norm();
        if (span < config_.stand_min_span_m || span > config_.stand_max_span_m) continue;
        const Eigen::Vector2d u = d / span;
        if (std::abs(a.along.dot(u)) > std::sin(kMaxTurn) || std::abs(b.along.dot(u)) > std::sin(kMaxTurn) ||
            std::abs(a.along.dot(b.along)) < std::cos(kMaxTurn)) {
          continue;
        }
        paired[i] = paired[j] = true;
        ParsedObject stand;
        stand.object.category = ObjectCategory::kZone;
        stand.object.label = "stand";
        stand.object.color = palette_.colors()[color].name;
        stand.color_index = color;
        stand.mask = a.mask | b.mask;
        const Eigen::Vector2d middle = 0.5 * (a.center + b.center);
        stand.object.pose = {middle.x(), middle.y(), geometry::WrapAngle(std::atan2(u.y(), u.x()), M_PI)};
        stand.object.size_x_m = span + 0.5 * (a.width + b.width);
        stand.object.size_y_m = 0.5 * (a.length + b.length);
        stand.object.top_height_m = stand.object.size_z_m = 0.5 * (a.top + b.top);
        stand.symmetry_period_rad = M_PI;
        used |= stand.mask;
        scene.objects.push_back(std::move(stand));
      }
    }
  }
}

std::optional<ParsedObject> SceneParser::TrayOf(const ParsedScene& scene, const cv::Mat& region,
                                                const cv::Mat& filled, int color) const {
  const HeightmapGeometry& geometry = scene.heightmap.geometry;
  const double pixel = geometry.pixel_size_m();
  const cv::Mat& height = scene.heightmap.height;
  const double block = config_.block_size_m;
  const cv::RotatedRect rect = MaskRect(filled);
  double yaw, sx, sy;
  RectYawAndSize(rect, pixel, &yaw, &sx, &sy);
  if (sy > sx) std::swap(sx, sy), yaw += M_PI / 2;  // Tray x along its length.
  if (sx < config_.tray_min_length_m || sx > config_.tray_max_length_m || sy < 0.75 * block ||
      sy > 3.0 * block)
    return std::nullopt;
  if (cv::countNonZero(filled) < 0.8 * rect.size.area()) return std::nullopt;
  // The handles: what rises well above the plate, at both ends of the length. The plate is most of the
  // region, so its level is a low percentile of the region's heights, on the table or raised on a stand.
  const double plate_level = Percentile(MaskHeights(height, region), 0.25);
  const cv::Mat tall = region & (height > plate_level + config_.tray_min_handle_rise_m);
  const cv::Mat plate = region & ~tall;
  if (cv::countNonZero(plate) < 0.4 * cv::countNonZero(region)) return std::nullopt;
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(tall, labels, stats, centroids, 8, CV_32S);
  std::vector<int> parts;
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) * pixel * pixel >= config_.min_object_area_m2) parts.push_back(i);
  }
  if (parts.size() < 2) return std::nullopt;
  std::sort(parts.begin(), parts.end(), [&](int a, int b) {
    return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA);
  });
  parts.resize(2);
  const Eigen::Vector2d along(std::cos(yaw), std::sin(yaw));
  std::vector<Eigen::Vector2d> ends;
  ParsedObject tray;
  for (int part : parts) {
    const double row = centroids.at<double>(part, 1);
    const double col = centroids.at<double>(part, 0);
    ends.push_back(geometry.PixelCenterToWorld(row, col, 0.0).head<2>());
    ParsedObject::Handle handle;
    handle.pixel = cv::Point(static_cast<int>(std::lround(col)), static_cast<int>(std::lround(row)));
    handle.top_height_m = Percentile(MaskHeights(height, labels == part), 0.5);
    tray.handles.push_back(handle);
  }
  if (std::abs(along.dot(ends[1] - ends[0])) < 0.5 * sx) return std::nullopt;
  tray.object.category = ObjectCategory::kKitPiece;
  tray.object.label = "tray";
  tray.object.color = palette_.colors()[color].name;
  tray.color_index = color;
  tray.mask = filled;
  const Eigen::Vector3d c = geometry.PixelCenterToWorld(rect.center.y, rect.center.x, 0.0);
  tray.object.pose = {c.x(), c.y(), geometry::WrapAngle(yaw, M_PI)};
  tray.object.size_x_m = sx;
  tray.object.size_y_m = sy;
  tray.object.top_height_m = std::max(tray.handles[0].top_height_m, tray.handles[1].top_height_m);
  tray.symmetry_period_rad = M_PI;
  return tray;
}

std::optional<ParsedObject> SceneParser::ClothOf(const ParsedScene& scene, const cv::Mat& region,
                                                 const cv::Mat& filled, const std::vector<float>& heights,
                                                 int color) const {
  const double pixel = scene.heightmap.geometry.pixel_size_m();
  const cv::RotatedRect rect = MaskRect(filled);
  double yaw, sx, sy;
  RectYawAndSize(rect, pixel, &yaw, &sx, &sy);
  const double long_side = std::max(sx, sy);
  if (long_side < config_.cloth_min_length_m || std::min(sx, sy) < 0.45 * long_side ||
      Percentile(heights, 0.9) > config_.cloth_max_height_m ||
      cv::countNonZero(region) < 0.7 * rect.size.area()) {
    return std::nullopt;
  }
  ParsedObject cloth;
  cloth.object.category = ObjectCategory::kKitPiece;
  cloth.object.label = "cloth";
  cloth.object.color = palette_.colors()[color].name;
  cloth.color_index = color;
  cloth.mask = filled;
  const Eigen::Vector3d c = scene.heightmap.geometry.PixelCenterToWorld(rect.center.y, rect.center.x, 0.0);
  cloth.object.pose = {c.x(), c.y(), geometry::WrapAngle(yaw, M_PI / 2)};
  cloth.object.size_x_m = sx;
  cloth.object.size_y_m = sy;
  cloth.object.top_height_m = Percentile(heights, 0.5);
  cloth.symmetry_period_rad = M_PI / 2;
  return cloth;
}

void SceneParser::FindSolids(ParsedScene& scene, cv::Mat& used, bool kit_present) const {
  const HeightmapGeometry& geometry = scene.heightmap.geometry;
  const double pixel = geometry.pixel_size_m();
  const cv::Mat& height = scene.heightmap.height;
  const double block = config_.block_size_m;
  const double block_area_px = block * block / (pixel * pixel);
  const cv::Mat solid = (height >= config_.zone_max_height_m) & (used == 0);
  for (int color = 0; color < palette_.size(); ++color) {
    const cv::Mat pixels = (scene.color_class == color) & solid;
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(pixels, labels, stats, centroids, 8, CV_32S);
    for (int i = 1; i < n; ++i) {
      if (stats.at<int>(i, cv::CC_STAT_AREA) * pixel * pixel < config_.min_object_area_m2) continue;
      cv::Mat region = labels == i;
      const cv::Mat filled = FillHoles(region);
      const cv::RotatedRect rect = MaskRect(filled);
      double yaw, sx, sy;
      RectYawAndSize(rect, pixel, &yaw, &sx, &sy);
      const double long_side = std::max(sx, sy), short_side = std::min(sx, sy);
      const std::vector<float> heights = MaskHeights(height, region);
      const double top = Percentile(heights, 0.9);
      const double fill = cv::countNonZero(filled) / std::max(1.0, static_cast<double>(rect.size.area()));

      if (std::optional<ParsedObject> tray = TrayOf(scene, region, filled, color)) {
        used |= region;
        scene.objects.push_back(std::move(*tray));
        continue;
      }
      if (std::optional<ParsedObject> cloth = ClothOf(scene, region, filled, heights, color)) {
        used |= region;
        scene.objects.push_back(std::move(*cloth));
        continue;
      }
      ParsedObject o;
      o.object.color = palette_.colors()[color].name;
      o.color_index = color;
      // A lid (family roll-in-bowl-then-lid): bowl-sized but flat, its whole footprint at its top height,
      // where a bowl shows a ring of wall around a floor 3 cm lower.
      const double flat_fraction =
          static_cast<double>(
              std::count_if(heights.begin(), heights.end(), [top](float h) { return h >= top - 0.005; })) /
          std::max<size_t>(1, heights.size());
      // Solid too: a bowl seen as its wall ring alone (floor in shadow or another colour) is flat but hollow.
      const double solid_fraction =
          cv::countNonZero(region) / std::max(1.0, static_cast<double>(cv::countNonZero(filled)));
      // And at a lid's height: 1 cm on the table, above the rim on a bowl (a bowl drawn as a flat disc, as
      // the synthetic test renderer does, stands at the rim's height).
      const bool lid_height = top < 0.02 || top > config_.bowl_wall_height_m + 0.005;
      if (short_side >= config_.bowl_min_size_m && flat_fraction >= 0.8 && solid_fraction >= 0.9 &&
          lid_height) {
        o.object.category = ObjectCategory::kKitPiece;
        o.object.label = "lid";
        o.mask = filled;
        o.object.pose.yaw_rad = geometry::WrapAngle(yaw, M_PI / 2);
        o.object.size_x_m = sx;
        o.object.size_y_m = sy;
        o.object.top_height_m = Percentile(heights, 0.5);
        o.object.size_z_m = 0.01;
        o.symmetry_period_rad = M_PI / 2;
        used |= region;
        scene.objects.push_back(std::move(o));
        continue;
      }
      if (short_side >= config_.bowl_min_size_m) {
        // A block of the bowl's own colour inside it rises above the rim.
        const cv::Mat high = LargestComponent(region & (height > config_.bowl_wall_height_m + 0.004));
        const int high_area = cv::countNonZero(high);
        if (high_area >= 0.4 * block_area_px) {
          ParsedObject nested;
          nested.object.category = ObjectCategory::kBlock;
          nested.object.color = o.object.color;
          nested.color_index = color;
          nested.mask = high;
          nested.symmetry_period_rad = M_PI / 2;
          double nyaw, nx, ny;
          RectYawAndSize(MaskRect(high), pixel, &nyaw, &nx, &ny);
          nested.object.pose.yaw_rad = geometry::WrapAngle(nyaw, M_PI / 2);
          nested.object.size_x_m = nested.object.size_y_m = nested.object.size_z_m = block;
          nested.object.top_height_m = Percentile(MaskHeights(height, high), 0.5);
          // A roll (family roll-in-bowl-then-lid) stands 2.8 cm, where a block in a bowl tops out at 4.3 cm.
          if (!kit_present && nested.object.top_height_m < 0.75 * block + 0.005) {
            nested.object.label = "roll";
            nested.object.size_z_m = nested.object.top_height_m;
            nested.symmetry_period_rad = M_PI / 4;
          }
          nested.score = 0.8;
          scene.objects.push_back(std::move(nested));
        }
        o.object.category = ObjectCategory::kBowl;
        o.mask = filled;
        o.object.pose.yaw_rad = 0.0;
        o.object.size_x_m = sx;
        o.object.size_y_m = sy;
        o.object.top_height_m = high_area >= 0.4 * block_area_px ? config_.bowl_wall_height_m : top;
        o.object.size_z_m = o.object.top_height_m;
        o.symmetry_period_rad = 0.0;
        // Its outline at its flats and its hollow (lower than the rim), so the planners see a floor and
        // walls, not a solid box (perception/container_opening.h).
        if (std::optional<ContainerMeasurement> measured =
                MeasureContainer(filled, height, geometry, o.object.top_height_m, 0.0)) {
          o.object.pose.yaw_rad = measured->yaw_rad;
          o.object.size_x_m = measured->size_x_m;
          o.object.size_y_m = measured->size_y_m;
          o.object.opening = measured->opening;
        }
      } else if (!kit_present && long_side <= 1.35 * block && short_side >= 0.7 * block && fill >= 0.7 &&
                 top >= 0.024 && top < 0.034) {
        // A roll (family roll-in-bowl-then-lid): block-wide but its top at 2.8 cm (3.1 cm on a bowl's floor),
        // where a block's is at 4 cm and a letter's at 2 cm. Not with a kit in view: a kit square on the 5 mm
        // plate tops out at 2.5 cm.
        o.object.category = ObjectCategory::kBlock;
        o.object.label = "roll";
        o.mask = filled;
        o.object.pose.yaw_rad = geometry::WrapAngle(yaw, M_PI / 4);
        o.object.size_x_m = o.object.size_y_m = block;
        o.object.size_z_m = Percentile(heights, 0.5);
        o.object.top_height_m = Percentile(heights, 0.5);
        o.symmetry_period_rad = M_PI / 4;
      } else if (long_side <= 1.35 * block && short_side >= 0.7 * block && fill >= 0.8 &&
                 top >= 0.75 * block) {
        o.object.category = ObjectCategory::kBlock;
        o.mask = filled;
        o.object.pose.yaw_rad = geometry::WrapAngle(yaw, M_PI / 2);
        o.object.size_x_m = o.object.size_y_m = o.object.size_z_m = block;
        o.object.top_height_m = Percentile(heights, 0.5);
        o.symmetry_period_rad = M_PI / 2;
      } else if (long_side <= 0.11 && top <= 0.07) {
        o.mask = region;
        const cv::Moments m = cv::moments(region, true);
        const Eigen::Vector3d c = geometry.PixelCenterToWorld(m.m01 / m.m00, m.m10 / m.m00, 0.0);
        const ShapeKind first = kit_present ? ShapeKind::kKitShape : ShapeKind::kLetter;
        const ShapeKind second = kit_present ? ShapeKind::kLetter : ShapeKind::kKitShape;
        ShapeMatch match = matcher_->Match(region, first, c.head<2>());
        ShapeKind kind = first;
        if (match.score < config_.min_shape_score) {
          const ShapeMatch other = matcher_->Match(region, second, c.head<2>());
          if (other.score > match.score) match = other, kind = second;
        }
        o.object.category = kind == ShapeKind::kKitShape ? ObjectCategory::kKitPiece : ObjectCategory::kLetter;
        o.object.top_height_m = Percentile(heights, 0.5);
        if (match.score >= config_.min_shape_score) {
          o.object.label = match.label;
          o.object.pose = {match.origin_xy_m.x(), match.origin_xy_m.y(), match.yaw_rad};
          o.symmetry_period_rad = match.symmetry_period_rad;
          o.score = match.score;
        } else {
          o.object.pose.yaw_rad = geometry::WrapAngle(yaw, M_PI);
          o.score = std::max(0.1, match.score);
        }
        o.object.size_x_m = sx;
        o.object.size_y_m = sy;
      } else {
        o.object.category = ObjectCategory::kUnknown;
        o.mask = filled;
        o.object.pose.yaw_rad = geometry::WrapAngle(yaw, M_PI);
        o.object.size_x_m = sx;
        o.object.size_y_m = sy;
        o.object.top_height_m = top;
        o.score = 0.3;
      }
      used |= region;
      scene.objects.push_back(std::move(o));
    }
  }
}

void SceneParser::FinishObject(const ParsedScene& scene, ParsedObject& o) const {
  const HeightmapGeometry& geometry = scene.heightmap.geometry;
  const double pixel = geometry.pixel_size_m();
  o.box = MaskBoundingBox(o.mask);
  const cv::Moments m = cv::moments(o.mask, true);
  if (m.m00 > 0) {
    const Eigen::Vector3d c = geometry.PixelCenterToWorld(m.m01 / m.m00, m.m10 / m.m00, 0.0);
    o.centroid_xy_m = c.head<2>();
  }
  const ObjectCategory cat = o.object.category;
  if (cat == ObjectCategory::kKitHole && o.object.label.empty()) {
    const ShapeMatch match = matcher_->Match(o.mask, ShapeKind::kKitHole, o.centroid_xy_m);
    if (match.score >= config_.min_shape_score) {
      o.object.label = match.label;
      o.object.pose = {match.origin_xy_m.x(), match.origin_xy_m.y(), match.yaw_rad};
      o.symmetry_period_rad = match.symmetry_period_rad;
      o.score = match.score;
    } else {
      o.object.pose = {o.centroid_xy_m.x(), o.centroid_xy_m.y(), 0.0};
      o.score = std::max(0.1, match.score);
    }
    const cv::Rect b = o.box;
    o.object.size_x_m = b.width * pixel;
    o.object.size_y_m = b.height * pixel;
  }
  if (cat == ObjectCategory::kBlock || cat == ObjectCategory::kBowl || cat == ObjectCategory::kUnknown ||
      ((cat == ObjectCategory::kLetter || cat == ObjectCategory::kKitPiece) &&
       (o.object.label.empty() || o.object.label == "lid"))) {
    o.object.pose.x_m = o.centroid_xy_m.x();
    o.object.pose.y_m = o.centroid_xy_m.y();
  }
  if (cat == ObjectCategory::kLetter || cat == ObjectCategory::kKitPiece || cat == ObjectCategory::kUnknown) {
    // Own height = top minus the surface around the footprint.
    cv::Mat ring;
    cv::dilate(o.mask, ring, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(7, 7)));
    ring &= ~o.mask;
    ring &= scene.heightmap.valid;
    const double support = Percentile(MaskHeights(scene.heightmap.height, ring), 0.5);
    o.object.size_z_m = std::max(0.0, o.object.top_height_m - support);
  }
}

void SceneParser::AssignIds(std::vector<ParsedObject>& objects) const {
  std::sort(objects.begin(), objects.end(), [](const ParsedObject& a, const ParsedObject& b) {
    return std::make_tuple(CategoryOrder(a.object.category), a.object.color, a.object.label, a.object.pose.y_m,
                           a.object.pose.x_m) <
           std::make_tuple(CategoryOrder(b.object.category), b.object.color, b.object.label, b.object.pose.y_m,
                           b.object.pose.x_m);
  });
  std::map<std::string, int> counters;
  for (ParsedObject& o : objects) {
    std::string prefix(domain::CategoryName(o.object.category));
    if (!o.object.color.empty()) absl::StrAppend(&prefix, "_", o.object.color);
    if (!o.object.label.empty()) absl::StrAppend(&prefix, "_", o.object.label);
    o.object.id = absl::StrCat(prefix, "_", counters[prefix]++);
  }
}

std::string SceneParser::ContainerOf(const ParsedObject& object, const std::vector<ParsedObject>& objects) const {
  const ObjectCategory cat = object.object.category;
  if (cat != ObjectCategory::kBlock && cat != ObjectCategory::kLetter && cat != ObjectCategory::kKitPiece) return "";
  const Eigen::Vector2d p = object.centroid_xy_m;
  std::string best;
  for (const ParsedObject& c : objects) {
    if (&c == &object) continue;
    const Eigen::Vector2d d = p - Eigen::Vector2d(c.object.pose.x_m, c.object.pose.y_m);
    switch (c.object.category) {
      case ObjectCategory::kBowl:
        if (d.norm() < 0.4 * std::min(c.object.size_x_m, c.object.size_y_m)) return c.object.id;
        break;
      case ObjectCategory::kKitHole:
        if ((p - c.centroid_xy_m).norm() < 0.015) return c.object.id;
        break;
      case ObjectCategory::kZone: {
        const double cy = std::cos(c.object.pose.yaw_rad), sy = std::sin(c.object.pose.yaw_rad);
        const double lx = cy * d.x() + sy * d.y(), ly = -sy * d.x() + cy * d.y();
        if (std::abs(lx) <= c.object.size_x_m / 2 && std::abs(ly) <= c.object.size_y_m / 2) best = c.object.id;
        break;
      }
      default:
        break;
    }
  }
  return best;
}

std::string SceneParser::Describe(const std::vector<ParsedObject>& objects) const {
  if (objects.empty()) return "The workspace is empty.";
  std::vector<std::string> parts;
  for (const ParsedObject& o : objects) {
    std::string name;
    if (!o.object.color.empty()) absl::StrAppend(&name, o.object.color, " ");
    switch (o.object.category) {
      case ObjectCategory::kLetter:
        absl::StrAppend(&name, "letter ", o.object.label.empty() ? "(unrecognised)" : o.object.label);
        break;
      case ObjectCategory::kKitHole:
        absl::StrAppend(&name, o.object.label.empty() ? "kit" : o.object.label, " hole");
        break;
      case ObjectCategory::kKitPiece:
        if (o.object.label == "tray") {
          absl::StrAppend(&name, "tray");
        } else {
          absl::StrAppend(&name, o.object.label.empty() ? "kit" : o.object.label, " piece");
        }
        break;
      case ObjectCategory::kZone:
        absl::StrAppend(&name, o.object.label.empty() ? "zone" : o.object.label);
        break;
      default:
        absl::StrAppend(&name, domain::CategoryName(o.object.category));
    }
    std::string sentence = absl::StrFormat("a %s (%s) at x=%.3f y=%.3f m", name, o.object.id, o.object.pose.x_m,
                                           o.object.pose.y_m);
    if (o.object.category != ObjectCategory::kBowl) {
      absl::StrAppendFormat(&sentence, ", yaw %.0f deg", o.object.pose.yaw_rad * 180.0 / M_PI);
    }
    const std::string container = ContainerOf(o, objects);
    if (!container.empty()) absl::StrAppend(&sentence, ", inside ", container);
    if (o.object.category == ObjectCategory::kBlock && container.empty() &&
        o.object.top_height_m > config_.block_size_m * 1.5) {
      absl::StrAppendFormat(&sentence, ", on top of a stack (top at %.2f m)", o.object.top_height_m);
    }
    parts.push_back(std::move(sentence));
  }
  return absl::StrCat("The workspace contains ", objects.size(), " objects: ", absl::StrJoin(parts, "; "), ".");
}

}  // namespace exs2d::grounding
