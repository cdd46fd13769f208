#include "services/arm_gateway/arm_gateway_service.h"

#include <atomic>
#include <optional>
#include <random>
#include <thread>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/synchronization/notification.h"
#include "common/domain_proto/proto_domain.h"
#include "common/geometry/proto_geometry.h"
#include "common/grpc_status/grpc_status.h"
#include "common/logging/log_context.h"
#include "common/server/audit_interceptor.h"
#include "common/server/peer_rate_limiter.h"
#include "common/status/status_macros.h"
#include "services/arm_gateway/arm_gateway_conversions.h"
#include "spdlog/spdlog.h"

namespace exs2d::arm_gateway {
namespace {

grpc::Status Fail(const absl::Status& status) { return ToGrpcStatus(status); }

common::v1::Box ToProtoBox(const cell::BoxConfig& box) {
  common::v1::Box out;
  out.set_id(box.name);
  *out.mutable_pose() = geometry::ToProto(box.pose_in_world);
  *out.mutable_size_m() = geometry::ToProto(Eigen::Vector3d(box.size_m));
  return out;
}

const char* OutcomeName(ArmOutcome outcome) {
  switch (outcome) {
    case ArmOutcome::kCompleted: return "completed";
    case ArmOutcome::kStopped: return "stopped";
    case ArmOutcome::kFaulted: return "faulted";
    case ArmOutcome::kIdle: return "idle";
  }
  return "unknown";
}

// Per-arm outcome of every executed round, the round's motion time, and the default world's arm state (the
// hardware cell's arms, or the sim's default world): 1 for the state the arm is in, 0 for the others.
void RecordRound(const std::string& world_id, const RoundResult& result) {
  metrics::MetricRegistry& registry = metrics::MetricRegistry::Default();
  static metrics::MetricFamily<metrics::Counter>& outcomes = registry.AddCounter(
      "exs2d_arm_round_outcomes_total", "Arm outcomes of executed rounds (faulted = an arm fault).",
      {"arm", "outcome"});
  static metrics::MetricFamily<metrics::Histogram>& motion = registry.AddHistogram(
      "exs2d_arm_round_motion_seconds", "Motion time of executed rounds on the shared clock, seconds.", {},
      metrics::LatencyBucketsSeconds());
  static metrics::MetricFamily<metrics::Gauge>& state =
      registry.AddGauge("exs2d_arm_state", "Default world: 1 for the state each arm is in.", {"arm", "state"});
  motion.Get().Observe(result.motion_time_s);
  for (const ArmRoundResult& arm : result.arms) {
    outcomes.WithLabels({arm.arm, OutcomeName(arm.outcome)}).Increment();
    if (!world_id.empty()) continue;
    const ArmStatus& s = arm.final_state;
    const char* now = s.e_stopped ? "e_stopped" : s.faulted ? "faulted" : s.moving ? "moving" : "ready";
    for (const char* name : {"ready", "moving", "faulted", "e_stopped"}) {
      state.WithLabels({arm.arm, name}).Set(std::string(name) == now ? 1 : 0);
    }
  }
}

// 8 hex digits from the OS's entropy source and the clock: a gateway restarted within the same second, or on
// a machine whose random_device is deterministic, still draws another prefix.
std::string DrawWorldIdBoot() {
  std::random_device device;
  const uint64_t clock = static_cast<uint64_t>(absl::ToUnixNanos(absl::Now()));
  const uint64_t mixed = (static_cast<uint64_t>(device()) << 32 | device()) ^ clock ^ (clock >> 29);
  return absl::StrFormat("%08x", static_cast<uint32_t>(mixed ^ (mixed >> 32)));
}

}  // namespace

std::string ArmGatewayServiceImpl::ClientIdentity(const grpc::ServerContext& context) {
  // The same token fingerprint as the audit log and the same per-address key as the refused-call limiter
  // (common/server), so one client reads the same in all three.
  const auto& metadata = context.client_metadata();
  if (auto it = metadata.find("authorization"); it != metadata.end()) {
    const std::string token = TokenFingerprint(absl::string_view(it->second.data(), it->second.size()));
    if (token != "token:none") return token;
  }
  // "ipv4:127.0.0.1:40522" -> "127.0.0.1": the port changes with every connection, the host does not.
  return PeerRateLimiter::PeerHost(context.peer());
}

ArmGatewayServiceImpl::ArmGatewayServiceImpl(std::shared_ptr<const cell::CellModel> cell,
                                             std::unique_ptr<ArmBackend> default_world,
                                             std::unique_ptr<WorldFactory> factory,
                                             std::unique_ptr<TrajectoryValidator> validator, GatewayOptions options)
    : cell_(std::move(cell)),
      factory_(std::move(factory)),
      validator_(std::move(validator)),
      options_(std::move(options)) {
  for (const cell::CellArm& arm : cell_->arms()) {
    std::vector<std::string> names;
    for (const robot::JointInfo& joint : arm.robot->joints()) names.push_back(joint.name);
    joint_names_[arm.name] = std::move(names);
  }
  world_id_boot_ = options_.world_id_boot.empty() ? DrawWorldIdBoot() : options_.world_id_boot;
  auto world = std::make_shared<World>();
  world->backend = std::move(default_world);
  {
    absl::MutexLock lock(&mutex_);
    worlds_[""] = std::move(world);
  }
  if (factory_ != nullptr && options_.world_idle_timeout_s > 0) {
    const absl::Duration period =
        std::min(absl::Seconds(options_.world_idle_timeout_s) / 4, absl::Seconds(10));
    reaper_ = std::thread([this, period] {
      while (!stop_reaper_.WaitForNotificationWithTimeout(period)) {
        const int reaped = ReapIdleWorlds();
        if (reaped > 0) spdlog::info("reaped {} idle world(s)", reaped);
      }
    });
  }
  worlds_gauge_ = metrics::MetricRegistry::Default().AddGaugeCallback(
      "exs2d_arm_gateway_worlds", "Worlds alive in this gateway (the default world included).", {}, {}, [this] {
        absl::MutexLock lock(&mutex_);
        return static_cast<double>(worlds_.size());
      });
}

ArmGatewayServiceImpl::~ArmGatewayServiceImpl() {
  stop_reaper_.Notify();
  if (reaper_.joinable()) reaper_.join();
}

absl::StatusOr<std::shared_ptr<ArmGatewayServiceImpl::World>> ArmGatewayServiceImpl::FindWorld(
    const std::string& world_id) const {
  absl::MutexLock lock(&mutex_);
  auto it = worlds_.find(world_id);
  if (it == worlds_.end()) return absl::NotFoundError(absl::StrCat("world_id: no world \"", world_id, "\""));
  it->second->last_used = options_.clock();
  return it->second;
}

int ArmGatewayServiceImpl::ReapIdleWorlds() {
  if (factory_ == nullptr || options_.world_idle_timeout_s <= 0) return 0;
  std::vector<std::pair<std::string, std::shared_ptr<World>>> idle;
  {
    absl::MutexLock lock(&mutex_);
    const absl::Time cutoff = options_.clock() - absl::Seconds(options_.world_idle_timeout_s);
    for (auto it = worlds_.begin(); it != worlds_.end();) {
      World& world = *it->second;
      // TryLock: a world executing a round is in use however long the round lasts.
      if (it->first.empty() || world.last_used >= cutoff || !world.round_mutex.TryLock()) {
        ++it;
        continue;
      }
      world.round_mutex.Unlock();
      idle.emplace_back(it->first, std::move(it->second));
      it = worlds_.erase(it);
    }
  }
  for (auto& [id, world] : idle) {
    spdlog::info("world {} of {} idle for over {} s: deleted", id, world->owner,
                 options_.world_idle_timeout_s);
    world->backend->EmergencyStop("world reaped: idle").IgnoreError();
  }
  return static_cast<int>(idle.size());
}

absl::StatusOr<SimulatedWorld*> ArmGatewayServiceImpl::FindSimulatedWorld(const std::string& world_id,
                                                                          std::shared_ptr<World>* holder) const {
  ASSIGN_OR_RETURN(*holder, FindWorld(world_id));
  auto* simulated = dynamic_cast<SimulatedWorld*>((*holder)->backend.get());
  if (simulated == nullptr) {
    return absl::FailedPreconditionError(absl::StrCat("the \"", (*holder)->backend->backend_name(),
                                                      "\" backend is not a simulation: no episodes or rewards"));
  }
  return simulated;
}

grpc::Status ArmGatewayServiceImpl::ListArms(grpc::ServerContext*, const arm::v1::ListArmsRequest* request,
                                             arm::v1::ListArmsResponse* response) {
  auto world = FindWorld(request->world_id());
  if (!world.ok()) return Fail(world.status());
  auto states = (*world)->backend->GetArmStates();
  if (!states.ok()) return Fail(states.status());
  for (const ArmStatus& state : *states) *response->add_arms() = ToProto(state);
  return grpc::Status::OK;
}

grpc::Status ArmGatewayServiceImpl::GetArmState(grpc::ServerContext*, const arm::v1::GetArmStateRequest* request,
                                                arm::v1::GetArmStateResponse* response) {
  auto world = FindWorld(request->world_id());
  if (!world.ok()) return Fail(world.status());
  auto states = (*world)->backend->GetArmStates();
  if (!states.ok()) return Fail(states.status());
  for (const ArmStatus& state : *states) {
    if (state.name == request->arm()) {
      *response->mutable_state() = ToProto(state);
      return grpc::Status::OK;
    }
  }
  return Fail(absl::NotFoundError(absl::StrCat("arm: no arm \"", request->arm(), "\"")));
}

grpc::Status ArmGatewayServiceImpl::Capture(grpc::ServerContext*, const arm::v1::CaptureRequest* request,
                                            arm::v1::CaptureResponse* response) {
  auto world = FindWorld(request->world_id());
  if (!world.ok()) return Fail(world.status());
  auto frame = (*world)->backend->Capture();
  if (!frame.ok()) return Fail(frame.status());
  auto observation = ToProto(*frame, request->color_encoding(), request->depth_encoding(), options_.cell_id,
                             request->world_id());
  if (!observation.ok()) return Fail(observation.status());
  *response->mutable_observation() = std::move(*observation);
  return grpc::Status::OK;
}

grpc::Status ArmGatewayServiceImpl::ExecuteRound(grpc::ServerContext* context,
                                                 const arm::v1::ExecuteRoundRequest* request,
                                                 grpc::ServerWriter<arm::v1::ExecuteRoundResponse>* writer) {
  ScopedLogContext log_context("round", request->round_id());
  auto world = FindWorld(request->world_id());
  if (!world.ok()) return Fail(world.status());
  if (!(request->settle_timeout_s() >= 0 && request->settle_timeout_s() <= 60)) {
    return Fail(absl::InvalidArgumentError("settle_timeout_s: must be in [0, 60] seconds"));
  }
  auto command = FromProto(request->trajectory(), joint_names_, request->settle_timeout_s());
  if (!command.ok()) return Fail(command.status());
  for (int i = 0; i < request->scene_objects_size(); ++i) {
    absl::StatusOr<domain::SceneObject> object =
        domain::FromProto(request->scene_objects(i), absl::StrCat("scene_objects[", i, "]"));
    if (!object.ok()) return Fail(object.status());
    command->scene_objects.push_back(*std::move(object));
  }
  auto states = (*world)->backend->GetArmStates();
  if (!states.ok()) return Fail(states.status());
  for (const ArmMotion& motion : command->arms) {
    for (const ArmStatus& state : *states) {
      if (state.name == motion.arm && (state.e_stopped || state.faulted)) {
        return Fail(absl::FailedPreconditionError(absl::StrCat("arm ", motion.arm, " is ",
                                                               state.e_stopped ? "e-stopped" : "faulted", ": ",
                                                               state.fault_reason, "; call ResetFault")));
      }
    }
  }
  if (absl::Status safe = validator_->Validate(*command, *states); !safe.ok()) {
    spdlog::warn("refused round {}: {}", request->round_id(), std::string(safe.message()));
    return Fail(safe);
  }
  World& w = **world;
  if (!w.round_mutex.TryLock()) {
    return Fail(absl::FailedPreconditionError("world is executing another round"));
  }
  // Watchdog: a broken stream, a client cancel or a passed deadline stops the arms.
  std::atomic<bool> cancel{false};
  absl::Notification round_done;
  std::thread watchdog([&] {
    const absl::Duration period = absl::Seconds(options_.watchdog_period_s);
    while (!round_done.WaitForNotificationWithTimeout(period)) {
      if (context->IsCancelled()) {
        cancel.store(true);
        spdlog::warn("execute stream of round {} broke: stopping the arms", request->round_id());
        return;
      }
    }
  });
  uint64_t sequence = 0;
  double last_progress = -1e9;
  auto progress = [&](const RoundProgress& p) {
    // Checked on every backend callback (sim: every 50 ms of simulated time), not only by the wall-clock
    // watchdog: a fast simulation must stop within a fraction of its own second.
    if (context->IsCancelled()) cancel.store(true);
    if (p.elapsed_s - last_progress < options_.progress_period_s) return;
    last_progress = p.elapsed_s;
    arm::v1::ExecuteRoundResponse event;
    event.set_round_id(request->round_id());
    event.set_sequence(++sequence);
    *event.mutable_progress() = ToProto(p);
    if (!writer->Write(event)) cancel.store(true);
  };
  absl::StatusOr<RoundResult> result = w.backend->ExecuteRound(*command, cancel, progress);
  round_done.Notify();
  watchdog.join();
  w.round_mutex.Unlock();
  {
    absl::MutexLock lock(&mutex_);
    w.last_used = options_.clock();  // A round longer than the idle timeout leaves the world fresh.
  }
  if (!result.ok()) return Fail(result.status());
  RecordRound(request->world_id(), *result);
  arm::v1::ExecuteRoundResponse event;
  event.set_round_id(request->round_id());
  event.set_sequence(++sequence);
  *event.mutable_result() = ToProto(*result);
  writer->Write(event);
  if (cancel.load()) return Fail(absl::CancelledError("round stopped: the execute stream broke"));
  return grpc::Status::OK;
}

grpc::Status ArmGatewayServiceImpl::Stop(grpc::ServerContext*, const arm::v1::StopRequest* request,
                                         arm::v1::StopResponse* response) {
  auto world = FindWorld(request->world_id());
  if (!world.ok()) return Fail(world.status());
  const std::string reason = request->reason().empty() ? "e-stop" : request->reason();
  absl::Status stopped = (*world)->backend->EmergencyStop(reason);
  auto states = (*world)->backend->GetArmStates();
  if (states.ok()) {
    for (const ArmStatus& state : *states) *response->add_arms() = ToProto(state);
  }
  if (!stopped.ok()) return Fail(stopped);
  return grpc::Status::OK;
}

grpc::Status ArmGatewayServiceImpl::ResetFault(grpc::ServerContext*, const arm::v1::ResetFaultRequest* request,
                                               arm::v1::ResetFaultResponse* response) {
  auto world = FindWorld(request->world_id());
  if (!world.ok()) return Fail(world.status());
  if (absl::Status reset = (*world)->backend->ResetFault(request->arm()); !reset.ok()) return Fail(reset);
  auto states = (*world)->backend->GetArmStates();
  if (!states.ok()) return Fail(states.status());
  for (const ArmStatus& state : *states) *response->add_arms() = ToProto(state);
  return grpc::Status::OK;
}

grpc::Status ArmGatewayServiceImpl::GetCellModel(grpc::ServerContext*, const arm::v1::GetCellModelRequest* request,
                                                 arm::v1::GetCellModelResponse* response) {
  auto world = FindWorld(request->world_id());
  if (!world.ok()) return Fail(world.status());
  const cell::CellConfig& config = cell_->config();
  response->set_cell_id(options_.cell_id);
  response->set_backend(std::string((*world)->backend->backend_name()));
  response->set_urdf(options_.urdf_text);
  for (const cell::CellArm& arm : cell_->arms()) {
    arm::v1::ArmModel* model = response->add_arms();
    model->set_name(arm.name);
    *model->mutable_base_pose() = geometry::ToProto(arm.base_in_world);
    for (const robot::JointInfo& joint : arm.robot->joints()) {
      model->add_joint_names(joint.name);
      model->add_joint_lower_limits_rad(joint.lower);
      model->add_joint_upper_limits_rad(joint.upper);
      model->add_joint_speed_limits_rad_per_s(joint.max_velocity);
    }
    model->set_tool_frame(arm.robot->tool_frame());
    for (int i = 0; i < arm.park_joints.size(); ++i) model->add_park_joint_positions_rad(arm.park_joints[i]);
    *model->mutable_end_effector() = ToProto(arm.end_effector);
  }
  auto* w = response->mutable_workspace();
  w->set_x_min_m(config.workspace.x_min_m);
  w->set_x_max_m(config.workspace.x_max_m);
  w->set_y_min_m(config.workspace.y_min_m);
  w->set_y_max_m(config.workspace.y_max_m);
  w->set_z_min_m(0.0);
  w->set_z_max_m(config.workspace.z_max_m);
  *response->mutable_table() = ToProtoBox(config.table);
  for (const cell::BoxConfig& box : config.obstacles) *response->add_static_obstacles() = ToProtoBox(box);
  *response->mutable_camera_intrinsics() = geometry::ToProto(config.camera.intrinsics);
  *response->mutable_camera_pose() = geometry::ToProto(config.camera.camera_in_world());
  return grpc::Status::OK;
}

grpc::Status ArmGatewayServiceImpl::CreateWorld(grpc::ServerContext* context,
                                                const arm::v1::CreateWorldRequest* request,
                                                arm::v1::CreateWorldResponse* response) {
  if (factory_ == nullptr) {
    return Fail(absl::FailedPreconditionError("this arm gateway serves one hardware cell: no worlds to create"));
  }
  // Idle worlds go before the quotas are judged: a client whose tasks died does not stay locked out.
  ReapIdleWorlds();
  const std::string owner = ClientIdentity(*context);
  std::string id = request->world_id();
  {
    absl::MutexLock lock(&mutex_);
    if (!id.empty() && worlds_.count(id) != 0) {
      return Fail(absl::AlreadyExistsError(absl::StrCat("world_id: \"", id, "\" exists")));
    }
    int creating = 0;
    for (const auto& [who, count] : creating_) creating += count;
    // worlds_ holds the default world too: max_worlds created worlds besides it.
    if (static_cast<int>(worlds_.size()) - 1 + creating >= options_.max_worlds) {
      return Fail(absl::ResourceExhaustedError(
          absl::StrCat("sim.max_worlds: the gateway holds its ", options_.max_worlds, " worlds")));
    }
    int owned = creating_[owner];
    for (const auto& [world_id, world] : worlds_) owned += world->owner == owner ? 1 : 0;
    if (owned >= options_.max_worlds_per_client) {
      return Fail(absl::ResourceExhaustedError(
          absl::StrCat("sim.max_worlds_per_client: client ", owner, " holds ", owned,
                       " worlds, the quota is ", options_.max_worlds_per_client,
                       " (DeleteWorld one, or let it go idle for ", options_.world_idle_timeout_s, " s)")));
    }
    while (id.empty() || worlds_.count(id) != 0) id = absl::StrCat("w", world_id_boot_, "-", next_world_++);
    ++creating_[owner];
  }
  auto backend = factory_->CreateWorld();
  absl::MutexLock lock(&mutex_);
  if (--creating_[owner] == 0) creating_.erase(owner);
  if (!backend.ok()) return Fail(backend.status());
  auto world = std::make_shared<World>();
  world->backend = std::move(*backend);
  world->owner = owner;
  world->last_used = options_.clock();
  if (!worlds_.emplace(id, std::move(world)).second) {
    return Fail(absl::AlreadyExistsError(absl::StrCat("world_id: \"", id, "\" exists")));
  }
  spdlog::info("world {} created for {}", id, owner);
  response->set_world_id(id);
  return grpc::Status::OK;
}

grpc::Status ArmGatewayServiceImpl::DeleteWorld(grpc::ServerContext* context,
                                                const arm::v1::DeleteWorldRequest* request,
                                                arm::v1::DeleteWorldResponse*) {
  if (request->world_id().empty()) return Fail(absl::InvalidArgumentError("world_id: the default world stays"));
  const std::string caller = ClientIdentity(*context);
  std::shared_ptr<World> world;
  {
    absl::MutexLock lock(&mutex_);
    auto it = worlds_.find(request->world_id());
    if (it == worlds_.end()) {
      return Fail(absl::NotFoundError(absl::StrCat("world_id: no world \"", request->world_id(), "\"")));
    }
    if (it->second->owner != caller) {
      return Fail(absl::PermissionDeniedError(
          absl::StrCat("world_id: world \"", request->world_id(), "\" belongs to another client")));
    }
    world = std::move(it->second);
    worlds_.erase(it);
  }
  // A round still running in it stops; the world is freed when that round's call lets go of it.
  world->backend->EmergencyStop("world deleted").IgnoreError();
  return grpc::Status::OK;
}

grpc::Status ArmGatewayServiceImpl::ResetWorld(grpc::ServerContext*, const arm::v1::ResetWorldRequest* request,
                                               arm::v1::ResetWorldResponse* response) {
  if (request->family().empty()) return Fail(absl::InvalidArgumentError("family: required"));
  if (request->split() == arm::v1::TASK_SPLIT_UNSPECIFIED || !arm::v1::TaskSplit_IsValid(request->split())) {
    return Fail(absl::InvalidArgumentError("split: must be TRAIN or EVAL"));
  }
  std::shared_ptr<World> holder;
  auto world = FindSimulatedWorld(request->world_id(), &holder);
  if (!world.ok()) return Fail(world.status());
  if (!holder->round_mutex.TryLock()) return Fail(absl::FailedPreconditionError("world is executing a round"));
  auto episode = (*world)->ResetEpisode(request->family(), request->seed(), request->split() == arm::v1::TASK_SPLIT_EVAL);
  holder->round_mutex.Unlock();
  if (!episode.ok()) return Fail(episode.status());
  ToProto(*episode, response);
  return grpc::Status::OK;
}

grpc::Status ArmGatewayServiceImpl::EvaluateWorld(grpc::ServerContext*, const arm::v1::EvaluateWorldRequest* request,
                                                  arm::v1::EvaluateWorldResponse* response) {
  std::shared_ptr<World> holder;
  auto world = FindSimulatedWorld(request->world_id(), &holder);
  if (!world.ok()) return Fail(world.status());
  auto score = (*world)->Evaluate();
  if (!score.ok()) return Fail(score.status());
  ToProto(*score, response);
  return grpc::Status::OK;
}

grpc::Status ArmGatewayServiceImpl::GetWorldTruth(grpc::ServerContext*, const arm::v1::GetWorldTruthRequest* request,
                                                  arm::v1::GetWorldTruthResponse* response) {
  std::optional<domain::Subtask> subtask;
  if (request->has_subtask()) {
    absl::StatusOr<domain::Subtask> parsed = domain::FromProto(request->subtask(), "subtask");
    if (!parsed.ok()) return Fail(parsed.status());
    subtask = *std::move(parsed);
  }
  std::shared_ptr<World> holder;
  auto world = FindSimulatedWorld(request->world_id(), &holder);
  if (!world.ok()) return Fail(world.status());
  auto truth = (*world)->GetTruth(subtask.has_value() ? &*subtask : nullptr);
  if (!truth.ok()) return Fail(truth.status());
  ToProto(*truth, response);
  return grpc::Status::OK;
}

}  // namespace exs2d::arm_gateway
