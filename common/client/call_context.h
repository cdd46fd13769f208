// Per-call deadlines (docs/architecture.md §9: every outgoing call has one) and trace propagation (W3C traceparent,
// common/tracing). grpc::ClientContext is neither copyable nor movable, hence the unique_ptr.
//
//   auto context = NewClientContext(absl::Seconds(2));   // carries the current thread's trace, if any
//   grpc::Status status = stub->GroundSubtask(context.get(), request, &response);
//
//   PropagateTrace(context.get(), task_id);              // a task's calls, from any of its threads
//
// Thread-safety: pure functions.
#ifndef EXS2D_COMMON_CLIENT_CALL_CONTEXT_H_
#define EXS2D_COMMON_CLIENT_CALL_CONTEXT_H_

#include <grpcpp/client_context.h>

#include <memory>

#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "common/client/channel_factory.h"

namespace exs2d {

// Sets the deadline to now + `timeout` (a non-positive timeout makes the call fail at once with
// DEADLINE_EXCEEDED, which is what an exhausted budget should do).
void SetDeadlineFromNow(grpc::ClientContext* context, absl::Duration timeout);

// Adds `traceparent` (a child span) and `exs2d-task-id` to the call: the trace of task `task_id` when one is
// registered (tracing::TaskTraces), else the trace of the request this thread is handling, else nothing.
void PropagateTrace(grpc::ClientContext* context, absl::string_view task_id = "");

// A context whose deadline is now + `timeout`, with PropagateTrace(context) applied.
std::unique_ptr<grpc::ClientContext> NewClientContext(absl::Duration timeout);

// A context with the channel's default deadline.
std::unique_ptr<grpc::ClientContext> NewClientContext(const ChannelOptions& options);

// The deadline of the server call `context` serves (InfiniteFuture when its client set none): the one
// conversion every handler uses to bound its work.
absl::Time CallDeadline(const grpc::ServerContext& context);

// The smaller of `timeout` and what is left until `parent`'s deadline, so a call made while serving another
// never outlives its caller's budget.
absl::Duration RemainingBudget(const grpc::ServerContext& parent, absl::Duration timeout);

}  // namespace exs2d

#endif  // EXS2D_COMMON_CLIENT_CALL_CONTEXT_H_
