#include "services/orchestrator/orchestrator_service.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/grpc_status/grpc_status.h"
#include "common/status/status_macros.h"
#include "services/orchestrator/recording/task_recorder.h"

namespace exs2d::orchestrator {
namespace {

bool Terminal(v1::TaskStatus status) {
  return status == v1::TASK_STATUS_SUCCEEDED || status == v1::TASK_STATUS_FAILED ||
         status == v1::TASK_STATUS_CANCELLED || status == v1::TASK_STATUS_INTERRUPTED;
}

}  // namespace

std::string RandomTaskId() {
  static thread_local std::mt19937_64 rng(std::random_device{}());
  return absl::StrFormat("t-%d-%08x", absl::ToUnixMicros(absl::Now()), static_cast<uint32_t>(rng()));
}

absl::Status ValidateExecuteTaskRequest(const v1::ExecuteTaskRequest& request) {
  if (request.instruction().empty() && !request.has_sim_episode()) {
    return absl::InvalidArgumentError("instruction: required unless sim_episode is set");
  }
  if (request.has_sim_episode()) {
    if (request.sim_episode().family().empty()) {
      return absl::InvalidArgumentError("sim_episode.family: required");
    }
    if (!exs2d::arm::v1::TaskSplit_IsValid(request.sim_episode().split())) {
      return absl::InvalidArgumentError("sim_episode.split: unknown value");
    }
  }
  const v1::TaskOptions& options = request.options();
  if (!v1::ExecutionMode_IsValid(options.mode())) return absl::InvalidArgumentError("options.mode: unknown value");
  if (!exs2d::coordination::v1::AllocationMode_IsValid(options.allocation_mode())) {
    return absl::InvalidArgumentError("options.allocation_mode: unknown value");
  }
  if (!exs2d::grounding::v1::MaskMode_IsValid(options.mask_mode())) {
    return absl::InvalidArgumentError("options.mask_mode: unknown value");
  }
  if (!exs2d::coordination::v1::Planner_IsValid(options.planner())) {
    return absl::InvalidArgumentError("options.planner: unknown value");
  }
  if (options.max_rounds() > 1000) return absl::InvalidArgumentError("options.max_rounds: at most 1000");
  if (!std::isfinite(options.deadline_s()) || options.deadline_s() < 0 || options.deadline_s() > 86400) {
    return absl::InvalidArgumentError("options.deadline_s: must be in [0, 86400] seconds");
  }
  if (options.max_retries_per_subtask() > 10) {
    return absl::InvalidArgumentError("options.max_retries_per_subtask: at most 10");
  }
  return absl::OkStatus();
}

OrchestratorServiceImpl::OrchestratorServiceImpl(TaskStore* store, EventLog* events, TaskManager* manager,
                                                 TaskIdGenerator ids)
    : store_(store), events_(events), manager_(manager), ids_(std::move(ids)) {}

absl::Status OrchestratorServiceImpl::StreamEvents(grpc::ServerContext* context, const std::string& task_id,
                                                   uint64_t after_sequence,
                                                   const std::function<bool(const v1::TaskEvent&)>& write) {
  uint64_t sent = after_sequence;
  // The runner records a task's final status just before it appends TaskFinished (and, for a task whose
  // set-up failed, TaskAccepted before it): a terminal task without its TaskFinished yet is still finishing.
  // Only a record that never gets one (written before recovery appended them) ends the stream without it.
  constexpr absl::Duration kFinishingGrace = absl::Seconds(2);
  absl::Time terminal_since = absl::InfiniteFuture();
  while (!context->IsCancelled()) {
    ASSIGN_OR_RETURN(std::vector<v1::TaskEvent> events, store_->ListEvents(task_id, sent));
    for (const v1::TaskEvent& event : events) {
      if (!write(event)) return absl::OkStatus();  // Client gone.
      sent = event.sequence();
      if (event.has_finished()) return absl::OkStatus();
    }
    ASSIGN_OR_RETURN(v1::Task task, store_->GetTask(task_id));
    if (Terminal(task.status()) && task.last_sequence() <= sent) {
      const absl::Time now = absl::Now();
      if (terminal_since == absl::InfiniteFuture()) terminal_since = now;
      if (now - terminal_since >= kFinishingGrace) return absl::OkStatus();
    }
    // Wake on a new event; the timeout only bounds how late a client cancellation is noticed.
    events_->WaitForEvents(task_id, sent, absl::Milliseconds(200));
  }
  return absl::CancelledError("client cancelled the stream");
}

grpc::Status OrchestratorServiceImpl::ExecuteTask(grpc::ServerContext* context,
                                                  const v1::ExecuteTaskRequest* request,
                                                  grpc::ServerWriter<v1::ExecuteTaskResponse>* writer) {
  if (absl::Status valid = ValidateExecuteTaskRequest(*request); !valid.ok()) return ToGrpcStatus(valid);
  // A whole-task deadline shorter than one capture cannot be met: say so before a record exists, instead of
  // storing a task that fails at its first call (issue 17: 0.001 s gave UNAVAILABLE and a FAILED record).
  if (const double deadline_s = request->options().deadline_s(); deadline_s > 0 && deadline_s < kMinTaskDeadlineS) {
    return ToGrpcStatus(absl::DeadlineExceededError(
        absl::StrCat("options.deadline_s: ", deadline_s, " s passes before the first observation (at least ",
                     kMinTaskDeadlineS, " s); nothing was started")));
  }
  absl::StatusOr<const CellDependencies*> cell = manager_->FindCell(request->cell_id());
  if (!cell.ok()) return ToGrpcStatus(cell.status());
  if (request->has_sim_episode() && !(*cell)->simulated) {
    return ToGrpcStatus(absl::InvalidArgumentError(
        absl::StrCat("sim_episode: cell \"", (*cell)->cell_id, "\" is a hardware cell")));
  }
  absl::StatusOr<CreateTaskResult> created = store_->CreateTask(ids_(), *request, absl::Now());
  if (!created.ok()) return ToGrpcStatus(created.status());
  const std::string task_id = created->task.task_id();
  if (created->created) {
    if (absl::Status started = manager_->Start(*cell, created->task); !started.ok()) {
      v1::Task refused = created->task;
      refused.set_status(v1::TASK_STATUS_FAILED);
      refused.set_status_message(std::string(started.message()));
      store_->UpdateTask(refused, absl::Now()).IgnoreError();
      // The task has an id: its stream, like every other, is TaskAccepted then TaskFinished; the caller then
      // gets the refusal's own code.
      events_->FinishWithoutRunning(refused, v1::TASK_STATUS_FAILED, refused.status_message()).IgnoreError();
      StreamEvents(context, task_id, 0, [writer](const v1::TaskEvent& event) {
        v1::ExecuteTaskResponse response;
        *response.mutable_event() = event;
        return writer->Write(response);
      }).IgnoreError();
      return ToGrpcStatus(started);
    }
  }
  absl::Status streamed = StreamEvents(context, task_id, 0, [writer](const v1::TaskEvent& event) {
    v1::ExecuteTaskResponse response;
    *response.mutable_event() = event;
    return writer->Write(response);
  });
  if (!streamed.ok()) return ToGrpcStatus(streamed);
  // The caller that started the task learns that a dependency was down (UNAVAILABLE) or the deadline passed;
  // every other ending is in the task's final event and the stream closes OK.
  absl::Status final_status = manager_->FinalStatus(task_id, absl::Seconds(5));
  if (absl::IsUnavailable(final_status) || absl::IsDeadlineExceeded(final_status)) return ToGrpcStatus(final_status);
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::WatchTask(grpc::ServerContext* context, const v1::WatchTaskRequest* request,
                                                grpc::ServerWriter<v1::WatchTaskResponse>* writer) {
  if (request->task_id().empty()) return ToGrpcStatus(absl::InvalidArgumentError("task_id: required"));
  absl::Status streamed = StreamEvents(context, request->task_id(), request->after_sequence(),
                                       [writer](const v1::TaskEvent& event) {
                                         v1::WatchTaskResponse response;
                                         *response.mutable_event() = event;
                                         return writer->Write(response);
                                       });
  return ToGrpcStatus(streamed);
}

grpc::Status OrchestratorServiceImpl::GetTask(grpc::ServerContext*, const v1::GetTaskRequest* request,
                                              v1::GetTaskResponse* response) {
  if (request->task_id().empty()) return ToGrpcStatus(absl::InvalidArgumentError("task_id: required"));
  absl::StatusOr<v1::Task> task = store_->GetTask(request->task_id());
  if (!task.ok()) return ToGrpcStatus(task.status());
  *response->mutable_task() = std::move(*task);
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::ListTasks(grpc::ServerContext*, const v1::ListTasksRequest* request,
                                                v1::ListTasksResponse* response) {
  if (!v1::TaskStatus_IsValid(request->status_filter())) {
    return ToGrpcStatus(absl::InvalidArgumentError("status_filter: unknown value"));
  }
  absl::StatusOr<TaskPage> page =
      store_->ListTasks(request->page_size(), request->page_token(), request->status_filter());
  if (!page.ok()) return ToGrpcStatus(page.status());
  for (v1::Task& task : page->tasks) *response->add_tasks() = std::move(task);
  response->set_next_page_token(page->next_page_token);
  return grpc::Status::OK;
}

grpc::Status OrchestratorServiceImpl::CancelTask(grpc::ServerContext*, const v1::CancelTaskRequest* request,
                                                 v1::CancelTaskResponse* response) {
  if (request->task_id().empty()) return ToGrpcStatus(absl::InvalidArgumentError("task_id: required"));
  absl::StatusOr<v1::Task> task = store_->GetTask(request->task_id());
  if (!task.ok()) return ToGrpcStatus(task.status());
  if (Terminal(task->status())) {
    return ToGrpcStatus(absl::FailedPreconditionError(absl::StrCat(
        "task ", request->task_id(), " already ended as ", v1::TaskStatus_Name(task->status()))));
  }
  const std::string reason = request->reason().empty() ? "cancelled by client" : request->reason();
  if (absl::Status cancelled = manager_->Cancel(request->task_id(), reason); !cancelled.ok()) {
    return ToGrpcStatus(cancelled);
  }
  // Wait (bounded) for the runner to record the end, so the answer shows the final state.
  const absl::Time give_up = absl::Now() + absl::Seconds(30);
  for (uint64_t seen = task->last_sequence();;) {
    absl::StatusOr<v1::Task> now = store_->GetTask(request->task_id());
    if (!now.ok()) return ToGrpcStatus(now.status());
    if (Terminal(now->status()) || absl::Now() > give_up ||
        !events_->WaitForEvents(request->task_id(), seen, absl::Seconds(10))) {
      *response->mutable_task() = std::move(*now);
      return grpc::Status::OK;
    }
    seen = now->last_sequence();
  }
}

grpc::Status OrchestratorServiceImpl::DeleteTask(grpc::ServerContext*, const v1::DeleteTaskRequest* request,
                                                 v1::DeleteTaskResponse*) {
  if (request->task_id().empty()) return ToGrpcStatus(absl::InvalidArgumentError("task_id: required"));
  return ToGrpcStatus(store_->DeleteTask(request->task_id()));
}

grpc::Status OrchestratorServiceImpl::GetTaskRecording(grpc::ServerContext* context,
                                                       const v1::GetTaskRecordingRequest* request,
                                                       grpc::ServerWriter<v1::GetTaskRecordingResponse>* writer) {
  if (request->task_id().empty()) return ToGrpcStatus(absl::InvalidArgumentError("task_id: required"));
  absl::StatusOr<v1::Task> task = store_->GetTask(request->task_id());
  if (!task.ok()) return ToGrpcStatus(task.status());
  std::shared_ptr<recording::TaskRecorder> recorder = recording::InstalledTaskRecorder();
  if (recorder == nullptr) {
    return ToGrpcStatus(absl::NotFoundError(
        absl::StrCat("task_id: no recording of task ", request->task_id(), ": recording is off (recording.enabled)")));
  }
  absl::StatusOr<std::string> path = recorder->RecordingPath(request->task_id());
  if (!path.ok()) return ToGrpcStatus(path.status());
  std::ifstream file(*path, std::ios::binary | std::ios::ate);
  if (!file) return ToGrpcStatus(absl::InternalError(absl::StrCat("recording '", *path, "' cannot be read")));
  const uint64_t total = static_cast<uint64_t>(file.tellg());
  file.seekg(0);
  constexpr std::size_t kChunkBytes = 1 << 20;
  std::string buffer(kChunkBytes, '\0');
  for (uint64_t offset = 0; offset < total && !context->IsCancelled();) {
    file.read(buffer.data(), static_cast<std::streamsize>(std::min<uint64_t>(kChunkBytes, total - offset)));
    const std::size_t got = static_cast<std::size_t>(file.gcount());
    if (got == 0) return ToGrpcStatus(absl::InternalError(absl::StrCat("recording '", *path, "' ended early")));
    v1::GetTaskRecordingResponse chunk;
    chunk.set_data(buffer.data(), got);
    chunk.set_offset(offset);
    chunk.set_total_bytes(total);
    if (!writer->Write(chunk)) break;
    offset += got;
  }
  return grpc::Status::OK;
}

}  // namespace exs2d::orchestrator
