// Test and benchmark helpers for the sim backend: the default cell (numbers of deploy/cells/sim_default.yaml
// with the repository's Pro 630 URDF), blocks, and top-down pick/place trajectories computed with the
// project's IK (common/robot).
//
// Files are found through $EXS2D_SOURCE_DIR (set by ctest) or the current directory (the repo root).
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_TEST_SIM_TEST_UTIL_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_TEST_SIM_TEST_UTIL_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/arm_gateway/backends/sim/sim_types.h"

namespace exs2d::arm_gateway::sim::testing {

std::string SourcePath(const std::string& relative);

// The default dual-arm cell loaded from deploy/cells/sim_default.yaml (arms "left" at y = +0.25 and "right"
// at y = -0.25), with both arms' home overridden to the upright pose.
absl::StatusOr<SimWorldConfig> DefaultCellConfig();

// A cube of `size_m` standing on z = bottom_z_m (object frame at its centre).
SimObjectSpec MakeBlock(const std::string& id, double x_m, double y_m, double bottom_z_m, double size_m = 0.04,
                        double mass_kg = 0.03);

// Upright home pose [0, -90, 0, -90, 0, 0] deg.
std::vector<double> UprightJoints();
// Tool-down ready pose [0, -90, 90, -90, -90, 0] deg (the Pro 600 demo's HOME).
std::vector<double> ReadyJoints();

// Joints putting `arm`'s tool tip at `tip_world` pointing straight down, tool x at yaw_rad; seeded with
// `seed` (joint order of the URDF).
absl::StatusOr<std::vector<double>> TopDownIk(const SimWorldConfig& config, const std::string& arm,
                                              const Eigen::Vector3d& tip_world, double yaw_rad,
                                              const std::vector<double>& seed);

// A Ravens-style pick-and-place for one arm starting at `start`: up to the transit height above the pick
// point, straight down to it, suction on, straight up, across at the transit height, straight down to the
// place point, suction off, straight up (and, with return_to_start, up to the transit height and back to
// `start`). The tool yaw is pick_yaw at the pick and place_yaw at the place. Each vertical column is one
// IK branch, solved bottom-up in 2 cm steps with no joint moving more than 0.25 rad per step (no wrist flip
// through the objects); the column climbs to transit_height_m where the branch allows, at least to half
// the approach height. Segment times are the nominal ones stretched to keep every joint under 80% of its
// speed limit. Times in seconds from 0. NOT_FOUND (naming the arm and the point) when IK fails.
struct PickPlacePlan {
  ArmTrajectory trajectory;
  std::vector<SuctionEvent> suction;
  double release_time_s = 0.0;
};
struct PickPlaceOptions {
  double pick_yaw_rad = 0.0;
  double place_yaw_rad = 0.0;
  double approach_height_m = 0.12;        // above the pick/place point, for the straight-ish descent
  double transit_height_m = 0.25;         // tip height (above the table) while moving between them
  double segment_s = 0.8;
  bool return_to_start = false;
};
absl::StatusOr<PickPlacePlan> MakePickPlace(const SimWorldConfig& config, const std::string& arm,
                                            const std::vector<double>& start, const Eigen::Vector3d& pick_tip,
                                            const Eigen::Vector3d& place_tip, const PickPlaceOptions& options = {});

}  // namespace exs2d::arm_gateway::sim::testing

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_TEST_SIM_TEST_UTIL_H_
