#include "services/arm_gateway/backends/sim/gateway_sim_backend.h"

#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/backends/sim/frame_observation.h"
#include "services/arm_gateway/backends/sim/sim_task_episode.h"
#include "sim/tasks/episode_evaluator.h"
#include "sim/tasks/oracle.h"
#include "sim/tasks/scene_text.h"

namespace exs2d::arm_gateway::sim {
namespace {

Eigen::Isometry3d ToIsometry(const Pose& pose) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = pose.orientation.normalized().toRotationMatrix();
  out.translation() = pose.position_m;
  return out;
}

Eigen::VectorXd ToVector(const std::vector<double>& values) {
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

}  // namespace

absl::StatusOr<std::unique_ptr<GatewaySimBackend>> GatewaySimBackend::Create(const SimWorldConfig& config,
                                                                            const tasks::Workspace& workspace) {
  RETURN_IF_ERROR(tasks::ValidateWorkspace(workspace));
  ASSIGN_OR_RETURN(std::unique_ptr<SimWorld> world, SimWorld::Create(config));
  return std::unique_ptr<GatewaySimBackend>(new GatewaySimBackend(std::move(world), workspace));
}

GatewaySimBackend::GatewaySimBackend(std::unique_ptr<SimWorld> world, tasks::Workspace workspace)
    : world_(std::move(world)), workspace_(workspace), arm_infos_(world_->ArmInfos()) {}

std::vector<ArmStatus> GatewaySimBackend::ToStatus(const std::vector<ArmState>& states) const {
  std::vector<ArmStatus> out;
  const bool latched = world_->stop_latched();
  for (size_t i = 0; i < states.size(); ++i) {
    const ArmState& s = states[i];
    ArmStatus status;
    status.name = s.name;
    for (const SimArmInfo& info : arm_infos_) {
      if (info.name == s.name) status.joint_names = info.joint_names;
    }
    status.joint_positions_rad = ToVector(s.positions_rad);
    status.joint_velocities_rad_per_s = ToVector(s.velocities_rad_per_s);
    status.tool_pose_world = ToIsometry(s.tool_pose);
    status.gripper = !s.suction_on ? GripperStatus::kReleased
                                   : (s.held_object_id.empty() ? GripperStatus::kSuctionOn : GripperStatus::kHolding);
    status.held_object_id = s.held_object_id;
    status.moving = s.moving;
    status.faulted = s.faulted;
    status.fault_reason = s.fault_reason;
    status.e_stopped = latched;
    if (latched) status.fault_reason = s.faulted ? absl::StrCat("e-stop latched; ", s.fault_reason) : "e-stop latched";
    out.push_back(std::move(status));
  }
  return out;
}

absl::StatusOr<std::vector<ArmStatus>> GatewaySimBackend::GetArmStates() { return ToStatus(world_->ArmStates()); }

absl::StatusOr<CapturedFrame> GatewaySimBackend::Capture() {
  ASSIGN_OR_RETURN(RgbdFrame frame, world_->Capture());
  return ObservationOf(frame);
}

absl::StatusOr<arm_gateway::RoundResult> GatewaySimBackend::ExecuteRound(const arm_gateway::RoundCommand& command,
                                                                         const std::atomic<bool>& cancel,
                                                                         const arm_gateway::ProgressCallback& progress) {
  if (world_->stop_latched()) {
    absl::MutexLock lock(&mutex_);
    return absl::FailedPreconditionError(absl::StrCat("e-stop latched (", stop_reason_, "); call ResetFault"));
  }
  sim::RoundCommand sim_command;
  sim_command.max_settle_time_s = command.settle_timeout_s;
  for (const ArmMotion& motion : command.arms) {
    sim::ArmTrajectory trajectory;
    trajectory.arm = motion.arm;
    for (const TrajectoryWaypoint& w : motion.waypoints) {
      trajectory.waypoints.push_back({w.time_s, std::vector<double>(w.positions_rad.data(),
                                                                     w.positions_rad.data() + w.positions_rad.size())});
    }
    sim_command.trajectories.push_back(std::move(trajectory));
    for (const GripperAction& g : motion.gripper_actions) {
      sim_command.suction_events.push_back({g.time_s, motion.arm, g.suction_on});
    }
  }
  std::sort(sim_command.suction_events.begin(), sim_command.suction_events.end(),
            [](const SuctionEvent& a, const SuctionEvent& b) { return a.time_s < b.time_s; });
  sim::ProgressCallback sim_progress;
  if (progress) {
    sim_progress = [this, &progress](const sim::RoundProgress& p) {
      arm_gateway::RoundProgress out;
      out.elapsed_s = p.round_time_s;
      out.arms = ToStatus(p.arms);
      progress(out);
    };
  }
  ASSIGN_OR_RETURN(sim::RoundResult result, world_->ExecuteRound(sim_command, sim_progress, &cancel));
  arm_gateway::RoundResult out;
  out.motion_time_s = result.motion_time_s;
  out.settle_time_s = result.settle_time_s;
  const std::vector<ArmStatus> finals = ToStatus(result.arms);
  for (const ArmStatus& final_state : finals) {
    ArmRoundResult arm;
    arm.arm = final_state.name;
    const bool moved = std::any_of(command.arms.begin(), command.arms.end(),
                                   [&](const ArmMotion& m) { return m.arm == final_state.name; });
    // A commanded arm that is faulted now faulted in this round: the world refuses rounds moving a faulted arm.
    arm.outcome = !moved                ? ArmOutcome::kIdle
                  : final_state.faulted ? ArmOutcome::kFaulted
                  : result.stopped      ? ArmOutcome::kStopped
                                        : ArmOutcome::kCompleted;
    if (arm.outcome == ArmOutcome::kFaulted) {
      arm.reason = final_state.fault_reason;
    } else if (result.stopped) {
      arm.reason = world_->stop_latched() ? "e-stop" : "round cancelled";
    }
    arm.holding_object = !final_state.held_object_id.empty();
    arm.held_object_id = final_state.held_object_id;
    arm.final_state = final_state;
    out.arms.push_back(std::move(arm));
  }
  return out;
}

absl::Status GatewaySimBackend::EmergencyStop(absl::string_view reason) {
  world_->LatchStop();
  absl::MutexLock lock(&mutex_);
  stop_reason_ = std::string(reason);
  return absl::OkStatus();
}

absl::Status GatewaySimBackend::ResetFault(absl::string_view arm) {
  if (!arm.empty() && std::none_of(arm_infos_.begin(), arm_infos_.end(),
                                   [&](const SimArmInfo& info) { return info.name == arm; })) {
    return absl::NotFoundError(absl::StrCat("arm: no arm \"", arm, "\""));
  }
  // The e-stop latch is per world: clearing it for one arm clears it for the cell.
  world_->ClearStopLatch();
  // An injected fault is not cleared by ResetFault: it lasts until the world is reset (sim.fault_injection).
  for (const ArmState& state : world_->ArmStates()) {
    if (state.faulted && (arm.empty() || state.name == arm)) {
      return absl::FailedPreconditionError(
          absl::StrCat("arm ", state.name, " stays faulted until the world is reset: ", state.fault_reason));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<EpisodeInfo> GatewaySimBackend::ResetEpisode(const std::string& family, uint64_t seed,
                                                            bool eval_split) {
  absl::StatusOr<tasks::Episode> episode = ResetWorldToTask(
      *world_, family, seed, eval_split ? tasks::Split::kEval : tasks::Split::kTrain, workspace_);
  if (absl::IsNotFound(episode.status())) {
    return absl::InvalidArgumentError(absl::StrCat("family: ", episode.status().message()));
  }
  if (!episode.ok()) return episode.status();
  world_->ClearStopLatch();
  EpisodeInfo info;
  info.family = family;
  info.seed = seed;
  info.eval_split = eval_split;
  info.instruction = episode->instruction;
  info.ground_truth = episode->subtasks;
  info.max_rounds = episode->max_rounds;
  absl::MutexLock lock(&mutex_);
  episode_ = std::move(*episode);
  return info;
}

absl::StatusOr<EpisodeScore> GatewaySimBackend::Evaluate() {
  absl::MutexLock lock(&mutex_);
  if (!episode_.has_value()) return absl::FailedPreconditionError("no episode: call ResetWorld first");
  ASSIGN_OR_RETURN(tasks::EpisodeEvaluation evaluation,
                   tasks::EvaluateEpisode(*episode_, ObjectPoseMapOf(world_->ObjectStates())));
  EpisodeScore score;
  score.reward = evaluation.reward;
  for (const tasks::ObjectGoalResult& goal : evaluation.details) {
    GoalScore g;
    g.object_id = goal.object_id;
    g.credit = goal.credit;
    g.satisfied = goal.satisfied;
    g.detail = goal.reason;
    score.goals.push_back(std::move(g));
  }
  // Weights: each goal's share of the episode (equal shares, as the families define them).
  for (GoalScore& g : score.goals) g.weight = score.goals.empty() ? 0.0 : 1.0 / score.goals.size();
  return score;
}

absl::StatusOr<std::unique_ptr<ArmBackend>> GatewaySimWorldFactory::CreateWorld() {
  ASSIGN_OR_RETURN(std::unique_ptr<GatewaySimBackend> world, GatewaySimBackend::Create(config_, workspace_));
  return std::unique_ptr<ArmBackend>(std::move(world));
}

namespace {

bool SameRef(const domain::ObjectRef& a, const domain::ObjectRef& b) {
  return a.category == b.category && a.color == b.color && a.label == b.label;
}

// Words two subtask texts share (case-insensitive): what tells apart ground-truth subtasks that pick and
// place the same objects (the tray's "left handle" and "right handle").
int SharedWords(absl::string_view a, absl::string_view b) {
  const std::vector<std::string> a_words = absl::StrSplit(absl::AsciiStrToLower(a), ' ', absl::SkipEmpty());
  const std::set<std::string> b_words = absl::StrSplit(absl::AsciiStrToLower(b), ' ', absl::SkipEmpty());
  std::set<std::string> shared;
  for (const std::string& word : a_words) {
    if (b_words.count(word) != 0) shared.insert(word);
  }
  return static_cast<int>(shared.size());
}

// Of `candidates` (in truth order), the one whose text shares most words with `subtask`'s; the first on a
// tie.
const domain::Subtask* ClosestText(const std::vector<const domain::Subtask*>& candidates,
                                   const domain::Subtask& subtask) {
  const domain::Subtask* best = nullptr;
  int best_shared = -1;
  for (const domain::Subtask* t : candidates) {
    const int shared = SharedWords(t->text, subtask.text);
    if (shared > best_shared) {
      best = t;
      best_shared = shared;
    }
  }
  return best;
}

// The ground-truth subtask a (generated) subtask stands for: by object ids (the ids GetTruth's scene hands
// out), preferring those whose target matches too; else by category, colour and label of pick and target.
// Several that pick and place the same objects (both handles of one tray) are told apart by their text.
const domain::Subtask* MatchGroundTruth(const std::vector<domain::Subtask>& truth, const domain::Subtask& subtask) {
  std::vector<const domain::Subtask*> by_ids;
  std::vector<const domain::Subtask*> by_pick;
  for (const domain::Subtask& t : truth) {
    if (subtask.pick.object_id.empty() || t.pick.object_id != subtask.pick.object_id) continue;
    if (!subtask.target.object_id.empty() && t.target.object_id == subtask.target.object_id)
      by_ids.push_back(&t);
    by_pick.push_back(&t);
  }
  if (!by_ids.empty()) return ClosestText(by_ids, subtask);
  if (!by_pick.empty()) return ClosestText(by_pick, subtask);
  std::vector<const domain::Subtask*> by_refs;
  for (const domain::Subtask& t : truth) {
    if (SameRef(t.pick, subtask.pick) && SameRef(t.target, subtask.target)) by_refs.push_back(&t);
  }
  return by_refs.empty() ? nullptr : ClosestText(by_refs, subtask);
}

}  // namespace

absl::StatusOr<WorldTruth> GatewaySimBackend::GetTruth(const domain::Subtask* subtask) {
  absl::MutexLock lock(&mutex_);
  if (!episode_.has_value()) return absl::FailedPreconditionError("no episode: call ResetWorld first");
  const tasks::ObjectPoseMap poses = ObjectPoseMapOf(world_->ObjectStates());
  WorldTruth truth;
  truth.scene = tasks::DescribeScene(*episode_, poses);
  if (subtask == nullptr) return truth;
  const domain::Subtask* match = MatchGroundTruth(episode_->subtasks, *subtask);
  if (match == nullptr) {
    return absl::NotFoundError(absl::StrCat("subtask: no ground-truth subtask picks \"",
                                            subtask->pick.object_id.empty() ? subtask->pick.description
                                                                            : subtask->pick.object_id,
                                            "\" (", subtask->text, ")"));
  }
  ASSIGN_OR_RETURN(tasks::OracleAction action, tasks::OracleActionFor(*episode_, match->id, poses));
  truth.has_action = true;
  truth.action.subtask_id = action.subtask_id;
  truth.action.object_id = action.object_id;
  truth.action.target_object_id = action.target_object_id;
  truth.action.pick_position_m = action.pick_position_m;
  truth.action.pick_yaw_rad = action.pick_yaw_rad;
  truth.action.place_position_m = action.place_position_m;
  truth.action.place_yaw_rad = action.place_yaw_rad;
  return truth;
}

}  // namespace exs2d::arm_gateway::sim
