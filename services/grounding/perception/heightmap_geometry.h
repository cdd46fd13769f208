// The pixel grid of an orthographic top-down heightmap over a workspace, with Ravens' conventions
// (reference/ravens-cliport-tasks.md §1.1): rows run along world +y, columns along world +x, pixel (0, 0)
// sits at (x_min, y_min); points are binned with floor, and `xyz_to_pix` rounds.
//
// Two pixel→world mappings exist on purpose:
//   - RavensPixelToWorld (x = x_min + col * pixel, the pixel's lower corner) is Ravens' `pix_to_xyz`; the
//     CLIPort decoders use it, because the models were trained with labels made by WorldToPixel (round).
//   - PixelCenterToWorld (x = x_min + (col + 0.5) * pixel) is the centre of the floor bin; the classical
//     backend measures image content with it, avoiding Ravens' half-pixel (1.6 mm) bias.
//
// Units: meters. Thread-safety: immutable after Create; safe to share.
#ifndef EXS2D_SERVICES_GROUNDING_PERCEPTION_HEIGHTMAP_GEOMETRY_H_
#define EXS2D_SERVICES_GROUNDING_PERCEPTION_HEIGHTMAP_GEOMETRY_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "absl/status/statusor.h"
#include "services/grounding/perception/observation.h"

namespace exs2d::grounding {

// Ravens' pixel size in meters.
inline constexpr double kRavensPixelSizeM = 0.003125;

class HeightmapGeometry {
 public:
  // INVALID_ARGUMENT for bad bounds, a pixel size that is not finite and positive, or a grid that would
  // be empty or larger than 4096 px on a side.
  static absl::StatusOr<HeightmapGeometry> Create(const WorkspaceBounds& bounds,
                                                  double pixel_size_m = kRavensPixelSizeM);

  const WorkspaceBounds& bounds() const { return bounds_; }
  double pixel_size_m() const { return pixel_size_m_; }
  int rows() const { return rows_; }  // Along y: round((y_max - y_min) / pixel).
  int cols() const { return cols_; }  // Along x: round((x_max - x_min) / pixel).
  cv::Size size() const { return cv::Size(cols_, rows_); }

  // Ravens pix_to_xyz; `height_m` is the heightmap value (the result's z = z_min + height).
  Eigen::Vector3d RavensPixelToWorld(double row, double col, double height_m) const;
  // Centre of the floor bin (row, col); fractional pixels are allowed (e.g. mask centroids).
  Eigen::Vector3d PixelCenterToWorld(double row, double col, double height_m) const;
  // Ravens xyz_to_pix (round); may fall outside the grid, check with Contains.
  cv::Point WorldToPixel(double x_m, double y_m) const;
  // The floor bin a world point falls into (the heightmap's own binning).
  cv::Point WorldToBin(double x_m, double y_m) const;
  // Continuous inverse of PixelCenterToWorld: (col, row) with bin centres at integers.
  cv::Point2d WorldToPixelCenter(double x_m, double y_m) const;
  bool Contains(cv::Point pixel) const {
    return pixel.x >= 0 && pixel.y >= 0 && pixel.x < cols_ && pixel.y < rows_;
  }

 private:
  HeightmapGeometry(const WorkspaceBounds& bounds, double pixel_size_m, int rows, int cols)
      : bounds_(bounds), pixel_size_m_(pixel_size_m), rows_(rows), cols_(cols) {}

  WorkspaceBounds bounds_;
  double pixel_size_m_;
  int rows_;
  int cols_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_PERCEPTION_HEIGHTMAP_GEOMETRY_H_
