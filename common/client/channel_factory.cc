#include "common/client/channel_factory.h"

#include <algorithm>

#include <grpc/grpc.h>
#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/channel_arguments.h>
#include <grpcpp/support/client_interceptor.h>
#include <grpcpp/support/validate_service_config.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "common/status/status_macros.h"

namespace exs2d {
namespace {

absl::StatusOr<std::string> ReadFile(const std::string& path, absl::string_view option) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    return absl::InvalidArgumentError(
        absl::StrCat("channel option '", option, "': cannot read '", path, "': ", std::strerror(errno)));
  }
  std::stringstream contents;
  contents << file.rdbuf();
  return contents.str();
}

absl::StatusOr<std::string> ReadToken(const std::string& path) {
  ASSIGN_OR_RETURN(const std::string contents, ReadFile(path, "token_file"));
  for (absl::string_view line : absl::StrSplit(contents, '\n')) {
    line = absl::StripAsciiWhitespace(line);
    if (!line.empty() && !absl::StartsWith(line, "#")) return std::string(line);
  }
  return absl::InvalidArgumentError(absl::StrCat("channel option 'token_file': '", path, "' holds no token"));
}

// gRPC service-config durations are decimal seconds with an "s" suffix.
std::string JsonDuration(absl::Duration duration) {
  return absl::StrFormat("%.3fs", absl::ToDoubleSeconds(duration));
}

class BearerTokenInterceptor final : public grpc::experimental::Interceptor {
 public:
  explicit BearerTokenInterceptor(const std::string* header) : header_(header) {}

  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(
            grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA)) {
      std::multimap<std::string, std::string>* metadata = methods->GetSendInitialMetadata();
      if (metadata->count("authorization") == 0) metadata->emplace("authorization", *header_);
    }
    methods->Proceed();
  }

 private:
  const std::string* header_;  // owned by the factory, which the channel keeps alive
};

class BearerTokenInterceptorFactory final : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit BearerTokenInterceptorFactory(std::string token) : header_(absl::StrCat("Bearer ", token)) {}

  grpc::experimental::Interceptor* CreateClientInterceptor(
      grpc::experimental::ClientRpcInfo* /*info*/) override {
    return new BearerTokenInterceptor(&header_);
  }

 private:
  const std::string header_;
};

absl::Status ValidateOptions(const ChannelOptions& options) {
  if (options.target.empty()) return absl::InvalidArgumentError("channel option 'target': must not be empty");
  const RetryPolicy& retry = options.retry;
  if (retry.max_attempts < 2 || retry.max_attempts > 5) {
    return absl::InvalidArgumentError(absl::StrCat(
        "channel option 'retry.max_attempts': expected an integer in [2, 5], got ", retry.max_attempts));
  }
  if (retry.initial_backoff < absl::Milliseconds(1) || retry.max_backoff < retry.initial_backoff) {
    return absl::InvalidArgumentError(
        "channel option 'retry.initial_backoff'/'retry.max_backoff': need 1 ms <= initial <= max");
  }
  if (!(retry.backoff_multiplier >= 1.0)) {
    return absl::InvalidArgumentError("channel option 'retry.backoff_multiplier': must be >= 1");
  }
  for (const std::string& name : options.idempotent_methods) {
    const std::vector<std::string> parts = absl::StrSplit(name, '/');
    const bool service_ok = !parts.empty() && !parts[0].empty() && absl::StrContains(parts[0], '.');
    if (!service_ok || parts.size() > 2 || (parts.size() == 2 && parts[1].empty())) {
      return absl::InvalidArgumentError(
          absl::StrCat("channel option 'idempotent_methods': expected 'package.Service/Method' or "
                       "'package.Service', got '",
                       name, "'"));
    }
  }
  if (options.tls.cert_file.empty() != options.tls.key_file.empty()) {
    return absl::InvalidArgumentError("channel option 'tls.cert_file'/'tls.key_file': must be set together");
  }
  if (!options.tls.enabled && (!options.tls.ca_file.empty() || !options.tls.cert_file.empty())) {
    return absl::InvalidArgumentError("channel option 'tls': files given but tls.enabled is false");
  }
  if (options.max_receive_message_bytes < 1024 || options.max_receive_message_bytes > INT32_MAX) {
    return absl::InvalidArgumentError("channel option 'max_receive_message_bytes': expected [1024, 2^31-1]");
  }
  return absl::OkStatus();
}

int ToMs(absl::Duration duration) {
  return static_cast<int>(std::min<int64_t>(absl::ToInt64Milliseconds(duration), INT32_MAX));
}

}  // namespace

absl::StatusOr<std::string> ChannelFactory::BuildServiceConfigJson(const ChannelOptions& options) {
  RETURN_IF_ERROR(ValidateOptions(options));
  nlohmann::json config;
  config["loadBalancingConfig"] = nlohmann::json::array(
      {{{options.load_balancing == ChannelOptions::LoadBalancing::kRoundRobin ? "round_robin" : "pick_first",
         nlohmann::json::object()}}});
  if (!options.idempotent_methods.empty()) {
    nlohmann::json names = nlohmann::json::array();
    for (const std::string& name : options.idempotent_methods) {
      const std::vector<std::string> parts = absl::StrSplit(name, '/');
      nlohmann::json entry = {{"service", parts[0]}};
      if (parts.size() == 2) entry["method"] = parts[1];
      names.push_back(entry);
    }
    nlohmann::json retry = {
        {"maxAttempts", options.retry.max_attempts},
        {"initialBackoff", JsonDuration(options.retry.initial_backoff)},
        {"maxBackoff", JsonDuration(options.retry.max_backoff)},
        {"backoffMultiplier", options.retry.backoff_multiplier},
        {"retryableStatusCodes", {"UNAVAILABLE"}},
    };
    config["methodConfig"] = nlohmann::json::array({{{"name", names}, {"retryPolicy", retry}}});
  }
  std::string json = config.dump();
  if (std::string error = grpc::experimental::ValidateServiceConfigJSON(json); !error.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("channel service config rejected by gRPC: ", error));
  }
  return json;
}

absl::StatusOr<std::shared_ptr<grpc::Channel>> ChannelFactory::Create(const ChannelOptions& options) {
  ASSIGN_OR_RETURN(const std::string service_config, BuildServiceConfigJson(options));

  std::shared_ptr<grpc::ChannelCredentials> credentials = grpc::InsecureChannelCredentials();
  if (options.tls.enabled) {
    grpc::SslCredentialsOptions ssl;
    if (!options.tls.ca_file.empty()) {
      ASSIGN_OR_RETURN(ssl.pem_root_certs, ReadFile(options.tls.ca_file, "tls.ca_file"));
    }
    if (!options.tls.cert_file.empty()) {
      ASSIGN_OR_RETURN(ssl.pem_cert_chain, ReadFile(options.tls.cert_file, "tls.cert_file"));
      ASSIGN_OR_RETURN(ssl.pem_private_key, ReadFile(options.tls.key_file, "tls.key_file"));
    }
    credentials = grpc::SslCredentials(ssl);
  }

  std::string token = options.bearer_token;
  if (token.empty() && !options.token_file.empty()) {
    ASSIGN_OR_RETURN(token, ReadToken(options.token_file));
  }

  grpc::ChannelArguments args;
  args.SetServiceConfigJSON(service_config);
  args.SetInt(GRPC_ARG_SERVICE_CONFIG_DISABLE_RESOLUTION, 1);
  args.SetInt(GRPC_ARG_ENABLE_RETRIES, 1);
  args.SetMaxReceiveMessageSize(static_cast<int>(options.max_receive_message_bytes));
  // gRPC gives up retrying a call once what it sent exceeds the per-call retry buffer (256 KiB by default);
  // one RGB-D observation is over 1 MB, so size the buffer for the largest request we send.
  args.SetInt(GRPC_ARG_PER_RPC_RETRY_BUFFER_SIZE, static_cast<int>(std::max<int64_t>(
                                                      32 * 1024 * 1024, options.max_receive_message_bytes)));
  if (options.keepalive_time > absl::ZeroDuration()) {
    args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, ToMs(options.keepalive_time));
    args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, ToMs(options.keepalive_timeout));
  }
  if (options.tls.enabled && !options.tls.server_name.empty()) {
    args.SetSslTargetNameOverride(options.tls.server_name);
  }

  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> interceptors;
  if (!token.empty()) interceptors.push_back(std::make_unique<BearerTokenInterceptorFactory>(token));
  return grpc::experimental::CreateCustomChannelWithInterceptors(options.target, credentials, args,
                                                                 std::move(interceptors));
}

absl::StatusOr<std::string> MakeStaticTarget(const std::vector<std::string>& addresses) {
  if (addresses.empty()) return absl::InvalidArgumentError("static target: no address");
  bool any_v6 = false;
  bool any_v4 = false;
  for (const std::string& address : addresses) {
    const std::size_t colon = address.rfind(':');
    if (colon == std::string::npos || colon + 1 == address.size() || colon == 0) {
      return absl::InvalidArgumentError(absl::StrCat("static target: '", address, "' needs host:port"));
    }
    (absl::StartsWith(address, "[") ? any_v6 : any_v4) = true;
  }
  if (any_v4 && any_v6)
    return absl::InvalidArgumentError("static target: cannot mix IPv4 and IPv6 addresses");
  return absl::StrCat(any_v6 ? "ipv6:" : "ipv4:", absl::StrJoin(addresses, ","));
}

}  // namespace exs2d
