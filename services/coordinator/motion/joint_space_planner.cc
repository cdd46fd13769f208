#include "services/coordinator/motion/joint_space_planner.h"

#include <cmath>
#include <exception>
#include <memory>
#include <mutex>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "ompl/base/PlannerTerminationCondition.h"
#include "ompl/base/ProblemDefinition.h"
#include "ompl/base/ScopedState.h"
#include "ompl/base/SpaceInformation.h"
#include "ompl/base/StateValidityChecker.h"
#include "ompl/base/spaces/RealVectorStateSpace.h"
#include "ompl/geometric/PathGeometric.h"
#include "ompl/geometric/PathSimplifier.h"
#include "ompl/util/Console.h"
#include "services/coordinator/motion/path_validation.h"
#include "services/coordinator/motion/planner_registry.h"

namespace exs2d::coordinator {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// Const and thread-safe: the FCL checker computes transforms on the stack.
class CellValidityChecker final : public ob::StateValidityChecker {
 public:
  CellValidityChecker(const ob::SpaceInformationPtr& si, const robot::CellCollisionChecker* checker)
      : ob::StateValidityChecker(si), checker_(checker) {}

  bool isValid(const ob::State* state) const override {
    const auto* values = state->as<ob::RealVectorStateSpace::StateType>()->values;
    return si_->satisfiesBounds(state) && checker_->IsCollisionFree(values);
  }

 private:
  const robot::CellCollisionChecker* checker_;
};

std::string Contacts(const robot::CellCollisionChecker& checker, const Eigen::VectorXd& q) {
  absl::StatusOr<robot::CollisionReport> report = checker.Check(q, /*find_all=*/true);
  if (!report.ok()) return std::string(report.status().message());
  std::vector<std::string> pairs;
  for (const robot::CollisionContact& contact : report->contacts) {
    pairs.push_back(absl::StrCat(contact.body_a, " - ", contact.body_b));
  }
  return absl::StrJoin(pairs, ", ");
}

void QuietOmplOnce() {
  static std::once_flag once;
  std::call_once(once, [] { ompl::msg::setLogLevel(ompl::msg::LOG_ERROR); });
}

}  // namespace

JointSpacePlanner::JointSpacePlanner(JointLimits limits, const JointPlannerOptions& options)
    : limits_(std::move(limits)), options_(options) {}

absl::StatusOr<std::unique_ptr<JointSpacePlanner>> JointSpacePlanner::Create(
    JointLimits limits, const JointPlannerOptions& options) {
  if (limits.lower.size() == 0 || limits.lower.size() != limits.upper.size()) {
    return absl::InvalidArgumentError("limits: lower and upper must be non-empty and of equal size");
  }
  if (!limits.lower.allFinite() || !limits.upper.allFinite() ||
      (limits.upper.array() <= limits.lower.array()).any()) {
    return absl::InvalidArgumentError("limits: every joint needs finite lower < upper");
  }
  if (!(options.timeout_s > 0.0)) return absl::InvalidArgumentError("options.timeout_s must be > 0");
  if (!(options.simplify_timeout_s >= 0.0))
    return absl::InvalidArgumentError("options.simplify_timeout_s must be >= 0");
  if (!(options.motion_resolution_rad > 0.0)) {
    return absl::InvalidArgumentError("options.motion_resolution_rad must be > 0");
  }
  if (!(options.rrt_range_rad >= 0.0))
    return absl::InvalidArgumentError("options.rrt_range_rad must be >= 0");
  if (!PlannerRegistry::Default().Traits(options.planner).ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.planner: unknown planner \"", options.planner,
                     "\" (known: ", absl::StrJoin(PlannerRegistry::Default().Names(), ", "), ")"));
  }
  QuietOmplOnce();
  return std::unique_ptr<JointSpacePlanner>(new JointSpacePlanner(std::move(limits), options));
}

absl::Status JointSpacePlanner::ValidateState(const Eigen::VectorXd& q, const char* what) const {
  if (q.size() != limits_.lower.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": expected ", limits_.lower.size(), " joints, got ", q.size()));
  }
  if (!q.allFinite()) return absl::InvalidArgumentError(absl::StrCat(what, ": non-finite joint value"));
  for (int j = 0; j < q.size(); ++j) {
    if (q[j] < limits_.lower[j] - 1e-9 || q[j] > limits_.upper[j] + 1e-9) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": joint ", j, " = ", q[j], " rad outside [",
                                                     limits_.lower[j], ", ", limits_.upper[j], "]"));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<std::vector<Eigen::VectorXd>> JointSpacePlanner::Plan(
    const robot::CellCollisionChecker& checker, const Eigen::VectorXd& start,
    const Eigen::VectorXd& goal, const std::vector<bool>& frozen) const {
  if (absl::Status status = ValidateState(start, "start"); !status.ok()) return status;
  if (absl::Status status = ValidateState(goal, "goal"); !status.ok()) return status;
  if (!frozen.empty() && frozen.size() != static_cast<size_t>(start.size())) {
    return absl::InvalidArgumentError(
        absl::StrCat("frozen: ", frozen.size(), " flags for ", start.size(), " joints"));
  }
  for (size_t j = 0; j < frozen.size(); ++j) {
    if (frozen[j] && goal[j] != start[j]) {
      return absl::InvalidArgumentError(absl::StrCat("goal[", j, "]: joint is frozen at ", start[j],
                                                     " rad but the goal moves it to ", goal[j], " rad"));
    }
  }
  if (checker.total_dof() != start.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("checker has ", checker.total_dof(), " joints, planner ", start.size()));
  }
  if (!checker.IsCollisionFree(start.data())) {
    return absl::FailedPreconditionError(
        absl::StrCat("start configuration in collision: ", Contacts(checker, start)));
  }
  if (!checker.IsCollisionFree(goal.data())) {
    return absl::NotFoundError(absl::StrCat("goal configuration in collision: ", Contacts(checker, goal)));
  }
  // The straight segment is the shortest path; checked at the same resolution (max-norm is stricter than L2).
  if (SegmentIsCollisionFree(checker, start, goal, options_.motion_resolution_rad)) {
    return std::vector<Eigen::VectorXd>{start, goal};
  }

  try {
    const int dof = static_cast<int>(start.size());
    auto space = std::make_shared<ob::RealVectorStateSpace>(dof);
    ob::RealVectorBounds bounds(dof);
    for (int j = 0; j < dof; ++j) {
      // A frozen joint gets degenerate bounds: sampling, interpolation and shortcuts all keep its value.
      const bool fixed = !frozen.empty() && frozen[j];
      bounds.setLow(j, fixed ? start[j] : limits_.lower[j]);
      bounds.setHigh(j, fixed ? start[j] : limits_.upper[j]);
    }
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(std::make_shared<CellValidityChecker>(si, &checker));
    si->setStateValidityCheckingResolution(options_.motion_resolution_rad / space->getMaximumExtent());
    si->setup();

    ob::ScopedState<ob::RealVectorStateSpace> start_state(space);
    ob::ScopedState<ob::RealVectorStateSpace> goal_state(space);
    for (int j = 0; j < dof; ++j) {
      start_state[j] = start[j];
      goal_state[j] = goal[j];
    }
    auto problem = std::make_shared<ob::ProblemDefinition>(si);
    problem->setStartAndGoalStates(start_state, goal_state);

    absl::StatusOr<ob::PlannerPtr> planner = PlannerRegistry::Default().Make(options_.planner, si);
    if (!planner.ok()) return absl::InvalidArgumentError(planner.status().message());
    absl::StatusOr<PlannerTraits> traits = PlannerRegistry::Default().Traits(options_.planner);
    if (options_.rrt_range_rad > 0.0 && (*planner)->params().hasParam("range")) {
      (*planner)->params().setParam("range", absl::StrCat(options_.rrt_range_rad));
    }
    (*planner)->setProblemDefinition(problem);
    (*planner)->setup();
    const ob::PlannerStatus status =
        (*planner)->solve(ob::timedPlannerTerminationCondition(options_.timeout_s));
    if (status == ob::PlannerStatus::TIMEOUT || status == ob::PlannerStatus::APPROXIMATE_SOLUTION) {
      return absl::DeadlineExceededError(
          absl::StrCat(options_.planner, " found no collision-free path within ", options_.timeout_s, " s"));
    }
    if (status != ob::PlannerStatus::EXACT_SOLUTION) {
      return absl::InternalError(absl::StrCat(options_.planner, " returned ", status.asString()));
    }
    auto* path = problem->getSolutionPath()->as<og::PathGeometric>();
    if (traits->returns_first_solution && options_.simplify_timeout_s > 0.0) {
      // Vertex reduction and random shortcuts only, a bounded number of attempts each (path length): they
      // take a first RRTConnect path to nearly its shortcut length. PathSimplifier::simplify also runs
      // B-spline smoothing and repeats until the budget is gone: it was most of PlanRound's time (motion
      // benchmark, family scenes) for waypoints that the time parameterization gains nothing from.
      const ob::PlannerTerminationCondition ptc = ob::timedPlannerTerminationCondition(options_.simplify_timeout_s);
      og::PathSimplifier simplifier(si);
      for (int pass = 0; pass < 4 && !ptc; ++pass) {
        const bool reduced = simplifier.reduceVertices(*path);
        const bool shortcut = !ptc && simplifier.shortcutPath(*path);
        if (!reduced && !shortcut) break;
      }
      if (!ptc) simplifier.reduceVertices(*path);
    }
    std::vector<Eigen::VectorXd> waypoints;
    for (size_t i = 0; i < path->getStateCount(); ++i) {
      const auto* values = path->getState(i)->as<ob::RealVectorStateSpace::StateType>()->values;
      waypoints.push_back(Eigen::Map<const Eigen::VectorXd>(values, dof));
    }
    // Exact endpoints (the simplifier keeps them, but planners may store copies with rounding).
    waypoints.front() = start;
    waypoints.back() = goal;
    return waypoints;
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("OMPL: ", e.what()));
  }
}

}  // namespace exs2d::coordinator
