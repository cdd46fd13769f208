// Durable record of every task: its request, status, every event it emitted and its final metrics (DESIGN §7).
// SQLite in WAL mode; a restarted orchestrator reopens the same file and serves every record.
//
// The stored record format is the public contract's own messages (exs2d.orchestrator.v1.Task and TaskEvent,
// serialized), so what a client reads back is byte-for-byte what was recorded.
//
// Idempotency: a task's client_request_id is UNIQUE; CreateTask with a known id returns the existing task
// and `created = false` instead of starting a second one.
//
// Thread-safety: all methods are safe to call concurrently (one connection, serialized by a mutex; SQLite's
// WAL lets other processes read meanwhile).
//
// Status codes: NOT_FOUND for an unknown task; INVALID_ARGUMENT for a bad page token or an event whose
// sequence is not last + 1; INTERNAL for SQLite errors (with SQLite's message); UNAVAILABLE when the database
// file cannot be opened.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_STORE_TASK_STORE_H_
#define EXS2D_SERVICES_ORCHESTRATOR_STORE_TASK_STORE_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "exs2d/orchestrator/v1/orchestrator.pb.h"

struct sqlite3;

namespace exs2d::orchestrator {

struct CreateTaskResult {
  v1::Task task;
  bool created = false;  // False when client_request_id matched an existing task.
};

struct TaskPage {
  std::vector<v1::Task> tasks;
  std::string next_page_token;  // Empty on the last page.
};

class TaskStore final {
 public:
  // Opens (creating if needed) the database at `path`; ":memory:" gives a private in-memory store.
  static absl::StatusOr<std::unique_ptr<TaskStore>> Open(const std::string& path);
  ~TaskStore();

  TaskStore(const TaskStore&) = delete;
  TaskStore& operator=(const TaskStore&) = delete;

  // Records a new QUEUED task with `task_id`, or returns the existing task with the same non-empty
  // client_request_id.
  absl::StatusOr<CreateTaskResult> CreateTask(const std::string& task_id, const v1::ExecuteTaskRequest& request,
                                              absl::Time now);

  // Appends an event; its sequence must be the task's last_sequence + 1. The task's last_sequence and
  // update_time follow.
  absl::Status AppendEvent(const v1::TaskEvent& event);

  // Replaces the mutable fields of a task (status, status_message, metrics, world_id, instruction).
  absl::Status UpdateTask(const v1::Task& task, absl::Time now);

  absl::StatusOr<v1::Task> GetTask(const std::string& task_id);

  // Events of a task with sequence > after_sequence, in order.
  absl::StatusOr<std::vector<v1::TaskEvent>> ListEvents(const std::string& task_id, uint64_t after_sequence);

  // Newest first. page_size 0 means 50; at most 1000. status UNSPECIFIED lists all.
  absl::StatusOr<TaskPage> ListTasks(uint32_t page_size, const std::string& page_token,
                                     v1::TaskStatus status_filter);

  // Marks every QUEUED or RUNNING task INTERRUPTED (called at start-up, when no task of this process can be
  // running), appends TaskFinished(INTERRUPTED, reason) to its events (TaskAccepted first when it had none),
  // and returns their ids.
  absl::StatusOr<std::vector<std::string>> InterruptUnfinished(absl::Time now, const std::string& reason);

 private:
  explicit TaskStore(sqlite3* db) : db_(db) {}
  absl::Status Exec(const char* sql) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  absl::StatusOr<v1::Task> GetTaskLocked(const std::string& task_id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  absl::Mutex mutex_;
  sqlite3* db_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace exs2d::orchestrator

#endif  // EXS2D_SERVICES_ORCHESTRATOR_STORE_TASK_STORE_H_
