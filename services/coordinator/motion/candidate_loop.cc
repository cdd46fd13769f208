#include "services/coordinator/motion/candidate_loop.h"

#include <algorithm>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "services/coordinator/motion/group_motion_failure.h"
#include "services/coordinator/scheduling/scheduler.h"

namespace exs2d::coordinator {
namespace {

std::string PairName(const ScheduledRound& round) {
  std::vector<std::string> parts;
  for (const ScheduledAction& action : round.actions)
    parts.push_back(absl::StrCat(action.subtask_id, "@", action.arm));
  return absl::StrJoin(parts, "+");
}

bool NoneReaches(const SchedulingTask& task) {
  return std::none_of(task.reachable_by_arm.begin(), task.reachable_by_arm.end(), [](bool b) { return b; });
}

}  // namespace

CandidateLoop::CandidateLoop(const cell::CellModel& cell, const RoundPlannerOptions& options,
                             ReachTable& reach, PairSequencer& sequencer, SchedulingProblem& problem,
                             const std::vector<PickPlaceAction>& actions, std::set<std::string> ready_ids,
                             RoundMotionFn motion, StopCheck stop)
    : cell_(cell),
      options_(options),
      reach_(reach),
      sequencer_(sequencer),
      problem_(problem),
      num_actions_(actions.size()),
      ready_ids_(std::move(ready_ids)),
      motion_(std::move(motion)),
      stop_(std::move(stop)),
      motion_actions_(actions) {
  for (PickPlaceAction& action : motion_actions_) {
    if (reach_.HasRelay(action.subtask_id)) action = reach_.RelayAction(action.subtask_id);
  }
}

absl::StatusOr<CandidateOutcome> CandidateLoop::Run() {
  const KinematicsLookup lookup = [this](int arm, const PickPlaceAction& action) {
    return reach_.ForMotion(arm, action);
  };
  while (true) {
    if (absl::Status stopped = Stopped(); !stopped.ok()) return stopped;
    absl::StatusOr<ScheduledRound> round = NextCandidate();
    if (!round.ok()) return round.status();
    absl::StatusOr<DualArmTrajectory> trajectory = motion_(*round, motion_actions_, lookup);
    if (trajectory.ok()) {
      Accept(*round, *std::move(trajectory));
      return CandidateOutcome{std::move(plan_), std::nullopt};
    }
    // Which arm failed, where and against what (the kinematics lookup's or the motion's typed failure).
    const std::optional<MotionFailure> failure = MotionFailureFromStatus(trajectory.status());
    if (round->simultaneous()) {
      RefuseGroupAssignment(*round, trajectory.status(), failure);
    } else if (round->actions.size() == 1) {
      absl::StatusOr<std::optional<UnplannableSubtask>> unplannable =
          SingleFailed(*round, trajectory.status(), failure);
      if (!unplannable.ok()) return unplannable.status();
      if (unplannable->has_value()) return CandidateOutcome{std::move(plan_), *std::move(*unplannable)};
    } else {
      RefusePair(*round, trajectory.status());
    }
  }
}

absl::StatusOr<ScheduledRound> CandidateLoop::NextCandidate() {
  // The feasibility cache lives inside one scheduling call, so every call sees the current rejections.
  absl::StatusOr<Schedule> schedule = PlanSchedule(problem_, options_.scheduler);
  if (!schedule.ok()) {
    // A group that no assignment can run: say why its last candidate failed, typed.
    if (schedule.status().code() == absl::StatusCode::kFailedPrecondition &&
        sequencer_.group_failure().has_value()) {
      GroupMotionFailure failure = *sequencer_.group_failure();
      absl::StrAppend(&failure.detail, failure.detail.empty() ? "" : "; ", schedule.status().message());
      return GroupMotionError(failure);
    }
    return schedule.status();
  }
  if (schedule->rounds.empty()) return absl::FailedPreconditionError("every subtask is done");
  if (plan_.rejected_pairs.empty()) plan_.lower_bound = schedule->lower_bound;
  plan_.planned_rounds = static_cast<int>(schedule->rounds.size());
  ScheduledRound round = schedule->rounds.front();
  sequencer_.Sequence(&round);
  return round;
}

void CandidateLoop::RefuseGroupAssignment(const ScheduledRound& round, const absl::Status& status,
                                          const std::optional<MotionFailure>& motion_failure) {
  // No fallback for a group: refuse this assignment (the scheduler may try the members the other way round)
  // and remember why.
  GroupMotionFailure failure;
  failure.group = round.actions[0].simultaneity_group;
  for (const ScheduledAction& action : round.actions) {
    failure.assignment.push_back(absl::StrCat(action.subtask_id, "@", action.arm));
  }
  failure.phase =
      std::string(PhaseName(motion_failure.has_value() ? motion_failure->phase : ActionPhase::kUnknown));
  failure.against = "no path";
  failure.arm = absl::StrCat(round.actions[0].arm, "+", round.actions[1].arm);
  if (motion_failure.has_value() && !motion_failure->obstacle.empty()) {
    failure.arm = motion_failure->arm;
    failure.against = motion_failure->obstacle;
  }
  failure.detail = std::string(status.message());
  sequencer_.RecordGroupFailure(failure);
  plan_.rejected_pairs.push_back(absl::StrCat(PairName(round), ": ", status.message()));
  sequencer_.Reject(round.actions[0], round.actions[1]);
  ++motion_failures_;
}

void CandidateLoop::Accept(const ScheduledRound& round, DualArmTrajectory trajectory) {
  for (const ScheduledAction& action : round.actions) {
    if (action.relay()) plan_.relay_actions.emplace(action.subtask_id, reach_.RelayAction(action.subtask_id));
  }
  plan_.round = round;
  plan_.trajectory = std::move(trajectory);
  const std::vector<int>& available_arms = reach_.available_arms();
  // A single action is a fallback only when two arms and at least two actions were there to pair, and the
  // mode pairs at all (sequential is one action per round by definition).
  if (round.actions.size() == 1 && available_arms.size() == 2 && num_actions_ >= 2 &&
      options_.scheduler.mode != AllocationMode::kSequential) {
    plan_.single_arm_fallback = true;
    plan_.reason =
        plan_.rejected_pairs.empty()
            ? "no pair passes precedence, reachability and the kinematic pre-check this round"
            : absl::StrCat("no pair could be motion-planned: ", absl::StrJoin(plan_.rejected_pairs, "; "));
  } else if (available_arms.size() == 1) {
    plan_.reason = absl::StrCat("only arm \"", cell_.arms()[available_arms[0]].name, "\" is available");
  }
}

absl::StatusOr<std::optional<UnplannableSubtask>> CandidateLoop::SingleFailed(
    const ScheduledRound& round, const absl::Status& status,
    const std::optional<MotionFailure>& motion_failure) {
  // That arm cannot do it from here: let the scheduler try the other arm or another subtask.
  const ScheduledAction& single = round.actions[0];
  auto task = std::find_if(problem_.tasks.begin(), problem_.tasks.end(),
                           [&](const SchedulingTask& t) { return t.id == single.subtask_id; });
  plan_.rejected_pairs.push_back(absl::StrCat(PairName(round), ": ", status.message()));
  const std::vector<int>& available_arms = reach_.available_arms();
  const int k = available_arms[single.arm_index];
  const bool against_other_arm = motion_failure.has_value() &&
                                 motion_failure->against == Obstruction::kOtherArm &&
                                 motion_failure->arm == single.arm;
  if (against_other_arm && !single.relay() &&
      resolved_clear_of_parked_.insert(single.subtask_id + "@" + single.arm).second) {
    // Its hovers and descents were solved without the other arm (it may move), but alone in the round the
    // other arm stays parked: solve them again on an IK branch and yaw clear of it there (the place hover of
    // seeds 3008 and 3172 reached across the parked arm's link2 on the first branch found).
    absl::StatusOr<bool> again = reach_.SolveClearOfParked(single.subtask_id, k);
    if (!again.ok()) return again.status();
    if (*again) return std::nullopt;
  }
  task->reachable_by_arm[single.arm_index] = false;
  if (NoneReaches(*task) && !single.relay() && relay_after_motion_.insert(single.subtask_id).second) {
    // The arm passed IK, but its motion ran into the other arm (near the other arm's base, that arm's links
    // are in the way wherever it parks): a handoff may still do it, with this arm ruled out at the end that
    // failed. A failure against a scene object is not the other arm's to fix.
    const bool at_pick = against_other_arm && motion_failure->at_pick();
    const bool at_place = against_other_arm && motion_failure->at_place();
    if (available_arms.size() == 2 && (at_pick || at_place) &&
        reach_.TryRelay(single.subtask_id, single.arm_index, at_pick).empty()) {
      const int giver = reach_.RelayGiverSlot(single.subtask_id);
      task->pick_reachable_by_arm = {giver == 0, giver == 1};
      task->place_reachable_by_arm = {giver == 1, giver == 0};
      task->relay_position_m = reach_.RelayAction(single.subtask_id).place_position_m;
      for (PickPlaceAction& action : motion_actions_) {
        if (action.subtask_id == single.subtask_id) action = reach_.RelayAction(single.subtask_id);
      }
      return std::nullopt;
    }
  }
  if (!NoneReaches(*task)) return std::nullopt;
  // No arm's motion for this subtask can be planned on this observation (a time-out, a start state in
  // collision or an internal error is the round's, not the subtask's): report it for its subtask with every
  // candidate tried, and plan the round for the rest.
  if (status.code() != absl::StatusCode::kNotFound || ready_ids_.count(single.subtask_id) == 0) {
    if (plan_.rejected_pairs.size() == 1) return status;
    return WithCandidatesTried(status);
  }
  UnplannableSubtask unplannable;
  unplannable.subtask_id = single.subtask_id;
  unplannable.failure = motion_failure;
  unplannable.reason = absl::StrCat(
      "no motion for ready subtask \"", single.subtask_id, "\" could be planned",
      motion_failure.has_value() ? absl::StrCat(" (", DescribeMotionFailure(*motion_failure), ")") : "", ": ",
      absl::StrJoin(plan_.rejected_pairs, "; "));
  return std::optional<UnplannableSubtask>(std::move(unplannable));
}

absl::Status CandidateLoop::Stopped() const {
  if (!stop_) return absl::OkStatus();
  const absl::Status stop = stop_();
  if (stop.ok() || plan_.rejected_pairs.empty()) return stop;
  return WithCandidatesTried(stop);
}

absl::Status CandidateLoop::WithCandidatesTried(const absl::Status& status) const {
  return absl::Status(
      status.code(),
      absl::StrCat(status.message(), " (candidates tried: ", absl::StrJoin(plan_.rejected_pairs, "; "), ")"));
}

void CandidateLoop::RefusePair(const ScheduledRound& round, const absl::Status& status) {
  plan_.rejected_pairs.push_back(absl::StrCat(PairName(round), ": ", status.message()));
  sequencer_.Reject(round.actions[0], round.actions[1]);
  if (++motion_failures_ >= options_.max_motion_candidates) sequencer_.ForceSingle();
}

}  // namespace exs2d::coordinator
