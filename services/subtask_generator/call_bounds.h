// What bounds one call into a subtask backend (subtask_backend.h): the caller's deadline and, optionally,
// whether the caller has gone away. Every model call, retry and backoff of a backend stops at either: a
// cancelled gRPC call gets no further model request, and an HTTP exchange in flight is aborted.
//
// A deadline alone converts implicitly (`backend.GenerateSubtasks(image, scene, text, deadline)`): such a
// call is never cancelled.
//
// Thread-safety: a CallBounds is read by the one call it bounds; `cancelled` may be asked from any thread
// (libcurl's progress callback asks it on the calling thread, during the transfer) and must be cheap and
// non-blocking.
// Status codes from Check: DEADLINE_EXCEEDED when the deadline has passed, CANCELLED when the caller has
// gone away (checked first); each message names `what` was about to start.
#ifndef EXS2D_SERVICES_SUBTASK_GENERATOR_CALL_BOUNDS_H_
#define EXS2D_SERVICES_SUBTASK_GENERATOR_CALL_BOUNDS_H_

#include <functional>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace exs2d::subtask {

struct CallBounds {
  // True once the caller has gone away (e.g. grpc::ServerContext::IsCancelled). Empty: never.
  using CancelledFunction = std::function<bool()>;

  CallBounds(absl::Time deadline_in) : deadline(deadline_in) {}  // NOLINT(google-explicit-constructor)
  CallBounds(absl::Time deadline_in, CancelledFunction cancelled_in)
      : deadline(deadline_in), cancelled(std::move(cancelled_in)) {}

  bool IsCancelled() const { return cancelled && cancelled(); }
  // OK while the call may go on; else why not, naming `what` (e.g. "model call attempt 2").
  absl::Status Check(absl::string_view what) const;

  absl::Time deadline;
  CancelledFunction cancelled;
};

}  // namespace exs2d::subtask

#endif  // EXS2D_SERVICES_SUBTASK_GENERATOR_CALL_BOUNDS_H_
