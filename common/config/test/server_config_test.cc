#include "common/config/server_config.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <string>

namespace exs2d {
namespace {

using ::testing::HasSubstr;

EnvLookup NoEnv() {
  return [](const std::string&) -> absl::optional<std::string> { return absl::nullopt; };
}

absl::StatusOr<ServerConfig> Read(absl::string_view yaml) {
  absl::StatusOr<ConfigReader> reader = ConfigReader::FromYamlString(yaml, "orchestrator", NoEnv());
  if (!reader.ok()) return reader.status();
  return ReadServerConfig(*reader, 50051);
}

TEST(ServerConfigTest, DefaultsWhenSectionIsAbsent) {
  absl::StatusOr<ServerConfig> config = Read("");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->port, 50051);
  EXPECT_EQ(config->ListenAddress(), "0.0.0.0:50051");
  EXPECT_FALSE(config->tls.enabled());
  EXPECT_TRUE(config->token_file.empty());
  EXPECT_EQ(config->log_level, "info");
}

TEST(ServerConfigTest, ReadsEveryKeyAndLeavesNoneUnused) {
  absl::StatusOr<ConfigReader> reader = ConfigReader::FromYamlString(R"(
server:
  host: "::1"
  port: 0
  log_level: debug
  max_receive_message_bytes: 4194304
  max_send_message_bytes: 2097152
  max_connection_age_s: 300
  max_connection_age_grace_s: 5
  keepalive_time_s: 30
  keepalive_timeout_s: 10
  shutdown_grace_s: 2.5
  tls:
    cert_file: s.crt
    key_file: s.key
    client_ca_file: ca.crt
    require_client_cert: true
    allowed_client_names: [orchestrator-client, exs2d-bench]
  metrics_port: 9450
  auth:
    token_file: tokens.txt
  metrics_auth:
    token_file: metrics-tokens.txt
)",
                                                                     "orchestrator", NoEnv());
  ASSERT_TRUE(reader.ok()) << reader.status();
  absl::StatusOr<ServerConfig> config = ReadServerConfig(*reader, 50051);
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_EQ(config->ListenAddress(), "[::1]:0");
  EXPECT_EQ(config->log_level, "debug");
  EXPECT_EQ(config->max_receive_message_bytes, 4194304);
  EXPECT_EQ(config->max_send_message_bytes, 2097152);
  EXPECT_DOUBLE_EQ(config->max_connection_age_s, 300);
  EXPECT_DOUBLE_EQ(config->max_connection_age_grace_s, 5);
  EXPECT_DOUBLE_EQ(config->keepalive_time_s, 30);
  EXPECT_DOUBLE_EQ(config->keepalive_timeout_s, 10);
  EXPECT_DOUBLE_EQ(config->shutdown_grace_s, 2.5);
  EXPECT_TRUE(config->tls.enabled());
  EXPECT_EQ(config->tls.client_ca_file, "ca.crt");
  EXPECT_TRUE(config->tls.require_client_cert);
  EXPECT_THAT(config->tls.allowed_client_names, ::testing::ElementsAre("orchestrator-client", "exs2d-bench"));
  EXPECT_EQ(config->token_file, "tokens.txt");
  EXPECT_EQ(config->metrics_port, 9450);
  EXPECT_EQ(config->metrics_token_file, "metrics-tokens.txt");
  EXPECT_TRUE(reader->CheckAllKeysUsed().ok()) << reader->CheckAllKeysUsed();
}

TEST(ServerConfigTest, BadPortIsReportedWithKey) {
  absl::StatusOr<ServerConfig> config = Read("server:\n  port: abc\n");
  ASSERT_FALSE(config.ok());
  EXPECT_EQ(config.status().message(),
            "config key 'server.port': expected an integer in [0, 65535], got 'abc'");
}

TEST(ServerConfigTest, KeyWithoutCertIsRejected) {
  absl::StatusOr<ServerConfig> config = Read("server:\n  tls:\n    key_file: s.key\n");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("'server.tls.cert_file'"));
}

TEST(ServerConfigTest, AMetricsTokenWithoutAMetricsPortIsRejected) {
  absl::StatusOr<ServerConfig> config = Read("server:\n  metrics_auth:\n    token_file: t\n");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("'server.metrics_auth.token_file'"));
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("needs server.metrics_port"));
}

TEST(ServerConfigTest, MetricsOverHttpsNeedsTheServersCertificateAndAMetricsPort) {
  absl::StatusOr<ServerConfig> config =
      Read("server:\n  metrics_port: 9450\n  metrics_tls: true\n  tls:\n    cert_file: a\n    key_file: b\n");
  ASSERT_TRUE(config.ok()) << config.status();
  EXPECT_TRUE(config->metrics_tls);
  config = Read("server:\n  metrics_port: 9450\n  metrics_tls: true\n");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("'server.metrics_tls'"));
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("needs tls.cert_file and tls.key_file"));
  config = Read("server:\n  metrics_tls: true\n  tls:\n    cert_file: a\n    key_file: b\n");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("needs server.metrics_port"));
}

TEST(ServerConfigTest, MutualTlsNeedsClientCa) {
  absl::StatusOr<ServerConfig> config =
      Read("server:\n  tls:\n    cert_file: a\n    key_file: b\n    require_client_cert: true\n");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("'server.tls.require_client_cert'"));
}

TEST(ServerConfigTest, AllowedClientNamesNeedMutualTlsAndBoundedNames) {
  absl::StatusOr<ServerConfig> config = Read(
      "server:\n  tls:\n    cert_file: a\n    key_file: b\n    allowed_client_names: "
      "[orchestrator-client]\n");
  ASSERT_FALSE(config.ok());
  EXPECT_EQ(config.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("'server.tls.allowed_client_names'"));
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("require_client_cert"));

  const std::string mutual =
      "server:\n  tls:\n    cert_file: a\n    key_file: b\n    client_ca_file: c\n    require_client_cert: "
      "true\n";
  config = Read(mutual + "    allowed_client_names: ['']\n");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("1 to 253 characters"));
  std::string many = "    allowed_client_names: [";
  for (int i = 0; i <= ServerTlsConfig::kMaxAllowedClientNames; ++i)
    many += (i ? ",n" : "n") + std::to_string(i);
  config = Read(mutual + many + "]\n");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("at most 32"));
}

TEST(ServerConfigTest, BadLogLevelIsRejected) {
  absl::StatusOr<ServerConfig> config = Read("server:\n  log_level: chatty\n");
  ASSERT_FALSE(config.ok());
  EXPECT_THAT(std::string(config.status().message()), HasSubstr("'server.log_level'"));
}

}  // namespace
}  // namespace exs2d
