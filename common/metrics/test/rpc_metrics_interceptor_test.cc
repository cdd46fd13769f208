#include "common/metrics/rpc_metrics_interceptor.h"

#include <gmock/gmock.h>
#include <grpcpp/create_channel.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "common/server/server_runner.h"
#include "common/server/test/test_service.h"
#include "server_test.grpc.pb.h"

namespace exs2d::metrics {
namespace {

using ::exs2d::common::test::v1::CountRequest;
using ::exs2d::common::test::v1::CountResponse;
using ::exs2d::common::test::v1::EchoRequest;
using ::exs2d::common::test::v1::EchoResponse;
using ::exs2d::common::test::v1::FlakyRequest;
using ::exs2d::common::test::v1::FlakyResponse;
using ::exs2d::common::test::v1::TestService;
using ::testing::HasSubstr;

constexpr char kService[] = "exs2d.common.test.v1.TestService";

void SetDeadline(grpc::ClientContext* context) {
  context->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
}

class RpcMetricsInterceptorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ServerConfig config;
    config.host = "127.0.0.1";
    config.port = 0;
    std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> interceptors;
    interceptors.push_back(MakeRpcMetricsInterceptorFactory(&registry_));
    auto runner = ServerRunner::Create(config, {BindService<TestService>(&service_)}, std::move(interceptors));
    ASSERT_TRUE(runner.ok()) << runner.status();
    runner_ = std::move(*runner);
    runner_->SetServing(true);
    stub_ = TestService::NewStub(grpc::CreateChannel(runner_->address(), grpc::InsecureChannelCredentials()));
  }

  // The value of one sample line of the rendered registry, or -1 when it is missing.
  double Sample(const std::string& series) const {
    const std::string text = registry_.Render();
    const std::string prefix = series + " ";
    std::size_t at = text.find("\n" + prefix);
    if (at == std::string::npos) return -1;
    at += 1 + prefix.size();
    return std::stod(text.substr(at, text.find('\n', at) - at));
  }

  MetricRegistry registry_;
  testing::TestServiceImpl service_;
  std::unique_ptr<ServerRunner> runner_;
  std::unique_ptr<TestService::Stub> stub_;
};

TEST_F(RpcMetricsInterceptorTest, CountsEveryCallByMethodTypeAndCode) {
  for (int i = 0; i < 3; ++i) {
    grpc::ClientContext context;
    SetDeadline(&context);
    EchoRequest request;
    request.set_message("hi");
    EchoResponse response;
    ASSERT_TRUE(stub_->Echo(&context, request, &response).ok());
  }
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    FlakyRequest request;
    request.set_fail_first(1);
    FlakyResponse response;
    EXPECT_EQ(stub_->FlakyNonIdempotent(&context, request, &response).error_code(), grpc::StatusCode::UNAVAILABLE);
  }
  {
    grpc::ClientContext context;
    SetDeadline(&context);
    CountRequest request;
    request.set_count(3);
    auto reader = stub_->Count(&context, request);
    CountResponse response;
    int seen = 0;
    while (reader->Read(&response)) ++seen;
    EXPECT_EQ(seen, 3);
    EXPECT_TRUE(reader->Finish().ok());
  }

  const std::string base = std::string("exs2d_rpc_server_handled_total{grpc_service=\"") + kService + "\",";
  EXPECT_EQ(Sample(base + "grpc_method=\"Echo\",grpc_type=\"unary\",grpc_code=\"OK\"}"), 3);
  EXPECT_EQ(Sample(base + "grpc_method=\"FlakyNonIdempotent\",grpc_type=\"unary\",grpc_code=\"UNAVAILABLE\"}"), 1);
  EXPECT_EQ(Sample(base + "grpc_method=\"Count\",grpc_type=\"server_stream\",grpc_code=\"OK\"}"), 1);
  const std::string histogram = std::string("exs2d_rpc_server_handling_seconds_count{grpc_service=\"") + kService +
                                "\",grpc_method=\"Echo\",grpc_code=\"OK\"}";
  EXPECT_EQ(Sample(histogram), 3);
  EXPECT_GE(Sample(std::string("exs2d_rpc_server_handling_seconds_sum{grpc_service=\"") + kService +
                   "\",grpc_method=\"Echo\",grpc_code=\"OK\"}"),
            0.0);
}

TEST(RpcMetricsNamesTest, SplitsMethodPathsAndNamesCodes) {
  EXPECT_EQ(SplitMethodPath("/exs2d.x.v1.S/Do"), std::make_pair(std::string("exs2d.x.v1.S"), std::string("Do")));
  EXPECT_EQ(SplitMethodPath("odd"), std::make_pair(std::string("unknown"), std::string("odd")));
  EXPECT_STREQ(StatusCodeName(0), "OK");
  EXPECT_STREQ(StatusCodeName(3), "INVALID_ARGUMENT");
  EXPECT_STREQ(StatusCodeName(16), "UNAUTHENTICATED");
  EXPECT_STREQ(StatusCodeName(99), "UNKNOWN");
}

}  // namespace
}  // namespace exs2d::metrics
