// Puts request validation (exs2d::validation::RequestValidator) in front of a synchronous generated gRPC
// service: every unary and server-streaming request is checked after it is deserialized and before the
// service's handler runs; a request out of bounds gets INVALID_ARGUMENT naming the field
// ("scene.objects[3].size_m.x: not finite (nan)") and never reaches the service's code. Small unknown fields
// are stripped before the handler sees the request. Client-streaming and bidirectional methods are passed
// through unchecked (no project service has one; their messages arrive inside the handler).
//
// Why a wrapping service and not a gRPC server interceptor (gRPC 1.51 experimental API): at
// POST_RECV_MESSAGE an interceptor sees the deserialized message, but cannot end the call with a status of its
// choice -- server-side interceptors cannot Hijack, and the request's status was fixed before they ran, so the
// handler would still run on the bad message. The wrapper mirrors the service's methods from its protobuf
// descriptor (as AuthenticatedService does) and each mirrored handler validates, then delegates to the
// service's own handler, or hands it an error status (the generated handlers then send it without calling the
// service). With auth on, ServerRunner puts the token check outside this one: unauthenticated callers learn
// nothing about the bounds.
//
// Limits: as AuthenticatedService -- a plain synchronous protobuf service (FAILED_PRECONDITION otherwise) that
// outlives this object and is not registered on a server itself.
//
// Thread-safety: immutable after Create; handlers run concurrently as gRPC calls them.
#ifndef EXS2D_COMMON_SERVER_VALIDATING_SERVICE_H_
#define EXS2D_COMMON_SERVER_VALIDATING_SERVICE_H_

#include <grpcpp/impl/service_type.h>

#include <deque>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/validation/request_validator.h"

namespace exs2d {

class ValidatingService final : public grpc::Service {
 public:
  // `full_name` is the proto service name; its descriptor must be linked in (INVALID_ARGUMENT otherwise).
  static absl::StatusOr<std::unique_ptr<ValidatingService>> Create(
      grpc::Service* service, absl::string_view full_name,
      std::shared_ptr<const validation::RequestValidator> validator);

 private:
  ValidatingService() = default;

  std::deque<std::string> method_paths_;  // "/pkg.Service/Method"; RpcServiceMethod keeps the char*
};

}  // namespace exs2d

#endif  // EXS2D_COMMON_SERVER_VALIDATING_SERVICE_H_
