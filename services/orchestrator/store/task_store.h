// Durable record of every task: its request, status, every event it emitted and its final metrics (docs/architecture.md §7).
// SQLite in WAL mode; a restarted orchestrator reopens the same file and serves every record.
//
// The stored record format is the public contract's own messages (exs2d.orchestrator.v1.Task and TaskEvent,
// serialized), so what a client reads back is byte-for-byte what was recorded.
//
// Idempotency: a task's client_request_id is UNIQUE; CreateTask with a known id returns the existing task
// and `created = false` instead of starting a second one.
//
// Bounded (issue 17): ListTasks pages by bytes as well as by count (TaskStoreOptions::max_page_bytes), so a
// page always fits a gRPC message whatever the records hold; DeleteTask removes a finished task and its
// events; a retention policy (age, count, bytes) deletes the oldest finished tasks on every CreateTask; and
// when the database is still over max_database_bytes, CreateTask refuses with RESOURCE_EXHAUSTED -- reads,
// events of running tasks and idempotent replays keep working. Sizes are the database's used pages
// ((page_count - freelist_count) * page_size), WAL included.
//
// Thread-safety: all methods are safe to call concurrently (one connection, serialized by a mutex; SQLite's
// WAL lets other processes read meanwhile).
//
// Status codes: NOT_FOUND for an unknown task; INVALID_ARGUMENT for a bad page token or an event whose
// sequence is not last + 1; FAILED_PRECONDITION for deleting a task that has not finished; RESOURCE_EXHAUSTED
// for a new task while the database is full; INTERNAL for SQLite errors (with SQLite's message); UNAVAILABLE when the database
// file cannot be opened.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_STORE_TASK_STORE_H_
#define EXS2D_SERVICES_ORCHESTRATOR_STORE_TASK_STORE_H_

#include <cstdint>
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

// Which finished tasks (SUCCEEDED, FAILED, CANCELLED, INTERRUPTED) are deleted, oldest first. Tasks that are
// QUEUED or RUNNING are never deleted. Zero / infinite means no limit.
struct RetentionPolicy {
  absl::Duration max_age = absl::InfiniteDuration();  // by create time
  int64_t max_tasks = 0;                              // finished tasks kept
  int64_t max_bytes = 0;                              // database bytes kept
};

struct TaskStoreOptions {
  RetentionPolicy retention;
  // CreateTask is RESOURCE_EXHAUSTED while the database holds more than this after retention; 0 = no cap.
  int64_t max_database_bytes = 0;
  // Serialized bytes of the tasks of one ListTasks page (gRPC's default message limit is 4 MiB on clients);
  // a single task larger than this is listed with its `request` left out and request_omitted set.
  int64_t max_page_bytes = 2 * 1024 * 1024;
};

class TaskStore final {
 public:
  // Opens (creating if needed) the database at `path`; ":memory:" gives a private in-memory store.
  static absl::StatusOr<std::unique_ptr<TaskStore>> Open(const std::string& path,
                                                          TaskStoreOptions options = {});
  ~TaskStore();

  TaskStore(const TaskStore&) = delete;
  TaskStore& operator=(const TaskStore&) = delete;

  // Records a new QUEUED task with `task_id`, or returns the existing task with the same non-empty
  // client_request_id. Applies the retention policy first; RESOURCE_EXHAUSTED when the database is still
  // over max_database_bytes (an existing client_request_id is still answered).
  absl::StatusOr<CreateTaskResult> CreateTask(const std::string& task_id, const v1::ExecuteTaskRequest& request,
                                              absl::Time now);

  // Appends an event; its sequence must be the task's last_sequence + 1. The task's last_sequence and
  // update_time follow.
  absl::Status AppendEvent(const v1::TaskEvent& event);

  // Replaces the mutable fields of a task (status, status_message, metrics, world_id, instruction).
  absl::Status UpdateTask(const v1::Task& task, absl::Time now);

  absl::StatusOr<v1::Task> GetTask(const std::string& task_id);

  // Events of a task with sequence > after_sequence, in order (none when after_sequence >= 2^63: sequences
  // are stored as SQLite's signed 64-bit integers).
  absl::StatusOr<std::vector<v1::TaskEvent>> ListEvents(const std::string& task_id, uint64_t after_sequence);

  // Newest first. page_size 0 means 50; at most 1000. status UNSPECIFIED lists all. A page also ends before
  // its tasks pass max_page_bytes (at least one task per page).
  absl::StatusOr<TaskPage> ListTasks(uint32_t page_size, const std::string& page_token,
                                     v1::TaskStatus status_filter);

  // Deletes a finished task and its events. NOT_FOUND for an unknown task, FAILED_PRECONDITION for one that
  // is QUEUED or RUNNING.
  absl::Status DeleteTask(const std::string& task_id);

  // Deletes what the retention policy says; returns how many tasks went.
  absl::StatusOr<int64_t> ApplyRetention(absl::Time now);

  // Bytes in use by the database (pages not on the free list).
  absl::StatusOr<int64_t> DatabaseBytes();

  // Marks every QUEUED or RUNNING task INTERRUPTED (called at start-up, when no task of this process can be
  // running), appends TaskFinished(INTERRUPTED, reason) to its events (TaskAccepted first when it had none),
  // and returns their ids.
  absl::StatusOr<std::vector<std::string>> InterruptUnfinished(absl::Time now, const std::string& reason);

 private:
  TaskStore(sqlite3* db, TaskStoreOptions options) : options_(options), db_(db) {}
  absl::Status Exec(const char* sql) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  absl::StatusOr<v1::Task> GetTaskLocked(const std::string& task_id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  absl::Status DeleteTaskLocked(const std::string& task_id) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  absl::StatusOr<int64_t> ApplyRetentionLocked(absl::Time now) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  absl::StatusOr<int64_t> DatabaseBytesLocked() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  absl::StatusOr<int64_t> PragmaInt(const char* sql) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const TaskStoreOptions options_;

  absl::Mutex mutex_;
  sqlite3* db_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace exs2d::orchestrator

#endif  // EXS2D_SERVICES_ORCHESTRATOR_STORE_TASK_STORE_H_
