#include "common/config/server_config.h"

#include "absl/strings/str_cat.h"
#include "common/status/status_macros.h"

namespace exs2d {
namespace {

constexpr int64_t kMaxMessageBytes = int64_t{2} * 1024 * 1024 * 1024 - 1;  // gRPC takes an int
constexpr double kMaxSeconds = 365.0 * 24 * 3600;

}  // namespace

std::string ServerConfig::ListenAddress() const {
  // An IPv6 literal needs brackets in a gRPC address.
  if (host.find(':') != std::string::npos && host.front() != '[') return absl::StrCat("[", host, "]:", port);
  return absl::StrCat(host, ":", port);
}

absl::StatusOr<ServerConfig> ReadServerConfig(ConfigReader& reader, int default_port,
                                              absl::string_view section) {
  const auto key = [&](absl::string_view name) { return absl::StrCat(section, ".", name); };
  ServerConfig config;
  ASSIGN_OR_RETURN(config.host, reader.GetString(key("host"), config.host));
  if (config.host.empty()) return ConfigReader::KeyError(key("host"), "must not be empty");
  ASSIGN_OR_RETURN(const int64_t port, reader.GetInt(key("port"), 0, 65535, default_port));
  config.port = static_cast<int>(port);
  ASSIGN_OR_RETURN(config.log_level,
                   reader.GetEnum(key("log_level"),
                                  {"trace", "debug", "info", "warn", "warning", "error", "critical", "off"},
                                  config.log_level));
  ASSIGN_OR_RETURN(config.log_format, reader.GetEnum(key("log_format"), {"text", "json"}, config.log_format));
  ASSIGN_OR_RETURN(const int64_t metrics_port, reader.GetInt(key("metrics_port"), -1, 65535, 0));
  config.metrics_port = static_cast<int>(metrics_port);
  ASSIGN_OR_RETURN(config.max_receive_message_bytes,
                   reader.GetInt(key("max_receive_message_bytes"), 1024, kMaxMessageBytes,
                                 config.max_receive_message_bytes));
  ASSIGN_OR_RETURN(
      config.max_send_message_bytes,
      reader.GetInt(key("max_send_message_bytes"), 1024, kMaxMessageBytes, config.max_send_message_bytes));
  ASSIGN_OR_RETURN(config.max_connection_age_s, reader.GetDouble(key("max_connection_age_s"), 0.0,
                                                                 kMaxSeconds, config.max_connection_age_s));
  ASSIGN_OR_RETURN(config.max_connection_age_grace_s,
                   reader.GetDouble(key("max_connection_age_grace_s"), 0.0, kMaxSeconds,
                                    config.max_connection_age_grace_s));
  ASSIGN_OR_RETURN(config.keepalive_time_s,
                   reader.GetDouble(key("keepalive_time_s"), 0.0, kMaxSeconds, config.keepalive_time_s));
  ASSIGN_OR_RETURN(config.keepalive_timeout_s, reader.GetDouble(key("keepalive_timeout_s"), 0.001,
                                                                kMaxSeconds, config.keepalive_timeout_s));
  ASSIGN_OR_RETURN(config.shutdown_grace_s,
                   reader.GetDouble(key("shutdown_grace_s"), 0.0, 3600.0, config.shutdown_grace_s));
  ASSIGN_OR_RETURN(config.shutdown_force_exit_s,
                   reader.GetDouble(key("shutdown_force_exit_s"), 0.1, 3600.0, config.shutdown_force_exit_s));
  ASSIGN_OR_RETURN(config.tls.cert_file, reader.GetString(key("tls.cert_file"), std::string()));
  ASSIGN_OR_RETURN(config.tls.key_file, reader.GetString(key("tls.key_file"), std::string()));
  ASSIGN_OR_RETURN(config.tls.client_ca_file, reader.GetString(key("tls.client_ca_file"), std::string()));
  ASSIGN_OR_RETURN(config.tls.require_client_cert, reader.GetBool(key("tls.require_client_cert"), false));
  ASSIGN_OR_RETURN(config.tls.allowed_client_names,
                   reader.GetStringList(key("tls.allowed_client_names"), std::vector<std::string>()));
  ASSIGN_OR_RETURN(config.token_file, reader.GetString(key("auth.token_file"), std::string()));
  ASSIGN_OR_RETURN(config.metrics_token_file,
                   reader.GetString(key("metrics_auth.token_file"), std::string()));
  if (!config.metrics_token_file.empty() && config.metrics_port == 0) {
    return ConfigReader::KeyError(key("metrics_auth.token_file"),
                                  "needs server.metrics_port (no metrics server runs)");
  }
  ASSIGN_OR_RETURN(config.metrics_tls, reader.GetBool(key("metrics_tls"), false));
  ASSIGN_OR_RETURN(config.refused_rate_per_s,
                   reader.GetDouble(key("auth.refused_rate_per_s"), 0.01, 1000.0, config.refused_rate_per_s));
  ASSIGN_OR_RETURN(config.refused_burst,
                   reader.GetDouble(key("auth.refused_burst"), 1.0, 10000.0, config.refused_burst));

  if (config.tls.cert_file.empty() != config.tls.key_file.empty()) {
    return ConfigReader::KeyError(config.tls.cert_file.empty() ? key("tls.cert_file") : key("tls.key_file"),
                                  "tls.cert_file and tls.key_file must be set together");
  }
  if (!config.tls.enabled() && !config.tls.client_ca_file.empty()) {
    return ConfigReader::KeyError(key("tls.client_ca_file"), "needs tls.cert_file and tls.key_file");
  }
  if (config.tls.require_client_cert && config.tls.client_ca_file.empty()) {
    return ConfigReader::KeyError(key("tls.require_client_cert"),
                                  "mutual TLS needs tls.client_ca_file to verify client certificates");
  }
  if (config.metrics_tls && (config.metrics_port == 0 || !config.tls.enabled())) {
    return ConfigReader::KeyError(
        key("metrics_tls"), config.metrics_port == 0
                                ? "needs server.metrics_port (no metrics server runs)"
                                : "needs tls.cert_file and tls.key_file (the metrics port serves the same "
                                  "certificate as the gRPC port)");
  }
  const std::vector<std::string>& names = config.tls.allowed_client_names;
  if (!names.empty() && !config.tls.require_client_cert) {
    return ConfigReader::KeyError(key("tls.allowed_client_names"),
                                  "needs tls.require_client_cert: true (mutual TLS names the caller)");
  }
  if (names.size() > static_cast<size_t>(ServerTlsConfig::kMaxAllowedClientNames)) {
    return ConfigReader::KeyError(
        key("tls.allowed_client_names"),
        absl::StrCat(names.size(), " names; at most ", ServerTlsConfig::kMaxAllowedClientNames));
  }
  for (const std::string& name : names) {
    if (name.empty() || name.size() > 253) {
      return ConfigReader::KeyError(
          key("tls.allowed_client_names"),
          absl::StrCat("a name must have 1 to 253 characters (got ", name.size(), ")"));
    }
  }
  return config;
}

}  // namespace exs2d
