#include "common/server/health_service.h"

#include "absl/strings/str_cat.h"

namespace exs2d {

using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;

HealthService::HealthService(const std::vector<std::string>& service_names) {
  serving_[""] = false;
  for (const std::string& name : service_names) serving_[name] = false;
}

absl::Status HealthService::SetServingStatus(absl::string_view service_name, bool serving) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = serving_.find(std::string(service_name));
  if (it == serving_.end()) {
    return absl::NotFoundError(absl::StrCat("health: service '", service_name, "' is not registered"));
  }
  if (shut_down_ || it->second == serving) return absl::OkStatus();
  it->second = serving;
  ++version_;
  changed_.notify_all();
  return absl::OkStatus();
}

void HealthService::SetAllServing(bool serving) {
  std::lock_guard<std::mutex> lock(mu_);
  if (shut_down_) return;
  for (auto& entry : serving_) entry.second = serving;
  ++version_;
  changed_.notify_all();
}

absl::StatusOr<bool> HealthService::IsServing(absl::string_view service_name) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = serving_.find(std::string(service_name));
  if (it == serving_.end()) {
    return absl::NotFoundError(absl::StrCat("health: service '", service_name, "' is not registered"));
  }
  return it->second;
}

void HealthService::Shutdown() {
  std::lock_guard<std::mutex> lock(mu_);
  for (auto& entry : serving_) entry.second = false;
  shut_down_ = true;
  ++version_;
  changed_.notify_all();
}

HealthService::ServingStatus HealthService::StatusLocked(const std::string& service_name) const {
  auto it = serving_.find(service_name);
  if (it == serving_.end()) return HealthCheckResponse::SERVICE_UNKNOWN;
  return it->second ? HealthCheckResponse::SERVING : HealthCheckResponse::NOT_SERVING;
}

grpc::Status HealthService::Check(grpc::ServerContext* /*context*/, const HealthCheckRequest* request,
                                  HealthCheckResponse* response) {
  std::lock_guard<std::mutex> lock(mu_);
  const ServingStatus status = StatusLocked(request->service());
  if (status == HealthCheckResponse::SERVICE_UNKNOWN) {
    return grpc::Status(grpc::StatusCode::NOT_FOUND, "unknown service");
  }
  response->set_status(status);
  return grpc::Status::OK;
}

grpc::Status HealthService::Watch(grpc::ServerContext* context, const HealthCheckRequest* request,
                                  grpc::ServerWriter<HealthCheckResponse>* writer) {
  std::unique_lock<std::mutex> lock(mu_);
  bool sent_any = false;
  ServingStatus last_sent = HealthCheckResponse::UNKNOWN;
  for (;;) {
    const ServingStatus current = StatusLocked(request->service());
    const bool ending = shut_down_;
    if (!sent_any || current != last_sent) {
      lock.unlock();
      HealthCheckResponse response;
      response.set_status(current);
      if (!writer->Write(response)) return grpc::Status(grpc::StatusCode::CANCELLED, "watcher went away");
      lock.lock();
      sent_any = true;
      last_sent = current;
    }
    if (ending) return grpc::Status::OK;
    if (context->IsCancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "watch cancelled");
    const uint64_t seen = version_;
    changed_.wait_for(lock, kWatchPollInterval, [&] { return version_ != seen || shut_down_; });
  }
}

}  // namespace exs2d
