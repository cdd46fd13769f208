// Rejection sampler of non-overlapping object placements on the table (Ravens' get_random_pose, without
// rendering): each object is represented by the oriented rectangle bounding its geometry in the table plane,
// poses are drawn uniformly (xy in the workspace, yaw in [0, 2*pi)) from the seeded stream and kept when the
// rectangle lies inside the workspace and clear of every rectangle already placed.
//
// Frames: world, meters, radians. Thread-safety: not thread-safe (mutable set of placed rectangles).
#ifndef EXS2D_SIM_TASKS_FOOTPRINT_SAMPLER_H_
#define EXS2D_SIM_TASKS_FOOTPRINT_SAMPLER_H_

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

#include "common/domain/scene.h"
#include "sim/tasks/episode.h"
#include "sim/tasks/seeded_random.h"

namespace exs2d::sim::tasks {

// Axis-aligned bounds of an object's geometry in its own frame.
struct Footprint {
  Eigen::Vector2d center_offset_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_extents_m = Eigen::Vector2d::Zero();
};

struct OrientedRect {
  Eigen::Vector2d center_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d half_extents_m = Eigen::Vector2d::Zero();
  double yaw_rad = 0.0;
};

// Bounds of every box (visual and colliding) in the object frame.
Footprint FootprintOf(const std::vector<GeometryBox>& boxes);
// The footprint placed at an object pose.
OrientedRect PlaceFootprint(const Footprint& footprint, const domain::Se2Pose& pose);
std::array<Eigen::Vector2d, 4> RectCorners(const OrientedRect& rect);
// True when the rectangles come closer than gap_m (separating-axis test on the rectangles grown by gap/2).
bool RectsOverlap(const OrientedRect& a, const OrientedRect& b, double gap_m);
// True when every corner lies inside the workspace shrunk by margin_m.
bool RectInside(const OrientedRect& rect, const Workspace& workspace, double margin_m);

class FootprintSampler final {
 public:
  // gap_m: minimum clearance between objects; edge_margin_m: minimum clearance to the workspace border.
  FootprintSampler(const Workspace& workspace, double gap_m, double edge_margin_m);

  // Draws up to max_attempts poses and keeps the first that fits; nullopt when none did (the caller decides
  // whether to retry the scene or reduce counts).
  std::optional<domain::Se2Pose> Place(const Footprint& footprint, SeededRandom& random, int max_attempts);

  const std::vector<OrientedRect>& placed() const { return placed_; }

 private:
  Workspace workspace_;
  double gap_m_;
  double edge_margin_m_;
  std::vector<OrientedRect> placed_;
};

inline constexpr double kObjectGapM = 0.01;        // Clearance between sampled objects.
inline constexpr double kWorkspaceMarginM = 0.01;  // Clearance to the workspace border.

// Places every object that stands on the table (empty support_id), in order, writing its pose (z = 0);
// scene_attempts fresh layouts of per_object_attempts draws each. false when no layout fitted them all.
bool LayoutOnTable(std::vector<TaskObject>& objects, const Workspace& workspace, SeededRandom& random,
                   int scene_attempts, int per_object_attempts);

}  // namespace exs2d::sim::tasks

#endif  // EXS2D_SIM_TASKS_FOOTPRINT_SAMPLER_H_
