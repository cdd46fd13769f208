// The candidate loop of PlanRound (round_planner.h): asks the scheduler for the best next round, motion-plans
// its first round, and on a motion failure refuses that candidate and asks again, until one plans:
//   - a simultaneity group's assignment that fails is refused (the scheduler may try the members the other
//     way round); when none is left the round fails with the group's typed failure (no fallback);
//   - a pair that fails is refused; after max_motion_candidates failed pairs only single actions are
//     offered (the other arm parked), and the plan says why (RoundPlan::single_arm_fallback, reason);
//   - a single action that ran into the parked other arm is solved again clear of it, then ruled out on that
//     arm, then offered as a handoff (ReachTable::TryRelay) with the arm ruled out at the end that failed;
//     a ready subtask whose motion fails NOT_FOUND on every arm is returned as unplannable (the caller plans
//     the round without it);
//   - before each candidate the stop check (RoundRequest::stop) is asked: a caller who has gone away or whose
//     deadline has passed ends the loop with its status, naming the candidates already tried.
//
// Units and frames as round_planner.h. Thread-safety: not thread-safe; one loop per PlanRound call.
// Status codes: the scheduler's errors; a group's FAILED_PRECONDITION with its GroupMotionFailure payload;
// FAILED_PRECONDITION "every subtask is done"; a motion failure that is the round's, not a subtask's
// (DEADLINE_EXCEEDED, INTERNAL, a start in collision), with every candidate tried in the message; the stop
// check's status (CANCELLED, DEADLINE_EXCEEDED) when it ends the loop.
#ifndef EXS2D_SERVICES_COORDINATOR_MOTION_CANDIDATE_LOOP_H_
#define EXS2D_SERVICES_COORDINATOR_MOTION_CANDIDATE_LOOP_H_

#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "common/cell/cell_model.h"
#include "services/coordinator/motion/motion_failure.h"
#include "services/coordinator/motion/pair_sequencer.h"
#include "services/coordinator/motion/reach_table.h"
#include "services/coordinator/motion/round_planner.h"
#include "services/coordinator/motion/trajectory.h"
#include "services/coordinator/scheduling/schedule.h"

namespace exs2d::coordinator {

// The motion of one assignment: `actions` as executed (relay legs substituted), kinematics from the lookup.
using RoundMotionFn = std::function<absl::StatusOr<DualArmTrajectory>(
    const ScheduledRound& round, const std::vector<PickPlaceAction>& actions,
    const KinematicsLookup& lookup)>;

struct CandidateOutcome {
  RoundPlan plan;  // The planned round, when `unplannable` is empty.
  // A ready subtask no arm's motion can do on this observation: plan the round without it.
  std::optional<UnplannableSubtask> unplannable;
};

class CandidateLoop final {
 public:
  // `problem.pair_feasible` must ask `sequencer`; every reference must outlive the loop. `actions`: the
  // request's actions; `ready_ids`: the ready subtasks; `stop`: RoundRequest::stop (may be empty).
  CandidateLoop(const cell::CellModel& cell, const RoundPlannerOptions& options, ReachTable& reach,
                PairSequencer& sequencer, SchedulingProblem& problem,
                const std::vector<PickPlaceAction>& actions, std::set<std::string> ready_ids,
                RoundMotionFn motion, StopCheck stop = nullptr);

  absl::StatusOr<CandidateOutcome> Run();

 private:
  // The scheduler's next first round, sequenced; its lower bound and round count recorded in the plan.
  absl::StatusOr<ScheduledRound> NextCandidate();
  void RefuseGroupAssignment(const ScheduledRound& round, const absl::Status& status,
                             const std::optional<MotionFailure>& failure);
  void Accept(const ScheduledRound& round, DualArmTrajectory trajectory);
  // A single action whose motion failed: nullopt to try again, or the subtask no arm can do.
  absl::StatusOr<std::optional<UnplannableSubtask>> SingleFailed(const ScheduledRound& round,
                                                                 const absl::Status& status,
                                                                 const std::optional<MotionFailure>& failure);
  void RefusePair(const ScheduledRound& round, const absl::Status& status);
  // The stop check's status, with the candidates tried so far; OK to go on.
  absl::Status Stopped() const;
  // `status` with every refused candidate so far named in its message.
  absl::Status WithCandidatesTried(const absl::Status& status) const;

  const cell::CellModel& cell_;
  const RoundPlannerOptions& options_;
  ReachTable& reach_;
  PairSequencer& sequencer_;
  SchedulingProblem& problem_;
  const size_t num_actions_;
  std::set<std::string> ready_ids_;
  RoundMotionFn motion_;
  StopCheck stop_;
  std::vector<PickPlaceAction> motion_actions_;  // The actions as executed: a relay leg ends at its point.
  RoundPlan plan_;
  int motion_failures_ = 0;
  std::set<std::string> relay_after_motion_;  // Subtasks given a handoff after their motion failed.
  // "subtask@arm" solved again clear of the parked other arm after their motion ran into it.
  std::set<std::string> resolved_clear_of_parked_;
};

}  // namespace exs2d::coordinator

#endif  // EXS2D_SERVICES_COORDINATOR_MOTION_CANDIDATE_LOOP_H_
