#include "services/orchestrator/event_log.h"

#include "common/status/status_macros.h"
#include "services/orchestrator/recording/task_recorder.h"
#include "services/orchestrator/task_event_metrics.h"
#include "google/protobuf/util/time_util.h"

namespace exs2d::orchestrator {

absl::StatusOr<v1::TaskEvent> EventLog::Append(v1::TaskEvent event) {
  absl::MutexLock lock(&mutex_);
  TaskState& state = tasks_[event.task_id()];
  if (!state.known) {
    ASSIGN_OR_RETURN(v1::Task task, store_->GetTask(event.task_id()));
    state.last_sequence = task.last_sequence();
    state.known = true;
  }
  event.set_sequence(state.last_sequence + 1);
  *event.mutable_time() =
      google::protobuf::util::TimeUtil::MicrosecondsToTimestamp(absl::ToUnixMicros(absl::Now()));
  RETURN_IF_ERROR(store_->AppendEvent(event));
  state.last_sequence = event.sequence();
  RecordTaskEventMetrics(event);
  recording::RecordEvent(event);
  return event;
}

bool EventLog::WaitForEvents(const std::string& task_id, uint64_t after_sequence, absl::Duration timeout) {
  absl::MutexLock lock(&mutex_);
  auto has_news = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) {
    auto it = tasks_.find(task_id);
    return it != tasks_.end() && (it->second.finished || it->second.last_sequence > after_sequence);
  };
  return mutex_.AwaitWithTimeout(absl::Condition(&has_news), timeout);
}

void EventLog::MarkFinished(const std::string& task_id) {
  absl::MutexLock lock(&mutex_);
  tasks_[task_id].finished = true;
}

absl::Status EventLog::FinishWithoutRunning(const v1::Task& task, v1::TaskStatus status,
                                            const std::string& message) {
  ASSIGN_OR_RETURN(v1::Task stored, store_->GetTask(task.task_id()));
  if (stored.last_sequence() == 0) {
    v1::TaskEvent accepted;
    accepted.set_task_id(task.task_id());
    *accepted.mutable_accepted()->mutable_request() = task.request();
    accepted.mutable_accepted()->set_world_id(task.world_id());
    accepted.mutable_accepted()->set_instruction(task.instruction().empty() ? task.request().instruction()
                                                                            : task.instruction());
    RETURN_IF_ERROR(Append(std::move(accepted)).status());
  }
  v1::TaskEvent finished;
  finished.set_task_id(task.task_id());
  finished.mutable_finished()->set_status(status);
  finished.mutable_finished()->set_status_message(message);
  *finished.mutable_finished()->mutable_metrics() = stored.metrics();
  absl::Status appended = Append(std::move(finished)).status();
  MarkFinished(task.task_id());
  return appended;
}

}  // namespace exs2d::orchestrator
