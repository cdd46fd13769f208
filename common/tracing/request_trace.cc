#include "common/tracing/request_trace.h"

#include <grpcpp/server.h>
#include <grpcpp/server_context.h>
#include <spdlog/spdlog.h>

#include <map>
#include <mutex>
#include <utility>
#include <vector>

namespace exs2d::tracing {
namespace {

struct ThreadTrace {
  const TraceContext* trace = nullptr;
  std::string task_id;
};

ThreadTrace& Current() {
  thread_local ThreadTrace current;
  return current;
}

// The scopes the request hooks opened on this thread (Pre and Post bracket one handler on one thread).
std::vector<std::unique_ptr<ScopedTrace>>& HookScopes() {
  thread_local std::vector<std::unique_ptr<ScopedTrace>> scopes;
  return scopes;
}

std::string MetadataValue(const grpc::ServerContext& context, const char* key) {
  const auto& metadata = context.client_metadata();
  auto it = metadata.find(key);
  if (it == metadata.end()) return "";
  return std::string(it->second.data(), it->second.size());
}

class TracingCallbacks final : public grpc::Server::GlobalCallbacks {
 public:
  void PreSynchronousRequest(grpc::ServerContext* context) override {
    const std::string header = MetadataValue(*context, kTraceparentKey);
    TraceContext trace;
    if (header.empty()) {
      trace = NewTrace();
    } else if (absl::StatusOr<TraceContext> parsed = ParseTraceparent(header); parsed.ok()) {
      trace = *std::move(parsed);
    } else {
      trace = NewTrace();
      spdlog::debug("{} (new trace {} started)", std::string(parsed.status().message()), trace.trace_id);
    }
    std::string task_id = MetadataValue(*context, kTaskIdKey);
    if (task_id.size() > 128) task_id.clear();  // an id, not a payload
    HookScopes().push_back(std::make_unique<ScopedTrace>(std::move(trace), std::move(task_id)));
  }

  void PostSynchronousRequest(grpc::ServerContext*) override {
    if (!HookScopes().empty()) HookScopes().pop_back();
  }
};

std::mutex& TaskTracesMutex() {
  static std::mutex mutex;
  return mutex;
}

std::map<std::string, TraceContext>& TaskTraceMap() {
  static auto* traces = new std::map<std::string, TraceContext>();
  return *traces;
}

}  // namespace

bool InstallServerTracing() {
  static std::once_flag once;
  bool installed = false;
  std::call_once(once, [&] {
    grpc::Server::SetGlobalCallbacks(new TracingCallbacks());  // owned by gRPC from here on
    installed = true;
  });
  return installed;
}

const TraceContext* CurrentTrace() { return Current().trace; }
const std::string& CurrentTaskId() { return Current().task_id; }

ScopedTrace::ScopedTrace(TraceContext trace, std::string task_id)
    : previous_trace_(Current().trace), previous_task_id_(Current().task_id), trace_(std::move(trace)) {
  trace_log_.emplace("trace_id", trace_.trace_id);
  if (!task_id.empty()) task_log_.emplace("task_id", task_id);
  Current().trace = &trace_;
  if (!task_id.empty()) Current().task_id = std::move(task_id);
}

ScopedTrace::~ScopedTrace() {
  Current().trace = previous_trace_;
  Current().task_id = previous_task_id_;
  task_log_.reset();
  trace_log_.reset();
}

void TaskTraces::Put(const std::string& task_id, const TraceContext& trace) {
  std::lock_guard<std::mutex> lock(TaskTracesMutex());
  TaskTraceMap()[task_id] = trace;
}

std::optional<TraceContext> TaskTraces::Find(const std::string& task_id) {
  std::lock_guard<std::mutex> lock(TaskTracesMutex());
  auto it = TaskTraceMap().find(task_id);
  if (it == TaskTraceMap().end()) return std::nullopt;
  return it->second;
}

void TaskTraces::Erase(const std::string& task_id) {
  std::lock_guard<std::mutex> lock(TaskTracesMutex());
  TaskTraceMap().erase(task_id);
}

void InjectTraceMetadata(grpc::ClientContext* context, const TraceContext& trace, absl::string_view task_id) {
  context->AddMetadata(kTraceparentKey, FormatTraceparent(ChildSpan(trace)));
  if (!task_id.empty()) context->AddMetadata(kTaskIdKey, std::string(task_id));
}

}  // namespace exs2d::tracing
