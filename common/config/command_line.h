// The command line every service binary shares, on Abseil flags:
//
//   exs2d_grounding --config=/etc/exs2d/grounding.yaml --port=50053
//
//   --config   path of the service's YAML file; when absent, EXS2D_<SERVICE>_CONFIG is used, and when that
//              is unset too the service runs on defaults and environment variables alone
//   --port     overrides server.port (highest precedence, above the file and EXS2D_<SERVICE>_SERVER_PORT)
//
// A binary may define more ABSL_FLAGs of its own; --help lists them all.
//
//   int main(int argc, char** argv) {
//     const CommandLineOptions flags = ParseCommandLine(argc, argv, "ExS2D grounding service");
//     absl::StatusOr<ConfigReader> reader = LoadServiceConfig("grounding", flags);
//     if (!reader.ok()) ExitWithConfigError("grounding", reader.status());
//     absl::StatusOr<GroundingConfig> config = ReadGroundingConfig(*reader);   // the service's own struct
//     if (!config.ok()) ExitWithConfigError("grounding", config.status());
//     if (absl::Status unused = reader->CheckAllKeysUsed(); !unused.ok()) ExitWithConfigError(...);
//
// Thread-safety: start-up only (Abseil flag parsing is process-global).
#ifndef EXS2D_COMMON_CONFIG_COMMAND_LINE_H_
#define EXS2D_COMMON_CONFIG_COMMAND_LINE_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/config/config_reader.h"

namespace exs2d {

// Exit code of a service whose configuration is invalid.
inline constexpr int kConfigErrorExitCode = 2;

struct CommandLineOptions {
  std::string config_path;              // "" = not given
  std::optional<int> port;              // nullopt = not given
  std::vector<std::string> positional;  // arguments after the flags (argv[0] excluded)
};

// Parses argv with absl::ParseCommandLine (which prints usage and exits on --help or an unknown flag) and
// returns the common flags.
CommandLineOptions ParseCommandLine(int argc, char** argv, absl::string_view usage);

// The current values of --config and --port (after Abseil parsed the command line).
CommandLineOptions ReadCommandLineFlags();

// The service's ConfigReader: the file named by --config (or EXS2D_<SERVICE>_CONFIG, or none), with --port
// set as the override of server.port. INVALID_ARGUMENT from ConfigReader::FromFile, or for a --port outside
// [0, 65535].
absl::StatusOr<ConfigReader> LoadServiceConfig(absl::string_view service_name,
                                               const CommandLineOptions& flags,
                                               EnvLookup env = ProcessEnvironment());

// Prints "<service_name>: invalid configuration: <message>" to stderr and exits with kConfigErrorExitCode.
[[noreturn]] void ExitWithConfigError(absl::string_view service_name, const absl::Status& status);

}  // namespace exs2d

#endif  // EXS2D_COMMON_CONFIG_COMMAND_LINE_H_
