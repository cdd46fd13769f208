// Piecewise-linear joint trajectories (common/robot): where a time falls between the knots of a trajectory,
// and the joints there. One definition for everything that samples or plays a trajectory: the coordinator's
// DualArmTrajectory, the arm gateway's safety validator, and the sim, Pro 630 and fake backends.
//
// Times are seconds on the trajectory's clock, non-decreasing; joints are radians. Before the first knot the
// trajectory holds the first knot's joints, after the last the last's.
//
// Thread-safety: pure functions.
#ifndef EXS2D_COMMON_ROBOT_PIECEWISE_LINEAR_H_
#define EXS2D_COMMON_ROBOT_PIECEWISE_LINEAR_H_

#include <cstddef>
#include <vector>

#include "Eigen/Core"

namespace exs2d::robot {

// The knots around a time: `before` at or before it, `after` after it, and how far it is between them.
struct KnotSpan {
  std::size_t before = 0;
  std::size_t after = 0;    // == before before the first knot, at or after the last (the trajectory holds).
  double fraction = 0.0;    // In [0, 1): (t - time(before)) / (time(after) - time(before)); 0 when held.
  double duration_s = 0.0;  // time(after) - time(before) (> 0 unless held).
};

// The span of `num_knots` (>= 1) knots whose times time_of(0) ... time_of(num_knots - 1) are non-decreasing.
template <typename TimeOf>
KnotSpan LocateKnotSpan(std::size_t num_knots, double t, TimeOf time_of) {
  KnotSpan span;
  if (num_knots == 0 || t < time_of(0)) return span;
  if (t >= time_of(num_knots - 1)) {
    span.before = span.after = num_knots - 1;
    return span;
  }
  // The first knot after t: time_of(0) <= t < time_of(num_knots - 1), so 1 <= after <= num_knots - 1. At
  // the first knot's time the span is the first segment at fraction 0 (its velocity is the segment's).
  std::size_t low = 1, high = num_knots - 1;
  while (low < high) {
    const std::size_t mid = low + (high - low) / 2;
    if (time_of(mid) > t) {
      high = mid;
    } else {
      low = mid + 1;
    }
  }
  span.after = low;
  span.before = low - 1;
  span.duration_s = time_of(span.after) - time_of(span.before);
  span.fraction = (t - time_of(span.before)) / span.duration_s;
  return span;
}

inline KnotSpan LocateKnotSpan(const std::vector<double>& times_s, double t) {
  return LocateKnotSpan(times_s.size(), t, [&](std::size_t i) { return times_s[i]; });
}

// The joints at `span` between the knots' joints `before` and `after`.
inline Eigen::VectorXd JointsAt(const KnotSpan& span, const Eigen::VectorXd& before,
                                const Eigen::VectorXd& after) {
  if (span.before == span.after) return before;
  return before + span.fraction * (after - before);
}

}  // namespace exs2d::robot

#endif  // EXS2D_COMMON_ROBOT_PIECEWISE_LINEAR_H_
