// Per-method RPC counts of a running service, read from its Prometheus /metrics endpoint: the
// `exs2d_rpc_server_handled_total{grpc_service, grpc_method, grpc_type, grpc_code}` counter the metrics
// interceptor writes (common/metrics/rpc_metrics_interceptor.h). The scale-out bench reads every replica's
// counts before and after a load, so the difference shows how many calls each replica really answered.
//
// Thread-safety: free functions; ScrapeRpcCounts blocks on one HTTP GET. Errors: ParseRpcCounts:
// INVALID_ARGUMENT naming the line for a handled_total sample without a method, code or number;
// ScrapeRpcCounts: INVALID_ARGUMENT for an address that is not host:port, UNAVAILABLE when the endpoint does
// not answer 200.
#ifndef EXS2D_TOOLS_SCALEOUT_RPC_COUNTS_H_
#define EXS2D_TOOLS_SCALEOUT_RPC_COUNTS_H_

#include <map>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace exs2d::scaleout {

// (method, code) → calls, e.g. {"GroundSubtask", "OK"} → 1200. Methods are bare ("GroundSubtask").
using RpcCounts = std::map<std::pair<std::string, std::string>, double>;

// The handled_total samples of a /metrics page (other metrics are skipped).
absl::StatusOr<RpcCounts> ParseRpcCounts(absl::string_view exposition);

// GET http://<address>/metrics and parse it.
absl::StatusOr<RpcCounts> ScrapeRpcCounts(const std::string& address, absl::Duration timeout);

// Calls of `method` with `code` ("" for every code) in `after` minus those in `before`.
double CountDelta(const RpcCounts& before, const RpcCounts& after, const std::string& method,
                  const std::string& code = "");

}  // namespace exs2d::scaleout

#endif  // EXS2D_TOOLS_SCALEOUT_RPC_COUNTS_H_
