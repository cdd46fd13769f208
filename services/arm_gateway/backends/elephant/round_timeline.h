// Turns a RoundCommand's per-arm trajectories into lock-step steps for hardware that only understands
// "move to these joints at this speed" (the Pro 630's set_angles): the union of every waypoint time and every
// gripper-action time on the round's shared clock, with each arm's target at that time (linear interpolation
// in joint space between its own waypoints, hold after its last one), the speed argument per arm and segment,
// and the suction events that fire once the step's targets are reached.
//
// Executing the steps with a barrier (every arm finishes step k before any arm starts step k+1) keeps the
// arms on the planned relative timing even when the controllers run slower than planned, which is what the
// dual-arm collision check assumed.
//
// Speed mapping (documented in README.md): the Pro 630 speed argument 0..2000 scales the controller's joint
// feed rate, 2000 = full_scale_joint_speed_rad_per_s (default 108 deg/s, the on-robot MAX_ANGULAR_SPEED cap).
// A segment's argument is ceil(2000 * v / full_scale) clamped to [min_speed_arg, 2000], where v is the
// largest joint speed |dq| / dt of that arm on that segment. The controller moves all joints together, the
// largest one at that speed, so the segment takes about dt (longer when clamped at 2000).
//
// Units: radians, seconds. Thread-safety: immutable value type.
//
// Status codes: Build returns INVALID_ARGUMENT naming the field for an empty trajectory, a waypoint of the
// wrong size or with a non-finite value, times that are not strictly increasing, or gripper actions out of
// time order or with a non-finite time.
#ifndef EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_ROUND_TIMELINE_H_
#define EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_ROUND_TIMELINE_H_

#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "absl/status/statusor.h"
#include "services/arm_gateway/arm_backend.h"

namespace exs2d::arm_gateway::elephant {

struct SpeedMapping {
  double full_scale_joint_speed_rad_per_s = 108.0 * M_PI / 180.0;
  int min_speed_arg = 1;

  // Speed argument for a largest joint speed (rad/s).
  int SpeedArgFor(double joint_speed_rad_per_s) const;
  // Largest joint speed (rad/s) the controller uses at a speed argument.
  double JointSpeedAt(int speed_arg) const;
};

struct TimelineStep {
  double time_s = 0.0;
  // Per arm, indexed like the command's `arms`.
  std::vector<Eigen::VectorXd> targets;     // Joint targets at time_s.
  std::vector<bool> moves;                  // False: target equals the previous one, send nothing.
  std::vector<int> speed_args;              // Valid where moves is true.
  std::vector<double> expected_duration_s;  // Controller time for the move at that speed argument.
  std::vector<std::vector<bool>> suction;   // Suction on/off events at this time, in order.
};

class RoundTimeline final {
 public:
  // `dof` is the joint count every waypoint must have.
  static absl::StatusOr<RoundTimeline> Build(const std::vector<ArmMotion>& motions, int dof,
                                             const SpeedMapping& speed);

  // Step 0 is at the earliest time and never moves (the first waypoint is the current joints); it may carry
  // suction events scheduled at or before the start.
  const std::vector<TimelineStep>& steps() const { return steps_; }
  // Each arm's starting joints (its first waypoint).
  const std::vector<Eigen::VectorXd>& start_joints() const { return start_joints_; }

 private:
  std::vector<TimelineStep> steps_;
  std::vector<Eigen::VectorXd> start_joints_;
};

}  // namespace exs2d::arm_gateway::elephant

#endif  // EXS2D_SERVICES_ARM_GATEWAY_BACKENDS_ELEPHANT_ROUND_TIMELINE_H_
