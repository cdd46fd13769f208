#include "common/service/service_main.h"

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <utility>

#include "common/config/command_line.h"
#include "common/logging/logging.h"
#include "spdlog/spdlog.h"

namespace exs2d {

ServiceMain::ServiceMain(std::string service_name, absl::string_view usage, int default_port, int argc,
                         char** argv)
    : service_name_(std::move(service_name)) {
  absl::StatusOr<std::unique_ptr<ShutdownSignal>> signal = ShutdownSignal::Install();
  if (!signal.ok()) {
    std::fprintf(stderr, "%s: %s\n", service_name_.c_str(), std::string(signal.status().message()).c_str());
    std::exit(1);
  }
  signal_ = std::move(*signal);
  const CommandLineOptions flags = ParseCommandLine(argc, argv, usage);
  absl::StatusOr<ConfigReader> reader = LoadServiceConfig(service_name_, flags);
  ExitIfError(reader.status());
  reader_ = std::make_unique<ConfigReader>(std::move(*reader));
  absl::StatusOr<ServerConfig> server = ReadServerConfig(*reader_, default_port);
  ExitIfError(server.status());
  server_ = std::move(*server);
  ExitIfError(InitLogging(service_name_, server_.log_level));
}

void ServiceMain::ExitIfError(const absl::Status& status) const {
  if (!status.ok()) ExitWithConfigError(service_name_, status);
}

void ServiceMain::CheckAllKeysUsed() const { ExitIfError(reader_->CheckAllKeysUsed()); }

int ServiceMain::Serve(std::vector<ServiceBinding> services, const std::function<absl::Status()>& ready) {
  absl::StatusOr<std::unique_ptr<ServerRunner>> runner = ServerRunner::Create(server_, std::move(services));
  if (!runner.ok()) {
    spdlog::critical("cannot start the server: {}", runner.status().ToString());
    return 1;
  }
  // One line on stdout, flushed, for whoever started us (tests, tools/demo.sh) to learn the port.
  std::cout << "EXS2D_LISTENING " << (*runner)->address() << std::endl;
  spdlog::info("listening on {}", (*runner)->address());
  if (ready) {
    if (absl::Status status = ready(); !status.ok()) {
      spdlog::critical("backend failed to become ready: {}", status.ToString());
      (*runner)->Shutdown(absl::ZeroDuration());
      return 1;
    }
  }
  (*runner)->SetServing(true);
  spdlog::info("serving");
  const int signal_number = (*runner)->RunUntilSignal(*signal_);
  spdlog::info("shut down after signal {}", signal_number);
  return 0;
}

}  // namespace exs2d
