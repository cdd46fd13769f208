#include "common/config/command_line.h"

#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_cat.h"

ABSL_FLAG(std::string, config, "",
          "Path of the service's YAML config file (default: $EXS2D_<SERVICE>_CONFIG, else none)");
ABSL_FLAG(std::optional<int>, port, std::nullopt,
          "Listen port; overrides server.port from the file and the environment (0 = any free port)");

namespace exs2d {

CommandLineOptions ParseCommandLine(int argc, char** argv, absl::string_view usage) {
  absl::SetProgramUsageMessage(usage);
  std::vector<char*> rest = absl::ParseCommandLine(argc, argv);
  CommandLineOptions options = ReadCommandLineFlags();
  for (std::size_t i = 1; i < rest.size(); ++i) options.positional.emplace_back(rest[i]);
  return options;
}

CommandLineOptions ReadCommandLineFlags() {
  CommandLineOptions options;
  options.config_path = absl::GetFlag(FLAGS_config);
  options.port = absl::GetFlag(FLAGS_port);
  return options;
}

absl::StatusOr<ConfigReader> LoadServiceConfig(absl::string_view service_name,
                                               const CommandLineOptions& flags, EnvLookup env) {
  std::string path = flags.config_path;
  if (path.empty()) {
    const std::string env_name = ConfigReader::Empty(service_name, env).EnvVarName("config");
    if (absl::optional<std::string> from_env = env(env_name); from_env.has_value()) path = *from_env;
  }
  absl::StatusOr<ConfigReader> reader =
      path.empty() ? absl::StatusOr<ConfigReader>(ConfigReader::Empty(service_name, env))
                   : ConfigReader::FromFile(path, service_name, env);
  if (!reader.ok()) return reader.status();
  if (flags.port.has_value()) {
    if (*flags.port < 0 || *flags.port > 65535) {
      return absl::InvalidArgumentError(
          absl::StrCat("flag --port: expected an integer in [0, 65535], got '", *flags.port, "'"));
    }
    reader->SetOverride("server.port", absl::StrCat(*flags.port), "--port");
  }
  return reader;
}

void ExitWithConfigError(absl::string_view service_name, const absl::Status& status) {
  const std::string line = absl::StrCat(service_name, ": invalid configuration: ", status.message(), "\n");
  std::fputs(line.c_str(), stderr);
  std::fflush(stderr);
  std::exit(kConfigErrorExitCode);
}

}  // namespace exs2d
