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
// The same cell with parallel grippers on both arms (deploy/cells/sim_gripper.yaml), homes upright too.
absl::StatusOr<SimWorldConfig> GripperCellConfig();
// Any cell file (path relative to the repository root), homes overridden to upright.
absl::StatusOr<SimWorldConfig> CellConfigFromFile(const std::string& relative_path);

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

// One arm's part of a two-arm carry: where its cup grips the shared object and where that grip point is
// released, with the tool yaw at each.
struct CarryLeg {
  std::string arm;
  std::vector<double> start;  // the arm's joints now
  Eigen::Vector3d pick_tip = Eigen::Vector3d::Zero();
  Eigen::Vector3d place_tip = Eigen::Vector3d::Zero();
  double pick_yaw_rad = 0.0;
  double place_yaw_rad = 0.0;
  // The grip holds no torque (SimObjectSpec::suction_pivots), so the tool may turn freely: the planner then
  // keeps the tool at a fixed angle to the arm's bearing (tried at 0, +-90 and 180 degrees), which keeps the
  // wrist on one IK branch as J1 swings; pick_yaw_rad / place_yaw_rad are ignored.
  bool free_yaw = false;
};
struct DualCarryPlan {
  std::vector<ArmTrajectory> trajectories;  // one per leg, on the same waypoint times
  std::vector<SuctionEvent> suction;        // both cups on together, both off together
  double grasp_time_s = 0.0;
  double release_time_s = 0.0;
};
// A synchronized two-arm carry of one object gripped at two points (a tray by its handles): both arms go to
// the top of their pick columns, descend together, grip at the same instant, rise together by lift_m, carry
// the object with the two cup tips moving as one rigid pair (the midpoint on a straight line, the pair
// turning from its pick to its place bearing; IK every 1 cm, each from the previous solution), descend
// together, release at the same instant, rise and return to their starts. Every waypoint time is shared:
// each segment lasts as long as the slower arm needs (80% of the joint speed limits). The pick and place
// tip pairs must be equally far apart (one rigid object): INVALID_ARGUMENT otherwise. NOT_FOUND naming the
// arm and point when IK fails or a step would change IK branch (a joint moving over 0.25 rad).
// arc_height_m > 0: the carry's midpoint also rises by arc_height_m * sin(pi s) along the way (s = 0..1): a
// fold of a cloth (lift_m small, the corners swung up, over and down about the fold line).
absl::StatusOr<DualCarryPlan> MakeDualCarry(const SimWorldConfig& config, const std::vector<CarryLeg>& legs,
                                            double lift_m = 0.08, double segment_s = 0.8,
                                            double arc_height_m = 0.0);

}  // namespace exs2d::arm_gateway::sim::testing

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_SIM_TEST_SIM_TEST_UTIL_H_
