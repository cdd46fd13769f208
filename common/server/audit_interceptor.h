// Audit log of chosen RPCs (issue 17 point 6: every motion RPC with the caller's identity): a gRPC server
// interceptor that writes one line when an audited call arrives and one when it ends, on the "audit" logger
// (spdlog; the service's log sink and format), e.g.
//
//   audit: /exs2d.arm.v1.ArmGatewayService/ExecuteRound from ipv4:10.0.0.7:51234 by tls:orchestrator
//          token:sha256:3f9a1c0b7e21: started
//   audit: /exs2d.arm.v1.ArmGatewayService/ExecuteRound from ... : ended OK
//
// The identity is what the server can vouch for or the caller presented: the TLS peer identity (the client
// certificate's subject name or SAN, when mutual TLS verified one; "tls:none" otherwise) and the first 12 hex
// digits of the SHA-256 of the bearer token ("token:none" without one) -- a fingerprint to tell callers
// apart, never the token. Whether the token was accepted shows in the end line (UNAUTHENTICATED). Calls are
// logged whether or not auth is on, so a plaintext sim stack audits too (by peer address).
//
// Thread-safety: the factory is immutable; gRPC makes one interceptor per call.
#ifndef EXS2D_COMMON_SERVER_AUDIT_INTERCEPTOR_H_
#define EXS2D_COMMON_SERVER_AUDIT_INTERCEPTOR_H_

#include <grpcpp/support/server_interceptor.h>

#include <memory>
#include <set>
#include <string>

#include "absl/strings/string_view.h"

namespace exs2d {

// `audited_paths` are full method paths ("/exs2d.arm.v1.ArmGatewayService/Stop").
std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> MakeAuditInterceptorFactory(
    std::set<std::string> audited_paths);

// "token:sha256:<12 hex>" of a `Bearer <token>` authorization value; "token:none" without a bearer token.
std::string TokenFingerprint(absl::string_view authorization_value);

}  // namespace exs2d

#endif  // EXS2D_COMMON_SERVER_AUDIT_INTERCEPTOR_H_
