// Process-wide signal behaviour. The first test installs the handler before any gRPC thread exists, so every
// later thread inherits the blocked mask (the same order a service's main follows).
#include "common/server/shutdown_signal.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "common/server/server_runner.h"
#include "common/server/test/test_service.h"
#include "server_test.grpc.pb.h"

namespace exs2d {
namespace {

using ::exs2d::common::test::v1::BlockRequest;
using ::exs2d::common::test::v1::BlockResponse;
using ::exs2d::common::test::v1::TestService;

std::unique_ptr<ShutdownSignal>& Signal() {
  static std::unique_ptr<ShutdownSignal> signal;
  return signal;
}

TEST(ShutdownSignalTest, AAA_InstallsOnceAndSeesSigterm) {
  absl::StatusOr<std::unique_ptr<ShutdownSignal>> installed = ShutdownSignal::Install();
  ASSERT_TRUE(installed.ok()) << installed.status();
  EXPECT_EQ(ShutdownSignal::Install().status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ((*installed)->WaitFor(absl::ZeroDuration()), -1);
  ASSERT_EQ(kill(getpid(), SIGTERM), 0);
  EXPECT_EQ((*installed)->Wait(), SIGTERM);
  // The process is still alive, and a second signal does not change the recorded reason.
  ASSERT_EQ(kill(getpid(), SIGINT), 0);
  EXPECT_EQ((*installed)->Wait(), SIGTERM);
  installed->reset();
  // After destruction a new one can be installed (the mask stays blocked).
  absl::StatusOr<std::unique_ptr<ShutdownSignal>> again = ShutdownSignal::Install();
  ASSERT_TRUE(again.ok()) << again.status();
  Signal() = *std::move(again);
}

TEST(ShutdownSignalTest, SigintDuringACallShutsTheServerDownGracefully) {
  ASSERT_NE(Signal(), nullptr);
  exs2d::testing::TestServiceImpl service;
  ServerConfig config;
  config.host = "127.0.0.1";
  config.port = 0;
  config.shutdown_grace_s = 30;
  auto runner = ServerRunner::Create(config, {BindService<TestService>(&service)});
  ASSERT_TRUE(runner.ok()) << runner.status();
  (*runner)->SetServing(true);

  grpc::Status status;
  BlockResponse response;
  std::thread caller([&] {
    auto stub =
        TestService::NewStub(grpc::CreateChannel((*runner)->address(), grpc::InsecureChannelCredentials()));
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
    status = stub->Block(&context, BlockRequest(), &response);
  });
  service.block_entered().WaitForNotification();

  int received = -1;
  std::thread serve([&] { received = (*runner)->RunUntilSignal(*Signal()); });
  ASSERT_EQ(kill(getpid(), SIGINT), 0);
  // The in-flight call is still held; health must have flipped once shutdown began.
  while (!(*runner)->is_shutting_down()) std::this_thread::yield();
  service.ReleaseBlocked();
  serve.join();
  caller.join();
  EXPECT_EQ(received, SIGINT);
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_TRUE(response.released());
  EXPECT_FALSE(*(*runner)->health().IsServing(""));
}

TEST(ShutdownSignalTest, TriggerWakesWaitersWithZero) {
  Signal().reset();
  absl::StatusOr<std::unique_ptr<ShutdownSignal>> signal = ShutdownSignal::Install();
  ASSERT_TRUE(signal.ok()) << signal.status();
  std::thread trigger([&] { (*signal)->Trigger(); });
  EXPECT_EQ((*signal)->Wait(), 0);
  trigger.join();
}

// Issue 17 point 3: a shutdown that hangs (here a shutdown step that never returns) still ends the process,
// grace + shutdown_force_exit_s after the signal, with exit code 3 and the reason logged.
TEST(ShutdownSignalDeathTest, AShutdownThatHangsExitsWithCode3AfterTheGrace) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        Signal().reset();
        absl::StatusOr<std::unique_ptr<ShutdownSignal>> signal = ShutdownSignal::Install();
        if (!signal.ok()) std::_Exit(10);
        ServerConfig config;
        config.host = "127.0.0.1";
        config.port = 0;
        config.shutdown_grace_s = 0.1;
        config.shutdown_force_exit_s = 0.2;
        exs2d::testing::TestServiceImpl service;
        auto runner = ServerRunner::Create(config, {BindService<TestService>(&service)});
        if (!runner.ok()) std::_Exit(11);
        (*signal)->Trigger();
        (*runner)->RunUntilSignal(**signal, [] { absl::SleepFor(absl::Hours(1)); });
        std::_Exit(12);  // Never reached: the watchdog ends the process first.
      },
      ::testing::ExitedWithCode(3), "");  // The reason is logged (spdlog, stdout here).
}

}  // namespace
}  // namespace exs2d
