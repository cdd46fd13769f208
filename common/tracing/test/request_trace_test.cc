#include "common/tracing/request_trace.h"

#include <gmock/gmock.h>
#include <grpcpp/create_channel.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/client/call_context.h"
#include "common/logging/log_context.h"
#include "common/server/server_runner.h"
#include "server_test.grpc.pb.h"

namespace exs2d::tracing {
namespace {

using ::exs2d::common::test::v1::EchoRequest;
using ::exs2d::common::test::v1::EchoResponse;
using ::exs2d::common::test::v1::TestService;
using ::testing::HasSubstr;

// What one handler saw.
struct Seen {
  std::string trace_id;
  std::string span_id;
  std::string task_id;
  std::string log_context;
};

// Echo records the trace it ran under; with a downstream stub it first calls Echo there, as a service that
// calls another while handling a request.
class RecordingService final : public TestService::Service {
 public:
  explicit RecordingService(TestService::Stub* downstream = nullptr, std::string task_id = "")
      : downstream_(downstream), task_id_(std::move(task_id)) {}

  grpc::Status Echo(grpc::ServerContext*, const EchoRequest* request, EchoResponse* response) override {
    Seen seen;
    if (const TraceContext* trace = CurrentTrace()) {
      seen.trace_id = trace->trace_id;
      seen.span_id = trace->span_id;
    }
    seen.task_id = CurrentTaskId();
    seen.log_context = CurrentLogContext();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      seen_.push_back(seen);
    }
    if (downstream_ != nullptr) {
      std::unique_ptr<grpc::ClientContext> context = NewClientContext(absl::Seconds(10));
      if (!task_id_.empty()) {
        context = std::make_unique<grpc::ClientContext>();
        SetDeadlineFromNow(context.get(), absl::Seconds(10));
        PropagateTrace(context.get(), task_id_);
      }
      EchoResponse below;
      grpc::Status status = downstream_->Echo(context.get(), *request, &below);
      if (!status.ok()) return status;
    }
    response->set_message(request->message());
    return grpc::Status::OK;
  }

  std::vector<Seen> seen() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return seen_;
  }

 private:
  TestService::Stub* downstream_;
  std::string task_id_;
  mutable std::mutex mutex_;
  std::vector<Seen> seen_;
};

class RequestTraceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { InstallServerTracing(); }  // before the first server of the process

  std::unique_ptr<ServerRunner> Serve(RecordingService* service) {
    ServerConfig config;
    config.host = "127.0.0.1";
    config.port = 0;
    auto runner = ServerRunner::Create(config, {BindService<TestService>(service)});
    EXPECT_TRUE(runner.ok()) << runner.status();
    if (!runner.ok()) return nullptr;
    (*runner)->SetServing(true);
    return std::move(*runner);
  }

  static std::unique_ptr<TestService::Stub> StubOn(const ServerRunner& runner) {
    return TestService::NewStub(grpc::CreateChannel(runner.address(), grpc::InsecureChannelCredentials()));
  }

  static grpc::Status Echo(TestService::Stub* stub, const std::string& traceparent, const std::string& task_id = "") {
    grpc::ClientContext context;
    SetDeadlineFromNow(&context, absl::Seconds(10));
    if (!traceparent.empty()) context.AddMetadata(kTraceparentKey, traceparent);
    if (!task_id.empty()) context.AddMetadata(kTaskIdKey, task_id);
    EchoRequest request;
    request.set_message("hi");
    EchoResponse response;
    return stub->Echo(&context, request, &response);
  }
};

TEST_F(RequestTraceTest, InstallingTwiceIsHarmless) { EXPECT_FALSE(InstallServerTracing()); }

TEST_F(RequestTraceTest, TheClientsTraceparentBecomesTheHandlersTraceAndLogContext) {
  RecordingService service;
  auto runner = Serve(&service);
  ASSERT_NE(runner, nullptr);
  auto stub = StubOn(*runner);
  ASSERT_TRUE(Echo(stub.get(), "00-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01", "t-42").ok());
  const std::vector<Seen> seen = service.seen();
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].trace_id, "4bf92f3577b34da6a3ce929d0e0e4736");
  EXPECT_EQ(seen[0].span_id, "00f067aa0ba902b7");
  EXPECT_EQ(seen[0].task_id, "t-42");
  EXPECT_EQ(seen[0].log_context, "trace_id=4bf92f3577b34da6a3ce929d0e0e4736 task_id=t-42");
  // Nothing leaks to the test's own thread.
  EXPECT_EQ(CurrentTrace(), nullptr);
}

TEST_F(RequestTraceTest, AMissingOrMalformedHeaderStartsANewTracePerRequest) {
  RecordingService service;
  auto runner = Serve(&service);
  ASSERT_NE(runner, nullptr);
  auto stub = StubOn(*runner);
  ASSERT_TRUE(Echo(stub.get(), "").ok());
  ASSERT_TRUE(Echo(stub.get(), "00-00000000000000000000000000000000-00f067aa0ba902b7-01").ok());
  const std::vector<Seen> seen = service.seen();
  ASSERT_EQ(seen.size(), 2u);
  for (const Seen& s : seen) {
    EXPECT_EQ(s.trace_id.size(), 32u);
    EXPECT_NE(s.trace_id, "00000000000000000000000000000000");
    EXPECT_EQ(s.log_context, "trace_id=" + s.trace_id);
  }
  EXPECT_NE(seen[0].trace_id, seen[1].trace_id);
}

TEST_F(RequestTraceTest, CallsMadeWhileHandlingCarryTheTraceAsAChildSpan) {
  RecordingService below;
  auto below_runner = Serve(&below);
  ASSERT_NE(below_runner, nullptr);
  auto below_stub = StubOn(*below_runner);
  RecordingService above(below_stub.get());
  auto above_runner = Serve(&above);
  ASSERT_NE(above_runner, nullptr);
  auto above_stub = StubOn(*above_runner);

  ASSERT_TRUE(Echo(above_stub.get(), "00-4bf92f3577b34da6a3ce929d0e0e4736-00f067aa0ba902b7-01", "t-7").ok());
  ASSERT_EQ(below.seen().size(), 1u);
  const Seen seen = below.seen()[0];
  EXPECT_EQ(seen.trace_id, "4bf92f3577b34da6a3ce929d0e0e4736");
  EXPECT_NE(seen.span_id, "00f067aa0ba902b7");  // the middle service's own span
  EXPECT_EQ(seen.task_id, "t-7");
}

TEST_F(RequestTraceTest, ARegisteredTaskTraceIsSentFromAnyThread) {
  RecordingService below;
  auto below_runner = Serve(&below);
  ASSERT_NE(below_runner, nullptr);
  auto below_stub = StubOn(*below_runner);
  const TraceContext task_trace = NewTrace();
  TaskTraces::Put("t-99", task_trace);
  RecordingService above(below_stub.get(), "t-99");
  auto above_runner = Serve(&above);
  ASSERT_NE(above_runner, nullptr);
  auto above_stub = StubOn(*above_runner);

  // The incoming request has its own trace; the task's registered trace wins for the task's calls.
  ASSERT_TRUE(Echo(above_stub.get(), "").ok());
  ASSERT_EQ(below.seen().size(), 1u);
  EXPECT_EQ(below.seen()[0].trace_id, task_trace.trace_id);
  EXPECT_EQ(below.seen()[0].task_id, "t-99");
  EXPECT_THAT(below.seen()[0].log_context, HasSubstr("task_id=t-99"));
  TaskTraces::Erase("t-99");
  EXPECT_FALSE(TaskTraces::Find("t-99").has_value());
}

TEST(ScopedTraceTest, ScopesNestAndRestore) {
  EXPECT_EQ(CurrentTrace(), nullptr);
  const TraceContext outer = NewTrace();
  {
    ScopedTrace outer_scope(outer, "t-1");
    ASSERT_NE(CurrentTrace(), nullptr);
    EXPECT_EQ(CurrentTrace()->trace_id, outer.trace_id);
    {
      const TraceContext inner = NewTrace();
      ScopedTrace inner_scope(inner);
      EXPECT_EQ(CurrentTrace()->trace_id, inner.trace_id);
      EXPECT_EQ(CurrentTaskId(), "t-1");
    }
    EXPECT_EQ(CurrentTrace()->trace_id, outer.trace_id);
    EXPECT_EQ(CurrentLogContext(), "trace_id=" + outer.trace_id + " task_id=t-1");
  }
  EXPECT_EQ(CurrentTrace(), nullptr);
  EXPECT_EQ(CurrentLogContext(), "");
}

}  // namespace
}  // namespace exs2d::tracing
