// Measures an open container (a bowl) from the heightmap: its outline as the octagon of its support lines in
// eight directions an eighth turn apart (a rectangle, an octagon and a circle are all described by it), and
// its hollow, the footprint pixels lower than half the rim's height: the inside of a bowl is lower than its
// rim. The result feeds domain::SceneObject's pose yaw, size and `opening`, so the planners model the bowl as
// a floor and walls (common/cell/scene_obstacles.h) instead of one solid box.
//
// What is measured (world frame, meters, radians; heights above the table):
//   - yaw_rad: the directions of the flats, the yaw in [0, pi/4) at which the four widths an eighth turn
//     apart add up least (an octagon's flats, a rectangle's sides);
//   - centre_xy_m: the middle of the outline's pixel centres along yaw and across it;
//   - the outline: the octagon of the pixel centres' support lines (half-widths along yaw and across it, the
//     corners cut where the diagonals' supports say so), every side then moved out or in alike until its
//     area is the footprint's pixel area; size_x_m / size_y_m are its widths, opening.corner_cut_m its cut
//     along each axis (0 for a rectangle, 0.29 x the width for an octagon or a circle);
//   - opening.wall_thickness_m: how far that outline's sides move in until its area is the hollow's convex
//     hull's (pixels whose centre lies in it, so what stands in the bowl is not wall);
//   - opening.floor_height_m: the 90th percentile of the hollow's heights above `bottom_m`, at least 0.
// Why areas: the heightmap keeps each bin's highest point, so a side's extreme pixel lies anywhere within a
// pixel of the true side, while an area averages that over the whole outline. The extremes' rule read the
// sim's 6 mm walls as 12-13 mm; the areas read 7.4-8.4 mm, the inside between the walls 0.1-5.7 mm narrower
// than true, never wider (grounding.sim_scenes BowlOpeningsMatchTheSimsBowlGeometryOnMujocoRenders).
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
