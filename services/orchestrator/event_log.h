// Appends task events to the task store and wakes the streams that watch them. Assigns each event its
// sequence number (last + 1) and time, so every event a client sees was stored first.
//
// Thread-safety: all methods are thread-safe. WaitForEvents blocks until a task has an event after a given
// sequence, the task is marked finished, or the timeout passes.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_EVENT_LOG_H_
#define EXS2D_SERVICES_ORCHESTRATOR_EVENT_LOG_H_

#include <map>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "exs2d/orchestrator/v1/orchestrator.pb.h"
#include "services/orchestrator/store/task_store.h"

namespace exs2d::orchestrator {

class EventLog final {
 public:
  explicit EventLog(TaskStore* store) : store_(store) {}

  // Stores `event` (task_id and payload set by the caller) with the next sequence number and the current
  // time; returns the stored event.
  absl::StatusOr<v1::TaskEvent> Append(v1::TaskEvent event);

  // Returns when the task's last sequence exceeds `after_sequence`, the task is marked finished, or
  // `timeout` passes. True when there is something new to read (or the task finished).
  bool WaitForEvents(const std::string& task_id, uint64_t after_sequence, absl::Duration timeout);

  // No more events will come for the task: wakes every waiter.
  void MarkFinished(const std::string& task_id);

  // Ends a task that never ran (refused by a busy hardware cell, cancelled while queued): appends TaskAccepted
  // (when the task has no event yet, so every stream starts with it) and TaskFinished(status, message), then
  // marks the task finished. `task` is the stored record (its request goes into TaskAccepted).
  absl::Status FinishWithoutRunning(const v1::Task& task, v1::TaskStatus status, const std::string& message);

 private:
  struct TaskState {
    uint64_t last_sequence = 0;
    bool known = false;
    bool finished = false;
  };

  TaskStore* store_;
  absl::Mutex mutex_;
  std::map<std::string, TaskState> tasks_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace exs2d::orchestrator

#endif  // EXS2D_SERVICES_ORCHESTRATOR_EVENT_LOG_H_
