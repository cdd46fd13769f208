#include "common/client/call_context.h"

#include <grpcpp/server_context.h>

#include <algorithm>
#include <chrono>
#include <optional>
#include <string>

#include "absl/time/clock.h"
#include "common/tracing/request_trace.h"

namespace exs2d {

void SetDeadlineFromNow(grpc::ClientContext* context, absl::Duration timeout) {
  if (timeout <= absl::ZeroDuration()) {
    // gRPC rounds deadlines to its millisecond clock, so "now" may still let a fast call through.
    context->set_deadline(std::chrono::system_clock::now() - std::chrono::seconds(1));
    return;
  }
  const absl::Duration bounded = std::min(std::max(timeout, absl::ZeroDuration()), absl::Hours(24 * 365));
  context->set_deadline(
      std::chrono::system_clock::now() +
      std::chrono::duration_cast<std::chrono::system_clock::duration>(absl::ToChronoNanoseconds(bounded)));
}

void PropagateTrace(grpc::ClientContext* context, absl::string_view task_id) {
  if (!task_id.empty()) {
    if (std::optional<tracing::TraceContext> trace = tracing::TaskTraces::Find(std::string(task_id))) {
      tracing::InjectTraceMetadata(context, *trace, task_id);
      return;
    }
  }
  if (const tracing::TraceContext* current = tracing::CurrentTrace()) {
    tracing::InjectTraceMetadata(context, *current, task_id.empty() ? tracing::CurrentTaskId() : task_id);
  }
}

std::unique_ptr<grpc::ClientContext> NewClientContext(absl::Duration timeout) {
  auto context = std::make_unique<grpc::ClientContext>();
  SetDeadlineFromNow(context.get(), timeout);
  PropagateTrace(context.get());
  return context;
}

std::unique_ptr<grpc::ClientContext> NewClientContext(const ChannelOptions& options) {
  return NewClientContext(options.default_deadline);
}

absl::Time CallDeadline(const grpc::ServerContext& context) {
  const std::chrono::system_clock::time_point deadline = context.deadline();
  if (deadline == std::chrono::system_clock::time_point::max()) return absl::InfiniteFuture();
  return absl::FromChrono(deadline);
}

absl::Duration RemainingBudget(const grpc::ServerContext& parent, absl::Duration timeout) {
  return std::min(timeout, CallDeadline(parent) - absl::Now());
}

}  // namespace exs2d
