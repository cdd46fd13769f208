// Carries a W3C trace context (trace_context.h) through the services:
//
//   server side  InstallServerTracing() (ServiceMain does it) registers gRPC's process-wide synchronous-request
//                hooks: before each handler runs, the call's `traceparent` metadata -- or a new trace when it
//                is missing or malformed -- and its `exs2d-task-id` become the handler thread's current trace,
//                and `trace_id=...` (and `task_id=...`) go on every log line the handler writes; after it
//                returns they are removed.
//   tasks        TaskTraces keeps the trace of each running task by task id (the orchestrator puts it there at
//                ExecuteTask), so calls made on any of the task's threads carry it.
//   client side  InjectTraceMetadata adds `traceparent` (a child span of the trace) and `exs2d-task-id` to an
//                outgoing call; common/client/call_context.h's PropagateTrace picks the trace to send.
//
// Thread-safety: CurrentTrace/ScopedTrace are per thread; TaskTraces is thread-safe; InstallServerTracing may be
// called from any thread, any number of times (only the first call installs), but before the first
// grpc::Server is built, or it does nothing (gRPC then has its default hooks) and returns false.
#ifndef EXS2D_COMMON_TRACING_REQUEST_TRACE_H_
#define EXS2D_COMMON_TRACING_REQUEST_TRACE_H_

#include <grpcpp/client_context.h>

#include <memory>
#include <optional>
#include <string>

#include "absl/strings/string_view.h"
#include "common/logging/log_context.h"
#include "common/tracing/trace_context.h"

namespace exs2d::tracing {

inline constexpr char kTaskIdKey[] = "exs2d-task-id";

// True when this call installed the hooks (false when they were already installed by an earlier call).
bool InstallServerTracing();

// The trace of what this thread is doing now (a request being handled, a task's loop); nullptr when none.
const TraceContext* CurrentTrace();
// The task id that came with the current request, empty when none.
const std::string& CurrentTaskId();

// Makes `trace` (and `task_id`, when not empty) current on this thread and puts them in the log context for
// the scope's lifetime. Scopes nest; destroy in reverse order on the same thread (a stack object does).
class ScopedTrace final {
 public:
  explicit ScopedTrace(TraceContext trace, std::string task_id = "");
  ~ScopedTrace();
  ScopedTrace(const ScopedTrace&) = delete;
  ScopedTrace& operator=(const ScopedTrace&) = delete;

 private:
  const TraceContext* previous_trace_;
  std::string previous_task_id_;
  TraceContext trace_;
  std::optional<ScopedLogContext> trace_log_;
  std::optional<ScopedLogContext> task_log_;
};

// Traces of running tasks by task id.
class TaskTraces final {
 public:
  static void Put(const std::string& task_id, const TraceContext& trace);
  static std::optional<TraceContext> Find(const std::string& task_id);
  static void Erase(const std::string& task_id);
};

// Adds `traceparent: <ChildSpan(trace)>` and, when not empty, `exs2d-task-id` to the call's metadata. Call
// before the call starts.
void InjectTraceMetadata(grpc::ClientContext* context, const TraceContext& trace, absl::string_view task_id);

}  // namespace exs2d::tracing

#endif  // EXS2D_COMMON_TRACING_REQUEST_TRACE_H_
