// ValidatingService as ServerRunner installs it: requests out of the project's bounds are INVALID_ARGUMENT
// naming the field and never reach the handler (unary and server streaming); small unknown fields are
// stripped before the handler sees the request; with auth on, the token is checked first.
#include "common/server/validating_service.h"

#include <gmock/gmock.h>
#include <grpcpp/create_channel.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "common/server/server_runner.h"
#include "common/server/test/test_certificates.h"
#include "common/server/test/test_service.h"
#include "common/validation/exs2d_request_limits.h"
#include "server_test.grpc.pb.h"

namespace exs2d {
namespace {

using ::exs2d::common::test::v1::CountRequest;
using ::exs2d::common::test::v1::CountResponse;
using ::exs2d::common::test::v1::EchoRequest;
using ::exs2d::common::test::v1::EchoResponse;
using ::exs2d::common::test::v1::TestService;
using ::exs2d::testing::TestServiceImpl;

ServerConfig LocalConfig() {
  ServerConfig config;
  config.host = "127.0.0.1";
  config.port = 0;
  return config;
}

std::unique_ptr<TestService::Stub> StubFor(const ServerRunner& runner) {
  return TestService::NewStub(grpc::CreateChannel(runner.address(), grpc::InsecureChannelCredentials()));
}

void SetDeadline(grpc::ClientContext* context) {
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
}

grpc::Status Echo(TestService::Stub& stub, const EchoRequest& request, EchoResponse* response,
                  const std::string& token = "") {
  grpc::ClientContext context;
  SetDeadline(&context);
  if (!token.empty()) context.AddMetadata("authorization", token);
  return stub.Echo(&context, request, response);
}

void AddUnknownField(google::protobuf::Message* message, int number, size_t bytes) {
  message->GetReflection()->MutableUnknownFields(message)->AddLengthDelimited(number, std::string(bytes, 'u'));
}

TEST(ValidatingServiceTest, AnOverlongStringIsInvalidArgumentAndNeverReachesTheHandler) {
  TestServiceImpl service;
  auto runner = ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  auto stub = StubFor(**runner);
  const size_t bound = validation::Exs2dDefaultLimits().max_string_bytes;
  EchoRequest request;
  request.set_message(std::string(bound + 1, 'x'));
  EchoResponse response;
  grpc::Status status = Echo(*stub, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), absl::StrCat("message: ", bound + 1, " bytes, at most ", bound, " allowed"));
  EXPECT_EQ(service.handled_calls(), 0);

  request.set_message(std::string(bound, 'x'));
  ASSERT_TRUE(Echo(*stub, request, &response).ok());
  EXPECT_EQ(response.message(), request.message());
  EXPECT_EQ(service.handled_calls(), 1);
}

TEST(ValidatingServiceTest, ServerStreamingRequestsAreCheckedToo) {
  TestServiceImpl service;
  auto runner = ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  auto stub = StubFor(**runner);
  CountRequest request;
  request.set_count(3);
  AddUnknownField(&request, 77, 4096);
  grpc::ClientContext context;
  SetDeadline(&context);
  auto reader = stub->Count(&context, request);
  CountResponse value;
  int received = 0;
  while (reader->Read(&value)) ++received;
  grpc::Status status = reader->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(status.error_message(), ::testing::HasSubstr("bytes of unknown fields (field numbers 77)"));
  EXPECT_EQ(received, 0);
  EXPECT_EQ(service.handled_calls(), 0);
}

TEST(ValidatingServiceTest, SmallUnknownFieldsAreStrippedBeforeTheHandler) {
  TestServiceImpl service;
  auto runner = ServerRunner::Create(LocalConfig(), {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  auto stub = StubFor(**runner);
  EchoRequest request;
  request.set_message("ping");
  AddUnknownField(&request, 9, 100);  // a newer client's field
  EchoResponse response;
  grpc::Status status = Echo(*stub, request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.message(), "ping");
  // The handler saw the request without the field (test_service.cc echoes the unknown-field byte count).
  EXPECT_EQ(service.last_unknown_field_bytes(), 0u);
}

TEST(ValidatingServiceTest, WithAuthOnTheTokenIsCheckedBeforeTheBounds) {
  const std::string token_file = ::testing::TempDir() + "/exs2d_validating_tokens.txt";
  ASSERT_TRUE(exs2d::testing::WriteTextFile(token_file, "secret\n").ok());
  ServerConfig config = LocalConfig();
  config.token_file = token_file;
  TestServiceImpl service;
  auto runner = ServerRunner::Create(config, {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  auto stub = StubFor(**runner);
  EchoRequest request;
  request.set_message(std::string(100000, 'x'));
  EchoResponse response;
  EXPECT_EQ(Echo(*stub, request, &response).error_code(), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Echo(*stub, request, &response, "Bearer secret").error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(service.handled_calls(), 0);
}

TEST(ValidatingServiceTest, CreateRefusesWhatItCannotWrap) {
  TestServiceImpl service;
  EXPECT_EQ(ValidatingService::Create(&service, "no.such.Service", validation::Exs2dRequestValidator())
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ValidatingService::Create(&service, "exs2d.common.test.v1.TestService", nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
  TestService::AsyncService async_service;
  EXPECT_EQ(ValidatingService::Create(&async_service, "exs2d.common.test.v1.TestService",
                                      validation::Exs2dRequestValidator())
                .status()
                .code(),
            absl::StatusCode::kFailedPrecondition);
}

}  // namespace
}  // namespace exs2d
