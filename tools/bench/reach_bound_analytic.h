// The rounds bound of an episode with each arm's reach decided by closed-form IK (common/robot/analytic_ik.h)
// instead of the round planner's numerical IK filter (coordinator ReachesTopDown, which physical_bound.h
// uses). An IK false negative of the planner therefore cannot raise the bound the planner is measured
// against: this bound only depends on the kinematics.
//
// Reach of a point by an arm: some tool yaw (the action's own yaw and its quarter and half turns, as the
// planner tries, then a fine grid of yaw_step_rad over the full turn: a suction cup holds at any angle) and some approach height the planner could use (approach_heights_m) for which every
// sample of the vertical path from the point up to the hover (path_step_m apart, both ends included) has a
// closed-form IK solution within the joint limits (any branch at each sample). Collisions (own links, table,
// other arm) are not checked. Every pose the planner's test accepts is accepted here (its yaws are among
// these, its IK solutions lie within the limits), so reach here is a superset, the bound is at most the
// physical bound, and it stays a lower bound for any schedule. The count itself is the coordinator's ComputeRoundsLowerBound on the same reach matrix
// (a subtask only one arm reaches end to end is that arm's; one no arm does end to end but one picks and the
// other places is a handoff; one with an unreachable pick or place counts as reachable by every arm).
//
// Frames and units: world frame, meters, radians. Thread-safety: AnalyticReachBound is immutable after
// Create; Compute may run concurrently.
// Status codes: Create: INVALID_ARGUMENT when an arm's model is not the Pro 630 chain (analytic_ik.h) or the
// options are out of range (the field named). Compute: INVALID_ARGUMENT for a subtask without its action or
// a malformed DAG, the scheduler's codes otherwise.
#ifndef EXS2D_TOOLS_BENCH_REACH_BOUND_ANALYTIC_H_
#define EXS2D_TOOLS_BENCH_REACH_BOUND_ANALYTIC_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "common/domain/subtask.h"
#include "common/robot/analytic_ik.h"
#include "services/coordinator/motion/round_planner.h"

namespace exs2d::bench {

struct AnalyticReachOptions {
  double yaw_step_rad = 2.5 * M_PI / 180;         // 144 yaws over the full turn.
  std::vector<double> approach_heights_m = {0.10};  // The round planner's hover (RoundPlannerOptions).
  double path_step_m = 0.01;                      // Samples of the vertical approach path.
};

struct AnalyticBoundResult {
  int rounds = 0;  // The bound (with pipelining).
  std::vector<std::string> relays;
  std::vector<std::string> unreachable;
  std::vector<std::vector<bool>> pick_reach;   // [subtask][arm], in `subtasks` order.
  std::vector<std::vector<bool>> place_reach;
};

class AnalyticReachBound final {
 public:
  static absl::StatusOr<std::unique_ptr<AnalyticReachBound>> Create(std::shared_ptr<const cell::CellModel> cell,
                                                                    const AnalyticReachOptions& options = {});

  // Whether arm `arm` (cell order) reaches `position_m` top-down (definition above); `yaw_rad` is the
  // action's nominal tool yaw.
  bool Reaches(int arm, const Eigen::Vector3d& position_m, double yaw_rad) const;

  absl::StatusOr<AnalyticBoundResult> Compute(const std::vector<domain::Subtask>& subtasks,
                                              const std::vector<coordinator::PickPlaceAction>& actions) const;

 private:
  AnalyticReachBound(std::shared_ptr<const cell::CellModel> cell, AnalyticReachOptions options,
                     std::vector<std::unique_ptr<robot::AnalyticIk>> ik)
      : cell_(std::move(cell)), options_(std::move(options)), ik_(std::move(ik)) {}

  std::shared_ptr<const cell::CellModel> cell_;
  AnalyticReachOptions options_;
  std::vector<std::unique_ptr<robot::AnalyticIk>> ik_;  // Per cell arm.
};

}  // namespace exs2d::bench

#endif  // EXS2D_TOOLS_BENCH_REACH_BOUND_ANALYTIC_H_
