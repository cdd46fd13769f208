// A synchronized trajectory of every arm of the cell on ONE clock (docs/architecture.md §6): joint waypoints of the
// concatenated state (dual-arm: [q_left(6), q_right(6)], rad) at strictly increasing times (s, from 0),
// linear in joint space between waypoints, plus gripper (suction) events at times. The arm gateway executes
// it; its safety layer re-validates it.
//
// Time parameterization: each segment lasts max_j |Δq_j| / (speed_scale · v_max_j), so the slowest joint of
// the two arms moves at its speed limit and every other joint slower: both arms start and finish each segment
// together. Velocities are piecewise constant (the controllers interpolate; see arm_gateway).
//
// Thread-safety: plain values.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_TRAJECTORY_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_TRAJECTORY_H_

#include <string>
#include <vector>

#include "Eigen/Core"

namespace exs2d::coordinator {

enum class GripperAction { kGrasp = 0, kRelease };

struct GripperEvent {
  double time_s = 0.0;
  std::string arm;
  GripperAction action = GripperAction::kGrasp;
  std::string subtask_id;
};

// A named stretch of the round on the shared clock (see group_motion_failure.h for the names): e.g. "grasp"
// from the end of the descents to the end of the dwell. In a simultaneity group's round every phase starts
// and ends together for both arms (the faster arm's straight segments are time-scaled to the slower's).
struct MotionPhase {
  std::string name;
  double start_s = 0.0;
  double end_s = 0.0;
};

struct DualArmTrajectory {
  std::vector<std::string> arm_names;      // Order of the arms' joints in each waypoint.
  std::vector<int> joint_offsets;          // Offset of each arm's joints in a waypoint.
  std::vector<double> times_s;             // times_s[0] = 0, strictly increasing.
  std::vector<Eigen::VectorXd> positions;  // One per time, rad.
  std::vector<GripperEvent> events;        // Sorted by time.
  std::vector<MotionPhase> phases;         // In time order, as the round planner built them.

  double duration_s() const { return times_s.empty() ? 0.0 : times_s.back(); }
  // Linear interpolation at `time_s` (clamped to [0, duration]).
  Eigen::VectorXd PositionAt(double time_s) const;
  // Appends a waypoint reached at the speed limits from the last one (the first waypoint goes at t = 0).
  // A waypoint equal to the last one is skipped unless dwell_s > 0, which holds it for that long.
  void AppendWaypoint(const Eigen::VectorXd& q, const Eigen::VectorXd& max_velocity, double dwell_s = 0.0);
  // Same, but the segment lasts at least min_duration_s (a speed profile slower than the joints' limits).
  void AppendWaypointAtLeast(const Eigen::VectorXd& q, const Eigen::VectorXd& max_velocity,
                             double min_duration_s);
  // Adds an event at the current end of the trajectory.
  void AddEventAtEnd(const std::string& arm, GripperAction action, const std::string& subtask_id);
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_TRAJECTORY_H_
