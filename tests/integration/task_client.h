// Client-side helpers of the integration tests: build simulated-episode requests, run ExecuteTask to its end
// while collecting (and optionally reacting to) every event, and check the stream's invariants.
//
// Thread-safety: free functions; a TaskRun belongs to its caller. The on_event callback runs on the reading
// thread, between two reads, so it may call the orchestrator (CancelTask) or kill a process.
#ifndef EXS2D_TESTS_INTEGRATION_TASK_CLIENT_H_
#define EXS2D_TESTS_INTEGRATION_TASK_CLIENT_H_

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "exs2d/orchestrator/v1/orchestrator.grpc.pb.h"

namespace exs2d::integration {

namespace orchestrator_v1 = ::exs2d::orchestrator::v1;

// What one ExecuteTask (or WatchTask) call delivered.
struct TaskRun {
  grpc::Status stream_status;  // how the stream ended
  std::vector<orchestrator_v1::TaskEvent> events;
  std::string task_id;                     // from the first event
  std::string world_id;                    // from the accepted event
  bool has_finished = false;               // a TaskFinished event arrived
  orchestrator_v1::TaskFinished finished;  // that event
  absl::Duration wall_time;                // call start to stream end
};

// The orchestrator-side deadline SimTaskRequest sets: a stuck task ends FAILED ("task deadline passed") well
// within the ctest TIMEOUT. Client calls wait kSimTaskDeadlineS plus a margin for the evaluation.
constexpr double kSimTaskDeadlineS = 60.0;
constexpr absl::Duration kSimTaskClientTimeout = absl::Seconds(90);

// A simulated episode of `family` (seed, eval split) in `mode`, with the instruction left to the episode and
// the task deadline kSimTaskDeadlineS.
orchestrator_v1::ExecuteTaskRequest SimTaskRequest(const std::string& family, uint64_t seed,
                                                   orchestrator_v1::ExecutionMode mode);

// Runs the task and reads its stream to the end (bounded by `timeout`). `on_event` sees each event as it
// arrives.
TaskRun ExecuteTask(orchestrator_v1::OrchestratorService::Stub* stub,
                    const orchestrator_v1::ExecuteTaskRequest& request, absl::Duration timeout,
                    const std::function<void(const orchestrator_v1::TaskEvent&)>& on_event = nullptr);

// WatchTask(task_id, after_sequence) to the end of the stream.
TaskRun WatchTask(orchestrator_v1::OrchestratorService::Stub* stub, const std::string& task_id,
                  uint64_t after_sequence, absl::Duration timeout);

// GetTask with a deadline; the gRPC error as an absl status.
absl::StatusOr<orchestrator_v1::Task> GetTask(orchestrator_v1::OrchestratorService::Stub* stub,
                                              const std::string& task_id);

// Every task the store lists (all pages, newest first).
absl::StatusOr<std::vector<orchestrator_v1::Task>> ListAllTasks(
    orchestrator_v1::OrchestratorService::Stub* stub, orchestrator_v1::TaskStatus filter);

// The stream invariants of the public API: sequence numbers 1, 2, 3... without gaps, every event carries the
// task id, the first event is TaskAccepted (also for a task whose set-up failed) and a TaskFinished (if any)
// is the last. Empty when they hold, else what is wrong.
std::string StreamViolations(const TaskRun& run);

// "accepted observation_captured scene_described ... finished(SUCCEEDED)" for failure messages.
std::string EventSummary(const TaskRun& run);

// Index of the first event of this kind, or -1.
int FirstEventIndex(const TaskRun& run, orchestrator_v1::TaskEvent::EventCase kind);
// Number of events of this kind.
int CountEvents(const TaskRun& run, orchestrator_v1::TaskEvent::EventCase kind);

}  // namespace exs2d::integration

#endif  // EXS2D_TESTS_INTEGRATION_TASK_CLIENT_H_
