#include "services/grounding/backends/classical/shape_matcher.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "absl/strings/str_cat.h"
#include "common/geometry/angles.h"
#include "services/grounding/backends/classical/shape_region.h"
#include "services/grounding/object_query.h"
#include "services/grounding/perception/masks.h"

namespace exs2d::grounding {
namespace {

constexpr double kTwoPi = 2 * M_PI;

Eigen::Vector2d Rotate(double yaw, const Eigen::Vector2d& v) {
  return {std::cos(yaw) * v.x() - std::sin(yaw) * v.y(), std::sin(yaw) * v.x() + std::cos(yaw) * v.y()};
}

Eigen::Vector2d ShapeCentroid(const ShapeDefinition& shape) {
  // Numerical, so overlapping strokes are not counted twice.
  const ShapeRegion region(shape);
  double sx = 0, sy = 0, n = 0;
  for (double x = -0.1; x <= 0.1; x += 0.0005) {
    for (double y = -0.1; y <= 0.1; y += 0.0005) {
      if (region.Contains(x, y)) sx += x, sy += y, n += 1;
    }
  }
  return n > 0 ? Eigen::Vector2d(sx / n, sy / n) : Eigen::Vector2d::Zero();
}

}  // namespace

cv::Mat ShapeMatcher::RenderShape(const ShapeDefinition& shape, const Eigen::Vector2d& centroid, double yaw_rad,
                                  double pixel_size_m, cv::Point2d center_px) {
  cv::Mat out(kPatch, kPatch, CV_8UC1, cv::Scalar(0));
  const ShapeRegion region(shape);
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  // 2x2 samples per pixel, on when half of them are: observed masks run slightly fat (a heightmap cell is
  // the object's as soon as one of its points lands there), so half coverage matches them best.
  static constexpr double kOffsets[2] = {-0.25, 0.25};
  for (int r = 0; r < kPatch; ++r) {
    for (int col = 0; col < kPatch; ++col) {
      // Stops as soon as the pixel's fate is known (2 hits, or too few samples left to reach 2).
      int hits = 0;
      int tested = 0;
      for (int sample = 0; sample < 4 && hits < 2 && hits + (4 - tested) >= 2; ++sample, ++tested) {
        const double oy = kOffsets[sample / 2];
        const double ox = kOffsets[sample % 2];
        const double dx = (col + ox - center_px.x) * pixel_size_m;
        const double dy = (r + oy - center_px.y) * pixel_size_m;
        const double lx = c * dx + s * dy + centroid.x();
        const double ly = -s * dx + c * dy + centroid.y();
        if (region.Contains(lx, ly)) ++hits;
      }
      if (hits >= 2) out.at<uint8_t>(r, col) = 255;
    }
  }
  return out;
}

cv::Mat ShapeMatcher::Render(int shape_index, const Eigen::Vector2d& centroid, double yaw_rad,
                             cv::Point2d center_px) const {
  return RenderShape(shapes_[shape_index], centroid, yaw_rad, pixel_size_m_, center_px);
}

absl::StatusOr<std::unique_ptr<ShapeMatcher>> ShapeMatcher::Create(std::vector<ShapeDefinition> shapes,
                                                                   double pixel_size_m, double hole_inflate_m) {
  if (shapes.empty()) return absl::InvalidArgumentError("shape matcher needs at least one shape");
  if (!(hole_inflate_m >= 0.0 && hole_inflate_m < 0.02)) {
    return absl::InvalidArgumentError("shape matcher hole_inflate_m must be in [0, 0.02)");
  }
  const size_t given = shapes.size();
  for (size_t i = 0; i < given; ++i) {
    if (shapes[i].kind != ShapeKind::kKitShape) continue;
    ShapeDefinition hole = shapes[i];
    hole.kind = ShapeKind::kKitHole;
    for (Stroke& stroke : hole.strokes) {
      stroke.size_x_m += 2 * hole_inflate_m;
      stroke.size_y_m += 2 * hole_inflate_m;
    }
    shapes.push_back(std::move(hole));
  }
  if (!(pixel_size_m > 0.0) || !std::isfinite(pixel_size_m)) {
    return absl::InvalidArgumentError("shape matcher pixel size must be finite and positive");
  }
  std::vector<Entry> entries;
  const cv::Point2d center(kPatch / 2, kPatch / 2);
  for (const ShapeDefinition& shape : shapes) {
    if (shape.strokes.empty()) {
      return absl::InvalidArgumentError(absl::StrCat("shape \"", shape.label, "\" has no strokes"));
    }
    Entry e;
    e.centroid = ShapeCentroid(shape);
    for (int k = 0; k < kRotations; ++k) {
      e.rotations.push_back(RenderShape(shape, e.centroid, kTwoPi * k / kRotations, pixel_size_m, center));
    }
    e.area_px = cv::countNonZero(e.rotations[0]);
    // Smallest rotation step (a divisor of 36) that maps the footprint onto itself.
    e.period_rad = kTwoPi;
    for (int step : {4, 9, 12, 18}) {
      if (MaskIou(e.rotations[0], e.rotations[step]) > 0.9 &&
          MaskIou(e.rotations[0], e.rotations[(2 * step) % kRotations]) > 0.9) {
        e.period_rad = kTwoPi * step / kRotations;
        break;
      }
    }
    entries.push_back(std::move(e));
  }
  return std::unique_ptr<ShapeMatcher>(new ShapeMatcher(std::move(shapes), std::move(entries), pixel_size_m));
}

std::vector<std::string> ShapeMatcher::Labels() const {
  std::vector<std::string> out;
  for (const ShapeDefinition& s : shapes_) {
    if (std::find(out.begin(), out.end(), s.label) == out.end()) out.push_back(s.label);
  }
  return out;
}

double ShapeMatcher::MaxArea(ShapeKind kind) const {
  double area = 0.0;
  for (size_t i = 0; i < shapes_.size(); ++i) {
    if (shapes_[i].kind == kind) area = std::max(area, entries_[i].area_px);
  }
  return area;
}

ShapeMatch ShapeMatcher::Match(const cv::Mat& mask, ShapeKind kind, const Eigen::Vector2d& centroid_xy_m,
                               const std::string& only_label) const {
  ShapeMatch best;
  const cv::Moments m = cv::moments(mask, true);
  if (m.m00 <= 0) return best;
  const double cx = m.m10 / m.m00, cy = m.m01 / m.m00;
  const int ox = static_cast<int>(std::lround(cx)) - kPatch / 2;
  const int oy = static_cast<int>(std::lround(cy)) - kPatch / 2;
  cv::Mat patch(kPatch, kPatch, CV_8UC1, cv::Scalar(0));
  const cv::Rect window(ox, oy, kPatch, kPatch);
  const cv::Rect inside = window & cv::Rect(0, 0, mask.cols, mask.rows);
  if (inside.area() > 0) mask(inside).copyTo(patch(cv::Rect(inside.x - ox, inside.y - oy, inside.width, inside.height)));
  const double area = m.m00;
  const cv::Point2d center(cx - ox, cy - oy);

  // Coarse pass: the best 10-degree bin of every shape of this kind with a comparable area.
  struct Candidate {
    int shape = -1;
    int bin = 0;
    double score = 0.0;
  };
  std::vector<Candidate> coarse;
  for (size_t i = 0; i < shapes_.size(); ++i) {
    if (shapes_[i].kind != kind || (!only_label.empty() && shapes_[i].label != only_label)) continue;
    const Entry& e = entries_[i];
    if (area < 0.55 * e.area_px || area > 1.8 * e.area_px) continue;
    Candidate c{static_cast<int>(i), 0, 0.0};
    for (int k = 0; k < kRotations; ++k) {
      const int inter = cv::countNonZero(patch & e.rotations[k]);
      const int uni = cv::countNonZero(patch | e.rotations[k]);
      const double iou = uni > 0 ? static_cast<double>(inter) / uni : 0.0;
      if (iou > c.score) c.score = iou, c.bin = k;
    }
    coarse.push_back(c);
  }
  if (coarse.empty()) return best;
  std::sort(coarse.begin(), coarse.end(), [](const Candidate& a, const Candidate& b) { return a.score > b.score; });
  // Fine pass on every close contender, not just the coarse winner: near-rotations of each other (C vs O
  // with a small gap, plus vs X, N vs Z) are told apart only at the exact yaw, where a 5-degree error
  // costs more IoU than the shapes differ by.
  double best_score = 0.0;
  double best_yaw = 0.0;
  for (size_t j = 0; j < coarse.size() && j < 4; ++j) {
    if (coarse[j].score < coarse.front().score - 0.12) break;
    const Entry& e = entries_[coarse[j].shape];
    const double coarse_yaw = kTwoPi * coarse[j].bin / kRotations;
    for (double delta_deg : {-6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0}) {
      const double yaw = coarse_yaw + delta_deg * M_PI / 180.0;
      const double iou = MaskIou(patch, Render(coarse[j].shape, e.centroid, yaw, center));
      if (iou > best_score + 1e-9) best_score = iou, best_yaw = yaw, best.shape_index = coarse[j].shape;
    }
  }
  const Entry& e = entries_[best.shape_index];
  best.label = shapes_[best.shape_index].label;
  best.score = best_score;
  best.symmetry_period_rad = e.period_rad;
  best.yaw_rad = geometry::WrapAngle(best_yaw, e.period_rad);
  best.centroid_in_shape_m = e.centroid;
  best.origin_xy_m = centroid_xy_m - Rotate(best.yaw_rad, e.centroid);
  return best;
}

}  // namespace exs2d::grounding
