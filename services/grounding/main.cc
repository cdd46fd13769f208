// exs2d_grounding: SA-Map grounding (docs/architecture.md §1 step 2). Config: services/grounding/config.yaml.
#include <memory>

#include "common/service/service_main.h"
#include "services/grounding/grounding_config.h"
#include "services/grounding/grounding_service.h"
#include "spdlog/spdlog.h"

namespace exs2d::grounding {
namespace {

int Main(int argc, char** argv) {
  ServiceMain service("grounding", "ExS2D grounding service (SA-Map)", 50052, argc, argv);
  absl::StatusOr<GroundingConfig> config = ReadGroundingConfig(service.config());
  service.ExitIfError(config.status());
  service.CheckAllKeysUsed();

  GroundingServiceImpl impl(config->service);
  // The backend (templates, model weights, the remote model server) is built after the server listens, so
  // health reports NOT_SERVING until it is ready.
  auto ready = [&]() -> absl::Status {
    absl::StatusOr<std::unique_ptr<Grounder>> grounder = CreateGrounder(*config);
    if (!grounder.ok()) return grounder.status();
    spdlog::info("grounding backend \"{}\" ready", std::string((*grounder)->backend_name()));
    impl.SetGrounder(std::shared_ptr<const Grounder>(std::move(*grounder)));
    return absl::OkStatus();
  };
  return service.Serve({BindService<exs2d::grounding::v1::GroundingService>(&impl)}, ready);
}

}  // namespace
}  // namespace exs2d::grounding

int main(int argc, char** argv) { return exs2d::grounding::Main(argc, argv); }
