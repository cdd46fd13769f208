// The gRPC adapter of the public API (exs2d.orchestrator.v1.OrchestratorService). Validates requests, records
// tasks idempotently, starts them on the TaskManager and streams their stored events; it holds no loop logic.
//
// Streams: ExecuteTask and WatchTask send every stored event after a sequence number, then live ones until
// the task finishes; a client that disconnects simply stops reading (the task goes on; CancelTask stops it).
// Every task that got an id streams TaskAccepted first and TaskFinished last: a task a busy hardware cell
// refuses is stored FAILED with those two events, which ExecuteTask streams before ending FAILED_PRECONDITION.
//
// Store: ListTasks pages by bytes as well as count, DeleteTask removes finished tasks (TaskStore).
//
// Thread-safety: gRPC calls methods concurrently; all state is in the thread-safe store, event log and manager.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_ORCHESTRATOR_SERVICE_H_
#define EXS2D_SERVICES_ORCHESTRATOR_ORCHESTRATOR_SERVICE_H_

#include <functional>
#include <string>

#include "exs2d/orchestrator/v1/orchestrator.grpc.pb.h"
#include "services/orchestrator/event_log.h"
#include "services/orchestrator/store/task_store.h"
#include "services/orchestrator/task_manager.h"

namespace exs2d::orchestrator {

// Whole-task deadlines (options.deadline_s) below this are DEADLINE_EXCEEDED at once, with nothing stored.
inline constexpr double kMinTaskDeadlineS = 1.0;

// Returns a new unique task id.
using TaskIdGenerator = std::function<std::string()>;

// "t-<unix micros>-<random hex>".
std::string RandomTaskId();

class OrchestratorServiceImpl final : public v1::OrchestratorService::Service {
 public:
  OrchestratorServiceImpl(TaskStore* store, EventLog* events, TaskManager* manager,
                          TaskIdGenerator ids = RandomTaskId);

  grpc::Status ExecuteTask(grpc::ServerContext* context, const v1::ExecuteTaskRequest* request,
                           grpc::ServerWriter<v1::ExecuteTaskResponse>* writer) override;
  grpc::Status WatchTask(grpc::ServerContext* context, const v1::WatchTaskRequest* request,
                         grpc::ServerWriter<v1::WatchTaskResponse>* writer) override;
  grpc::Status GetTask(grpc::ServerContext* context, const v1::GetTaskRequest* request,
                       v1::GetTaskResponse* response) override;
  grpc::Status ListTasks(grpc::ServerContext* context, const v1::ListTasksRequest* request,
                         v1::ListTasksResponse* response) override;
  grpc::Status CancelTask(grpc::ServerContext* context, const v1::CancelTaskRequest* request,
                          v1::CancelTaskResponse* response) override;
  // Deletes a finished task (TaskStore::DeleteTask): FAILED_PRECONDITION while queued or running.
  grpc::Status DeleteTask(grpc::ServerContext* context, const v1::DeleteTaskRequest* request,
                          v1::DeleteTaskResponse* response) override;
  // The MCAP file of the installed recorder (recording/task_recorder.h), in 1 MiB chunks.
  grpc::Status GetTaskRecording(grpc::ServerContext* context, const v1::GetTaskRecordingRequest* request,
                                grpc::ServerWriter<v1::GetTaskRecordingResponse>* writer) override;

 private:
  // Writes events of `task_id` after `after_sequence` through `write` until the task finishes or the client
  // goes away.
  absl::Status StreamEvents(grpc::ServerContext* context, const std::string& task_id, uint64_t after_sequence,
                            const std::function<bool(const v1::TaskEvent&)>& write);

  TaskStore* store_;
  EventLog* events_;
  TaskManager* manager_;
  TaskIdGenerator ids_;
};

// INVALID_ARGUMENT naming the field for an ExecuteTaskRequest that makes no sense (required fields, unknown
// enum values, ranges). Sizes and finiteness are checked before the handler by the server's request validator
// (common/validation, installed by ServerRunner).
absl::Status ValidateExecuteTaskRequest(const v1::ExecuteTaskRequest& request);

}  // namespace exs2d::orchestrator

#endif  // EXS2D_SERVICES_ORCHESTRATOR_ORCHESTRATOR_SERVICE_H_
