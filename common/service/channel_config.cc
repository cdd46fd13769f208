#include "common/service/channel_config.h"

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"

namespace exs2d {

absl::Status ReadChannelSecurity(ConfigReader& reader, absl::string_view section, ChannelOptions& options) {
  auto key = [&](absl::string_view name) { return absl::StrCat(section, ".", name); };
  ASSIGN_OR_RETURN(options.tls.enabled, reader.GetBool(key("tls.enabled"), false));
  ASSIGN_OR_RETURN(options.tls.ca_file, reader.GetString(key("tls.ca_file"), std::string()));
  ASSIGN_OR_RETURN(options.tls.cert_file, reader.GetString(key("tls.cert_file"), std::string()));
  ASSIGN_OR_RETURN(options.tls.key_file, reader.GetString(key("tls.key_file"), std::string()));
  ASSIGN_OR_RETURN(options.tls.server_name, reader.GetString(key("tls.server_name"), std::string()));
  ASSIGN_OR_RETURN(options.token_file, reader.GetString(key("token_file"), std::string()));
  return absl::OkStatus();
}

absl::StatusOr<ChannelOptions> ReadChannelOptions(ConfigReader& reader, absl::string_view section,
                                                  std::vector<std::string> idempotent_methods,
                                                  absl::optional<std::string> default_target) {
  auto key = [&](absl::string_view name) { return absl::StrCat(section, ".", name); };
  ChannelOptions options;
  ASSIGN_OR_RETURN(options.target, reader.GetString(key("target"), default_target));
  if (options.target.empty()) return ConfigReader::KeyError(key("target"), "must not be empty");
  ASSIGN_OR_RETURN(double timeout_s, reader.GetDouble(key("timeout_s"), 0.001, 3600.0, 10.0));
  options.default_deadline = absl::Seconds(timeout_s);
  RETURN_IF_ERROR(ReadChannelSecurity(reader, section, options));
  options.idempotent_methods = std::move(idempotent_methods);
  return options;
}

}  // namespace exs2d
