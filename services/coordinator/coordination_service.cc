#include "services/coordinator/coordination_service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "common/client/call_context.h"
#include "common/domain/subtask.h"
#include "common/domain_proto/proto_domain.h"
#include "common/grpc_status/grpc_status.h"
#include "common/robot/pose_utils.h"
#include "common/status/status_macros.h"
#include "services/coordinator/coordination_conversions.h"
#include "services/coordinator/scheduling/grounding_candidates.h"
#include "services/coordinator/scheduling/scheduler.h"

namespace exs2d::coordinator {
namespace {

namespace cv1 = exs2d::coordination::v1;

grpc::Status Fail(const absl::Status& status) { return ToGrpcStatus(status); }

// The lower bound needs only the DAG: two arms that reach everything.
absl::StatusOr<RoundsLowerBound> DagLowerBound(const std::vector<domain::Subtask>& subtasks,
                                               const std::vector<std::string>& done) {
  SchedulingProblem problem;
  for (const domain::Subtask& s : subtasks) {
    SchedulingTask task;
    task.id = s.id;
    task.predecessors = s.predecessors;
    task.simultaneity_group = s.simultaneity_group;
    task.reachable_by_arm = {true, true};
    problem.tasks.push_back(std::move(task));
  }
  problem.done = done;
  problem.arms = {SchedulingArm{"arm0"}, SchedulingArm{"arm1"}};  // positions: the members' Zero() defaults
  return ComputeRoundsLowerBound(problem);
}

// Seconds until the call's deadline (infinity when its client set none).
double SecondsLeft(const grpc::ServerContext& context) {
  return absl::ToDoubleSeconds(CallDeadline(context) - absl::Now());
}

}  // namespace

CoordinationServiceImpl::CoordinationServiceImpl(std::shared_ptr<const cell::CellModel> cell,
                                                 CoordinatorOptions options)
    : cell_(std::move(cell)), options_(std::move(options)) {}

absl::StatusOr<const RoundPlanner*> CoordinationServiceImpl::PlannerFor(AllocationMode mode,
                                                                        const std::string& planner,
                                                                        double timeout_s) {
  // Planning budgets are bucketed to 10 ms so the cache stays small.
  const double bucket = std::max(0.01, std::round(timeout_s * 100.0) / 100.0);
  const auto key = std::make_tuple(static_cast<int>(mode), planner, bucket);
  absl::MutexLock lock(&mutex_);
  auto it = planners_.find(key);
  if (it != planners_.end()) return it->second.get();
  RoundPlannerOptions options = options_.planner;
  options.scheduler.mode = mode;
  options.joint.planner = planner;
  options.joint.timeout_s = bucket;
  ASSIGN_OR_RETURN(std::unique_ptr<RoundPlanner> created, RoundPlanner::Create(cell_, options));
  const RoundPlanner* raw = created.get();
  planners_.emplace(key, std::move(created));
  return raw;
}

grpc::Status CoordinationServiceImpl::ComputeLevels(grpc::ServerContext*, const cv1::ComputeLevelsRequest* request,
                                                    cv1::ComputeLevelsResponse* response) {
  absl::StatusOr<std::vector<domain::Subtask>> subtasks = domain::FromProto(request->dag(), "dag");
  if (!subtasks.ok()) return Fail(subtasks.status());
  absl::StatusOr<std::vector<std::vector<std::string>>> levels = domain::ComputeLevels(*subtasks);
  if (!levels.ok()) return Fail(levels.status());
  const std::vector<std::string> done(request->done_subtask_ids().begin(), request->done_subtask_ids().end());
  const std::vector<std::string> failed(request->failed_subtask_ids().begin(),
                                        request->failed_subtask_ids().end());
  absl::StatusOr<GroundingCandidates> candidates = FindGroundingCandidates(*subtasks, done, failed);
  if (!candidates.ok()) return Fail(candidates.status());
  for (const std::vector<std::string>& level : *levels) {
    cv1::Level* out = response->add_levels();
    for (const std::string& id : level) out->add_subtask_ids(id);
  }
  for (const std::string& id : candidates->ready) response->add_ready_subtask_ids(id);
  for (const std::string& id : candidates->candidates) response->add_grounding_candidate_ids(id);
  if (!subtasks->empty()) {
    absl::StatusOr<RoundsLowerBound> bound = DagLowerBound(*subtasks, done);
    if (!bound.ok()) return Fail(bound.status());
    response->set_rounds_lower_bound(static_cast<uint32_t>(bound->with_pipelining()));
  }
  return grpc::Status::OK;
}

grpc::Status CoordinationServiceImpl::PlanRound(grpc::ServerContext* context, const cv1::PlanRoundRequest* request,
                                                cv1::PlanRoundResponse* response) {
  const absl::Time start = absl::Now();
  absl::StatusOr<RoundRequest> round_request = RoundRequestFromProto(*request);
  if (!round_request.ok()) return Fail(round_request.status());
  // Asked between candidates: a caller who has gone away, or whose deadline has passed, gets no more
  // planning.
  round_request->stop = [context, deadline = CallDeadline(*context)] {
    if (context->IsCancelled()) return absl::CancelledError("PlanRound: the caller cancelled the call");
    if (absl::Now() >= deadline) {
      return absl::DeadlineExceededError("PlanRound: the call's deadline passed while planning");
    }
    return absl::OkStatus();
  };
  absl::StatusOr<AllocationMode> mode = FromProto(request->allocation_mode());
  if (!mode.ok()) return Fail(mode.status());
  absl::StatusOr<std::string> planner_name = FromProto(request->planner());
  if (!planner_name.ok()) return Fail(planner_name.status());
  if (!(request->planning_time_s() >= 0) || request->planning_time_s() > options_.max_planning_time_s) {
    return Fail(absl::InvalidArgumentError(
        absl::StrCat("planning_time_s: must be in [0, ", options_.max_planning_time_s, "] seconds")));
  }
  double budget = request->planning_time_s() > 0 ? request->planning_time_s() : options_.planner.joint.timeout_s;
  // The call's deadline bounds planning too: leave a margin for the answer.
  budget = std::min(budget, std::max(0.01, (SecondsLeft(*context) - 0.05) / 4.0));
  absl::StatusOr<const RoundPlanner*> planner = PlannerFor(*mode, *planner_name, budget);
  if (!planner.ok()) return Fail(planner.status());

  absl::StatusOr<RoundPlan> plan = (*planner)->PlanRound(*round_request);
  if (!plan.ok()) {
    spdlog::warn("PlanRound failed: {}", std::string(plan.status().message()));
    const absl::Status status =
        PlanRoundStatusForCaller(plan.status(), absl::Seconds(SecondsLeft(*context)), budget);
    // Which subtasks the failure belongs to, so the caller charges those only.
    if (std::optional<cv1::PlanRoundFailure> failure = PlanRoundFailureFromStatus(status))
      context->AddTrailingMetadata(kPlanRoundFailureMetadataKey, failure->SerializeAsString());
    return Fail(status);
  }
  if (!plan->rejected_pairs.empty()) {
    spdlog::info("PlanRound rejected {} candidate(s): {}", plan->rejected_pairs.size(),
                 absl::StrJoin(plan->rejected_pairs, "; "));
  }

  double cost = 0.0;
  std::vector<std::string> done_after = round_request->done;
  for (const ScheduledAction& action : plan->round.actions) {
    auto relay = plan->relay_actions.find(action.subtask_id);
    auto planned = std::find_if(round_request->actions.begin(), round_request->actions.end(),
                                [&](const PickPlaceAction& a) { return a.subtask_id == action.subtask_id; });
    auto changed = plan->planned_actions.find(action.subtask_id);  // A joint carry's rigid place.
    *response->add_assignments() =
        ToProto(action, action.relay() && relay != plan->relay_actions.end() ? &relay->second : nullptr,
                changed != plan->planned_actions.end()    ? &changed->second
                : planned != round_request->actions.end() ? &*planned
                                                          : nullptr);
    if (!action.relay()) done_after.push_back(action.subtask_id);
    cost += action.cost_m;
    if (action.relay() && relay != plan->relay_actions.end()) {
      spdlog::info("PlanRound: relay leg of {} on {} to ({:.3f}, {:.3f}, {:.3f})", action.subtask_id, action.arm,
                   relay->second.place_position_m.x(), relay->second.place_position_m.y(),
                   relay->second.place_position_m.z());
    }
  }
  for (const UnplannableSubtask& unplannable : plan->unplannable) {
    cv1::UnplannableSubtask* out = response->add_unplannable_subtasks();
    out->set_subtask_id(unplannable.subtask_id);
    out->set_reason(unplannable.reason);
    spdlog::info("PlanRound: {}", unplannable.reason);
  }
  *response->mutable_trajectory() = ToProto(plan->trajectory, plan->round);
  response->set_single_arm_fallback(plan->single_arm_fallback);
  response->set_fallback_reason(plan->reason);
  response->set_rounds_lower_bound(static_cast<uint32_t>(plan->lower_bound.with_pipelining()));
  response->set_scheduled_rounds_remaining(static_cast<uint32_t>(plan->planned_rounds));
  response->set_cost_m(cost);
  // round_request->subtasks already leaves out the failed subtasks and those behind them.
  absl::StatusOr<GroundingCandidates> next = FindGroundingCandidates(round_request->subtasks, done_after);
  if (!next.ok()) return Fail(next.status());
  for (const std::string& id : next->candidates) response->add_next_grounding_candidate_ids(id);
  cv1::PlanStats* stats = response->mutable_stats();
  stats->set_candidates_tried(static_cast<uint32_t>(plan->rejected_pairs.size() + 1));
  stats->set_candidates_infeasible(static_cast<uint32_t>(plan->rejected_pairs.size()));
  stats->set_planning_time_s(absl::ToDoubleSeconds(absl::Now() - start));
  return grpc::Status::OK;
}

grpc::Status CoordinationServiceImpl::PlanSchedule(grpc::ServerContext*, const cv1::PlanScheduleRequest* request,
                                                   cv1::PlanScheduleResponse* response) {
  absl::StatusOr<std::vector<domain::Subtask>> subtasks = domain::FromProto(request->dag(), "dag");
  if (!subtasks.ok()) return Fail(subtasks.status());
  absl::StatusOr<AllocationMode> mode = FromProto(request->allocation_mode());
  if (!mode.ok()) return Fail(mode.status());
  const std::vector<std::string> done(request->done_subtask_ids().begin(), request->done_subtask_ids().end());
  const std::set<std::string> done_set(done.begin(), done.end());
  absl::StatusOr<std::vector<PickPlaceAction>> actions = FromProto(request->actions());
  if (!actions.ok()) return Fail(actions.status());
  absl::StatusOr<std::vector<ArmJointState>> arms = FromProto(request->arms(), {});
  if (!arms.ok()) return Fail(arms.status());

  SchedulingProblem problem;
  problem.done = done;
  std::vector<const cell::CellArm*> cell_arms;
  for (const ArmJointState& arm : *arms) {
    absl::StatusOr<const cell::CellArm*> cell_arm = cell_->FindArm(arm.name);
    if (!cell_arm.ok()) return Fail(cell_arm.status());
    if (arm.joints_rad.size() != (*cell_arm)->robot->dof()) {
      return Fail(absl::InvalidArgumentError(absl::StrCat("arms: joints of ", arm.name, " have the wrong size")));
    }
    cell_arms.push_back(*cell_arm);
    problem.arms.push_back({arm.name, (*cell_arm)->ToolPoseInWorld(arm.joints_rad).translation(),
                            (*cell_arm)->base_in_world.translation()});
  }
  for (const domain::Subtask& s : *subtasks) {
    SchedulingTask task;
    task.id = s.id;
    task.predecessors = s.predecessors;
    task.simultaneity_group = s.simultaneity_group;
    auto action = std::find_if(actions->begin(), actions->end(),
                               [&](const PickPlaceAction& a) { return a.subtask_id == s.id; });
    if (action == actions->end()) {
      if (done_set.count(s.id) == 0) {
        return Fail(absl::InvalidArgumentError(absl::StrCat("actions: no action for remaining subtask ", s.id)));
      }
      task.reachable_by_arm.assign(problem.arms.size(), true);
    } else {
      task.pick_position_m = action->pick_position_m;
      task.place_position_m = action->place_position_m;
      for (size_t a = 0; a < cell_arms.size(); ++a) {
        const Eigen::VectorXd& seed = (*arms)[a].joints_rad;
        const bool pick = cell_arms[a]->SolveIkInWorld(robot::TopDownToolPose(action->pick_position_m, action->pick_yaw_rad), seed).ok();
        const bool place = cell_arms[a]->SolveIkInWorld(robot::TopDownToolPose(action->place_position_m, action->place_yaw_rad), seed).ok();
        task.reachable_by_arm.push_back(pick && place);
        // Per endpoint too: a pick only one arm reaches and a place only the other is a relay task (two legs).
        task.pick_reachable_by_arm.push_back(pick);
        task.place_reachable_by_arm.push_back(place);
      }
    }
    problem.tasks.push_back(std::move(task));
  }
  SchedulerOptions options = options_.planner.scheduler;
  options.mode = *mode;
  absl::StatusOr<Schedule> schedule = coordinator::PlanSchedule(problem, options);
  if (!schedule.ok()) return Fail(schedule.status());
  absl::StatusOr<RoundsLowerBound> bound = ComputeRoundsLowerBound(problem);
  if (!bound.ok()) return Fail(bound.status());
  double cost = 0.0;
  for (const ScheduledRound& round : schedule->rounds) {
    cv1::ScheduledRound* out = response->add_rounds();
    for (const ScheduledAction& action : round.actions) {
      *out->add_assignments() = ToProto(action);
      cost += action.cost_m;
    }
  }
  response->set_rounds_lower_bound(static_cast<uint32_t>(bound->with_pipelining()));
  response->set_cost_m(cost);
  return grpc::Status::OK;
}

}  // namespace exs2d::coordinator
