#include "services/orchestrator/task_runner.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <future>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/client/call_context.h"
#include "common/geometry/angles.h"
#include "common/grpc_status/grpc_status.h"
#include "common/image/image_codec.h"
#include "common/logging/log_context.h"
#include "common/observation/proto_observation.h"
#include "common/status/status_macros.h"
#include "google/protobuf/util/message_differencer.h"
#include "google/protobuf/util/time_util.h"
#include "services/orchestrator/group_check.h"
#include "services/orchestrator/recording/task_recorder.h"
#include "spdlog/spdlog.h"

namespace exs2d::orchestrator {
namespace {

// Ravens' "done" threshold: on a simulated cell a task whose every subtask was verified on camera is
// SUCCEEDED only when the cell's own evaluation (EvaluateWorld) reaches it too.
constexpr double kSimulatedDoneReward = 0.99;

// Why the simulated cell's evaluation falls short: its first goal not fully met ("kit_piece_2: yaw 41 deg
// off, > 15"), or the reward alone when no goal says why.
std::string EvaluationShortfall(const exs2d::arm::v1::EvaluateWorldResponse& evaluated) {
  for (const exs2d::arm::v1::GoalResult& goal : evaluated.goals()) {
    if (!goal.satisfied()) return absl::StrCat(goal.object_id(), ": ", goal.detail());
  }
  return "no goal names why";
}

// Trailing-metadata key of a failed PlanRound's serialized coordination.v1.PlanRoundFailure (the
// coordinator's coordination_conversions.h kPlanRoundFailureMetadataKey).
constexpr char kPlanRoundFailureMetadataKey[] = "exs2d-plan-round-failure-bin";

// What a failed PlanRound names in `trailers`: the subtask ids (none when it names none or cannot be read),
// and whether the failure lasts for the rest of the task (PlanRoundFailure.lasting).
struct PlanRoundNamed {
  std::vector<std::string> ids;
  bool lasting = false;
};
PlanRoundNamed NamedByPlanRoundFailure(const std::multimap<grpc::string_ref, grpc::string_ref>& trailers) {
  PlanRoundNamed named;
  auto it = trailers.find(kPlanRoundFailureMetadataKey);
  if (it == trailers.end()) return named;
  exs2d::coordination::v1::PlanRoundFailure failure;
  if (!failure.ParseFromArray(it->second.data(), static_cast<int>(it->second.size()))) return named;
  for (const exs2d::coordination::v1::UnplannableSubtask& subtask : failure.subtasks())
    named.ids.push_back(subtask.subtask_id());
  named.lasting = failure.lasting() && !named.ids.empty();
  return named;
}

namespace arm = exs2d::arm::v1;
namespace common = exs2d::common::v1;
namespace coordination = exs2d::coordination::v1;
namespace grounding = exs2d::grounding::v1;
namespace subtask = exs2d::subtask::v1;
using ::google::protobuf::util::MessageDifferencer;

// A subtask outcome's reason is cut to this many bytes (a coordinator's reason lists every candidate tried).
constexpr size_t kMaxOutcomeReasonBytes = 1024;

// At most `limit` bytes of `text`, cut at a UTF-8 character boundary, "..." marking a cut.
std::string Bounded(const std::string& text, size_t limit) {
  if (text.size() <= limit) return text;
  size_t end = limit - 3;
  while (end > 0 && (static_cast<unsigned char>(text[end]) & 0xC0) == 0x80) --end;
  return text.substr(0, end) + "...";
}

bool IsDependencyFailure(grpc::StatusCode code) {
  return code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::DEADLINE_EXCEEDED;
}

bool SameObjectKind(const common::ObjectRef& ref, const common::SceneObject& object) {
  if (ref.category() != common::OBJECT_CATEGORY_UNSPECIFIED && ref.category() != object.category()) return false;
  if (!ref.color().empty() && ref.color() != object.color()) return false;
  if (!ref.label().empty() && ref.label() != object.label()) return false;
  return true;
}

// The same object in two references of one plan: same kind, and the same scene id where both name one.
bool SameObject(const common::ObjectRef& a, const common::ObjectRef& b) {
  if (!a.object_id().empty() && !b.object_id().empty() && a.object_id() != b.object_id()) return false;
  return a.category() == b.category() && a.color() == b.color() && a.label() == b.label();
}

constexpr int kThumbnailWidth = 320;

// A JPEG of the color image at most kThumbnailWidth wide. A JPEG frame at least twice that wide is decoded
// straight at half size (libjpeg scales in the DCT: a fraction of a full decode plus a resize); a RAW_RGB8
// frame is resized from the message's own bytes.
absl::StatusOr<EncodedImage> Thumbnail(const common::Observation& observation) {
  const common::Image& color = observation.color();
  cv::Mat rgb;
  if (color.encoding() == common::IMAGE_ENCODING_JPEG && color.width() >= 2 * kThumbnailWidth &&
      !color.data().empty()) {
    try {
      const cv::Mat bytes(1, static_cast<int>(color.data().size()), CV_8UC1,
                          const_cast<char*>(color.data().data()));
      const cv::Mat bgr = cv::imdecode(bytes, cv::IMREAD_REDUCED_COLOR_2);
      if (!bgr.empty()) cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    } catch (const cv::Exception&) {
      rgb.release();  // Not a decodable JPEG after all: the full decode below reports why.
    }
  }
  if (color.encoding() == common::IMAGE_ENCODING_RAW_RGB8 && color.width() > 0 && color.height() > 0 &&
      color.data().size() == static_cast<size_t>(color.width()) * color.height() * 3) {
    // Raw pixels are read where they lie (the resize below writes a new image): no 0.9 MB decode copy.
    rgb = cv::Mat(static_cast<int>(color.height()), static_cast<int>(color.width()), CV_8UC3,
                  const_cast<char*>(color.data().data()));
  }
  if (rgb.empty()) {
    ASSIGN_OR_RETURN(rgb, observation::DecodeColor(observation, "observation"));
  }
  if (rgb.cols > kThumbnailWidth) {
    cv::Mat small;
    cv::resize(rgb, small, cv::Size(kThumbnailWidth, rgb.rows * kThumbnailWidth / rgb.cols), 0, 0, cv::INTER_AREA);
    rgb = small;
  }
  return EncodeColorImage(rgb, ImageEncoding::kJpeg, 80);
}

// The one end effector every arm of the cell has, for GroundSubtask (grounding chooses a subtask's grasp
// before an arm is assigned to it); unset when the gateway reports none. Arms with different end effectors
// are FAILED_PRECONDITION: a gripper's grasp can be off the piece for a cup, a cup's point a poor grip.
absl::StatusOr<common::EndEffector> CellEndEffector(const arm::GetCellModelResponse& cell) {
  const arm::ArmModel* first = nullptr;
  for (const arm::ArmModel& model : cell.arms()) {
    if (model.end_effector().type() == common::END_EFFECTOR_TYPE_UNSPECIFIED) continue;
    if (first == nullptr) {
      first = &model;
    } else if (!MessageDifferencer::Equals(first->end_effector(), model.end_effector())) {
      return absl::FailedPreconditionError(absl::StrCat(
          "cell ", cell.cell_id(), ": the arms' end effectors differ (", first->name(), ": ",
          first->end_effector().ShortDebugString(), "; ", model.name(), ": ",
          model.end_effector().ShortDebugString(),
          "); grounding chooses one grasp per subtask before its arm is assigned, so every arm of the cell "
          "file needs the same end_effector"));
    }
  }
  return first == nullptr ? common::EndEffector() : first->end_effector();
}

}  // namespace

TaskRunner::TaskRunner(Dependencies dependencies, LoopConfig config, EventLog* events, TaskStore* store,
                       v1::Task task, bool simulated_cell)
    : deps_(std::move(dependencies)),
      config_(config),
      events_(events),
      store_(store),
      task_(std::move(task)),
      simulated_cell_(simulated_cell) {
  deadline_s_ = task_.request().options().deadline_s() > 0 ? task_.request().options().deadline_s()
                                                           : config_.default_deadline_s;
  deadline_ = absl::Now() + absl::Seconds(deadline_s_);
}

void TaskRunner::Cancel(const std::string& reason) {
  {
    absl::MutexLock lock(&cancel_mutex_);
    if (cancelled_.exchange(true)) return;
    cancel_reason_ = reason.empty() ? "cancelled by client" : reason;
    // Every call in flight ends now (a stalled dependency included); the loop then sees the cancellation.
    for (grpc::ClientContext* context : in_flight_) context->TryCancel();
  }
  StopArms(absl::StrCat("task ", task_.task_id(), interrupted_.load() ? " interrupted: " : " cancelled: ",
                        reason.empty() ? "cancelled by client" : reason));
}

void TaskRunner::Interrupt(const std::string& reason) {
  interrupted_.store(true);
  Cancel(reason);
}

bool TaskRunner::Register(grpc::ClientContext* context) const {
  absl::MutexLock lock(&cancel_mutex_);
  if (cancelled_.load()) return false;
  in_flight_.insert(context);
  return true;
}

void TaskRunner::Unregister(grpc::ClientContext* context) const {
  absl::MutexLock lock(&cancel_mutex_);
  in_flight_.erase(context);
}

grpc::Status TaskRunner::Call(const std::string& name, absl::Duration timeout,
                              const std::function<grpc::Status(grpc::ClientContext*)>& call) const {
  const absl::Time first_attempt = absl::Now();
  absl::Duration backoff = config_.retry_initial_backoff;
  thread_local std::minstd_rand jitter_source(std::random_device{}());
  while (true) {
    std::unique_ptr<grpc::ClientContext> context = Context(timeout);
    if (!Register(context.get())) {
      absl::MutexLock lock(&cancel_mutex_);
      return grpc::Status(grpc::StatusCode::CANCELLED, cancel_reason_);
    }
    const grpc::Status status = call(context.get());
    Unregister(context.get());
    if (status.error_code() != grpc::StatusCode::UNAVAILABLE) return status;

    // Transient or lasting? Wait and try again while this call's outage, the task's retry budget and its
    // deadline all allow; Cancel() wakes the wait.
    const double jitter = std::uniform_real_distribution<double>(0.8, 1.2)(jitter_source);
    const absl::Duration wait = backoff * jitter;
    const absl::Time now = absl::Now();
    absl::MutexLock lock(&cancel_mutex_);
    if (cancelled_.load()) return grpc::Status(grpc::StatusCode::CANCELLED, cancel_reason_);
    if (now + wait - first_attempt > config_.outage_limit || retry_waited_ + wait > config_.retry_budget ||
        now + wait >= deadline_) {
      spdlog::warn("{} still unavailable after {} ({} retries this task): giving up: {}", name,
                   absl::FormatDuration(now - first_attempt), dependency_retries_, status.error_message());
      return status;
    }
    retry_waited_ += wait;
    ++dependency_retries_;
    spdlog::warn("{} unavailable ({}); retrying in {}", name, status.error_message(),
                 absl::FormatDuration(wait));
    auto is_cancelled = [this] { return cancelled_.load(); };
    cancel_mutex_.AwaitWithTimeout(absl::Condition(&is_cancelled), wait);
    if (cancelled_.load()) return grpc::Status(grpc::StatusCode::CANCELLED, cancel_reason_);
    backoff = std::min(backoff * 2, config_.retry_max_backoff);
  }
}

absl::Status TaskRunner::CheckCancelled() const {
  if (!cancelled_.load()) {
    if (absl::Now() > deadline_) return absl::DeadlineExceededError("task deadline passed");
    return absl::OkStatus();
  }
  absl::MutexLock lock(&cancel_mutex_);
  return absl::CancelledError(cancel_reason_);
}

std::unique_ptr<grpc::ClientContext> TaskRunner::Context(absl::Duration timeout) const {
  auto context = std::make_unique<grpc::ClientContext>();
  const absl::Time call_deadline = std::min(absl::Now() + timeout, deadline_);
  context->set_deadline(absl::ToChronoTime(call_deadline));
  PropagateTrace(context.get(), task_.task_id());
  return context;
}

absl::Status TaskRunner::Dependency(const std::string& name, const grpc::Status& status) const {
  if (status.ok()) return absl::OkStatus();
  // The task's own end, not the dependency's: cancelled (by a client or a shutdown), or out of time.
  if (cancelled_.load()) return CheckCancelled();
  if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED && absl::Now() >= deadline_) {
    return absl::DeadlineExceededError(
        absl::StrCat("task deadline passed (", deadline_s_, " s) while waiting for ", name));
  }
  const absl::Status inner = FromGrpcStatus(status);
  if (IsDependencyFailure(status.error_code())) {
    return absl::UnavailableError(absl::StrCat("dependency ", name, " unavailable: ", inner.message()));
  }
  return absl::Status(inner.code(), absl::StrCat(name, ": ", inner.message()));
}

absl::Status TaskRunner::Emit(v1::TaskEvent event) {
  event.set_task_id(task_.task_id());
  return events_->Append(std::move(event)).status();
}

absl::Status TaskRunner::EmitAccepted() {
  v1::TaskEvent accepted;
  *accepted.mutable_accepted()->mutable_request() = task_.request();
  accepted.mutable_accepted()->set_world_id(world_id_);
  accepted.mutable_accepted()->set_instruction(task_.instruction().empty() ? task_.request().instruction()
                                                                           : task_.instruction());
  accepted_emitted_ = true;
  return Emit(std::move(accepted));
}

void TaskRunner::AddStage(const std::string& stage, absl::Duration spent) {
  stage_seconds_[stage] += absl::ToDoubleSeconds(spent);
}

void TaskRunner::StopArms(const std::string& reason) {
  arm::StopRequest request;
  request.set_world_id(world_id_);
  request.set_reason(reason);
  // Not through Call(): this runs after a cancellation, with deadlines of its own, retrying any failure.
  const absl::Time give_up = absl::Now() + config_.stop_timeout;
  grpc::Status status;
  for (int attempt = 1;; ++attempt) {
    arm::StopResponse response;
    auto context = std::make_unique<grpc::ClientContext>();
    context->set_deadline(absl::ToChronoTime(std::min(absl::Now() + absl::Seconds(2), give_up)));
    PropagateTrace(context.get(), task_.task_id());
    status = deps_.arm_gateway->Stop(context.get(), request, &response);
    if (status.ok()) return;
    if (absl::Now() + absl::Milliseconds(200) >= give_up) break;
    spdlog::warn("stop of the arms of world '{}' failed (attempt {}): {}; retrying", world_id_, attempt,
                 status.error_message());
    absl::SleepFor(absl::Milliseconds(200));
  }
  spdlog::error("could not stop the arms of world '{}' within {}: {}", world_id_,
                absl::FormatDuration(config_.stop_timeout), status.error_message());
}

absl::Status TaskRunner::Observe(uint32_t round, const std::vector<std::string>& speculate) {
  // Calls still running on the previous observation are joined first: the new one replaces it.
  speculative_.clear();
  unused_groundings_.clear();

  absl::Time start = absl::Now();
  arm::CaptureRequest capture;
  capture.set_world_id(world_id_);
  capture.set_color_encoding(config_.capture_color_encoding);
  capture.set_depth_encoding(common::IMAGE_ENCODING_RAW_DEPTH_F32);
  arm::CaptureResponse captured;
  RETURN_IF_ERROR(
      Dependency(deps_.arm_gateway_name,
                 Call(deps_.arm_gateway_name, config_.capture_timeout, [&](grpc::ClientContext* context) {
                   return deps_.arm_gateway->Capture(context, capture, &captured);
                 })));
  // The frame moves into the DescribeScene request (no 2 MB copy) and back out once the call is done; until
  // then the thumbnail reads it there (both only read it).
  grounding::DescribeSceneRequest describe;
  describe.mutable_observation()->Swap(captured.mutable_observation());
  *describe.mutable_workspace() = workspace_;
  AddStage("capture", absl::Now() - start);

  // The thumbnail is made while DescribeScene runs.
  start = absl::Now();
  std::future<std::pair<grpc::Status, grounding::DescribeSceneResponse>> described_future =
      std::async(std::launch::async, [this, &describe, timeout = config_.grounding_timeout] {
        ScopedLogContext log_context(log_context_);
        std::pair<grpc::Status, grounding::DescribeSceneResponse> out;
        out.first = Call(deps_.grounding_name, timeout, [&](grpc::ClientContext* context) {
          out.second.Clear();
          return deps_.grounding->DescribeScene(context, describe, &out.second);
        });
        return out;
      });
  const common::Observation& frame = describe.observation();
  v1::TaskEvent event;
  auto* observed = event.mutable_observation_captured();
  observed->set_round(round);
  *observed->mutable_capture_time() = frame.capture_time();
  observed->set_width(frame.color().width());
  observed->set_height(frame.color().height());
  // A thumbnail for progress views and frame strips; a frame that does not decode simply has none.
  if (absl::StatusOr<EncodedImage> jpeg = Thumbnail(frame); jpeg.ok()) {
    auto* thumbnail = observed->mutable_thumbnail();
    thumbnail->set_width(static_cast<uint32_t>(jpeg->width));
    thumbnail->set_height(static_cast<uint32_t>(jpeg->height));
    thumbnail->set_encoding(common::IMAGE_ENCODING_JPEG);
    thumbnail->set_data(std::move(jpeg->data));
  }
  const absl::Status emitted = Emit(std::move(event));
  recording::Record(task_.task_id(), "/observation", frame);

  std::pair<grpc::Status, grounding::DescribeSceneResponse> described = described_future.get();
  AddStage("describe", absl::Now() - start);
  recording::Record(task_.task_id(), "/scene", described.second.scene());
  auto observation = std::make_shared<common::Observation>();
  observation->Swap(describe.mutable_observation());
  observation_ = std::move(observation);
  observation_id_ = described.second.observation_id();
  RETURN_IF_ERROR(emitted);
  RETURN_IF_ERROR(Dependency(deps_.grounding_name, described.first));
  // Only now: the grounding replica has just parsed this frame into its scene cache and holds it under
  // observation_id, so these calls send only the id and skip the heightmap. They run alongside verification,
  // ComputeLevels and ListArms.
  if (config_.speculative_grounding) {
    for (const std::string& id : speculate) {
      const common::Subtask* s = FindSubtask(id);
      if (s != nullptr) speculative_[id] = SpeculativeGrounding{*s, StartGrounding(*s)};
    }
  }
  scene_ = std::move(*described.second.mutable_scene());
  v1::TaskEvent scene_event;
  scene_event.mutable_scene_described()->set_object_count(static_cast<uint32_t>(scene_.objects_size()));
  scene_event.mutable_scene_described()->set_text(scene_.text());
  return Emit(std::move(scene_event));
}

absl::Status TaskRunner::Generate(bool replanned) {
  const absl::Time start = absl::Now();
  subtask::GenerateSubtasksRequest request;
  *request.mutable_observation() = *observation_;
  *request.mutable_scene() = scene_;
  request.set_instruction(task_.instruction());
  subtask::GenerateSubtasksResponse response;
  RETURN_IF_ERROR(Dependency(
      deps_.subtask_generator_name,
      Call(deps_.subtask_generator_name, config_.generate_timeout, [&](grpc::ClientContext* context) {
        return deps_.subtask_generator->GenerateSubtasks(context, request, &response);
      })));
  dag_ = std::move(*response.mutable_dag());
  if (task_.request().options().infer_precedence()) {
    subtask::InferPrecedenceRequest infer;
    *infer.mutable_subtasks() = dag_.subtasks();
    *infer.mutable_observation() = *observation_;
    *infer.mutable_scene() = scene_;
    infer.set_instruction(task_.instruction());
    subtask::InferPrecedenceResponse inferred;
    RETURN_IF_ERROR(Dependency(
        deps_.subtask_generator_name,
        Call(deps_.subtask_generator_name, config_.generate_timeout, [&](grpc::ClientContext* context) {
          return deps_.subtask_generator->InferPrecedence(context, infer, &inferred);
        })));
    dag_ = std::move(*inferred.mutable_dag());
  }
  AddStage("generate", absl::Now() - start);
  progress_.clear();
  for (const common::Subtask& s : dag_.subtasks()) progress_[s.id()] = SubtaskProgress{};

  coordination::ComputeLevelsRequest levels_request;
  *levels_request.mutable_dag() = dag_;
  coordination::ComputeLevelsResponse levels;
  RETURN_IF_ERROR(
      Dependency(deps_.coordinator_name,
                 Call(deps_.coordinator_name, config_.plan_timeout, [&](grpc::ClientContext* context) {
                   return deps_.coordinator->ComputeLevels(context, levels_request, &levels);
                 })));
  if (!replanned) task_.mutable_metrics()->set_rounds_lower_bound(levels.rounds_lower_bound());
  task_.mutable_metrics()->set_subtasks_total(static_cast<uint32_t>(dag_.subtasks_size()));

  v1::TaskEvent event;
  auto* generated = event.mutable_subtasks_generated();
  *generated->mutable_dag() = dag_;
  generated->set_backend(response.backend());
  generated->set_rounds_lower_bound(levels.rounds_lower_bound());
  generated->set_replanned(replanned);
  return Emit(std::move(event));
}

std::future<TaskRunner::GroundingOutcome> TaskRunner::StartGrounding(const common::Subtask& subtask) const {
  // Everything the call reads is captured by value: it may outlive this round's loop state.
  return std::async(
      std::launch::async,
      [this, observation = observation_, observation_id = observation_id_, workspace = workspace_,
       end_effector = end_effector_, subtask, instruction = task_.instruction(),
       mask_mode = task_.request().options().mask_mode(), timeout = config_.grounding_timeout] {
        ScopedLogContext log_context(log_context_);
        grounding::GroundSubtaskRequest request;
        *request.mutable_workspace() = workspace;
        if (end_effector.type() != common::END_EFFECTOR_TYPE_UNSPECIFIED) {
          *request.mutable_end_effector() = end_effector;
        }
        *request.mutable_subtask() = subtask;
        request.set_instruction(instruction);
        request.set_mask_mode(mask_mode);
        GroundingOutcome outcome;
        if (!observation_id.empty()) {
          // The replica that described the frame still holds it: name it instead of sending 2 MB again.
          request.set_observation_id(observation_id);
          outcome.status = Call(deps_.grounding_name, timeout, [&](grpc::ClientContext* context) {
            return deps_.grounding->GroundSubtask(context, request, &outcome.response);
          });
          // FAILED_PRECONDITION: this replica does not hold the frame (another replica behind the round-robin
          // channel, or evicted); INVALID_ARGUMENT: a server that predates observation ids. Send the frame.
          const grpc::StatusCode code = outcome.status.error_code();
          if (code != grpc::StatusCode::FAILED_PRECONDITION && code != grpc::StatusCode::INVALID_ARGUMENT) {
            recording::Record(task_.task_id(), "/grounded_action", outcome.response);
            return outcome;
          }
          request.clear_observation_id();
          outcome = GroundingOutcome{};
        }
        *request.mutable_observation() = *observation;
        outcome.status = Call(deps_.grounding_name, timeout, [&](grpc::ClientContext* context) {
          return deps_.grounding->GroundSubtask(context, request, &outcome.response);
        });
        recording::Record(task_.task_id(), "/grounded_action", outcome.response);
        return outcome;
      });
}

absl::Status TaskRunner::GroundActions(const std::vector<std::string>& ready,
                                       const std::vector<std::string>& candidates,
                                       std::vector<coordination::ActionWithObjects>* actions,
                                       std::map<std::string, std::string>* failures) {
  const absl::Time start = absl::Now();
  const std::set<std::string> ready_set(ready.begin(), ready.end());
  std::vector<const common::Subtask*> to_ground;
  for (const std::string& id : candidates) {
    const common::Subtask* s = FindSubtask(id);
    if (s == nullptr) {
      return absl::InternalError(
          absl::StrCat(deps_.coordinator_name, ": grounding candidate ", id, " is not in the plan"));
    }
    to_ground.push_back(s);
  }

  // Reuse a call started on this very observation for the same subtask; start the others now. The channel is
  // round-robin over every grounding replica.
  std::vector<std::future<GroundingOutcome>> futures;
  for (const common::Subtask* s : to_ground) {
    auto it = speculative_.find(s->id());
    if (it != speculative_.end() && MessageDifferencer::Equals(it->second.subtask, *s)) {
      futures.push_back(std::move(it->second.outcome));
      speculative_.erase(it);
    } else {
      futures.push_back(StartGrounding(*s));
    }
  }
  for (auto& [id, unused] : speculative_) unused_groundings_.push_back(std::move(unused.outcome));
  speculative_.clear();

  std::map<std::string, coordination::ActionWithObjects> grounded;
  absl::Status dependency_error;
  for (size_t i = 0; i < futures.size(); ++i) {
    GroundingOutcome outcome = futures[i].get();
    const common::Subtask& s = *to_ground[i];
    const bool is_ready = ready_set.count(s.id()) != 0;
    if (!outcome.status.ok()) {
      // A candidate successor that cannot be grounded yet is simply not pipelined; a ready subtask that
      // cannot be grounded is a failed attempt of that subtask, with the grounder's answer for it.
      if (IsDependencyFailure(outcome.status.error_code())) {
        if (dependency_error.ok()) dependency_error = Dependency(deps_.grounding_name, outcome.status);
      } else if (is_ready) {
        (*failures)[s.id()] = std::string(Dependency(deps_.grounding_name, outcome.status).message());
      }
      continue;
    }
    // The grounder's scene ids of the picked object and its target travel with the action.
    coordination::ActionWithObjects& action = grounded[s.id()];
    *action.mutable_action() = std::move(*outcome.response.mutable_action());
    action.mutable_action()->set_subtask_id(s.id());
    action.set_pick_object_id(outcome.response.pick_mask().object_id());
    action.set_place_object_id(outcome.response.place_mask().object_id());
  }
  AddStage("ground", absl::Now() - start);
  if (!dependency_error.ok()) return dependency_error;

  // Pipelined successors go as grounded: the coordinator predicts where one that stacks on a moving object
  // ends (Assignment.place_pose).
  for (const common::Subtask* s : to_ground) {
    auto it = grounded.find(s->id());
    if (it != grounded.end()) actions->push_back(it->second);
  }
  return absl::OkStatus();
}

const common::Subtask* TaskRunner::FindSubtask(const std::string& id) const {
  for (const common::Subtask& s : dag_.subtasks()) {
    if (s.id() == id) return &s;
  }
  return nullptr;
}

absl::Status TaskRunner::ExecuteRound(const coordination::PlanRoundResponse& plan, uint32_t round,
                                      const std::vector<coordination::ActionWithObjects>& actions,
                                      arm::RoundResult* result) {
  const absl::Time start = absl::Now();
  arm::ExecuteRoundRequest request;
  request.set_world_id(world_id_);
  request.set_round_id(absl::StrCat(task_.task_id(), "/r", round));
  std::map<std::string, const coordination::ActionWithObjects*> action_of;
  for (const coordination::ActionWithObjects& action : actions)
    action_of[action.action().subtask_id()] = &action;
  // The safety layer checks against the scene only when it knows what each gripping arm carries; a subtask
  // grounded without an object id (a model backend that reports none) leaves the scene out of this round.
  bool objects_known = true;
  // A dropped arm is not commanded at all (the gateway refuses any trajectory naming a faulted arm); the
  // coordinator holds it still where it stopped, so leaving its constant trajectory out changes no motion.
  for (const common::ArmTrajectory& arm_trajectory : plan.trajectory().arms()) {
    if (excluded_arms_.count(arm_trajectory.arm()) == 0) {
      common::ArmTrajectory& sent = *request.mutable_trajectory()->add_arms();
      sent = arm_trajectory;
      auto action = action_of.find(arm_trajectory.subtask_id());
      if (action != action_of.end() && sent.pick_object_id().empty()) {
        sent.set_pick_object_id(action->second->pick_object_id());
        sent.set_place_object_id(action->second->place_object_id());
      }
      if (!sent.gripper_events().empty() && sent.pick_object_id().empty()) objects_known = false;
      continue;
    }
    double max_motion_rad = 0.0;
    for (const common::JointTrajectoryPoint& point : arm_trajectory.points()) {
      const common::JointTrajectoryPoint& first = arm_trajectory.points(0);
      for (int j = 0; j < point.positions_rad_size() && j < first.positions_rad_size(); ++j) {
        max_motion_rad = std::max(max_motion_rad, std::abs(point.positions_rad(j) - first.positions_rad(j)));
      }
    }
    if (max_motion_rad > 1e-6 || !arm_trajectory.gripper_events().empty()) {
      return absl::InternalError(absl::StrCat(deps_.coordinator_name, ": the round's trajectory moves excluded arm ",
                                              arm_trajectory.arm(), " (a joint by up to ", max_motion_rad,
                                              " rad, ", arm_trajectory.gripper_events_size(), " gripper events)"));
    }
  }
  request.mutable_trajectory()->set_duration_s(plan.trajectory().duration_s());
  if (!config_.gateway_scene_check) {
    // The gateway checks arms, table and static obstacles only (loop.gateway_scene_check is off).
  } else if (objects_known) {
    *request.mutable_scene_objects() = scene_.objects();
  } else {
    spdlog::warn(
        "round {}: an arm grips an object without a scene id; the gateway checks it against arms, "
        "table and static obstacles only",
        round);
  }
  // Never repeated (the arms may have moved): a stream that breaks is handled by the caller.
  std::unique_ptr<grpc::ClientContext> context = Context(config_.round_timeout);
  if (!Register(context.get())) return CheckCancelled();
  auto reader = deps_.arm_gateway->ExecuteRound(context.get(), request);
  arm::ExecuteRoundResponse response;
  bool have_result = false;
  while (reader->Read(&response)) {
    recording::Record(task_.task_id(), "/round/executed", response);
    if (response.has_result()) {
      *result = response.result();
      have_result = true;
    }
  }
  const grpc::Status status = reader->Finish();
  Unregister(context.get());
  AddStage("execute", absl::Now() - start);
  RETURN_IF_ERROR(CheckCancelled());
  if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
    // The gateway went away mid-round: what the arms did is unknown until the next observation.
    return absl::UnavailableError(status.error_message());
  }
  RETURN_IF_ERROR(Dependency(deps_.arm_gateway_name, status));
  if (!have_result) return absl::InternalError("arm gateway ended the round without a result");
  return absl::OkStatus();
}

bool TaskRunner::ObjectNear(const common::ObjectRef& ref, double x, double y) const {
  return NearestObject(ref, x, y) != nullptr;
}

const common::SceneObject* TaskRunner::NearestObject(const common::ObjectRef& ref, double x, double y) const {
  const common::SceneObject* nearest = nullptr;
  double nearest_m = config_.verify_tolerance_m;
  for (const common::SceneObject& object : scene_.objects()) {
    if (!SameObjectKind(ref, object)) continue;
    const double distance_m = std::hypot(object.pose().x_m() - x, object.pose().y_m() - y);
    if (distance_m <= nearest_m) nearest = &object, nearest_m = distance_m;
  }
  return nearest;
}

absl::StatusOr<bool> TaskRunner::RecordFailedAttempt(const std::string& subtask_id, const std::string& reason,
                                                     uint32_t max_retries, bool counts_toward_limit) {
  SubtaskProgress& p = progress_[subtask_id];
  ++p.attempts;
  p.reason = reason;
  if (!counts_toward_limit) ++p.free_attempts;
  auto* metrics = task_.mutable_metrics();
  v1::TaskEvent event;
  const bool retried = p.attempts - p.free_attempts <= max_retries;
  if (retried) {
    metrics->set_retries(metrics->retries() + 1);
    event.mutable_subtask_retried()->set_subtask_id(subtask_id);
    event.mutable_subtask_retried()->set_attempt(p.attempts + 1);
    event.mutable_subtask_retried()->set_reason(reason);
  } else {
    p.failed = true;
    if (first_failed_id_.empty()) first_failed_id_ = subtask_id;
    metrics->set_subtasks_failed(metrics->subtasks_failed() + 1);
    event.mutable_subtask_failed()->set_subtask_id(subtask_id);
    event.mutable_subtask_failed()->set_reason(reason);
  }
  RETURN_IF_ERROR(Emit(std::move(event)));
  return retried;
}

absl::Status TaskRunner::DropArm(const std::string& arm, const std::string& reason) {
  if (!excluded_arms_.insert(arm).second) return absl::OkStatus();
  spdlog::warn("arm {} dropped from allocation: {}", arm, reason);
  v1::TaskEvent event;
  event.mutable_arm_dropped()->set_arm(arm);
  event.mutable_arm_dropped()->set_reason(reason);
  return Emit(std::move(event));
}

bool TaskRunner::ComesAfter(const common::Subtask& later, const std::string& earlier_id) const {
  std::set<std::string> seen;
  std::vector<const common::Subtask*> stack = {&later};
  while (!stack.empty()) {
    const common::Subtask* s = stack.back();
    stack.pop_back();
    for (const std::string& predecessor : s->predecessors()) {
      if (predecessor == earlier_id) return true;
      if (!seen.insert(predecessor).second) continue;
      if (const common::Subtask* p = FindSubtask(predecessor); p != nullptr) stack.push_back(p);
    }
  }
  return false;
}

bool TaskRunner::HiddenByLaterSubtask(const common::Subtask& s, double x, double y) const {
  return std::any_of(dag_.subtasks().begin(), dag_.subtasks().end(), [&](const common::Subtask& other) {
    if (other.id() == s.id()) return false;
    const bool stacked_on_it = SameObject(other.target(), s.pick());
    const bool covers_its_target = SameObject(other.target(), s.target()) && ComesAfter(other, s.id());
    return (stacked_on_it || covers_its_target) && ObjectNear(other.pick(), x, y);
  });
}

bool TaskRunner::ObjectPresent(const common::ObjectRef& ref) const {
  return std::any_of(scene_.objects().begin(), scene_.objects().end(),
                     [&](const common::SceneObject& object) { return SameObjectKind(ref, object); });
}

absl::Status TaskRunner::Run() {
  ScopedLogContext log_context("task_id", task_.task_id());
  log_context_ = CurrentLogContextPairs();
  const absl::Time start = absl::Now();
  task_.set_status(v1::TASK_STATUS_RUNNING);
  store_->UpdateTask(task_, absl::Now()).IgnoreError();

  absl::Status status = RunLoop();

  const std::vector<v1::SubtaskOutcome> outcomes = SubtaskOutcomes(
      status.ok() ? (round_limit_reached_ ? absl::StrCat("not reached within the round limit (",
                                                         *round_limit_reached_, " rounds)")
                                          : std::string("not reached"))
                  : absl::StrCat("not reached: the task stopped (", status.message(), ")"));
  v1::TaskStatus final_status;
  std::string final_message(status.message());
  if (status.ok()) {
    std::tie(final_status, final_message) = Decide(outcomes);
  } else if (absl::IsCancelled(status)) {
    final_status = interrupted_.load() ? v1::TASK_STATUS_INTERRUPTED : v1::TASK_STATUS_CANCELLED;
  } else {
    final_status = v1::TASK_STATUS_FAILED;
    StopArms(absl::StrCat("task ", task_.task_id(), " failed: ", status.message()));
  }
  if (final_status == v1::TASK_STATUS_FAILED) {
    // What was done before the task failed is part of its outcome (each subtask's state is recorded too); a
    // cancelled or interrupted task keeps its reason as given.
    size_t done = 0;
    for (const v1::SubtaskOutcome& outcome : outcomes) done += outcome.state() == v1::SUBTASK_STATE_DONE;
    if (!outcomes.empty())
      absl::StrAppend(&final_message, " (", done, " of ", outcomes.size(), " subtasks done)");
  }
  if (simulated_cell_ && !world_id_.empty() && task_.request().has_sim_episode()) {
    // Score what the arms achieved, even for a failed task (not when the orchestrator is shutting down: only
    // the cleanup is left time), then free the world. Neither is retried: this runs after the loop ended.
    auto cleanup_context = [&] {
      auto context = std::make_unique<grpc::ClientContext>();
      context->set_deadline(absl::ToChronoTime(absl::Now() + config_.cleanup_timeout));
      PropagateTrace(context.get(), task_.task_id());
      return context;
    };
    if (!interrupted_.load()) {
      const absl::Time evaluate_start = absl::Now();
      arm::EvaluateWorldRequest evaluate;
      evaluate.set_world_id(world_id_);
      arm::EvaluateWorldResponse evaluated;
      if (deps_.arm_gateway->EvaluateWorld(cleanup_context().get(), evaluate, &evaluated).ok()) {
        task_.mutable_metrics()->set_reward(evaluated.reward());
        task_.mutable_metrics()->set_reward_available(true);
        // The camera's verification and the simulator's ground truth disagree (e.g. a kit piece in its hole
        // but turned, which a position check passes): the task did not do what was asked, so it is not
        // SUCCEEDED. Each subtask keeps its verified state; the message names the unmet goal.
        if (final_status == v1::TASK_STATUS_SUCCEEDED && evaluated.reward() < kSimulatedDoneReward) {
          final_status = v1::TASK_STATUS_PARTIAL;
          final_message = absl::StrFormat(
              "every subtask verified on camera, but the simulated cell's evaluation gives reward %.3f "
              "(below "
              "%.2f): %s",
              evaluated.reward(), kSimulatedDoneReward, EvaluationShortfall(evaluated));
          spdlog::warn("task {}: {}", task_.task_id(), final_message);
        }
      }
      AddStage("evaluate", absl::Now() - evaluate_start);
    }
    arm::DeleteWorldRequest remove;
    remove.set_world_id(world_id_);
    arm::DeleteWorldResponse removed;
    if (const grpc::Status deleted =
            deps_.arm_gateway->DeleteWorld(cleanup_context().get(), remove, &removed);
        !deleted.ok()) {
      spdlog::warn("could not delete world '{}' (the gateway reaps idle worlds): {}", world_id_,
                   deleted.error_message());
    }
  }

  auto* metrics = task_.mutable_metrics();
  metrics->clear_stage_times();
  for (const auto& [stage, seconds] : stage_seconds_) {
    v1::StageTime* time = metrics->add_stage_times();
    time->set_stage(stage);
    time->set_seconds(seconds);
  }
  metrics->set_wall_time_s(absl::ToDoubleSeconds(absl::Now() - start));
  uint32_t blocked = 0;
  for (const v1::SubtaskOutcome& outcome : outcomes) blocked += outcome.state() == v1::SUBTASK_STATE_BLOCKED;
  metrics->set_subtasks_blocked(blocked);
  {
    absl::MutexLock lock(&cancel_mutex_);
    metrics->set_dependency_retries(dependency_retries_);
  }
  task_.set_status(final_status);
  task_.set_status_message(final_message);
  task_.clear_subtask_outcomes();
  for (const v1::SubtaskOutcome& outcome : outcomes) *task_.add_subtask_outcomes() = outcome;
  store_->UpdateTask(task_, absl::Now()).IgnoreError();

  // A task whose set-up failed (no world, no episode) still streams TaskAccepted before its TaskFinished.
  if (!accepted_emitted_) EmitAccepted().IgnoreError();
  v1::TaskEvent finished;
  finished.mutable_finished()->set_status(final_status);
  finished.mutable_finished()->set_status_message(task_.status_message());
  *finished.mutable_finished()->mutable_metrics() = task_.metrics();
  *finished.mutable_finished()->mutable_subtask_outcomes() = task_.subtask_outcomes();
  Emit(std::move(finished)).IgnoreError();
  events_->MarkFinished(task_.task_id());
  spdlog::info("task {} finished: {} ({})", task_.task_id(), v1::TaskStatus_Name(final_status),
               task_.status_message());
  return status;
}

std::vector<v1::SubtaskOutcome> TaskRunner::SubtaskOutcomes(const std::string& pending_reason) const {
  // A subtask behind a failed one is blocked: name the failed subtask it waits on (through blocked ones).
  std::map<std::string, std::string> blocker;  // Subtask -> the failed subtask it waits on; "" when none.
  std::function<std::string(const std::string&, int)> failed_behind = [&](const std::string& id, int depth) {
    auto known = blocker.find(id);
    if (known != blocker.end()) return known->second;
    std::string found;
    const common::Subtask* s = FindSubtask(id);
    if (s != nullptr && depth <= dag_.subtasks_size()) {
      for (const std::string& predecessor : s->predecessors()) {
        auto p = progress_.find(predecessor);
        if (p != progress_.end() && p->second.failed) {
          found = predecessor;
        } else if (p != progress_.end() && !p->second.done) {
          found = failed_behind(predecessor, depth + 1);
        }
        if (!found.empty()) break;
      }
    }
    blocker[id] = found;
    return found;
  };
  std::vector<v1::SubtaskOutcome> outcomes;
  for (const common::Subtask& s : dag_.subtasks()) {
    v1::SubtaskOutcome outcome;
    outcome.set_subtask_id(s.id());
    outcome.set_text(s.text());
    auto p = progress_.find(s.id());
    const SubtaskProgress progress = p == progress_.end() ? SubtaskProgress{} : p->second;
    outcome.set_attempts(progress.attempts);
    if (progress.done) {
      outcome.set_state(v1::SUBTASK_STATE_DONE);
      outcome.set_arm(progress.arm);
    } else if (progress.failed) {
      outcome.set_state(v1::SUBTASK_STATE_FAILED);
      outcome.set_reason(Bounded(progress.reason, kMaxOutcomeReasonBytes));
    } else if (const std::string waits_on = failed_behind(s.id(), 0); !waits_on.empty()) {
      outcome.set_state(v1::SUBTASK_STATE_BLOCKED);
      outcome.set_reason(absl::StrCat("waits on ", waits_on, ", which failed"));
    } else {
      outcome.set_state(v1::SUBTASK_STATE_PENDING);
      outcome.set_reason(Bounded(progress.reason.empty()
                                     ? pending_reason
                                     : absl::StrCat(pending_reason, "; last attempt: ", progress.reason),
                                 kMaxOutcomeReasonBytes));
    }
    outcomes.push_back(std::move(outcome));
  }
  return outcomes;
}

std::pair<v1::TaskStatus, std::string> TaskRunner::Decide(
    const std::vector<v1::SubtaskOutcome>& outcomes) const {
  size_t done = 0;
  size_t failed = 0;
  size_t blocked = 0;
  size_t pending = 0;
  for (const v1::SubtaskOutcome& outcome : outcomes) {
    done += outcome.state() == v1::SUBTASK_STATE_DONE;
    failed += outcome.state() == v1::SUBTASK_STATE_FAILED;
    blocked += outcome.state() == v1::SUBTASK_STATE_BLOCKED;
    pending += outcome.state() == v1::SUBTASK_STATE_PENDING;
  }
  const size_t total = outcomes.size();
  if (done == total)
    return {v1::TASK_STATUS_SUCCEEDED, absl::StrCat("every subtask done (", done, " of ", total, ")")};
  // The first real cause: the first subtask given up on, with its own reason; else the round limit.
  std::string cause;
  for (const v1::SubtaskOutcome& outcome : outcomes) {
    if (outcome.subtask_id() == first_failed_id_ && outcome.state() == v1::SUBTASK_STATE_FAILED) {
      cause = absl::StrCat(outcome.subtask_id(), " (", outcome.text(), ") failed: ", outcome.reason());
    }
  }
  if (cause.empty() && round_limit_reached_) {
    cause = absl::StrCat("the round limit (", *round_limit_reached_, " rounds) was reached");
  }
  if (cause.empty()) {
    for (const v1::SubtaskOutcome& outcome : outcomes) {
      if (outcome.state() != v1::SUBTASK_STATE_DONE) {
        cause = absl::StrCat(outcome.subtask_id(), " (", outcome.text(), "): ", outcome.reason());
        break;
      }
    }
  }
  std::vector<std::string> counts = {absl::StrCat(done, " of ", total, " subtasks done")};
  if (failed > 0) counts.push_back(absl::StrCat(failed, " failed"));
  if (blocked > 0) counts.push_back(absl::StrCat(blocked, " blocked behind a failed one"));
  if (pending > 0) counts.push_back(absl::StrCat(pending, " not reached"));
  const std::string message = absl::StrCat(absl::StrJoin(counts, ", "), "; first cause: ", cause);
  return {done == 0 ? v1::TASK_STATUS_FAILED : v1::TASK_STATUS_PARTIAL, message};
}

absl::Status TaskRunner::RunLoop() {
  RETURN_IF_ERROR(SetUp());
  const LoopLimits limits = Limits();
  uint32_t rounds = 0;
  while (true) {
    RETURN_IF_ERROR(CheckCancelled());
    RoundState round;
    round.number = rounds;
    RETURN_IF_ERROR(FindReady(&round));
    if (round.ready.empty()) break;  // Everything done, or what is left waits on failed subtasks.
    // Round limit: the task ends on its own terms (PARTIAL or FAILED: not every subtask done).
    if (rounds >= limits.max_rounds) {
      round_limit_reached_ = limits.max_rounds;
      return absl::OkStatus();
    }
    // The arms' states are needed for the plan only, but asking now overlaps the call with grounding.
    std::future<ListArmsOutcome> arms = StartListArms();
    ASSIGN_OR_RETURN(bool grounded, Ground(limits, &round));
    if (!grounded) continue;
    ASSIGN_OR_RETURN(bool settled, SettleWithoutMotion(round));
    ListArmsOutcome listed = arms.get();
    if (settled) continue;
    RETURN_IF_ERROR(DropFaultedArms(listed, &round));
    RETURN_IF_ERROR(CheckCancelled());
    ASSIGN_OR_RETURN(bool planned, Plan(limits, &round));
    if (!planned) continue;
    // Once cancelled (or out of time), no round is announced or sent to the arms.
    RETURN_IF_ERROR(CheckCancelled());
    rounds = ++round.number;
    RETURN_IF_ERROR(Execute(&round));
    RETURN_IF_ERROR(Verify(limits, round));
    RETURN_IF_ERROR(ReplanIfSceneChanged());
  }
  return absl::OkStatus();
}

TaskRunner::LoopLimits TaskRunner::Limits() const {
  const v1::TaskOptions& options = task_.request().options();
  LoopLimits limits;
  limits.max_rounds = options.max_rounds() > 0 ? options.max_rounds() : config_.default_max_rounds;
  limits.max_retries = options.max_retries_per_subtask() > 0 ? options.max_retries_per_subtask()
                                                             : config_.default_max_retries_per_subtask;
  limits.allocation = options.mode() == v1::EXECUTION_MODE_SEQUENTIAL
                          ? coordination::ALLOCATION_MODE_SEQUENTIAL
                          : options.allocation_mode();
  return limits;
}

absl::Status TaskRunner::SetUp() {
  // Simulated episode: a world of its own, reset to the episode.
  if (task_.request().has_sim_episode()) {
    if (!simulated_cell_) {
      return absl::FailedPreconditionError("sim_episode: the cell is not simulated");
    }
    arm::CreateWorldRequest create;
    arm::CreateWorldResponse created;
    // Retried like any call: a world made by an attempt whose answer was lost is reaped by the gateway.
    RETURN_IF_ERROR(
        Dependency(deps_.arm_gateway_name,
                   Call(deps_.arm_gateway_name, config_.capture_timeout, [&](grpc::ClientContext* context) {
                     return deps_.arm_gateway->CreateWorld(context, create, &created);
                   })));
    world_id_ = created.world_id();
    task_.set_world_id(world_id_);
    arm::ResetWorldRequest reset;
    reset.set_world_id(world_id_);
    reset.set_family(task_.request().sim_episode().family());
    reset.set_seed(task_.request().sim_episode().seed());
    reset.set_split(task_.request().sim_episode().split());
    arm::ResetWorldResponse reset_response;
    RETURN_IF_ERROR(
        Dependency(deps_.arm_gateway_name,
                   Call(deps_.arm_gateway_name, absl::Seconds(30), [&](grpc::ClientContext* context) {
                     return deps_.arm_gateway->ResetWorld(context, reset, &reset_response);
                   })));
    if (task_.instruction().empty()) task_.set_instruction(reset_response.instruction());
    if (task_.request().options().max_rounds() == 0 && reset_response.max_rounds() > 0) {
      config_.default_max_rounds = reset_response.max_rounds();
    }
  }
  store_->UpdateTask(task_, absl::Now()).IgnoreError();
  RETURN_IF_ERROR(EmitAccepted());

  arm::GetCellModelRequest cell_request;
  cell_request.set_world_id(world_id_);
  arm::GetCellModelResponse cell;
  RETURN_IF_ERROR(
      Dependency(deps_.arm_gateway_name,
                 Call(deps_.arm_gateway_name, config_.capture_timeout, [&](grpc::ClientContext* context) {
                   return deps_.arm_gateway->GetCellModel(context, cell_request, &cell);
                 })));
  workspace_ = cell.workspace();
  ASSIGN_OR_RETURN(end_effector_, CellEndEffector(cell));

  RETURN_IF_ERROR(CheckCancelled());
  RETURN_IF_ERROR(Observe(0));
  RETURN_IF_ERROR(CheckCancelled());
  return Generate(/*replanned=*/false);
}

absl::Status TaskRunner::FindReady(RoundState* round) {
  for (const auto& [id, p] : progress_) {
    if (p.done) round->done_ids.push_back(id);
    if (p.failed) round->failed_ids.push_back(id);
  }
  coordination::ComputeLevelsRequest request;
  *request.mutable_dag() = dag_;
  for (const std::string& id : round->done_ids) request.add_done_subtask_ids(id);
  for (const std::string& id : round->failed_ids) request.add_failed_subtask_ids(id);
  coordination::ComputeLevelsResponse levels;
  const absl::Time start = absl::Now();
  RETURN_IF_ERROR(
      Dependency(deps_.coordinator_name,
                 Call(deps_.coordinator_name, config_.plan_timeout, [&](grpc::ClientContext* context) {
                   return deps_.coordinator->ComputeLevels(context, request, &levels);
                 })));
  AddStage("plan", absl::Now() - start);
  // Failed subtasks are neither ready nor candidates (the coordinator leaves them out).
  round->ready.assign(levels.ready_subtask_ids().begin(), levels.ready_subtask_ids().end());
  round->candidates.assign(levels.grounding_candidate_ids().begin(), levels.grounding_candidate_ids().end());
  return absl::OkStatus();
}

std::future<TaskRunner::ListArmsOutcome> TaskRunner::StartListArms() const {
  return std::async(std::launch::async, [this, timeout = config_.capture_timeout, world = world_id_] {
    ScopedLogContext log_context(log_context_);
    arm::ListArmsRequest request;
    request.set_world_id(world);
    ListArmsOutcome out;
    out.status = Call(deps_.arm_gateway_name, timeout, [&](grpc::ClientContext* context) {
      out.response.Clear();
      return deps_.arm_gateway->ListArms(context, request, &out.response);
    });
    return out;
  });
}

absl::StatusOr<bool> TaskRunner::Ground(const LoopLimits& limits, RoundState* round) {
  std::map<std::string, std::string> failures;
  RETURN_IF_ERROR(GroundActions(round->ready, round->candidates, &round->actions, &failures));
  if (failures.empty()) return true;
  // A ready subtask could not be grounded on this observation (e.g. its object is hidden): it counts an
  // attempt with its own reason; the others go on this round; with none left, look again.
  for (const std::string& id : round->ready) {
    auto failure = failures.find(id);
    if (failure == failures.end()) continue;
    RETURN_IF_ERROR(RecordFailedAttempt(id, failure->second, limits.max_retries).status());
  }
  std::set<std::string> ready(round->ready.begin(), round->ready.end());
  const bool any_ready = std::any_of(round->actions.begin(), round->actions.end(), [&](const auto& action) {
    return ready.count(action.action().subtask_id()) != 0;
  });
  if (any_ready) {
    // The ungrounded ones sit this round out (PlanRoundRequest.deferred_subtask_ids), with what waits on
    // them.
    for (const auto& [id, unused] : failures) round->deferred.push_back(id);
    round->ready.erase(std::remove_if(round->ready.begin(), round->ready.end(),
                                      [&](const std::string& id) { return failures.count(id) != 0; }),
                       round->ready.end());
    return true;
  }
  RETURN_IF_ERROR(Observe(round->number, round->candidates));
  return false;
}

absl::StatusOr<bool> TaskRunner::SettleWithoutMotion(const RoundState& round) {
  bool settled = false;
  auto* metrics = task_.mutable_metrics();
  auto in_place = [&](const common::GroundedAction& action) {
    const double dx = action.pick_pose().position_m().x() - action.place_pose().position_m().x();
    const double dy = action.pick_pose().position_m().y() - action.place_pose().position_m().y();
    return std::hypot(dx, dy) <= 0.5 * config_.verify_tolerance_m;
  };
  // A simultaneity group settles only as a whole: one member in place while its partner is not is done again
  // with the partner.
  std::map<std::string, bool> group_in_place;
  for (const coordination::ActionWithObjects& grounded : round.actions) {
    const common::Subtask* s = FindSubtask(grounded.action().subtask_id());
    if (s == nullptr || s->simultaneity_group().empty()) continue;
    auto [it, inserted] = group_in_place.emplace(s->simultaneity_group(), true);
    it->second = it->second && in_place(grounded.action());
  }
  for (const coordination::ActionWithObjects& grounded : round.actions) {
    const common::GroundedAction& action = grounded.action();
    if (std::find(round.ready.begin(), round.ready.end(), action.subtask_id()) == round.ready.end()) continue;
    const common::Subtask* s = FindSubtask(action.subtask_id());
    if (s != nullptr && !s->simultaneity_group().empty() && !group_in_place[s->simultaneity_group()])
      continue;
    if (in_place(action)) {
      SubtaskProgress& p = progress_[action.subtask_id()];
      p.done = true;
      p.place_x_m = action.place_pose().position_m().x();
      p.place_y_m = action.place_pose().position_m().y();
      metrics->set_subtasks_done(metrics->subtasks_done() + 1);
      v1::TaskEvent event;
      event.mutable_subtask_done()->set_subtask_id(action.subtask_id());
      event.mutable_subtask_done()->set_round(round.number);
      RETURN_IF_ERROR(Emit(std::move(event)));
      settled = true;
    }
  }
  return settled;
}

absl::Status TaskRunner::DropFaultedArms(const ListArmsOutcome& listed, RoundState* round) {
  RETURN_IF_ERROR(Dependency(deps_.arm_gateway_name, listed.status));
  round->arms = listed.response;
  for (const common::ArmState& state : round->arms.arms()) {
    if (state.fault().faulted()) {
      RETURN_IF_ERROR(DropArm(
          state.name(), state.fault().reason().empty() ? "arm reported faulted" : state.fault().reason()));
    }
  }
  if (!round->arms.arms().empty() && excluded_arms_.size() >= static_cast<size_t>(round->arms.arms_size())) {
    return absl::FailedPreconditionError("every arm of the cell is faulted");
  }
  return absl::OkStatus();
}

absl::StatusOr<bool> TaskRunner::Plan(const LoopLimits& limits, RoundState* round) {
  coordination::PlanRoundRequest request;
  *request.mutable_dag() = dag_;
  for (const std::string& id : round->done_ids) request.add_done_subtask_ids(id);
  for (const coordination::ActionWithObjects& action : round->actions)
    *request.add_grounded_actions() = action;
  *request.mutable_arms() = round->arms.arms();
  for (const std::string& name : excluded_arms_) request.add_excluded_arms(name);
  for (const std::string& id : round->failed_ids) request.add_failed_subtask_ids(id);
  for (const std::string& id : round->deferred) request.add_deferred_subtask_ids(id);
  // The coordinator derives the obstacles from the scene itself (cell::ObstaclesFromScene).
  *request.mutable_scene_objects() = scene_.objects();
  request.set_allocation_mode(limits.allocation);
  request.set_planner(task_.request().options().planner());
  const absl::Time start = absl::Now();
  // The subtasks a failed call names (coordination.proto PlanRoundFailure, in its trailing metadata).
  PlanRoundNamed named;
  // No retry here: PlanRound itself falls back from pairs to single actions.
  const absl::Status planned =
      Dependency(deps_.coordinator_name,
                 Call(deps_.coordinator_name, config_.plan_timeout, [&](grpc::ClientContext* context) {
                   round->plan.Clear();
                   named = {};
                   grpc::Status status = deps_.coordinator->PlanRound(context, request, &round->plan);
                   if (!status.ok()) named = NamedByPlanRoundFailure(context->GetServerTrailingMetadata());
                   return status;
                 }));
  AddStage("plan", absl::Now() - start);
  recording::Record(task_.task_id(), "/round/planned", round->plan);
  if (absl::IsUnavailable(planned) || absl::IsCancelled(planned) || absl::IsDeadlineExceeded(planned))
    return planned;
  if (!planned.ok()) {
    // Motion could not be planned on this observation: the subtasks the failure names (a group that cannot
    // run together) count a failed attempt; a failure that names none is every ready subtask's. The next
    // round looks again, unless the failure lasts (a group in sequential mode or with one arm left): then
    // the named subtasks fail now, without retries that could not help.
    std::vector<std::string> charged;
    for (const std::string& id : named.ids) {
      if (std::find(round->ready.begin(), round->ready.end(), id) != round->ready.end())
        charged.push_back(id);
    }
    const bool lasting = named.lasting && !charged.empty();
    if (charged.empty()) charged = round->ready;
    bool any_left = false;
    for (const std::string& id : charged) {
      ASSIGN_OR_RETURN(bool retried, RecordFailedAttempt(id, std::string(planned.message()),
                                                         lasting ? 0 : limits.max_retries));
      any_left = any_left || retried;
    }
    if (any_left) RETURN_IF_ERROR(Observe(round->number, round->candidates));
    return false;
  }
  const coordination::PlanRoundResponse& plan = round->plan;
  // A ready subtask no arm can do on this observation counts a failed attempt with its own reason; the round
  // goes on with the rest.
  bool any_retried = false;
  for (const coordination::UnplannableSubtask& unplannable : plan.unplannable_subtasks()) {
    if (std::find(round->ready.begin(), round->ready.end(), unplannable.subtask_id()) == round->ready.end()) {
      return absl::InternalError(absl::StrCat(deps_.coordinator_name, ": unplannable subtask \"",
                                              unplannable.subtask_id(), "\" is not a ready subtask"));
    }
    ASSIGN_OR_RETURN(bool retried,
                     RecordFailedAttempt(unplannable.subtask_id(),
                                         absl::StrCat(deps_.coordinator_name, ": ", unplannable.reason()),
                                         limits.max_retries));
    any_retried = any_retried || retried;
  }
  if (plan.assignments_size() == 0) {
    if (plan.unplannable_subtasks_size() > 0) {
      if (any_retried) RETURN_IF_ERROR(Observe(round->number, round->candidates));
      return false;
    }
    return absl::FailedPreconditionError(
        absl::StrCat("coordinator planned no action for ready subtasks ", absl::StrJoin(round->ready, ", "),
                     plan.fallback_reason().empty() ? "" : absl::StrCat(": ", plan.fallback_reason())));
  }
  for (const coordination::Assignment& assignment : plan.assignments()) {
    if (excluded_arms_.count(assignment.arm()) != 0) {
      // Never move an arm that was dropped, whatever the plan says.
      return absl::InternalError(absl::StrCat(deps_.coordinator_name, ": planned subtask ",
                                              assignment.subtask_id(), " for excluded arm ",
                                              assignment.arm()));
    }
  }
  return true;
}

absl::Status TaskRunner::Execute(RoundState* round) {
  const coordination::PlanRoundResponse& plan = round->plan;
  auto* metrics = task_.mutable_metrics();
  metrics->set_rounds(round->number);
  metrics->set_cost_m(metrics->cost_m() + plan.cost_m());
  {
    v1::TaskEvent event;
    auto* planned_event = event.mutable_round_planned();
    planned_event->set_round(round->number);
    *planned_event->mutable_assignments() = plan.assignments();
    planned_event->set_single_arm_fallback(plan.single_arm_fallback());
    planned_event->set_fallback_reason(plan.fallback_reason());
    planned_event->set_rounds_lower_bound(plan.rounds_lower_bound());
    planned_event->set_duration_s(plan.trajectory().duration_s());
    RETURN_IF_ERROR(Emit(std::move(event)));
  }

  arm::RoundResult& result = round->result;
  if (const absl::Status executed = ExecuteRound(plan, round->number, round->actions, &result);
      absl::IsUnavailable(executed)) {
    round->result_lost = absl::StrCat("the round's result was lost: dependency ", deps_.arm_gateway_name,
                                      " unavailable: ", executed.message());
    spdlog::warn("round {}: {}; verifying on the next observation", round->number, round->result_lost);
    absl::MutexLock lock(&cancel_mutex_);
    ++dependency_retries_;
  } else {
    RETURN_IF_ERROR(executed);
  }
  metrics->set_motion_time_s(metrics->motion_time_s() + result.motion_time_s());
  {
    v1::TaskEvent event;
    auto* executed = event.mutable_round_executed();
    executed->set_round(round->number);
    executed->set_motion_time_s(result.motion_time_s());
    if (!round->result_lost.empty()) {
      // Each assigned arm's outcome is unknown: say so rather than leave it out.
      for (const coordination::Assignment& a : plan.assignments()) {
        v1::ArmRoundOutcome* outcome = executed->add_arms();
        outcome->set_arm(a.arm());
        outcome->set_outcome(arm::ARM_OUTCOME_UNSPECIFIED);
        outcome->set_reason(round->result_lost);
        outcome->set_subtask_id(a.subtask_id());
      }
    }
    for (const arm::ArmRoundResult& arm_result : result.arms()) {
      v1::ArmRoundOutcome* outcome = executed->add_arms();
      outcome->set_arm(arm_result.arm());
      outcome->set_outcome(arm_result.outcome());
      outcome->set_reason(arm_result.reason());
      for (const coordination::Assignment& a : plan.assignments()) {
        if (a.arm() == arm_result.arm()) outcome->set_subtask_id(a.subtask_id());
      }
      if (arm_result.outcome() == arm::ARM_OUTCOME_FAULTED)
        round->faulted[arm_result.arm()] = arm_result.reason();
    }
    RETURN_IF_ERROR(Emit(std::move(event)));
  }
  for (const auto& [name, reason] : round->faulted) RETURN_IF_ERROR(DropArm(name, reason));
  if (excluded_arms_.size() >= static_cast<size_t>(round->arms.arms_size())) {
    return absl::FailedPreconditionError("every arm of the cell is faulted");
  }
  return absl::OkStatus();
}

absl::Status TaskRunner::Verify(const LoopLimits& limits, const RoundState& round) {
  const coordination::PlanRoundResponse& plan = round.plan;
  const std::map<std::string, std::string>& faulted = round.faulted;
  auto* metrics = task_.mutable_metrics();
  // Closed loop: observe again and verify each subtask of the round on the new scene. Grounding for what
  // should be ready next starts with the description; it assumes every completed final leg succeeded. After a
  // fault the faulted arm's subtask is still to do: speculate on this round's candidates instead.
  const std::vector<std::string> next_candidates =
      faulted.empty() ? std::vector<std::string>(plan.next_grounding_candidate_ids().begin(),
                                                 plan.next_grounding_candidate_ids().end())
                      : round.candidates;
  // A kit hole a subtask's piece goes into, as seen on the scene this round was grounded and planned on
  // (scene_ until the Observe below; Plan sent its objects): the piece must end turned like it, which a
  // position check alone misses (a turned piece sits at its hole's centre). Only holes whose shape symmetry
  // perception knows.
  struct HoleSeen {
    std::string id;
    double yaw_rad = 0.0;
    double symmetry_rad = 0.0;
  };
  std::map<std::string, HoleSeen> holes;  // By subtask id.
  for (const coordination::ActionWithObjects& action : round.actions) {
    for (const common::SceneObject& object : scene_.objects()) {
      if (!action.place_object_id().empty() && object.id() == action.place_object_id() &&
          object.category() == common::OBJECT_CATEGORY_KIT_HOLE && object.yaw_symmetry_rad() > 0.0) {
        holes[action.action().subtask_id()] = {object.id(), object.pose().yaw_rad(),
                                               object.yaw_symmetry_rad()};
      }
    }
  }
  RETURN_IF_ERROR(Observe(round.number, next_candidates));
  std::map<std::string, const coordination::ActionWithObjects*> grounded;
  for (const coordination::ActionWithObjects& action : round.actions)
    grounded[action.action().subtask_id()] = &action;
  // Final legs first, decided below once every one of them was checked (a group's members together).
  struct FinalLeg {
    const common::Subtask* subtask = nullptr;
    std::string arm;
    // The grounded grasp, the planned release, and whether it folds its object onto itself (its grounded
    // place object is its pick object: a cloth's corner onto another).
    GroupMemberMotion motion;
    bool arm_faulted = false;
    std::string fault;
    bool placed = false;
    std::string turned;      // Why an object at its place is not placed: turned in its kit hole.
    double check_x_m = 0.0;  // Where its object was looked for (a shared object: the middle of the places).
    double check_y_m = 0.0;
  };
  std::vector<FinalLeg> legs;
  for (const coordination::Assignment& assignment : plan.assignments()) {
    const common::Subtask* s = FindSubtask(assignment.subtask_id());
    if (s == nullptr || grounded.count(s->id()) == 0) continue;
    auto fault = faulted.find(assignment.arm());
    const bool arm_faulted = fault != faulted.end();
    if (assignment.relay()) {
      // A handoff leg: the object should now wait at the relay point for the other arm. The subtask stays
      // pending either way; only a missed relay point is a failed attempt.
      metrics->set_relay_legs(metrics->relay_legs() + 1);
      const common::Pose& relay = assignment.relay_place_pose();
      if (!arm_faulted && ObjectNear(s->pick(), relay.position_m().x(), relay.position_m().y())) {
        spdlog::info("subtask {}: relay leg by arm {} done; the other arm finishes it", s->id(),
                     assignment.arm());
        continue;
      }
      const bool cut_off = arm_faulted || !round.result_lost.empty();
      RETURN_IF_ERROR(RecordFailedAttempt(s->id(),
                                          arm_faulted
                                              ? absl::StrCat("arm ", assignment.arm(),
                                                             " faulted on the relay leg: ", fault->second)
                                          : cut_off ? round.result_lost
                                                    : "object not at its relay point after the round",
                                          limits.max_retries, /*counts_toward_limit=*/!cut_off)
                          .status());
      continue;
    }
    if (!assignment.has_place_pose()) {
      return absl::InternalError(
          absl::StrCat(deps_.coordinator_name, ": assignment of subtask ", s->id(), " has no place_pose"));
    }
    // Where the coordinator planned the release (for a pipelined subtask, predicted on its predecessor).
    const common::Pose& place = assignment.place_pose();
    FinalLeg leg;
    leg.subtask = s;
    leg.arm = assignment.arm();
    const coordination::ActionWithObjects& action = *grounded.at(s->id());
    leg.motion.pick = {action.action().pick_pose().position_m().x(),
                       action.action().pick_pose().position_m().y()};
    leg.motion.place = {place.position_m().x(), place.position_m().y()};
    leg.motion.folds =
        !action.pick_object_id().empty() && action.pick_object_id() == action.place_object_id();
    leg.arm_faulted = arm_faulted;
    if (arm_faulted) leg.fault = fault->second;
    legs.push_back(std::move(leg));
  }

  // A simultaneity group's members (one object carried by both arms, two corners folded together) succeed or
  // fail together: a member whose partner did not make it is not done either. Members that pick the same
  // object are checked where the object itself should lie (group_check.h: the middle of their places, or for
  // a fold three quarters of the way there from the middle of their grasps).
  std::map<std::string, std::vector<size_t>> groups;
  for (size_t i = 0; i < legs.size(); ++i) {
    const std::string& group = legs[i].subtask->simultaneity_group();
    if (!group.empty()) groups[group].push_back(i);
  }
  for (FinalLeg& leg : legs) {
    const common::Subtask& s = *leg.subtask;
    double x = leg.motion.place.x_m;
    double y = leg.motion.place.y_m;
    if (!s.simultaneity_group().empty()) {
      const std::vector<size_t>& members = groups[s.simultaneity_group()];
      const bool shared_object = std::all_of(members.begin(), members.end(), [&](size_t i) {
        return MessageDifferencer::Equals(legs[i].subtask->pick(), s.pick());
      });
      if (shared_object && members.size() > 1) {
        std::vector<GroupMemberMotion> motions;
        for (size_t i : members) motions.push_back(legs[i].motion);
        const PointXy point = SharedObjectCheckPoint(motions);
        x = point.x_m;
        y = point.y_m;
      }
    }
    // Placed where planned, or placed and then covered by a later subtask's object (a block under the next
    // block of a stack, a roll under its bowl's lid: neither is visible). Not after a fault: the arm froze
    // over the scene and may hide the object it dropped, so only the object itself at its place counts.
    leg.check_x_m = x;
    leg.check_y_m = y;
    const common::SceneObject* piece = NearestObject(s.pick(), x, y);
    leg.placed =
        piece != nullptr || (!leg.arm_faulted && !ObjectPresent(s.pick()) && HiddenByLaterSubtask(s, x, y));
    // In its kit hole, the piece must also be turned like the hole (when perception knows the piece's shape
    // too: a piece it did not match has only its bounding box's yaw).
    if (auto hole = holes.find(s.id());
        leg.placed && piece != nullptr && piece->yaw_symmetry_rad() > 0.0 && hole != holes.end()) {
      const double turn =
          geometry::YawDistance(piece->pose().yaw_rad(), hole->second.yaw_rad, hole->second.symmetry_rad);
      if (turn > config_.verify_yaw_tolerance_rad) {
        leg.placed = false;
        leg.turned =
            absl::StrFormat("object in %s but turned %.1f deg from it (tolerance %.1f deg)", hole->second.id,
                            turn * 180.0 / M_PI, config_.verify_yaw_tolerance_rad * 180.0 / M_PI);
      }
    }
  }
  for (FinalLeg& leg : legs) {
    const common::Subtask& s = *leg.subtask;
    std::string partner_failed;  // "<id> (<why>)" of the first group member that did not make it.
    if (!s.simultaneity_group().empty()) {
      for (size_t i : groups[s.simultaneity_group()]) {
        const FinalLeg& other = legs[i];
        if (other.subtask != leg.subtask && !other.placed) {
          partner_failed = absl::StrCat(other.subtask->id(), other.arm_faulted ? " (its arm faulted)" : "");
          break;
        }
      }
    }
    if (leg.placed && partner_failed.empty()) {
      SubtaskProgress& p = progress_[s.id()];
      p.done = true;
      p.arm = leg.arm;
      p.place_x_m = leg.check_x_m;  // Where later scene checks expect its object.
      p.place_y_m = leg.check_y_m;
      metrics->set_subtasks_done(metrics->subtasks_done() + 1);
      v1::TaskEvent event;
      event.mutable_subtask_done()->set_subtask_id(s.id());
      event.mutable_subtask_done()->set_round(round.number);
      event.mutable_subtask_done()->set_arm(leg.arm);
      RETURN_IF_ERROR(Emit(std::move(event)));
      continue;
    }
    const bool group_fault = std::any_of(legs.begin(), legs.end(), [&](const FinalLeg& other) {
      return other.arm_faulted && !s.simultaneity_group().empty() &&
             other.subtask->simultaneity_group() == s.simultaneity_group();
    });
    if (leg.arm_faulted) {
      // Not the subtask's failure: it is grounded again on this observation and given to another arm.
      RETURN_IF_ERROR(RecordFailedAttempt(s.id(), absl::StrCat("arm ", leg.arm, " faulted: ", leg.fault),
                                          limits.max_retries, /*counts_toward_limit=*/false)
                          .status());
    } else if (!round.result_lost.empty()) {
      // Nor here: the round was cut off by the gateway, not by anything the subtask did.
      RETURN_IF_ERROR(
          RecordFailedAttempt(s.id(), round.result_lost, limits.max_retries, /*counts_toward_limit=*/false)
              .status());
    } else if (!leg.placed) {
      RETURN_IF_ERROR(
          RecordFailedAttempt(s.id(),
                              leg.turned.empty() ? "object not at its target after the round" : leg.turned,
                              limits.max_retries,
                              /*counts_toward_limit=*/!group_fault)
              .status());
    } else {
      // In place, but its partner is not: the group is done again, together.
      RETURN_IF_ERROR(RecordFailedAttempt(s.id(),
                                          absl::StrCat("simultaneity group ", s.simultaneity_group(),
                                                       ": partner ", partner_failed, " not at its target"),
                                          limits.max_retries, /*counts_toward_limit=*/!group_fault)
                          .status());
    }
  }
  return absl::OkStatus();
}

absl::Status TaskRunner::ReplanIfSceneChanged() {
  // Does the scene still match the plan? A done subtask's object that left its place, or a pending
  // subtask's object that vanished, asks for new subtasks.
  std::vector<std::string> mismatches;
  for (const common::Subtask& s : dag_.subtasks()) {
    const SubtaskProgress& p = progress_[s.id()];
    if (p.done && ObjectPresent(s.pick()) && !ObjectNear(s.pick(), p.place_x_m, p.place_y_m)) {
      mismatches.push_back(absl::StrCat(s.id(), " undone"));
    } else if (!p.done && !p.failed && !ObjectPresent(s.pick())) {
      mismatches.push_back(absl::StrCat(s.id(), " object missing"));
    }
  }
  if (mismatches.empty() || replans_ >= config_.max_replans) return absl::OkStatus();
  ++replans_;
  spdlog::info("scene no longer matches the plan ({}); generating new subtasks",
               absl::StrJoin(mismatches, ", "));
  // A scene the generator cannot make a plan of (a lid misread as its bowl: "the scene has no roll") does
  // not end the task: the plan it had goes on, and its pending subtasks succeed or fail on their own.
  const common::SubtaskDag previous_dag = dag_;
  const std::map<std::string, SubtaskProgress> previous_progress = progress_;
  const absl::Status replanned = Generate(/*replanned=*/true);
  if (!replanned.ok() && !absl::IsUnavailable(replanned) && !absl::IsDeadlineExceeded(replanned) &&
      !absl::IsCancelled(replanned)) {
    spdlog::warn("new subtasks refused ({}); going on with the current plan",
                 std::string(replanned.message()));
    dag_ = previous_dag;
    progress_ = previous_progress;
    return absl::OkStatus();
  }
  RETURN_IF_ERROR(replanned);
  // The new plan starts from the observed scene: what is already in place completes without motion.
  task_.mutable_metrics()->set_subtasks_done(0);
  task_.mutable_metrics()->set_subtasks_failed(0);
  return absl::OkStatus();
}

}  // namespace exs2d::orchestrator
