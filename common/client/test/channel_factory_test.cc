#include "common/client/channel_factory.h"

#include <gmock/gmock.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/support/validate_service_config.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "common/client/call_context.h"
#include "common/server/server_runner.h"
#include "common/server/test/test_certificates.h"
#include "common/server/test/test_service.h"
#include "server_test.grpc.pb.h"

namespace exs2d {
namespace {

using ::exs2d::common::test::v1::BlockRequest;
using ::exs2d::common::test::v1::BlockResponse;
using ::exs2d::common::test::v1::EchoRequest;
using ::exs2d::common::test::v1::EchoResponse;
using ::exs2d::common::test::v1::FlakyRequest;
using ::exs2d::common::test::v1::FlakyResponse;
using ::exs2d::common::test::v1::TestService;
using ::exs2d::testing::TestServiceImpl;
using ::testing::HasSubstr;

constexpr char kIdempotent[] = "exs2d.common.test.v1.TestService/FlakyIdempotent";

ServerConfig LocalConfig() {
  ServerConfig config;
  config.host = "127.0.0.1";
  config.port = 0;
  return config;
}

std::unique_ptr<ServerRunner> Start(TestServiceImpl* service, ServerConfig config = LocalConfig()) {
  auto runner = ServerRunner::Create(config, {BindService<TestService>(service)});
  EXPECT_TRUE(runner.ok()) << runner.status();
  return runner.ok() ? *std::move(runner) : nullptr;
}

ChannelOptions OptionsFor(const std::string& target) {
  ChannelOptions options;
  options.target = target;
  options.idempotent_methods = {kIdempotent};
  options.retry.initial_backoff = absl::Milliseconds(5);
  options.retry.max_backoff = absl::Milliseconds(20);
  return options;
}

grpc::Status Echo(const std::shared_ptr<grpc::Channel>& channel, EchoResponse* response = nullptr) {
  auto stub = TestService::NewStub(channel);
  auto context = NewClientContext(absl::Seconds(10));
  EchoRequest request;
  request.set_message("hi");
  EchoResponse local;
  return stub->Echo(context.get(), request, response != nullptr ? response : &local);
}

TEST(ServiceConfigTest, RetryPolicyCoversOnlyIdempotentMethods) {
  ChannelOptions options = OptionsFor("dns:///grounding:50053");
  options.idempotent_methods = {kIdempotent, "exs2d.grounding.v1.GroundingService"};
  absl::StatusOr<std::string> json = ChannelFactory::BuildServiceConfigJson(options);
  ASSERT_TRUE(json.ok()) << json.status();
  EXPECT_EQ(grpc::experimental::ValidateServiceConfigJSON(*json), "");
  const nlohmann::json config = nlohmann::json::parse(*json);
  EXPECT_TRUE(config["loadBalancingConfig"][0].contains("round_robin"));
  ASSERT_EQ(config["methodConfig"].size(), 1u);
  const nlohmann::json& method_config = config["methodConfig"][0];
  ASSERT_EQ(method_config["name"].size(), 2u);
  EXPECT_EQ(method_config["name"][0]["service"], "exs2d.common.test.v1.TestService");
  EXPECT_EQ(method_config["name"][0]["method"], "FlakyIdempotent");
  EXPECT_FALSE(method_config["name"][1].contains("method"));
  EXPECT_EQ(method_config["retryPolicy"]["maxAttempts"], 4);
  EXPECT_EQ(method_config["retryPolicy"]["retryableStatusCodes"], nlohmann::json::array({"UNAVAILABLE"}));
}

TEST(ServiceConfigTest, NoIdempotentMethodsMeansNoRetryPolicy) {
  ChannelOptions options = OptionsFor("dns:///x:1");
  options.idempotent_methods.clear();
  options.load_balancing = ChannelOptions::LoadBalancing::kPickFirst;
  const nlohmann::json config = nlohmann::json::parse(*ChannelFactory::BuildServiceConfigJson(options));
  EXPECT_FALSE(config.contains("methodConfig"));
  EXPECT_TRUE(config["loadBalancingConfig"][0].contains("pick_first"));
}

TEST(ChannelFactoryTest, BadOptionsAreInvalidArgument) {
  const auto code = [](const ChannelOptions& options) {
    return ChannelFactory::Create(options).status().code();
  };
  ChannelOptions options = OptionsFor("");
  EXPECT_EQ(code(options), absl::StatusCode::kInvalidArgument);
  options = OptionsFor("dns:///x:1");
  options.idempotent_methods = {"NoPackage/Method"};
  EXPECT_EQ(code(options), absl::StatusCode::kInvalidArgument);
  options.idempotent_methods = {"a.B/"};
  EXPECT_EQ(code(options), absl::StatusCode::kInvalidArgument);
  options = OptionsFor("dns:///x:1");
  options.retry.max_attempts = 7;
  EXPECT_THAT(std::string(ChannelFactory::Create(options).status().message()),
              HasSubstr("retry.max_attempts"));
  options = OptionsFor("dns:///x:1");
  options.tls.enabled = true;
  options.tls.cert_file = "c.crt";
  EXPECT_EQ(code(options), absl::StatusCode::kInvalidArgument);
  options.tls.cert_file.clear();
  options.tls.ca_file = "/nonexistent/ca.crt";
  EXPECT_THAT(std::string(ChannelFactory::Create(options).status().message()), HasSubstr("tls.ca_file"));
  options = OptionsFor("dns:///x:1");
  options.token_file = "/nonexistent/token";
  EXPECT_EQ(code(options), absl::StatusCode::kInvalidArgument);
}

TEST(ChannelFactoryTest, IdempotentMethodIsRetriedOnUnavailable) {
  TestServiceImpl service;
  auto runner = Start(&service);
  ASSERT_NE(runner, nullptr);
  auto channel = ChannelFactory::Create(OptionsFor(runner->address()));
  ASSERT_TRUE(channel.ok()) << channel.status();
  auto stub = TestService::NewStub(*channel);
  auto context = NewClientContext(absl::Seconds(10));
  FlakyRequest request;
  request.set_fail_first(2);
  FlakyResponse response;
  const grpc::Status status = stub->FlakyIdempotent(context.get(), request, &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.attempt(), 3);
  EXPECT_EQ(service.idempotent_attempts(), 3);
}

TEST(ChannelFactoryTest, RetriesStopAtMaxAttempts) {
  TestServiceImpl service;
  auto runner = Start(&service);
  ASSERT_NE(runner, nullptr);
  ChannelOptions options = OptionsFor(runner->address());
  options.retry.max_attempts = 3;
  auto channel = ChannelFactory::Create(options);
  ASSERT_TRUE(channel.ok());
  auto stub = TestService::NewStub(*channel);
  auto context = NewClientContext(absl::Seconds(10));
  FlakyRequest request;
  request.set_fail_first(10);
  FlakyResponse response;
  EXPECT_EQ(stub->FlakyIdempotent(context.get(), request, &response).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(service.idempotent_attempts(), 3);
}

TEST(ChannelFactoryTest, NonIdempotentMethodIsNotRetried) {
  TestServiceImpl service;
  auto runner = Start(&service);
  ASSERT_NE(runner, nullptr);
  auto channel = ChannelFactory::Create(OptionsFor(runner->address()));
  ASSERT_TRUE(channel.ok());
  auto stub = TestService::NewStub(*channel);
  auto context = NewClientContext(absl::Seconds(10));
  FlakyRequest request;
  request.set_fail_first(2);
  FlakyResponse response;
  EXPECT_EQ(stub->FlakyNonIdempotent(context.get(), request, &response).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(service.non_idempotent_attempts(), 1);
}

TEST(ChannelFactoryTest, RoundRobinSpreadsCallsOverEveryAddress) {
  TestServiceImpl first("first");
  TestServiceImpl second("second");
  auto runner_a = Start(&first);
  auto runner_b = Start(&second);
  ASSERT_NE(runner_a, nullptr);
  ASSERT_NE(runner_b, nullptr);
  absl::StatusOr<std::string> target = MakeStaticTarget({runner_a->address(), runner_b->address()});
  ASSERT_TRUE(target.ok()) << target.status();
  auto channel = ChannelFactory::Create(OptionsFor(*target));
  ASSERT_TRUE(channel.ok());
  std::set<std::string> seen;
  // round_robin picks among READY subchannels; the second may connect a little after the first.
  for (int i = 0; i < 200 && seen.size() < 2; ++i) {
    EchoResponse response;
    ASSERT_TRUE(Echo(*channel, &response).ok());
    seen.insert(response.server_id());
  }
  EXPECT_EQ(seen, (std::set<std::string>{"first", "second"}));
}

TEST(ChannelFactoryTest, BearerTokenIsSentOnEveryCall) {
  const std::string token_file = ::testing::TempDir() + "/exs2d_client_tokens.txt";
  ASSERT_TRUE(exs2d::testing::WriteTextFile(token_file, "s3cret\n").ok());
  TestServiceImpl service;
  ServerConfig config = LocalConfig();
  config.token_file = token_file;
  auto runner = Start(&service, config);
  ASSERT_NE(runner, nullptr);

  ChannelOptions without = OptionsFor(runner->address());
  EXPECT_EQ(Echo(*ChannelFactory::Create(without)).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  ChannelOptions with = without;
  with.bearer_token = "s3cret";
  EXPECT_TRUE(Echo(*ChannelFactory::Create(with)).ok());
  ChannelOptions from_file = without;
  from_file.token_file = token_file;
  EXPECT_TRUE(Echo(*ChannelFactory::Create(from_file)).ok());
  ChannelOptions wrong = without;
  wrong.bearer_token = "guess";
  EXPECT_EQ(Echo(*ChannelFactory::Create(wrong)).error_code(), grpc::StatusCode::UNAUTHENTICATED);

  // A caller that forwards its own credentials keeps them.
  auto stub = TestService::NewStub(*ChannelFactory::Create(wrong));
  auto context = NewClientContext(absl::Seconds(10));
  context->AddMetadata("authorization", "Bearer s3cret");
  EchoResponse response;
  EXPECT_TRUE(stub->Echo(context.get(), EchoRequest(), &response).ok());
}

TEST(ChannelFactoryTest, MutualTlsWithCertificatesMadeByOpenssl) {
  absl::StatusOr<exs2d::testing::TestCertificates> certs =
      exs2d::testing::MakeTestCertificates(::testing::TempDir() + "/exs2d_client_tls");
  ASSERT_TRUE(certs.ok()) << certs.status();
  TestServiceImpl service;
  ServerConfig config = LocalConfig();
  config.tls.cert_file = certs->server_cert;
  config.tls.key_file = certs->server_key;
  config.tls.client_ca_file = certs->ca_cert;
  config.tls.require_client_cert = true;
  auto runner = Start(&service, config);
  ASSERT_NE(runner, nullptr);

  ChannelOptions options = OptionsFor(runner->address());
  options.tls.enabled = true;
  options.tls.ca_file = certs->ca_cert;
  EXPECT_EQ(Echo(*ChannelFactory::Create(options)).error_code(), grpc::StatusCode::UNAVAILABLE);
  options.tls.cert_file = certs->client_cert;
  options.tls.key_file = certs->client_key;
  EXPECT_TRUE(Echo(*ChannelFactory::Create(options)).ok());
  // Dialled by address, verified against the certificate's DNS name.
  options.target = absl::StrCat("ipv4:127.0.0.1:", runner->port());
  options.tls.server_name = "localhost";
  EXPECT_TRUE(Echo(*ChannelFactory::Create(options)).ok());
  options.tls.server_name = "not-the-server";
  EXPECT_EQ(Echo(*ChannelFactory::Create(options)).error_code(), grpc::StatusCode::UNAVAILABLE);
}

TEST(CallContextTest, DeadlineEndsACallThatTakesTooLong) {
  TestServiceImpl service;
  auto runner = Start(&service);
  ASSERT_NE(runner, nullptr);
  auto channel = ChannelFactory::Create(OptionsFor(runner->address()));
  ASSERT_TRUE(channel.ok());
  auto stub = TestService::NewStub(*channel);
  auto context = NewClientContext(absl::Milliseconds(200));
  BlockResponse response;
  EXPECT_EQ(stub->Block(context.get(), BlockRequest(), &response).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);
  service.ReleaseBlocked();
  auto expired = NewClientContext(absl::ZeroDuration());
  EchoResponse echo;
  EXPECT_EQ(stub->Echo(expired.get(), EchoRequest(), &echo).error_code(),
            grpc::StatusCode::DEADLINE_EXCEEDED);
}

TEST(StaticTargetTest, BuildsIpv4AndIpv6Lists) {
  EXPECT_EQ(*MakeStaticTarget({"10.0.0.1:5", "10.0.0.2:6"}), "ipv4:10.0.0.1:5,10.0.0.2:6");
  EXPECT_EQ(*MakeStaticTarget({"[::1]:5"}), "ipv6:[::1]:5");
  EXPECT_EQ(MakeStaticTarget({}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MakeStaticTarget({"10.0.0.1"}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MakeStaticTarget({"10.0.0.1:5", "[::1]:5"}).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace exs2d
