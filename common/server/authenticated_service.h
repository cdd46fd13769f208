// Puts caller checks in front of a synchronous generated gRPC service, for insecure and TLS servers alike:
//   - bearer tokens: calls without a valid `authorization: Bearer <token>` get UNAUTHENTICATED;
//   - certificate names (mutual TLS, server.tls.allowed_client_names): calls whose verified client
//     certificate names none of the allowed names (its subject CN, or a DNS / URI subjectAltName; exact
//     match) get PERMISSION_DENIED, whatever token they carry, so a service that holds the shared internal
//     token still cannot call a peer it is not meant to (only the orchestrator's certificate moves the arms).
// A refused call never reaches the service's code. Refusals are logged (per peer: the first, then at most
// every 10 s with the count) and, with a PeerRateLimiter, rate-limited per peer: beyond its budget a peer
// gets RESOURCE_EXHAUSTED ("too many unauthenticated calls") instead.
//
// Why not the usual hooks (gRPC 1.51): an AuthMetadataProcessor only runs on secure server credentials, and a
// server interceptor cannot end a call with a status of its choice (no Hijack on the server side; TryCancel
// yields CANCELLED while the handler still runs). So this class mirrors the service's methods (taken from
// its protobuf descriptor, which fixes their order and types), and each mirrored handler checks the token,
// then either delegates to the service's own handler or answers with gRPC's ErrorMethodHandler.
//
// Limits: the wrapped service must be a plain synchronous protobuf service (no WithAsyncMethod_,
// WithCallbackMethod_, WithRawMethod_ or WithGenericMethod_ variants) -- FAILED_PRECONDITION otherwise. The
// wrapped service object must outlive this one and must not be registered on a server itself.
//
// Thread-safety: immutable after Create; handlers run concurrently as gRPC calls them.
#ifndef EXS2D_COMMON_SERVER_AUTHENTICATED_SERVICE_H_
#define EXS2D_COMMON_SERVER_AUTHENTICATED_SERVICE_H_

#include <grpcpp/impl/service_type.h>

#include <deque>
#include <memory>
#include <set>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/server/peer_rate_limiter.h"
#include "common/server/token_authenticator.h"

namespace exs2d {

class AuthenticatedService final : public grpc::Service {
 public:
  // `full_name` is the proto service name ("exs2d.arm.v1.ArmGatewayService"); its descriptor must be linked
  // in (INVALID_ARGUMENT otherwise). `authenticator` null: no token check; `allowed_client_names` empty: no
  // certificate-name check; INVALID_ARGUMENT when both are off. `open_methods` are method names (e.g.
  // "GetStatus") left without either check; INVALID_ARGUMENT for a name the service does not have.
  static absl::StatusOr<std::unique_ptr<AuthenticatedService>> Create(
      grpc::Service* service, absl::string_view full_name,
      std::shared_ptr<const TokenAuthenticator> authenticator, const std::set<std::string>& open_methods = {},
      std::shared_ptr<PeerRateLimiter> refused_limiter = nullptr,
      const std::set<std::string>& allowed_client_names = {});

 private:
  AuthenticatedService() = default;

  std::deque<std::string> method_paths_;  // "/pkg.Service/Method"; RpcServiceMethod keeps the char*
};

}  // namespace exs2d

#endif  // EXS2D_COMMON_SERVER_AUTHENTICATED_SERVICE_H_
