// 2D strokes: the rectangles letters and kit shapes are built from (MuJoCo collides convex shapes, so a
// concave letter is a union of boxes). A stroke is a rectangle in the shape frame (x right, y up when the
// shape is read upright), extruded into a GeometryBox for the simulator. Also the raster helpers used to
// check the declared mirror / rotational symmetries of the stroke tables and to sample points for the zone
// metric.
//
// Units: meters and radians. Thread-safety: pure functions.
#ifndef EXS2D_SIM_TASKS_STROKE_GEOMETRY_H_
#define EXS2D_SIM_TASKS_STROKE_GEOMETRY_H_

#include <Eigen/Core>
#include <vector>

#include "sim/tasks/episode.h"

namespace exs2d::sim::tasks {

struct Stroke {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double length_m = 0.0;  // Along the stroke's own x axis (rotated by yaw_rad).
  double width_m = 0.0;
  double yaw_rad = 0.0;
};

// A pen stroke from (x0, y0) to (x1, y1) of the given width with square caps (extends width/2 past each
// end, so strokes meeting at a point leave no notch). A zero-length segment is a width x width square.
Stroke Segment(double x0, double y0, double x1, double y1, double width);

// The stroke extruded from z = z_bottom to z_bottom + height, grown by inflate_m on each side in the plane.
GeometryBox StrokeToBox(const Stroke& stroke, double z_bottom_m, double height_m, bool collides,
                        double inflate_m = 0.0);

// Corners of the stroke rectangle, counter-clockwise.
std::vector<Eigen::Vector2d> StrokeCorners(const Stroke& stroke);

// True when the point lies in the union of the strokes.
bool StrokesContain(const std::vector<Stroke>& strokes, const Eigen::Vector2d& point);

// Axis-aligned bounding box of the union: min corner, max corner.
std::pair<Eigen::Vector2d, Eigen::Vector2d> StrokesBounds(const std::vector<Stroke>& strokes);

// Mirror y -> -y about the shape frame's x axis (a top-bottom mirror: a horizontal axis of symmetry).
std::vector<Stroke> MirrorTopBottom(const std::vector<Stroke>& strokes);
// Mirror x -> -x (a left-right mirror: a vertical axis of symmetry).
std::vector<Stroke> MirrorLeftRight(const std::vector<Stroke>& strokes);
// Rotation by angle about the shape origin.
std::vector<Stroke> Rotate(const std::vector<Stroke>& strokes, double angle_rad);

// Intersection over union of the two unions of strokes, rasterised on a grid of cell_m centred on the
// origin; 1 for identical shapes. Used to verify symmetry claims independently of how strokes are split.
double RasterIoU(const std::vector<Stroke>& a, const std::vector<Stroke>& b, double cell_m = 0.0005);

// Centres of the grid cells of spacing_m (aligned with each box) covering every box of an object, at each
// box's mid-height, in the object frame. The zone metric's sample points.
std::vector<Eigen::Vector3d> SampleBoxPoints(const std::vector<GeometryBox>& boxes, double spacing_m);

// The point on the strokes' centre lines nearest to the area centroid of the union: a suction grasp point
// that is on material even when the centroid is not (an O, a U).
Eigen::Vector2d StrokeGraspPoint(const std::vector<Stroke>& strokes);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_STROKE_GEOMETRY_H_
