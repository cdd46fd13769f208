// The one gRPC server interceptor (gRPC 1.51 experimental API) that counts every RPC a server answers and
// times it, per method and final status code, into a MetricRegistry:
//
//   exs2d_rpc_server_handled_total{grpc_service, grpc_method, grpc_type, grpc_code}    counter
//   exs2d_rpc_server_handling_seconds{grpc_service, grpc_method, grpc_code}           histogram
//
// (names after the grpc-ecosystem go-grpc-prometheus ones; `grpc_type` is unary, client_stream,
// server_stream or bidi_stream). Latency runs from the interceptor's creation -- the call's arrival -- to
// the moment the status is sent. A request that is refused (INVALID_ARGUMENT, FAILED_PRECONDITION,
// OUT_OF_RANGE, UNAUTHENTICATED, PERMISSION_DENIED, RESOURCE_EXHAUSTED) is logged once here with the method,
// the code and the message, which names the field (the project's rule for refusals): a warning, or info for
// FAILED_PRECONDITION and RESOURCE_EXHAUSTED (states callers handle, e.g. a replica without the frame); the
// handlers need not log it again.
//
// ServerRunner installs it first on every server (common/server/server_runner.h), so it also sees calls that
// token auth or request validation refuse before the handler runs.
//
// Thread-safety: the factory is thread-safe; each interceptor belongs to one call.
#ifndef EXS2D_COMMON_METRICS_RPC_METRICS_INTERCEPTOR_H_
#define EXS2D_COMMON_METRICS_RPC_METRICS_INTERCEPTOR_H_

#include <grpcpp/support/server_interceptor.h>

#include <memory>
#include <string>
#include <utility>

#include "common/metrics/metric_registry.h"

namespace exs2d::metrics {

// "/exs2d.grounding.v1.GroundingService/GroundSubtask" -> {"exs2d.grounding.v1.GroundingService",
// "GroundSubtask"}; {"unknown", path} when there is no second slash.
std::pair<std::string, std::string> SplitMethodPath(const std::string& path);

// "OK", "INVALID_ARGUMENT", ... as in google.rpc.Code; "UNKNOWN" outside 0..16.
const char* StatusCodeName(int code);

// `registry` must outlive every server the factory is installed on.
std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> MakeRpcMetricsInterceptorFactory(
    MetricRegistry* registry);

}  // namespace exs2d::metrics

#endif  // EXS2D_COMMON_METRICS_RPC_METRICS_INTERCEPTOR_H_
