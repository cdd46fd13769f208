#include "common/server/server_runner.h"

#include <gmock/gmock.h>
#include <grpcpp/create_channel.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/security/credentials.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/server/audit_interceptor.h"
#include "common/server/test/test_certificates.h"
#include "common/server/test/test_service.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "reflection_mirror.pb.h"
#include "server_test.grpc.pb.h"

namespace exs2d {
namespace {

using ::exs2d::common::test::v1::BlockRequest;
using ::exs2d::common::test::v1::BlockResponse;
using ::exs2d::common::test::v1::CountRequest;
using ::exs2d::common::test::v1::CountResponse;
using ::exs2d::common::test::v1::EchoRequest;
using ::exs2d::common::test::v1::EchoResponse;
using ::exs2d::common::test::v1::SumRequest;
using ::exs2d::common::test::v1::SumResponse;
using ::exs2d::common::test::v1::TestService;
using ::exs2d::testing::TestServiceImpl;
using ::grpc::health::v1::Health;
using ::grpc::health::v1::HealthCheckRequest;
using ::grpc::health::v1::HealthCheckResponse;
using ::testing::Contains;
using ::testing::IsSupersetOf;

constexpr char kTestServiceName[] = "exs2d.common.test.v1.TestService";

ServerConfig LocalConfig() {
  ServerConfig config;
  config.host = "127.0.0.1";
  config.port = 0;
  config.shutdown_grace_s = 10;
  return config;
}

std::shared_ptr<grpc::Channel> Plaintext(const ServerRunner& runner) {
  return grpc::CreateChannel(runner.address(), grpc::InsecureChannelCredentials());
}

void SetDeadline(grpc::ClientContext* context, int seconds = 10) {
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(seconds));
}

grpc::Status CallEcho(const std::shared_ptr<grpc::Channel>& channel, const std::string& token = "",
                      EchoResponse* out = nullptr) {
  auto stub = TestService::NewStub(channel);
  grpc::ClientContext context;
  SetDeadline(&context);
  if (!token.empty()) context.AddMetadata("authorization", token);
  EchoRequest request;
  request.set_message("ping");
  EchoResponse response;
  grpc::Status status = stub->Echo(&context, request, &response);
  if (out != nullptr) *out = response;
  return status;
}

absl::StatusOr<HealthCheckResponse::ServingStatus> CheckHealth(const std::shared_ptr<grpc::Channel>& channel,
                                                               const std::string& service) {
  auto stub = Health::NewStub(channel);
  grpc::ClientContext context;
  SetDeadline(&context);
  HealthCheckRequest request;
  request.set_service(service);
  HealthCheckResponse response;
  grpc::Status status = stub->Check(&context, request, &response);
  if (!status.ok())
    return absl::Status(static_cast<absl::StatusCode>(status.error_code()), status.error_message());
  return response.status();
}

TEST(ServerRunnerTest, ServesOnThePickedPort) {
  TestServiceImpl service("alpha");
  absl::StatusOr<std::unique_ptr<ServerRunner>> runner =
      ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  EXPECT_GT((*runner)->port(), 0);
  EchoResponse response;
  ASSERT_TRUE(CallEcho(Plaintext(**runner), "", &response).ok());
  EXPECT_EQ(response.message(), "ping");
  EXPECT_EQ(response.server_id(), "alpha");
}

TEST(ServerRunnerTest, HealthIsNotServingUntilTheServiceSaysSo) {
  TestServiceImpl service;
  auto runner = ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  auto channel = Plaintext(**runner);
  EXPECT_EQ(*CheckHealth(channel, ""), HealthCheckResponse::NOT_SERVING);
  EXPECT_EQ(*CheckHealth(channel, kTestServiceName), HealthCheckResponse::NOT_SERVING);
  EXPECT_EQ(CheckHealth(channel, "no.such.Service").status().code(), absl::StatusCode::kNotFound);

  ASSERT_TRUE((*runner)->SetServing(kTestServiceName, true).ok());
  EXPECT_EQ(*CheckHealth(channel, kTestServiceName), HealthCheckResponse::SERVING);
  EXPECT_EQ(*CheckHealth(channel, ""), HealthCheckResponse::NOT_SERVING);
  (*runner)->SetServing(true);
  EXPECT_EQ(*CheckHealth(channel, ""), HealthCheckResponse::SERVING);
  EXPECT_EQ((*runner)->SetServing("no.such.Service", true).code(), absl::StatusCode::kNotFound);
}

TEST(ServerRunnerTest, HealthWatchSeesServingAndThenShutdown) {
  TestServiceImpl service;
  auto runner = ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  auto stub = Health::NewStub(Plaintext(**runner));
  grpc::ClientContext context;
  SetDeadline(&context, 30);
  HealthCheckRequest request;
  auto reader = stub->Watch(&context, request);
  HealthCheckResponse update;
  ASSERT_TRUE(reader->Read(&update));
  EXPECT_EQ(update.status(), HealthCheckResponse::NOT_SERVING);
  (*runner)->SetServing(true);
  ASSERT_TRUE(reader->Read(&update));
  EXPECT_EQ(update.status(), HealthCheckResponse::SERVING);
  std::thread stopper([&] { (*runner)->Shutdown(absl::Seconds(10)); });
  ASSERT_TRUE(reader->Read(&update));
  EXPECT_EQ(update.status(), HealthCheckResponse::NOT_SERVING);
  EXPECT_FALSE(reader->Read(&update));
  reader->Finish().IgnoreError();
  stopper.join();
}

// Speaks grpc.reflection.v1alpha through the mirror messages: one list_services request.
absl::StatusOr<std::vector<std::string>> ListServicesByReflection(
    const std::shared_ptr<grpc::Channel>& channel) {
  using ::exs2d::common::test::v1::ReflectionRequestMirror;
  using ::exs2d::common::test::v1::ReflectionResponseMirror;
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  grpc::ClientContext context;
  SetDeadline(&context);
  auto call =
      stub.PrepareCall(&context, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
  void* tag = nullptr;
  bool ok = false;
  int next_tag = 1;
  const auto step = [&](auto&& start) -> bool {
    void* mine = reinterpret_cast<void*>(static_cast<intptr_t>(next_tag++));
    start(mine);
    return cq.Next(&tag, &ok) && tag == mine && ok;
  };
  if (!step([&](void* t) { call->StartCall(t); })) return absl::UnavailableError("start failed");
  ReflectionRequestMirror request;
  request.set_list_services("*");
  std::string bytes = request.SerializeAsString();
  grpc::Slice slice(bytes);
  grpc::ByteBuffer out_buffer(&slice, 1);
  if (!step([&](void* t) { call->Write(out_buffer, t); })) return absl::UnavailableError("write failed");
  grpc::ByteBuffer in_buffer;
  const bool read_ok = step([&](void* t) { call->Read(&in_buffer, t); });
  step([&](void* t) { call->WritesDone(t); });
  grpc::Status status;
  step([&](void* t) { call->Finish(&status, t); });
  if (!read_ok) return absl::UnavailableError(absl::StrCat("read failed: ", status.error_message()));
  std::vector<grpc::Slice> slices;
  if (!in_buffer.Dump(&slices).ok()) return absl::InternalError("dump failed");
  std::string response_bytes;
  for (const grpc::Slice& s : slices)
    response_bytes.append(reinterpret_cast<const char*>(s.begin()), s.size());
  ReflectionResponseMirror response;
  if (!response.ParseFromString(response_bytes)) return absl::InternalError("parse failed");
  if (response.has_error_response()) return absl::InternalError(response.error_response().error_message());
  std::vector<std::string> names;
  for (const auto& service : response.list_services_response().service()) names.push_back(service.name());
  return names;
}

TEST(ServerRunnerTest, ReflectionListsEveryService) {
  TestServiceImpl service;
  auto runner = ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  absl::StatusOr<std::vector<std::string>> names = ListServicesByReflection(Plaintext(**runner));
  ASSERT_TRUE(names.ok()) << names.status();
  EXPECT_THAT(*names, IsSupersetOf({std::string(kTestServiceName), std::string("grpc.health.v1.Health"),
                                    std::string("grpc.reflection.v1alpha.ServerReflection")}));
}

class TokenAuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    token_file_ = ::testing::TempDir() + "/exs2d_tokens.txt";
    ASSERT_TRUE(
        exs2d::testing::WriteTextFile(token_file_, "# operators\nsecret-one\n\n  secret-two  \n").ok());
  }

  std::unique_ptr<ServerRunner> Start(std::set<std::string> open_methods = {}) {
    ServerConfig config = LocalConfig();
    config.token_file = token_file_;
    auto runner =
        ServerRunner::Create(config, {BindService<TestService>(&service_, std::move(open_methods))});
    EXPECT_TRUE(runner.ok()) << runner.status();
    return runner.ok() ? *std::move(runner) : nullptr;
  }

  std::string token_file_;
  TestServiceImpl service_;
};

TEST_F(TokenAuthTest, MissingOrWrongTokenIsUnauthenticatedAndNeverReachesTheService) {
  auto runner = Start();
  ASSERT_NE(runner, nullptr);
  auto channel = Plaintext(*runner);
  EXPECT_EQ(CallEcho(channel).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(CallEcho(channel, "Bearer wrong").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(CallEcho(channel, "secret-one").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(CallEcho(channel, "Basic secret-one").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(service_.handled_calls(), 0);
  EXPECT_TRUE(CallEcho(channel, "Bearer secret-one").ok());
  EXPECT_TRUE(CallEcho(channel, "bearer secret-two").ok());
  EXPECT_EQ(service_.handled_calls(), 2);
}

// Issue 17 point 6: refused calls are rate-limited per peer (RESOURCE_EXHAUSTED beyond the burst), while a
// caller with a token is still served.
TEST_F(TokenAuthTest, RefusedCallsBeyondTheBurstAreResourceExhausted) {
  ServerConfig config = LocalConfig();
  config.token_file = token_file_;
  config.refused_burst = 3;
  config.refused_rate_per_s = 0.01;
  auto runner = ServerRunner::Create(config, {BindService<TestService>(&service_)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  auto channel = Plaintext(**runner);
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(CallEcho(channel, "Bearer guess").error_code(), grpc::StatusCode::UNAUTHENTICATED);
  const grpc::Status throttled = CallEcho(channel, "Bearer guess");
  EXPECT_EQ(throttled.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << throttled.error_message();
  EXPECT_NE(throttled.error_message().find("too many unauthenticated calls"), std::string::npos);
  EXPECT_TRUE(CallEcho(channel, "Bearer secret-one").ok());
  EXPECT_EQ(service_.handled_calls(), 1);
}

// Issue 17 point 6: audited methods are logged with the caller's identity (peer, TLS identity, token
// fingerprint, never the token) and outcome; other methods are not.
TEST_F(TokenAuthTest, AuditedCallsAreLoggedWithTheCallerAndTheOutcome) {
  auto stream = std::make_shared<std::ostringstream>();
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(*stream);
  auto previous = spdlog::default_logger();
  spdlog::drop("audit");
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("test", sink));
  {
    ServerConfig config = LocalConfig();
    config.token_file = token_file_;
    auto runner = ServerRunner::Create(config, {BindService<TestService>(&service_, {}, {"Echo"})});
    ASSERT_TRUE(runner.ok()) << runner.status();
    auto channel = Plaintext(**runner);
    EXPECT_TRUE(CallEcho(channel, "Bearer secret-one").ok());
    EXPECT_EQ(CallEcho(channel).error_code(), grpc::StatusCode::UNAUTHENTICATED);
    auto stub = TestService::NewStub(channel);
    grpc::ClientContext context;
    context.AddMetadata("authorization", "Bearer secret-one");
    CountRequest count;
    count.set_count(1);
    auto reader = stub->Count(&context, count);
    CountResponse response;
    while (reader->Read(&response)) {
    }
    EXPECT_TRUE(reader->Finish().ok());
  }
  spdlog::set_default_logger(previous);
  spdlog::drop("audit");
  const std::string log = stream->str();
  const std::string fingerprint = TokenFingerprint("Bearer secret-one");
  EXPECT_NE(fingerprint.find("token:sha256:"), std::string::npos);
  EXPECT_EQ(fingerprint.size(), std::string("token:sha256:").size() + 12);
  EXPECT_NE(log.find(absl::StrCat("/", kTestServiceName, "/Echo from ipv4:127.0.0.1:")), std::string::npos)
      << log;
  EXPECT_NE(log.find(absl::StrCat("by tls:none ", fingerprint, ": started")), std::string::npos) << log;
  EXPECT_NE(log.find(absl::StrCat("by tls:none ", fingerprint, ": ended OK")), std::string::npos) << log;
  EXPECT_NE(log.find("by tls:none token:none: ended code 16"), std::string::npos) << log;
  EXPECT_EQ(log.find("secret-one"), std::string::npos) << "the token itself is never logged";
  EXPECT_EQ(log.find("/Count from"), std::string::npos) << "Count is not audited";
}

TEST_F(TokenAuthTest, AnAuditedMethodThatDoesNotExistIsRefused) {
  auto runner = ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service_, {}, {"Launch"})});
  ASSERT_FALSE(runner.ok());
  EXPECT_EQ(runner.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(runner.status().message().find("audited method 'Launch'"), std::string::npos);
}

TEST_F(TokenAuthTest, HealthAndReflectionStayOpen) {
  auto runner = Start();
  ASSERT_NE(runner, nullptr);
  auto channel = Plaintext(*runner);
  EXPECT_EQ(*CheckHealth(channel, ""), HealthCheckResponse::NOT_SERVING);
  EXPECT_TRUE(ListServicesByReflection(channel).ok());
}

TEST_F(TokenAuthTest, StreamingCallsAreCheckedToo) {
  auto runner = Start();
  ASSERT_NE(runner, nullptr);
  auto stub = TestService::NewStub(Plaintext(*runner));
  for (const std::string& token : {std::string(), std::string("Bearer secret-two")}) {
    grpc::ClientContext count_context;
    SetDeadline(&count_context);
    if (!token.empty()) count_context.AddMetadata("authorization", token);
    CountRequest count_request;
    count_request.set_count(3);
    auto reader = stub->Count(&count_context, count_request);
    CountResponse value;
    int received = 0;
    while (reader->Read(&value)) ++received;
    const grpc::Status count_status = reader->Finish();

    grpc::ClientContext sum_context;
    SetDeadline(&sum_context);
    if (!token.empty()) sum_context.AddMetadata("authorization", token);
    SumResponse sum;
    auto writer = stub->Sum(&sum_context, &sum);
    SumRequest part;
    part.set_value(5);
    writer->Write(part);
    writer->Write(part);
    writer->WritesDone();
    const grpc::Status sum_status = writer->Finish();

    if (token.empty()) {
      EXPECT_EQ(count_status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
      EXPECT_EQ(received, 0);
      EXPECT_EQ(sum_status.error_code(), grpc::StatusCode::UNAUTHENTICATED);
      EXPECT_EQ(service_.handled_calls(), 0);
    } else {
      EXPECT_TRUE(count_status.ok()) << count_status.error_message();
      EXPECT_EQ(received, 3);
      EXPECT_TRUE(sum_status.ok()) << sum_status.error_message();
      EXPECT_EQ(sum.total(), 10);
    }
  }
}

TEST_F(TokenAuthTest, OpenMethodsNeedNoToken) {
  auto runner = Start({"Echo"});
  ASSERT_NE(runner, nullptr);
  auto channel = Plaintext(*runner);
  EXPECT_TRUE(CallEcho(channel).ok());
  auto stub = TestService::NewStub(channel);
  grpc::ClientContext context;
  SetDeadline(&context);
  CountRequest request;
  auto reader = stub->Count(&context, request);
  CountResponse value;
  while (reader->Read(&value)) {
  }
  EXPECT_EQ(reader->Finish().error_code(), grpc::StatusCode::UNAUTHENTICATED);
}

TEST_F(TokenAuthTest, UnknownOpenMethodAndMissingTokenFileAreRejected) {
  ServerConfig config = LocalConfig();
  config.token_file = token_file_;
  EXPECT_EQ(ServerRunner::Create(config, {BindService<TestService>(&service_, {"Nope"})}).status().code(),
            absl::StatusCode::kInvalidArgument);
  config.token_file = "/nonexistent/tokens";
  EXPECT_EQ(ServerRunner::Create(config, {BindService<TestService>(&service_)}).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST_F(TokenAuthTest, AsyncServicesCannotBeWrapped) {
  TestService::AsyncService async_service;
  ServerConfig config = LocalConfig();
  config.token_file = token_file_;
  EXPECT_EQ(ServerRunner::Create(config, {BindService<TestService>(&async_service)}).status().code(),
            absl::StatusCode::kFailedPrecondition);
}

class TlsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    absl::StatusOr<exs2d::testing::TestCertificates> made =
        exs2d::testing::MakeTestCertificates(::testing::TempDir() + "/exs2d_server_tls");
    ASSERT_TRUE(made.ok()) << made.status();
    certs_ = new exs2d::testing::TestCertificates(*made);
  }
  static void TearDownTestSuite() { delete certs_; }

  static std::string Read(const std::string& path) { return *exs2d::testing::ReadTextFile(path); }

  ServerConfig TlsConfig(bool mutual) {
    ServerConfig config = LocalConfig();
    config.tls.cert_file = certs_->server_cert;
    config.tls.key_file = certs_->server_key;
    if (mutual) {
      config.tls.client_ca_file = certs_->ca_cert;
      config.tls.require_client_cert = true;
    }
    return config;
  }

  std::shared_ptr<grpc::Channel> Secure(const ServerRunner& runner, const std::string& ca,
                                        const std::string& cert, const std::string& key) {
    grpc::SslCredentialsOptions options;
    options.pem_root_certs = Read(ca);
    if (!cert.empty()) {
      options.pem_cert_chain = Read(cert);
      options.pem_private_key = Read(key);
    }
    return grpc::CreateChannel(runner.address(), grpc::SslCredentials(options));
  }

  static exs2d::testing::TestCertificates* certs_;
  TestServiceImpl service_;
};

exs2d::testing::TestCertificates* TlsTest::certs_ = nullptr;

TEST_F(TlsTest, TlsOnlyAcceptsClientsThatTrustTheCa) {
  auto runner = ServerRunner::Create(TlsConfig(false), {BindService<TestService>(&service_)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  EXPECT_TRUE(CallEcho(Secure(**runner, certs_->ca_cert, "", "")).ok());
  EXPECT_NE(CallEcho(Plaintext(**runner)).error_code(), grpc::StatusCode::OK);
  EXPECT_EQ(CallEcho(Secure(**runner, certs_->other_ca_cert, "", "")).error_code(),
            grpc::StatusCode::UNAVAILABLE);
}

TEST_F(TlsTest, MutualTlsRefusesClientsWithoutAValidCertificate) {
  auto runner = ServerRunner::Create(TlsConfig(true), {BindService<TestService>(&service_)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  EXPECT_EQ(CallEcho(Secure(**runner, certs_->ca_cert, "", "")).error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(CallEcho(Secure(**runner, certs_->ca_cert, certs_->other_client_cert, certs_->other_client_key))
                .error_code(),
            grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(service_.handled_calls(), 0);
  EXPECT_TRUE(CallEcho(Secure(**runner, certs_->ca_cert, certs_->client_cert, certs_->client_key)).ok());
  EXPECT_EQ(service_.handled_calls(), 1);
}

TEST_F(TlsTest, MutualTlsAndTokenAuthCombine) {
  const std::string token_file = ::testing::TempDir() + "/exs2d_tls_tokens.txt";
  ASSERT_TRUE(exs2d::testing::WriteTextFile(token_file, "tok\n").ok());
  ServerConfig config = TlsConfig(true);
  config.token_file = token_file;
  auto runner = ServerRunner::Create(config, {BindService<TestService>(&service_)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  auto channel = Secure(**runner, certs_->ca_cert, certs_->client_cert, certs_->client_key);
  EXPECT_EQ(CallEcho(channel).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_TRUE(CallEcho(channel, "Bearer tok").ok());
}

TEST_F(TlsTest, AllowedClientNamesAdmitOnlyThoseCertificates) {
  const std::string token_file = ::testing::TempDir() + "/exs2d_tls_allowed_tokens.txt";
  ASSERT_TRUE(exs2d::testing::WriteTextFile(token_file, "tok\n").ok());
  ServerConfig config = TlsConfig(true);
  config.token_file = token_file;
  config.tls.allowed_client_names = {"exs2d-test-client", "exs2d-test-san"};
  auto runner = ServerRunner::Create(config, {BindService<TestService>(&service_)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  const int handled_before = service_.handled_calls();

  // Named by its CN, with the token: served. Without the token: still UNAUTHENTICATED.
  auto allowed = Secure(**runner, certs_->ca_cert, certs_->client_cert, certs_->client_key);
  EXPECT_TRUE(CallEcho(allowed, "Bearer tok").ok());
  EXPECT_EQ(CallEcho(allowed).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  // Named by its DNS subjectAltName (its CN is not in the list).
  EXPECT_TRUE(CallEcho(Secure(**runner, certs_->ca_cert, certs_->san_client_cert, certs_->san_client_key),
                       "Bearer tok")
                  .ok());
  // A certificate the CA signed for another caller: refused even with the right token, and never served.
  auto peer = Secure(**runner, certs_->ca_cert, certs_->peer_client_cert, certs_->peer_client_key);
  const grpc::Status refused = CallEcho(peer, "Bearer tok");
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_THAT(refused.error_message(), ::testing::HasSubstr("allowed_client_names"));
  EXPECT_EQ(service_.handled_calls(), handled_before + 2);
  // Health stays open to every certificate the CA signed (probes use the service's own).
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  grpc::ClientContext context;
  EXPECT_TRUE(grpc::health::v1::Health::NewStub(peer)->Check(&context, request, &response).ok());
}

TEST_F(TlsTest, AllowedClientNamesWithoutTokensStillCheckTheCertificate) {
  ServerConfig config = TlsConfig(true);
  config.tls.allowed_client_names = {"exs2d-test-client"};
  auto runner = ServerRunner::Create(config, {BindService<TestService>(&service_)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  EXPECT_TRUE(CallEcho(Secure(**runner, certs_->ca_cert, certs_->client_cert, certs_->client_key)).ok());
  EXPECT_EQ(CallEcho(Secure(**runner, certs_->ca_cert, certs_->peer_client_cert, certs_->peer_client_key))
                .error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
}

TEST_F(TlsTest, UnreadableCertificateIsInvalidArgument) {
  ServerConfig config = TlsConfig(false);
  config.tls.cert_file = "/nonexistent/server.crt";
  absl::StatusOr<std::unique_ptr<ServerRunner>> runner =
      ServerRunner::Create(config, {BindService<TestService>(&service_)});
  ASSERT_FALSE(runner.ok());
  EXPECT_EQ(runner.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(runner.status().message()), ::testing::HasSubstr("server.tls.cert_file"));
}

TEST(ServerRunnerTest, GracefulShutdownFinishesTheCallInFlightAndRefusesNewOnes) {
  TestServiceImpl service;
  auto runner = ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  const std::string address = (*runner)->address();
  (*runner)->SetServing(true);

  grpc::Status in_flight_status;
  BlockResponse in_flight_response;
  std::thread caller([&] {
    auto stub = TestService::NewStub(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
    grpc::ClientContext context;
    SetDeadline(&context, 60);
    in_flight_status = stub->Block(&context, BlockRequest(), &in_flight_response);
  });
  service.block_entered().WaitForNotification();

  std::thread stopper([&] { (*runner)->Shutdown(absl::Seconds(60)); });

  // Shutdown is in progress as long as Block is held. New calls on fresh connections must fail once the
  // listener is closed; try a bounded number of times (each attempt ends quickly either way).
  bool refused = false;
  for (int attempt = 0; attempt < 500 && !refused; ++attempt) {
    grpc::Status status = CallEcho(grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
    refused = !status.ok();
    if (refused) {
      // UNAVAILABLE when the connection is refused; CANCELLED when it raced the listener's closing.
      EXPECT_THAT(status.error_code(),
                  ::testing::AnyOf(grpc::StatusCode::UNAVAILABLE, grpc::StatusCode::CANCELLED))
          << status.error_message();
    }
  }
  EXPECT_TRUE(refused);
  EXPECT_TRUE((*runner)->is_shutting_down());
  EXPECT_FALSE(*(*runner)->health().IsServing(""));

  service.ReleaseBlocked();
  caller.join();
  stopper.join();
  EXPECT_TRUE(in_flight_status.ok()) << in_flight_status.error_message();
  EXPECT_TRUE(in_flight_response.released());
}

TEST(ServerRunnerTest, ShutdownCancelsCallsThatOutliveTheGrace) {
  TestServiceImpl service;
  auto runner = ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  grpc::Status status;
  std::thread caller([&] {
    auto stub = TestService::NewStub(Plaintext(**runner));
    grpc::ClientContext context;
    SetDeadline(&context, 60);
    BlockResponse response;
    status = stub->Block(&context, BlockRequest(), &response);
  });
  service.block_entered().WaitForNotification();
  (*runner)->Shutdown(absl::Milliseconds(100));
  caller.join();
  EXPECT_FALSE(status.ok());
  (*runner)->Shutdown();  // a second call returns at once
}

TEST(ServerRunnerTest, MessageSizeLimitIsEnforced) {
  TestServiceImpl service;
  ServerConfig config = LocalConfig();
  config.max_receive_message_bytes = 1024;
  auto runner = ServerRunner::Create(config, {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  auto stub = TestService::NewStub(Plaintext(**runner));
  grpc::ClientContext context;
  SetDeadline(&context);
  EchoRequest request;
  request.set_message(std::string(4096, 'x'));
  EchoResponse response;
  EXPECT_EQ(stub->Echo(&context, request, &response).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(CallEcho(Plaintext(**runner)).ok());
}

TEST(ServerRunnerTest, PortInUseIsUnavailable) {
  TestServiceImpl service;
  auto first = ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service)});
  ASSERT_TRUE(first.ok()) << first.status();
  ServerConfig config = LocalConfig();
  config.port = (*first)->port();
  TestServiceImpl other;
  EXPECT_EQ(ServerRunner::Create(config, {BindService<TestService>(&other)}).status().code(),
            absl::StatusCode::kUnavailable);
}

TEST(ServerRunnerTest, MaxConnectionAgeClosesConnectionsAndClientsReconnect) {
  TestServiceImpl service;
  ServerConfig config = LocalConfig();
  config.max_connection_age_s = 0.3;
  config.max_connection_age_grace_s = 0.1;
  config.keepalive_time_s = 1;
  config.keepalive_timeout_s = 1;
  auto runner = ServerRunner::Create(config, {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  auto channel = Plaintext(**runner);
  ASSERT_TRUE(CallEcho(channel).ok());
  ASSERT_EQ(channel->GetState(false), GRPC_CHANNEL_READY);
  // The server's GOAWAY at max age moves the channel out of READY (waited for as an event, bounded).
  const auto deadline = std::chrono::system_clock::now() + std::chrono::seconds(10);
  grpc_connectivity_state state = GRPC_CHANNEL_READY;
  while (state == GRPC_CHANNEL_READY && channel->WaitForStateChange(state, deadline)) {
    state = channel->GetState(false);
  }
  EXPECT_NE(state, GRPC_CHANNEL_READY);
  EXPECT_TRUE(CallEcho(channel).ok());
}

}  // namespace
}  // namespace exs2d
