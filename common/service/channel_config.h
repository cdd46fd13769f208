// Reads the client side of a dependency from a service's config into ChannelOptions (common/client):
//
//   grounding:                          # <section>
//     target: dns:///grounding:50052    # required; every address the name resolves to, round-robin
//     timeout_s: 10                     # default deadline per call
//     tls: {enabled: false, ca_file: "", cert_file: "", key_file: "", server_name: ""}
//     token_file: ""                    # bearer token for that service
//
// Every key is overridable by environment (EXS2D_<SERVICE>_GROUNDING_TARGET, ...).
#ifndef EXS2D_COMMON_SERVICE_CHANNEL_CONFIG_H_
#define EXS2D_COMMON_SERVICE_CHANNEL_CONFIG_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "common/client/channel_factory.h"
#include "common/config/config_reader.h"

namespace exs2d {

// The transport security of a dependency under `section`: `tls.{enabled, ca_file, cert_file, key_file,
// server_name}` and `token_file`, written into `options` (for a client whose target key has another name,
// e.g. grounding's `oracle.arm_gateway_target`). INVALID_ARGUMENT naming the key for a malformed value.
absl::Status ReadChannelSecurity(ConfigReader& reader, absl::string_view section, ChannelOptions& options);

// `idempotent_methods` are the methods (or whole services) the channel may retry.
absl::StatusOr<ChannelOptions> ReadChannelOptions(ConfigReader& reader, absl::string_view section,
                                                  std::vector<std::string> idempotent_methods,
                                                  absl::optional<std::string> default_target = absl::nullopt);

}  // namespace exs2d

#endif  // EXS2D_COMMON_SERVICE_CHANNEL_CONFIG_H_
