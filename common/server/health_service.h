// grpc.health.v1.Health for every ExS2D server (docs/architecture.md §8, §9; k8s native gRPC probes use Check).
//
// Unlike gRPC's default health service, which reports the overall service "" as SERVING the moment the server
// starts, every name registered here -- "" included -- starts NOT_SERVING and changes only when the service
// says its backend is ready (SetServingStatus). Shutdown() turns everything NOT_SERVING for good and ends the
// Watch streams, so that a draining server is not kept alive by its watchers.
//
// Check: NOT_FOUND for a name that is not registered. Watch: SERVICE_UNKNOWN for such a name, then an update
// on every change; a watcher notices its own cancellation within kWatchPollInterval (the synchronous API has
// no cancellation callback).
//
// Thread-safety: all methods are thread-safe.
#ifndef EXS2D_COMMON_SERVER_HEALTH_SERVICE_H_
#define EXS2D_COMMON_SERVER_HEALTH_SERVICE_H_

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace exs2d {

class HealthService final : public grpc::health::v1::Health::Service {
 public:
  static constexpr std::chrono::milliseconds kWatchPollInterval{200};

  // Registers "" and every name in `service_names` as NOT_SERVING.
  explicit HealthService(const std::vector<std::string>& service_names);

  // NOT_FOUND if `service_name` is not registered. Ignored (OK) after Shutdown().
  absl::Status SetServingStatus(absl::string_view service_name, bool serving);
  // Every registered name, "" included.
  void SetAllServing(bool serving);
  // NOT_FOUND if not registered.
  absl::StatusOr<bool> IsServing(absl::string_view service_name) const;

  void Shutdown();

  grpc::Status Check(grpc::ServerContext* context, const grpc::health::v1::HealthCheckRequest* request,
                     grpc::health::v1::HealthCheckResponse* response) override;
  grpc::Status Watch(grpc::ServerContext* context, const grpc::health::v1::HealthCheckRequest* request,
                     grpc::ServerWriter<grpc::health::v1::HealthCheckResponse>* writer) override;

 private:
  using ServingStatus = grpc::health::v1::HealthCheckResponse::ServingStatus;

  ServingStatus StatusLocked(const std::string& service_name) const;

  mutable std::mutex mu_;
  std::condition_variable changed_;
  std::map<std::string, bool> serving_;  // guarded by mu_
  uint64_t version_ = 0;                 // guarded by mu_; bumped on every change
  bool shut_down_ = false;               // guarded by mu_
};

}  // namespace exs2d

#endif  // EXS2D_COMMON_SERVER_HEALTH_SERVICE_H_
