// Parallel-gripper grasps chosen from an object's detected footprint (issue 15): where the two fingers close
// on a letter or a kit piece, which is not a box. A grasp is a closing line (the tool x axis) and a tool
// centre on it. The fingers close from the open stroke onto the outermost footprint points inside the pad's
// band along that line, so the object ends centred between them: the tool centre is put at the midpoint of
// those two contacts (a grasp elsewhere would push the object sideways by the difference while closing); a
// line whose contacts move when the pad's band is a pixel wider or narrower (a stroke grazing the pad's
// edge) is refused, because a pixel of mask error would move the object by centimetres there. Each
// candidate line goes through the footprint's centroid or close to it; among the lines whose contacts fit the
// stroke with margin and whose two open fingers, at the full stroke, stay clear of every neighbour taller
// than the finger tips, the best has the least width + 3 x (distance from the tool centre to the centroid):
// narrow, and near the middle (little torque on the pads; a U is held across its two arms, not by its base).
//
// Frames and units: world (cell) frame, xy in the table plane, meters and radians. A grasp's yaw is the
// closing direction's angle about world z, in [0, pi) (a half turn swaps the fingers). Neighbours are the
// oriented boxes a motion planner sees (a described object's footprint rectangle and its top height), so a
// finger the planner would refuse is refused here too.
//
// Thread-safety: immutable after Create; every method is const and safe to call concurrently.
// Status codes: Create returns INVALID_ARGUMENT naming the field of a bad geometry.
#ifndef EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_GRIPPER_GRASP_H_
#define EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_GRIPPER_GRASP_H_

#include <Eigen/Core>
#include <vector>

#include "absl/status/statusor.h"

namespace exs2d::grounding {

// The gripper the grasps are chosen for (the cell file's end_effector block; the sim's finger thickness).
struct GripperGeometry {
  double stroke_m = 0.07;             // Widest opening between the pads, (0, 0.25].
  double finger_width_m = 0.02;       // Pad width across the closing direction, (0, 0.1].
  double finger_thickness_m = 0.008;  // Finger along the closing direction, (0, 0.05].
  double grasp_depth_m = 0.015;       // Tips this far below the object's top (at most half its height), > 0.
  double clearance_m = 0.005;         // Free gap kept around each open finger (the planner's padding), >= 0.
  double contact_margin_m = 0.002;    // The contacts at least this far inside each open pad, >= 0.
};

// A neighbour the fingers must not enter: an oriented footprint rectangle and the height of its top.
struct GraspObstacle {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;
  Eigen::Vector2d size_m = Eigen::Vector2d::Zero();  // Along its own x and y.
  double top_m = 0.0;                                // Above the table.
};

struct GripperGrasp {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();  // Tool centre: midpoint of the two contacts.
  double yaw_rad = 0.0;                                // Closing direction, [0, pi).
  double width_m = 0.0;      // Between the two contacts (what the fingers close across).
  double across_m = 0.0;     // The footprint's extent across the closing direction.
  double offset_m = 0.0;     // From the footprint's centroid to the closing line.
  double clearance_m = 0.0;  // Free gap from either open finger to the nearest relevant neighbour.
};

class GripperGraspPlanner final {
 public:
  static absl::StatusOr<GripperGraspPlanner> Create(const GripperGeometry& geometry);

  const GripperGeometry& geometry() const { return geometry_; }

  // The feasible grasps of a footprint, best first (the cost above): `points` are the world xy of its pixels
  // (cells of `pixel_m`); `tip_height_m` is the finger tips' height at the grasp (an obstacle whose top is
  // lower is passed over). Empty when no line fits the stroke with clear fingers (a footprint wider than the
  // stroke every way, or neighbours on every side).
  std::vector<GripperGrasp> Candidates(const std::vector<Eigen::Vector2d>& points, double pixel_m,
                                       double tip_height_m,
                                       const std::vector<GraspObstacle>& obstacles) const;

  // The free gap between the two open fingers at (center, yaw) and the nearest obstacle taller than
  // `tip_height_m` (infinity when none is near); negative (the overlap) when a finger enters one.
  double FingerClearance(const Eigen::Vector2d& center_m, double yaw_rad, double tip_height_m,
                         const std::vector<GraspObstacle>& obstacles) const;

  // The two open fingers' footprints at (center, yaw), grown by `grow_m`: four corners each, world xy.
  std::vector<std::vector<Eigen::Vector2d>> FingerFootprints(const Eigen::Vector2d& center_m, double yaw_rad,
                                                             double grow_m) const;

 private:
  explicit GripperGraspPlanner(const GripperGeometry& geometry) : geometry_(geometry) {}

  GripperGeometry geometry_;
};

}  // namespace exs2d::grounding

#endif  // EXS2D_SERVICES_GROUNDING_BACKENDS_CLASSICAL_GRIPPER_GRASP_H_
