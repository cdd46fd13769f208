// Measures an open container (a bowl) from the heightmap: its outline as the octagon of its support lines in
// eight directions an eighth turn apart (a rectangle, an octagon and a circle are all described by it), and
// its hollow, the footprint pixels lower than half the rim's height: the inside of a bowl is lower than its
// rim. The result feeds domain::SceneObject's pose yaw, size and `opening`, so the planners model the bowl as
// a floor and walls (common/cell/scene_obstacles.h) instead of one solid box.
//
// What is measured (world frame, meters, radians; heights above the table):
//   - yaw_rad: the directions of the flats, the yaw in [0, pi/4) at which the four widths an eighth turn
//     apart add up least (an octagon's flats, a rectangle's sides);
//   - size_x_m / size_y_m: twice the larger of the two support distances from the centre along yaw and
//     yaw + pi/2, plus half a pixel each side (the pixels are squares around their centres);
//   - opening.corner_cut_m: hx + hy - sqrt(2) d, d the largest support distance along the diagonals, clamped
//     to [0, min(hx, hy)] (0 for a rectangle, 0.29 x the width for an octagon or a circle);
//   - opening.wall_thickness_m: along yaw and across it (and along the diagonals when the corners are cut,
//     by at least the thickness x tan(22.5 deg): scene_obstacles' rule), the largest outer support minus the
//     smallest support of the hollow's pixel centres (no half pixel: thicker walls, never thinner);
//   - opening.floor_height_m: the 90th percentile of the hollow's heights above `bottom_m`, at least 0.
// No opening (nullopt) when the hollow holds under a quarter of the footprint's pixels or the walls would
// not leave one (thickness >= half the shorter side): the planners then keep the solid box. For a round
// outline, the octagon's inner corners lie up to 8 % of the inner radius beyond a circle's inner wall
// (4 mm for a 12 cm bowl, under the coordinator's 5 mm collision padding); exact for octagons and rectangles.
//
// Thread-safety: a pure function. Status codes: none; an empty footprint gives nullopt.
#ifndef EXS2D_SERVICES_GROUNDING_PERCEPTION_CONTAINER_OPENING_H_
#define EXS2D_SERVICES_GROUNDING_PERCEPTION_CONTAINER_OPENING_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>

#include "common/domain/scene.h"
#include "services/grounding/perception/heightmap_geometry.h"

namespace exs2d::grounding {

struct ContainerMeasurement {
  Eigen::Vector2d centre_xy_m = Eigen::Vector2d::Zero();  // Centroid of the footprint's pixels.
  double yaw_rad = 0.0;
  double size_x_m = 0.0;
  double size_y_m = 0.0;
  std::optional<domain::ContainerOpening> opening;
};

// `footprint`: the container's filled mask (CV_8U, the heightmap's size); `height`: the heightmap (CV_32F,
// meters above the table); `rim_height_m`: its top above the table; `bottom_m`: its bottom above the table.
std::optional<ContainerMeasurement> MeasureContainer(const cv::Mat& footprint, const cv::Mat& height,
                                                     const HeightmapGeometry& geometry, double rim_height_m,
                                                     double bottom_m);

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_PERCEPTION_CONTAINER_OPENING_H_
