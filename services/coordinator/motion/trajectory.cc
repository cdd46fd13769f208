#include "services/coordinator/motion/trajectory.h"

#include <algorithm>

#include "common/robot/piecewise_linear.h"

namespace exs2d::coordinator {

Eigen::VectorXd DualArmTrajectory::PositionAt(double time_s) const {
  if (positions.empty()) return Eigen::VectorXd();
  const robot::KnotSpan span = robot::LocateKnotSpan(times_s, time_s);
  return robot::JointsAt(span, positions[span.before], positions[span.after]);
}

void DualArmTrajectory::AppendWaypoint(const Eigen::VectorXd& q, const Eigen::VectorXd& max_velocity,
                                       double dwell_s) {
  if (positions.empty()) {
    times_s.push_back(0.0);
    positions.push_back(q);
    if (dwell_s > 0.0) {
      times_s.push_back(dwell_s);
      positions.push_back(q);
    }
    return;
  }
  const Eigen::VectorXd delta = (q - positions.back()).cwiseAbs();
  const double duration = (delta.array() / max_velocity.array()).maxCoeff();
  const double step = std::max(duration, 0.0) + dwell_s;
  if (step <= 1e-9) return;
  if (duration > 1e-9) {
    times_s.push_back(times_s.back() + duration);
    positions.push_back(q);
  }
  if (dwell_s > 0.0) {
    times_s.push_back(times_s.back() + dwell_s);
    positions.push_back(q);
  }
}

void DualArmTrajectory::AppendWaypointAtLeast(const Eigen::VectorXd& q, const Eigen::VectorXd& max_velocity,
                                              double min_duration_s) {
  if (positions.empty() || min_duration_s <= 0.0) {
    AppendWaypoint(q, max_velocity);
    return;
  }
  const double duration = ((q - positions.back()).cwiseAbs().array() / max_velocity.array()).maxCoeff();
  times_s.push_back(times_s.back() + std::max(duration, min_duration_s));
  positions.push_back(q);
}

void DualArmTrajectory::AddEventAtEnd(const std::string& arm, GripperAction action,
                                      const std::string& subtask_id) {
  events.push_back(GripperEvent{duration_s(), arm, action, subtask_id});
}

}  // namespace exs2d::coordinator
