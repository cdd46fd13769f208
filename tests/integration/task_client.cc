#include "tests/integration/task_client.h"

#include "absl/strings/str_cat.h"

namespace exs2d::integration {
namespace {

std::string EventName(const orchestrator_v1::TaskEvent& event) {
  using orchestrator_v1::TaskEvent;
  switch (event.event_case()) {
    case TaskEvent::kAccepted:
      return "accepted";
    case TaskEvent::kObservationCaptured:
      return "observed";
    case TaskEvent::kSceneDescribed:
      return absl::StrCat("described(", event.scene_described().object_count(), ")");
    case TaskEvent::kSubtasksGenerated:
      return absl::StrCat("generated(", event.subtasks_generated().dag().subtasks_size(),
                          event.subtasks_generated().replanned() ? ",replanned" : "", ")");
    case TaskEvent::kRoundPlanned: {
      std::string who;
      for (const auto& a : event.round_planned().assignments()) {
        absl::StrAppend(&who, who.empty() ? "" : "+", a.arm(), "=", a.subtask_id(),
                        a.pipelined() ? "(pipelined)" : "");
      }
      return absl::StrCat(
          "planned(", event.round_planned().round(), ":", who,
          event.round_planned().single_arm_fallback()
              ? absl::StrCat(",fallback: ", event.round_planned().fallback_reason().substr(0, 160))
              : "",
          ")");
    }
    case TaskEvent::kRoundExecuted:
      return absl::StrCat("executed(", event.round_executed().round(), ")");
    case TaskEvent::kSubtaskDone:
      return absl::StrCat("done(", event.subtask_done().subtask_id(), ")");
    case TaskEvent::kSubtaskRetried:
      return absl::StrCat("retried(", event.subtask_retried().subtask_id(), ": ",
                          event.subtask_retried().reason(), ")");
    case TaskEvent::kSubtaskFailed:
      return absl::StrCat("failed(", event.subtask_failed().subtask_id(), ": ",
                          event.subtask_failed().reason(), ")");
    case TaskEvent::kArmDropped:
      return absl::StrCat("arm_dropped(", event.arm_dropped().arm(), ")");
    case TaskEvent::kFinished:
      return absl::StrCat("finished(", orchestrator_v1::TaskStatus_Name(event.finished().status()), ": ",
                          event.finished().status_message(), ")");
    case TaskEvent::EVENT_NOT_SET:
      break;
  }
  return "empty";
}

void Record(const orchestrator_v1::TaskEvent& event, TaskRun* run) {
  if (run->task_id.empty()) run->task_id = event.task_id();
  if (event.has_accepted()) run->world_id = event.accepted().world_id();
  if (event.has_finished()) {
    run->has_finished = true;
    run->finished = event.finished();
  }
  run->events.push_back(event);
}

}  // namespace

orchestrator_v1::ExecuteTaskRequest SimTaskRequest(const std::string& family, uint64_t seed,
                                                   orchestrator_v1::ExecutionMode mode) {
  orchestrator_v1::ExecuteTaskRequest request;
  request.mutable_sim_episode()->set_family(family);
  request.mutable_sim_episode()->set_seed(seed);
  request.mutable_sim_episode()->set_split(exs2d::arm::v1::TASK_SPLIT_EVAL);
  request.mutable_options()->set_mode(mode);
  request.mutable_options()->set_deadline_s(kSimTaskDeadlineS);
  return request;
}

TaskRun ExecuteTask(orchestrator_v1::OrchestratorService::Stub* stub,
                    const orchestrator_v1::ExecuteTaskRequest& request, absl::Duration timeout,
                    const std::function<void(const orchestrator_v1::TaskEvent&)>& on_event) {
  TaskRun run;
  const absl::Time start = absl::Now();
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(start + timeout));
  auto reader = stub->ExecuteTask(&context, request);
  orchestrator_v1::ExecuteTaskResponse response;
  while (reader->Read(&response)) {
    Record(response.event(), &run);
    if (on_event) on_event(response.event());
  }
  run.stream_status = reader->Finish();
  run.wall_time = absl::Now() - start;
  return run;
}

TaskRun WatchTask(orchestrator_v1::OrchestratorService::Stub* stub, const std::string& task_id,
                  uint64_t after_sequence, absl::Duration timeout) {
  TaskRun run;
  const absl::Time start = absl::Now();
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(start + timeout));
  orchestrator_v1::WatchTaskRequest request;
  request.set_task_id(task_id);
  request.set_after_sequence(after_sequence);
  auto reader = stub->WatchTask(&context, request);
  orchestrator_v1::WatchTaskResponse response;
  while (reader->Read(&response)) Record(response.event(), &run);
  run.stream_status = reader->Finish();
  run.wall_time = absl::Now() - start;
  return run;
}

absl::StatusOr<orchestrator_v1::Task> GetTask(orchestrator_v1::OrchestratorService::Stub* stub,
                                              const std::string& task_id) {
  grpc::ClientContext context;
  context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
  orchestrator_v1::GetTaskRequest request;
  request.set_task_id(task_id);
  orchestrator_v1::GetTaskResponse response;
  const grpc::Status status = stub->GetTask(&context, request, &response);
  if (!status.ok()) {
    return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
  }
  return response.task();
}

absl::StatusOr<std::vector<orchestrator_v1::Task>> ListAllTasks(
    orchestrator_v1::OrchestratorService::Stub* stub, orchestrator_v1::TaskStatus filter) {
  std::vector<orchestrator_v1::Task> tasks;
  std::string token;
  do {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
    orchestrator_v1::ListTasksRequest request;
    request.set_page_size(100);
    request.set_page_token(token);
    request.set_status_filter(filter);
    orchestrator_v1::ListTasksResponse response;
    const grpc::Status status = stub->ListTasks(&context, request, &response);
    if (!status.ok()) {
      return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
    }
    for (const orchestrator_v1::Task& task : response.tasks()) tasks.push_back(task);
    token = response.next_page_token();
  } while (!token.empty());
  return tasks;
}

std::string StreamViolations(const TaskRun& run) {
  std::string problems;
  for (size_t i = 0; i < run.events.size(); ++i) {
    const orchestrator_v1::TaskEvent& event = run.events[i];
    if (event.sequence() != i + 1) {
      absl::StrAppend(&problems, "event ", i, " has sequence ", event.sequence(), " (want ", i + 1, "); ");
    }
    if (event.task_id() != run.task_id) {
      absl::StrAppend(&problems, "event ", i, " has task id '", event.task_id(), "'; ");
    }
    if (event.has_finished() && i + 1 != run.events.size()) {
      absl::StrAppend(&problems, "finished event at ", i, " is not the last; ");
    }
  }
  // Even a task whose set-up failed (no world) streams TaskAccepted before its TaskFinished.
  if (!run.events.empty() && !run.events.front().has_accepted()) {
    absl::StrAppend(&problems, "first event is not 'accepted'; ");
  }
  return problems;
}

std::string EventSummary(const TaskRun& run) {
  std::string out;
  for (const orchestrator_v1::TaskEvent& event : run.events)
    absl::StrAppend(&out, out.empty() ? "" : " ", EventName(event));
  absl::StrAppend(&out, " | stream ", run.stream_status.error_code(), " ", run.stream_status.error_message());
  return out;
}

int FirstEventIndex(const TaskRun& run, orchestrator_v1::TaskEvent::EventCase kind) {
  for (size_t i = 0; i < run.events.size(); ++i) {
    if (run.events[i].event_case() == kind) return static_cast<int>(i);
  }
  return -1;
}

int CountEvents(const TaskRun& run, orchestrator_v1::TaskEvent::EventCase kind) {
  int count = 0;
  for (const orchestrator_v1::TaskEvent& event : run.events) count += event.event_case() == kind ? 1 : 0;
  return count;
}

}  // namespace exs2d::integration
