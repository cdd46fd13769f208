// Per-call deadlines (DESIGN.md §9: every outgoing call has one). grpc::ClientContext is neither copyable nor
// movable, hence the unique_ptr.
//
//   auto context = NewClientContext(absl::Seconds(2));
//   grpc::Status status = stub->GroundSubtask(context.get(), request, &response);
//
// Thread-safety: pure functions.
#ifndef EXS2D_COMMON_CLIENT_CALL_CONTEXT_H_
#define EXS2D_COMMON_CLIENT_CALL_CONTEXT_H_

#include <grpcpp/client_context.h>

#include <memory>

#include "absl/time/time.h"
#include "common/client/channel_factory.h"

namespace exs2d {

// Sets the deadline to now + `timeout` (a non-positive timeout makes the call fail at once with
// DEADLINE_EXCEEDED, which is what an exhausted budget should do).
void SetDeadlineFromNow(grpc::ClientContext* context, absl::Duration timeout);

// A context whose deadline is now + `timeout`.
std::unique_ptr<grpc::ClientContext> NewClientContext(absl::Duration timeout);

// A context with the channel's default deadline.
std::unique_ptr<grpc::ClientContext> NewClientContext(const ChannelOptions& options);

// The smaller of `timeout` and what is left until `parent`'s deadline, so a call made while serving another
// never outlives its caller's budget.
absl::Duration RemainingBudget(const grpc::ServerContext& parent, absl::Duration timeout);

}  // namespace exs2d

#endif  // EXS2D_COMMON_CLIENT_CALL_CONTEXT_H_
