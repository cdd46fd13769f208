// The one conversion between absl::Status (used everywhere inside the project) and grpc::Status (used only by
// the gRPC service adapters and clients). The canonical codes are the same numbers in both libraries, so the
// mapping is 1:1; the message is kept verbatim. Payloads of absl::Status are not carried (gRPC's rich error
// details are not used by this project).
//
// Thread-safety: pure functions.
#ifndef EXS2D_COMMON_GRPC_STATUS_GRPC_STATUS_H_
#define EXS2D_COMMON_GRPC_STATUS_GRPC_STATUS_H_

#include <grpcpp/support/status.h>

#include "absl/status/status.h"

namespace exs2d {

// absl::OkStatus() -> grpc::Status::OK; any other code keeps its number and message.
grpc::Status ToGrpcStatus(const absl::Status& status);

// grpc::Status::OK -> absl::OkStatus(); codes outside the canonical range become UNKNOWN (the message is
// kept).
absl::Status FromGrpcStatus(const grpc::Status& status);

}  // namespace exs2d

#endif  // EXS2D_COMMON_GRPC_STATUS_GRPC_STATUS_H_
