#include "common/server/server_runner.h"

#include <google/protobuf/descriptor.h>
#include <grpc/grpc.h>
#include <grpcpp/ext/health_check_service_server_builder_option.h>
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/security/server_credentials.h>
#include <grpcpp/server_builder.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "common/server/audit_interceptor.h"
#include "common/server/authenticated_service.h"
#include "common/server/token_authenticator.h"
#include "common/server/validating_service.h"
#include "common/validation/exs2d_request_limits.h"

namespace exs2d {
namespace {

// Lowest client keepalive interval the server tolerates (gRPC's default is 5 min and answers faster pings
// with GOAWAY "too_many_pings").
constexpr int kMinClientPingIntervalMs = 10000;

absl::StatusOr<std::string> ReadPemFile(const std::string& path, absl::string_view key) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    return absl::InvalidArgumentError(
        absl::StrCat("config key '", key, "': cannot read '", path, "': ", std::strerror(errno)));
  }
  std::stringstream contents;
  contents << file.rdbuf();
  if (contents.str().find("-----BEGIN") == std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat("config key '", key, "': '", path, "' is not a PEM file"));
  }
  return contents.str();
}

int SecondsToMs(double seconds) {
  const double ms = seconds * 1000.0;
  if (ms >= static_cast<double>(std::numeric_limits<int>::max())) return std::numeric_limits<int>::max();
  return static_cast<int>(ms);
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> MakeCredentials(const ServerConfig& config) {
  if (!config.tls.enabled()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions options;
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  absl::StatusOr<std::string> cert = ReadPemFile(config.tls.cert_file, "server.tls.cert_file");
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key = ReadPemFile(config.tls.key_file, "server.tls.key_file");
  if (!key.ok()) return key.status();
  pair.cert_chain = *std::move(cert);
  pair.private_key = *std::move(key);
  options.pem_key_cert_pairs.push_back(std::move(pair));
  if (!config.tls.client_ca_file.empty()) {
    absl::StatusOr<std::string> ca = ReadPemFile(config.tls.client_ca_file, "server.tls.client_ca_file");
    if (!ca.ok()) return ca.status();
    options.pem_root_certs = *std::move(ca);
    options.client_certificate_request = config.tls.require_client_cert
                                             ? GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY
                                             : GRPC_SSL_REQUEST_CLIENT_CERTIFICATE_AND_VERIFY;
  } else {
    options.client_certificate_request = GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE;
  }
  return grpc::SslServerCredentials(options);
}

}  // namespace

absl::StatusOr<std::unique_ptr<ServerRunner>> ServerRunner::Create(const ServerConfig& config,
                                                                   std::vector<ServiceBinding> services,
                                                                   InterceptorFactories interceptors) {
  std::unique_ptr<ServerRunner> runner(new ServerRunner());
  runner->config_ = config;

  absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> credentials = MakeCredentials(config);
  if (!credentials.ok()) return credentials.status();

  std::shared_ptr<const TokenAuthenticator> authenticator;
  if (!config.token_file.empty()) {
    absl::StatusOr<std::unique_ptr<TokenAuthenticator>> loaded =
        TokenAuthenticator::FromFile(config.token_file);
    if (!loaded.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("config key 'server.auth.token_file': ", loaded.status().message()));
    }
    authenticator = *std::move(loaded);
  }

  // Refused calls are rate-limited per peer (server.auth.refused_rate_per_s / refused_burst).
  const std::set<std::string> allowed_client_names(config.tls.allowed_client_names.begin(),
                                                   config.tls.allowed_client_names.end());
  std::shared_ptr<PeerRateLimiter> refused_limiter;
  if (authenticator != nullptr || !allowed_client_names.empty()) {
    refused_limiter = std::make_shared<PeerRateLimiter>(config.refused_rate_per_s, config.refused_burst);
  }

  std::vector<std::string> names;
  std::vector<grpc::Service*> to_register;
  std::set<std::string> audited_paths;
  for (const ServiceBinding& binding : services) {
    if (binding.service == nullptr || binding.full_name.empty()) {
      return absl::InvalidArgumentError("server: a service binding has no service or no name");
    }
    names.push_back(binding.full_name);
    for (const std::string& method : binding.audited_methods) {
      const google::protobuf::ServiceDescriptor* descriptor =
          google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(binding.full_name);
      if (descriptor == nullptr || descriptor->FindMethodByName(method) == nullptr) {
        return absl::InvalidArgumentError(
            absl::StrCat("server: audited method '", method, "' is not a method of ", binding.full_name));
      }
      audited_paths.insert(absl::StrCat("/", binding.full_name, "/", method));
    }
    // Every request is checked against the project's bounds before the service sees it (validating_service.h).
    absl::StatusOr<std::unique_ptr<ValidatingService>> validated = ValidatingService::Create(
        binding.service, binding.full_name, validation::Exs2dRequestValidator());
    if (!validated.ok()) return validated.status();
    grpc::Service* service = validated->get();
    runner->wrappers_.push_back(*std::move(validated));
    if (authenticator == nullptr && allowed_client_names.empty()) {
      to_register.push_back(service);
      continue;
    }
    absl::StatusOr<std::unique_ptr<AuthenticatedService>> wrapped =
        AuthenticatedService::Create(service, binding.full_name, authenticator, binding.open_methods,
                                     refused_limiter, allowed_client_names);
    if (!wrapped.ok()) return wrapped.status();
    to_register.push_back(wrapped->get());
    runner->wrappers_.push_back(*std::move(wrapped));
  }
  runner->health_ = std::make_unique<HealthService>(names);

  // Registers the reflection plugin for every ServerBuilder created from now on; repeated calls are harmless.
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();

  grpc::ServerBuilder builder;
  // Our HealthService replaces gRPC's default one, which would report "" SERVING at start.
  builder.SetOption(std::make_unique<grpc::HealthCheckServiceServerBuilderOption>(nullptr));
  builder.AddListeningPort(config.ListenAddress(), *credentials, &runner->port_);
  builder.SetMaxReceiveMessageSize(static_cast<int>(config.max_receive_message_bytes));
  builder.SetMaxSendMessageSize(static_cast<int>(config.max_send_message_bytes));
  if (config.max_connection_age_s > 0) {
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS, SecondsToMs(config.max_connection_age_s));
    builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS,
                               SecondsToMs(config.max_connection_age_grace_s));
  }
  if (config.keepalive_time_s > 0) {
    builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, SecondsToMs(config.keepalive_time_s));
    builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, SecondsToMs(config.keepalive_timeout_s));
  }
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, kMinClientPingIntervalMs);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  // gRPC sets SO_REUSEPORT by default; a second instance on the same port must fail, not share traffic.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  // The audit interceptor first: it sees every audited call, also those the token check refuses.
  if (!audited_paths.empty())
    interceptors.insert(interceptors.begin(), MakeAuditInterceptorFactory(audited_paths));
  if (!interceptors.empty()) builder.experimental().SetInterceptorCreators(std::move(interceptors));
  builder.RegisterService(runner->health_.get());
  for (grpc::Service* service : to_register) builder.RegisterService(service);

  runner->server_ = builder.BuildAndStart();
  if (runner->server_ == nullptr || runner->port_ == 0) {
    return absl::UnavailableError(
        absl::StrCat("server: cannot listen on ", config.ListenAddress(), " (address in use or not local?)"));
  }
  spdlog::info(
      "gRPC server listening on {}:{} (tls: {}, client certificates: {}{}, token auth: {})", config.host,
      runner->port_, config.tls.enabled() ? "on" : "off",
      config.tls.require_client_cert ? "required" : (config.tls.client_ca_file.empty() ? "no" : "optional"),
      allowed_client_names.empty()
          ? std::string()
          : absl::StrCat(" from [", absl::StrJoin(allowed_client_names, ","), "] only"),
      authenticator != nullptr ? "on" : "off");
  return runner;
}

ServerRunner::~ServerRunner() { Shutdown(absl::ZeroDuration()); }

std::string ServerRunner::address() const {
  std::string host = config_.host;
  if (host == "0.0.0.0" || host.empty()) host = "127.0.0.1";
  if (host == "::" || host == "[::]") host = "[::1]";
  if (host.find(':') != std::string::npos && host.front() != '[') host = absl::StrCat("[", host, "]");
  return absl::StrCat(host, ":", port_);
}

void ServerRunner::SetServing(bool serving) { health_->SetAllServing(serving); }

absl::Status ServerRunner::SetServing(absl::string_view service_name, bool serving) {
  return health_->SetServingStatus(service_name, serving);
}

void ServerRunner::Shutdown() { Shutdown(absl::Milliseconds(SecondsToMs(config_.shutdown_grace_s))); }

bool ServerRunner::is_shutting_down() const { return shutting_down_.load(); }

void ServerRunner::Shutdown(absl::Duration grace) {
  std::lock_guard<std::mutex> lock(shutdown_mu_);
  if (shut_down_ || server_ == nullptr) return;
  shutting_down_ = true;
  spdlog::info("gRPC server on port {} shutting down (grace {})", port_, absl::FormatDuration(grace));
  // Probes and watchers see NOT_SERVING first; then listeners close and new calls are refused while the
  // calls in flight get `grace` to finish.
  health_->Shutdown();
  const absl::Duration bounded = std::max(absl::ZeroDuration(), std::min(grace, absl::Hours(24)));
  server_->Shutdown(
      std::chrono::system_clock::now() +
      std::chrono::duration_cast<std::chrono::system_clock::duration>(absl::ToChronoNanoseconds(bounded)));
  server_->Wait();
  shut_down_ = true;
  spdlog::info("gRPC server on port {} stopped", port_);
}

int ServerRunner::RunUntilSignal(ShutdownSignal& signal, const std::function<void()>& before_grace) {
  const int signal_number = signal.Wait();
  spdlog::info("shutdown requested ({})",
               signal_number == 0 ? std::string("by the program") : absl::StrCat("signal ", signal_number));
  const absl::Duration force_exit_after =
      absl::Milliseconds(SecondsToMs(config_.shutdown_grace_s) + SecondsToMs(config_.shutdown_force_exit_s));
  std::thread([force_exit_after] {
    absl::SleepFor(force_exit_after);
    spdlog::critical(
        "the process did not shut down within {} of the shutdown signal (a call or a shutdown step "
        "ignores cancellation); exiting with code 3",
        absl::FormatDuration(force_exit_after));
    spdlog::default_logger()->flush();
    std::_Exit(3);
  }).detach();
  if (before_grace) before_grace();
  Shutdown();
  return signal_number;
}

}  // namespace exs2d
