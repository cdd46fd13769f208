// Owns the running tasks: one thread per task, one task at a time on a hardware cell (a second one gets
// FAILED_PRECONDITION, or waits in a bounded queue when it asked to), any number on a simulated cell (each in a
// world of its own). Cancellation and shutdown stop the arms through the runners.
//
// Thread-safety: all methods are thread-safe.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_TASK_MANAGER_H_
#define EXS2D_SERVICES_ORCHESTRATOR_TASK_MANAGER_H_

#include <deque>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/synchronization/mutex.h"
#include "common/metrics/metric_registry.h"
#include "services/orchestrator/event_log.h"
#include "services/orchestrator/store/task_store.h"
#include "services/orchestrator/task_runner.h"

namespace exs2d::orchestrator {

struct CellDependencies {
  std::string cell_id;
  bool simulated = true;
  Dependencies services;
};

struct TaskManagerOptions {
  LoopConfig loop;
  int queue_capacity = 4;  // Tasks waiting for a busy hardware cell.
};

class TaskManager final {
 public:
  TaskManager(std::vector<CellDependencies> cells, TaskManagerOptions options, TaskStore* store, EventLog* events);
  ~TaskManager();  // Interrupts what still runs (InterruptAll) and joins every thread.

  // INVALID_ARGUMENT naming cell_id when the cell is unknown; "" picks the first cell.
  absl::StatusOr<const CellDependencies*> FindCell(const std::string& cell_id) const;

  // Starts `task` (already stored as QUEUED) on `cell`. FAILED_PRECONDITION when a hardware cell is busy and
  // the task did not ask to wait, or the wait queue is full.
  absl::Status Start(const CellDependencies* cell, const v1::Task& task);

  // Cancels a running or queued task (a queued one ends CANCELLED with TaskAccepted + TaskFinished events).
  // NOT_FOUND when it is not running in this process.
  absl::Status Cancel(const std::string& task_id, const std::string& reason);

  // The status Run() returned for a task that ran here (UNAVAILABLE naming a dependency, ...). Waits up to
  // `timeout` for a running task's thread to report it (its last event is stored just before); OK when unknown.
  absl::Status FinalStatus(const std::string& task_id, absl::Duration timeout = absl::ZeroDuration()) const;

  // Server shutdown: refuses new tasks (UNAVAILABLE), interrupts every running task with `reason` (each ends
  // INTERRUPTED, its arms told to stop) and ends every queued one INTERRUPTED without running it. Returns at
  // once; the destructor joins the tasks' threads. Called on SIGTERM, before the server's grace period, so
  // the tasks end (and their WatchTask streams with them) within it.
  void InterruptAll(const std::string& reason);

 private:
  struct Running {
    std::unique_ptr<TaskRunner> runner;
    std::thread thread;
    std::string cell_id;
  };
  struct Queued {
    const CellDependencies* cell;
    v1::Task task;
  };

  void Launch(const CellDependencies* cell, const v1::Task& task) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  void OnFinished(const std::string& task_id, const std::string& cell_id, absl::Status status);

  std::vector<CellDependencies> cells_;
  TaskManagerOptions options_;
  TaskStore* store_;
  EventLog* events_;

  mutable absl::Mutex mutex_;
  std::map<std::string, Running> running_ ABSL_GUARDED_BY(mutex_);
  std::map<std::string, std::string> busy_cells_ ABSL_GUARDED_BY(mutex_);  // hardware cell -> task id
  std::map<std::string, std::deque<Queued>> queues_ ABSL_GUARDED_BY(mutex_);
  std::map<std::string, absl::Status> final_status_ ABSL_GUARDED_BY(mutex_);
  std::vector<std::thread> finished_threads_ ABSL_GUARDED_BY(mutex_);
  bool shutting_down_ ABSL_GUARDED_BY(mutex_) = false;
  // exs2d_tasks_running and exs2d_task_queue_depth, read at scrape time; last so they go first.
  metrics::GaugeCallbackHandle running_gauge_;
  metrics::GaugeCallbackHandle queue_gauge_;
};

}  // namespace exs2d::orchestrator

#endif  // EXS2D_SERVICES_ORCHESTRATOR_TASK_MANAGER_H_
