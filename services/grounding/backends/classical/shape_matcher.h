// Template matching of object masks against the stroke shapes at 36 rotations (10° bins, then refined to
// 2.5°), giving the shape label and its yaw modulo the shape's rotational symmetry. Templates are rendered
// once per pixel size at Create; the symmetry period of each shape is measured from its own templates
// (IoU of the shape with itself rotated by 360°/k).
//
// Frames: masks on the heightmap grid (rows along world +y, columns along +x), so a template at yaw θ is the
// shape turned by θ counter-clockwise about world z. Units: meters, radians.
//
// Thread-safety: immutable after Create; Match is const and safe concurrently.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SHAPE_MATCHER_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SHAPE_MATCHER_H_

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "services/grounding/backends/classical/shape_library.h"

namespace exs2d::grounding {

struct ShapeMatch {
  int shape_index = -1;
  std::string label;
  double score = 0.0;           // IoU of the mask with the template, in [0, 1].
  double yaw_rad = 0.0;         // Wrapped into (-period/2, period/2].
  double symmetry_period_rad = 2 * M_PI;  // 0 when any yaw fits.
  // World xy of the shape's frame origin (the stroke tables' origin), from the mask centroid.
  Eigen::Vector2d origin_xy_m = Eigen::Vector2d::Zero();
  // Offset of the shape's area centroid from its origin, in the shape frame.
  Eigen::Vector2d centroid_in_shape_m = Eigen::Vector2d::Zero();
};

class ShapeMatcher {
 public:
  static constexpr int kRotations = 36;

  // INVALID_ARGUMENT for an empty shape list, a shape without strokes, or a bad pixel size.
  // Every kKitShape also yields a kKitHole entry with its strokes grown by hole_inflate_m on each side (the
  // families draw hole markings 2 mm larger than the piece).
  static absl::StatusOr<std::unique_ptr<ShapeMatcher>> Create(std::vector<ShapeDefinition> shapes,
                                                              double pixel_size_m, double hole_inflate_m = 0.002);

  // Best match of `mask` (grid-sized CV_8U) among shapes of `kind`. `centroid_xy_m` is the world xy of the
  // mask's centroid (the caller's pixel→world). Returns score 0 / index -1 when no shape of that kind has a
  // comparable area.
  // A non-empty `only_label` restricts the search to that shape.
  ShapeMatch Match(const cv::Mat& mask, ShapeKind kind, const Eigen::Vector2d& centroid_xy_m,
                   const std::string& only_label = "") const;

  const std::vector<ShapeDefinition>& shapes() const { return shapes_; }
  double symmetry_period(int shape_index) const { return entries_[shape_index].period_rad; }
  std::vector<std::string> Labels() const;
  // Largest template area (pixels) among shapes of `kind`; 0 when there is none.
  double MaxArea(ShapeKind kind) const;

 private:
  struct Entry {
    Eigen::Vector2d centroid;          // Shape frame.
    double area_px = 0.0;
    double period_rad = 2 * M_PI;
    std::vector<cv::Mat> rotations;    // kRotations templates, kPatch x kPatch.
  };
  static constexpr int kPatch = 44;

  ShapeMatcher(std::vector<ShapeDefinition> shapes, std::vector<Entry> entries, double pixel_size_m)
      : shapes_(std::move(shapes)), entries_(std::move(entries)), pixel_size_m_(pixel_size_m) {}
  cv::Mat Render(int shape_index, const Eigen::Vector2d& centroid, double yaw_rad, cv::Point2d center_px) const;
  static cv::Mat RenderShape(const ShapeDefinition& shape, const Eigen::Vector2d& centroid, double yaw_rad,
                             double pixel_size_m, cv::Point2d center_px);

  std::vector<ShapeDefinition> shapes_;
  std::vector<Entry> entries_;
  double pixel_size_m_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_SHAPE_MATCHER_H_
