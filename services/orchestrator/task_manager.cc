#include "services/orchestrator/task_manager.h"

#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "common/tracing/request_trace.h"
#include "spdlog/spdlog.h"

namespace exs2d::orchestrator {

TaskManager::TaskManager(std::vector<CellDependencies> cells, TaskManagerOptions options, TaskStore* store,
                         EventLog* events)
    : cells_(std::move(cells)), options_(options), store_(store), events_(events) {
  metrics::MetricRegistry& registry = metrics::MetricRegistry::Default();
  running_gauge_ = registry.AddGaugeCallback("exs2d_tasks_running", "Tasks running in this orchestrator.", {}, {},
                                             [this] {
                                               absl::MutexLock lock(&mutex_);
                                               return static_cast<double>(running_.size());
                                             });
  queue_gauge_ = registry.AddGaugeCallback(
      "exs2d_task_queue_depth", "Tasks waiting for a busy hardware cell.", {}, {}, [this] {
        absl::MutexLock lock(&mutex_);
        std::size_t waiting = 0;
        for (const auto& [cell, queue] : queues_) waiting += queue.size();
        return static_cast<double>(waiting);
      });
}

TaskManager::~TaskManager() {
  InterruptAll("orchestrator shutting down");
  std::vector<std::thread> threads;
  {
    absl::MutexLock lock(&mutex_);
    for (auto& [id, running] : running_) threads.push_back(std::move(running.thread));
    threads.insert(threads.end(), std::make_move_iterator(finished_threads_.begin()),
                   std::make_move_iterator(finished_threads_.end()));
    finished_threads_.clear();
  }
  for (std::thread& thread : threads) {
    if (thread.joinable()) thread.join();
  }
}

absl::StatusOr<const CellDependencies*> TaskManager::FindCell(const std::string& cell_id) const {
  if (cells_.empty()) return absl::FailedPreconditionError("the orchestrator has no cell configured");
  if (cell_id.empty()) return &cells_.front();
  for (const CellDependencies& cell : cells_) {
    if (cell.cell_id == cell_id) return &cell;
  }
  std::string known;
  for (const CellDependencies& cell : cells_) absl::StrAppend(&known, known.empty() ? "" : ", ", cell.cell_id);
  return absl::InvalidArgumentError(absl::StrCat("cell_id: unknown cell \"", cell_id, "\" (known: ", known, ")"));
}

absl::Status TaskManager::Start(const CellDependencies* cell, const v1::Task& task) {
  // The task's trace: the one its ExecuteTask call came with (or was given on arrival), for every call it makes.
  const tracing::TraceContext* request_trace = tracing::CurrentTrace();
  const tracing::TraceContext trace = request_trace != nullptr ? *request_trace : tracing::NewTrace();
  absl::MutexLock lock(&mutex_);
  if (shutting_down_) return absl::UnavailableError("orchestrator is shutting down");
  if (!cell->simulated) {
    auto busy = busy_cells_.find(cell->cell_id);
    if (busy != busy_cells_.end()) {
      std::deque<Queued>& queue = queues_[cell->cell_id];
      if (!task.request().options().wait_for_cell()) {
        return absl::FailedPreconditionError(absl::StrCat("cell \"", cell->cell_id, "\" is running task ",
                                                          busy->second, "; one task at a time on a hardware cell"));
      }
      if (static_cast<int>(queue.size()) >= options_.queue_capacity) {
        return absl::FailedPreconditionError(absl::StrCat("cell \"", cell->cell_id, "\" is busy and its queue of ",
                                                          options_.queue_capacity, " tasks is full"));
      }
      tracing::TaskTraces::Put(task.task_id(), trace);
      queue.push_back({cell, task});
      return absl::OkStatus();
    }
    busy_cells_[cell->cell_id] = task.task_id();
  }
  tracing::TaskTraces::Put(task.task_id(), trace);
  Launch(cell, task);
  return absl::OkStatus();
}

void TaskManager::Launch(const CellDependencies* cell, const v1::Task& task) {
  auto runner = std::make_unique<TaskRunner>(cell->services, options_.loop, events_, store_, task, cell->simulated);
  TaskRunner* raw = runner.get();
  Running& running = running_[task.task_id()];
  running.runner = std::move(runner);
  running.cell_id = cell->cell_id;
  const std::string task_id = task.task_id();
  const std::string cell_id = cell->cell_id;
  running.thread = std::thread([this, raw, task_id, cell_id] {
    // trace_id on every line the task's thread logs (the runner adds task_id).
    const std::optional<tracing::TraceContext> trace = tracing::TaskTraces::Find(task_id);
    absl::Status status;
    {
      tracing::ScopedTrace scope(trace.has_value() ? *trace : tracing::NewTrace());
      status = raw->Run();
    }
    tracing::TaskTraces::Erase(task_id);
    OnFinished(task_id, cell_id, std::move(status));
  });
}

void TaskManager::OnFinished(const std::string& task_id, const std::string& cell_id, absl::Status status) {
  absl::MutexLock lock(&mutex_);
  final_status_[task_id] = status;
  auto it = running_.find(task_id);
  if (it != running_.end()) {
    // This runs on the task's own thread: hand the thread to the destructor to join.
    finished_threads_.push_back(std::move(it->second.thread));
    running_.erase(it);
  }
  auto busy = busy_cells_.find(cell_id);
  if (busy != busy_cells_.end() && busy->second == task_id) {
    busy_cells_.erase(busy);
    std::deque<Queued>& queue = queues_[cell_id];
    if (!queue.empty() && !shutting_down_) {
      Queued next = std::move(queue.front());
      queue.pop_front();
      busy_cells_[cell_id] = next.task.task_id();
      Launch(next.cell, next.task);
    }
  }
}

absl::Status TaskManager::Cancel(const std::string& task_id, const std::string& reason) {
  absl::MutexLock lock(&mutex_);
  auto it = running_.find(task_id);
  if (it != running_.end()) {
    it->second.runner->Cancel(reason);
    return absl::OkStatus();
  }
  for (auto& [cell_id, queue] : queues_) {
    for (auto q = queue.begin(); q != queue.end(); ++q) {
      if (q->task.task_id() != task_id) continue;
      v1::Task task = q->task;
      queue.erase(q);
      task.set_status(v1::TASK_STATUS_CANCELLED);
      task.set_status_message(reason);
      store_->UpdateTask(task, absl::Now()).IgnoreError();
      events_->FinishWithoutRunning(task, v1::TASK_STATUS_CANCELLED, reason).IgnoreError();
      return absl::OkStatus();
    }
  }
  return absl::NotFoundError(absl::StrCat("task ", task_id, " is not running"));
}

absl::Status TaskManager::FinalStatus(const std::string& task_id, absl::Duration timeout) const {
  absl::MutexLock lock(&mutex_);
  auto reported = [&]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) {
    return final_status_.count(task_id) != 0 || running_.count(task_id) == 0;
  };
  mutex_.AwaitWithTimeout(absl::Condition(&reported), timeout);
  auto it = final_status_.find(task_id);
  return it == final_status_.end() ? absl::OkStatus() : it->second;
}

void TaskManager::InterruptAll(const std::string& reason) {
  absl::MutexLock lock(&mutex_);
  if (shutting_down_) return;
  shutting_down_ = true;
  for (auto& [id, running] : running_) running.runner->Interrupt(reason);
  for (auto& [cell_id, queue] : queues_) {
    for (Queued& queued : queue) {
      v1::Task task = queued.task;
      task.set_status(v1::TASK_STATUS_INTERRUPTED);
      task.set_status_message(reason);
      store_->UpdateTask(task, absl::Now()).IgnoreError();
      events_->FinishWithoutRunning(task, v1::TASK_STATUS_INTERRUPTED, reason).IgnoreError();
    }
    queue.clear();
  }
}

}  // namespace exs2d::orchestrator
