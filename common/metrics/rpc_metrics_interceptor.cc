#include "common/metrics/rpc_metrics_interceptor.h"

#include <spdlog/spdlog.h>

#include <chrono>

namespace exs2d::metrics {
namespace {

using grpc::experimental::InterceptionHookPoints;
using grpc::experimental::ServerRpcInfo;

const char* TypeName(ServerRpcInfo::Type type) {
  switch (type) {
    case ServerRpcInfo::Type::UNARY: return "unary";
    case ServerRpcInfo::Type::CLIENT_STREAMING: return "client_stream";
    case ServerRpcInfo::Type::SERVER_STREAMING: return "server_stream";
    case ServerRpcInfo::Type::BIDI_STREAMING: return "bidi_stream";
  }
  return "unknown";
}

bool IsRefusal(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::OUT_OF_RANGE:
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return true;
    default:
      return false;
  }
}

struct RpcFamilies {
  MetricFamily<Counter>* handled;
  MetricFamily<Histogram>* seconds;
};

class RpcMetricsInterceptor final : public grpc::experimental::Interceptor {
 public:
  RpcMetricsInterceptor(ServerRpcInfo* info, RpcFamilies families)
      : families_(families),
        start_(std::chrono::steady_clock::now()),
        path_(info->method() != nullptr ? info->method() : ""),
        type_(TypeName(info->type())) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (!recorded_ && methods->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      Record(methods->GetSendStatus());
    }
    methods->Proceed();
  }

  ~RpcMetricsInterceptor() override {
    // The call ended without a status of ours (the client went away first).
    if (!recorded_) Record(grpc::Status(grpc::StatusCode::CANCELLED, "call ended before a status was sent"));
  }

 private:
  void Record(const grpc::Status& status) {
    recorded_ = true;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const auto [service, method] = SplitMethodPath(path_);
    const std::string code = StatusCodeName(static_cast<int>(status.error_code()));
    families_.handled->WithLabels({service, method, type_, code}).Increment();
    families_.seconds->WithLabels({service, method, code}).Observe(seconds);
    if (IsRefusal(status.error_code())) {
      // A caller's mistake is a warning; a state the caller handles (a busy cell, a replica without the frame,
      // a full queue) is information.
      const bool expected = status.error_code() == grpc::StatusCode::FAILED_PRECONDITION ||
                            status.error_code() == grpc::StatusCode::RESOURCE_EXHAUSTED;
      spdlog::log(expected ? spdlog::level::info : spdlog::level::warn, "refused {}: {}: {}", path_, code,
                  status.error_message());
    }
  }

  RpcFamilies families_;
  std::chrono::steady_clock::time_point start_;
  std::string path_;
  std::string type_;
  bool recorded_ = false;
};

class RpcMetricsInterceptorFactory final : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  explicit RpcMetricsInterceptorFactory(MetricRegistry* registry)
      : families_{&registry->AddCounter("exs2d_rpc_server_handled_total",
                                        "RPCs completed on the server, by method, type and status code.",
                                        {"grpc_service", "grpc_method", "grpc_type", "grpc_code"}),
                  &registry->AddHistogram("exs2d_rpc_server_handling_seconds",
                                          "Time from a call's arrival to its status being sent, seconds.",
                                          {"grpc_service", "grpc_method", "grpc_code"},
                                          LatencyBucketsSeconds())} {}

  grpc::experimental::Interceptor* CreateServerInterceptor(ServerRpcInfo* info) override {
    return new RpcMetricsInterceptor(info, families_);
  }

 private:
  RpcFamilies families_;
};

}  // namespace

std::pair<std::string, std::string> SplitMethodPath(const std::string& path) {
  const std::size_t start = (!path.empty() && path[0] == '/') ? 1 : 0;
  const std::size_t slash = path.find('/', start);
  if (slash == std::string::npos) return {"unknown", path};
  return {path.substr(start, slash - start), path.substr(slash + 1)};
}

const char* StatusCodeName(int code) {
  static constexpr const char* kNames[] = {
      "OK",          "CANCELLED",    "UNKNOWN",   "INVALID_ARGUMENT",    "DEADLINE_EXCEEDED", "NOT_FOUND",
      "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED", "FAILED_PRECONDITION", "ABORTED",
      "OUT_OF_RANGE", "UNIMPLEMENTED", "INTERNAL", "UNAVAILABLE", "DATA_LOSS", "UNAUTHENTICATED"};
  if (code < 0 || code > 16) return "UNKNOWN";
  return kNames[code];
}

std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface> MakeRpcMetricsInterceptorFactory(
    MetricRegistry* registry) {
  return std::make_unique<RpcMetricsInterceptorFactory>(registry);
}

}  // namespace exs2d::metrics
