// A dependency that is down gives a clear UNAVAILABLE (issue 7 item 9; docs/architecture.md §3, §9): the
// stack starts without one service (its target is a loopback port where nothing listens), a sim task is
// started, and
//   - ExecuteTask's stream ends with UNAVAILABLE whose message names the missing service;
//   - the task is recorded FAILED with that message, and its last event is TaskFinished FAILED;
//   - it was retried first (TaskMetrics.dependency_retries), within the outage limit set here.
// One stack per case (each leaves a different service out).
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "tests/integration/service_stack.h"
#include "tests/integration/task_client.h"

namespace exs2d::integration {
namespace {

namespace v1 = ::exs2d::orchestrator::v1;

class DependencyDownTest : public ::testing::TestWithParam<std::string> {};

TEST_P(DependencyDownTest, TaskFailsWithUnavailableNamingTheDependency) {
  const std::string missing = GetParam();
  ServiceStackOptions options;
  options.start_coordinator = missing != "coordinator";
  options.start_subtask_generator = missing != "subtask_generator";
  options.start_arm_gateway = missing != "arm_gateway";
  options.grounding_replicas = missing == "grounding" ? 0 : 1;
  // A dependency that never comes back: retried with backoff for 2 s (the shipped limit is 20 s), then the
  // outage counts as lasting.
  options.orchestrator_env = {"EXS2D_ORCHESTRATOR_LOOP_DEPENDENCY_OUTAGE_LIMIT_S=2"};
  absl::StatusOr<std::unique_ptr<ServiceStack>> started = ServiceStack::Start(options);
  ASSERT_TRUE(started.ok()) << started.status();
  ServiceStack& stack = **started;

  const TaskRun run =
      ExecuteTask(stack.orchestrator(), SimTaskRequest("blocks-in-bowls", 7, v1::EXECUTION_MODE_DUAL),
                  kSimTaskClientTimeout);
  std::printf("[integration] %s down: stream %d \"%s\" after %.2f s\n", missing.c_str(),
              run.stream_status.error_code(), run.stream_status.error_message().c_str(),
              absl::ToDoubleSeconds(run.wall_time));
  EXPECT_EQ(run.stream_status.error_code(), grpc::StatusCode::UNAVAILABLE)
      << EventSummary(run) << stack.LogTails();
  EXPECT_NE(run.stream_status.error_message().find(missing), std::string::npos)
      << "the message does not name " << missing << ": " << run.stream_status.error_message();
  EXPECT_EQ(StreamViolations(run), "") << EventSummary(run);
  ASSERT_FALSE(run.task_id.empty()) << "no event at all: " << EventSummary(run);
  ASSERT_TRUE(run.has_finished) << EventSummary(run);
  EXPECT_EQ(run.finished.status(), v1::TASK_STATUS_FAILED);

  absl::StatusOr<v1::Task> task = GetTask(stack.orchestrator(), run.task_id);
  ASSERT_TRUE(task.ok()) << task.status();
  EXPECT_EQ(task->status(), v1::TASK_STATUS_FAILED) << task->ShortDebugString();
  EXPECT_NE(task->status_message().find(missing), std::string::npos) << task->status_message();
  EXPECT_GT(task->metrics().dependency_retries(), 0u) << task->ShortDebugString();
}

INSTANTIATE_TEST_SUITE_P(Services, DependencyDownTest,
                         ::testing::Values("coordinator", "grounding", "subtask_generator", "arm_gateway"),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
}  // namespace exs2d::integration
