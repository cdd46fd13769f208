// Two grounding replicas behind one round-robin target (EXS2D_ORCHESTRATOR_GROUNDING_TARGET=ipv4:a,b); one is
// SIGKILLed mid-task, right after the first round was executed. Grounding calls are idempotent and retried on
// UNAVAILABLE, and round-robin drops the dead address, so the task still completes (issue 7 item 9; docs/architecture.md
// §8, §9). The test checks that grounding was still needed after the kill (the task observed and described
// the scene again), so the surviving replica really carried the rest of the task.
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

TEST(GroundingFailoverTest, TaskCompletesWhenOneOfTwoReplicasIsKilledAfterTheFirstRound) {
  ServiceStackOptions options;
  options.grounding_replicas = 2;
  absl::StatusOr<std::unique_ptr<ServiceStack>> started = ServiceStack::Start(options);
  ASSERT_TRUE(started.ok()) << started.status();
  ServiceStack& stack = **started;
  ASSERT_EQ(stack.grounding_replicas(), 2);
  EXPECT_EQ(stack.grounding_target().rfind("ipv4:", 0), 0u) << stack.grounding_target();

  int kill_after_event = -1;
  const TaskRun run =
      ExecuteTask(stack.orchestrator(), SimTaskRequest("blocks-in-bowls", 7, v1::EXECUTION_MODE_DUAL),
                  kSimTaskClientTimeout, [&](const v1::TaskEvent& event) {
                    if (kill_after_event >= 0 || !event.has_round_executed()) return;
                    kill_after_event = static_cast<int>(event.sequence());
                    stack.KillGroundingReplica(0);
                  });
  ASSERT_GE(kill_after_event, 0) << "no round was executed: " << EventSummary(run) << stack.LogTails();
  EXPECT_FALSE(stack.grounding_replica_running(0));
  EXPECT_TRUE(stack.grounding_replica_running(1));

  EXPECT_TRUE(run.stream_status.ok()) << EventSummary(run) << stack.LogTails();
  EXPECT_EQ(StreamViolations(run), "");
  ASSERT_TRUE(run.has_finished) << EventSummary(run);
  EXPECT_EQ(run.finished.status(), v1::TASK_STATUS_SUCCEEDED) << EventSummary(run) << stack.LogTails();

  // Grounding was used after the kill: a scene description and at least one more planned round followed.
  int described_after = 0;
  int planned_after = 0;
  for (const v1::TaskEvent& event : run.events) {
    if (static_cast<int>(event.sequence()) <= kill_after_event) continue;
    described_after += event.has_scene_described() ? 1 : 0;
    planned_after += event.has_round_planned() ? 1 : 0;
  }
  EXPECT_GE(described_after, 1) << EventSummary(run);
  EXPECT_GE(planned_after, 1) << "the task ended with its first round: the kill proved nothing. "
                              << EventSummary(run);
  std::printf(
      "[integration] grounding failover: replica 0 killed after event %d; %d descriptions and %d rounds "
      "planned afterwards; %s in %.1f s\n",
      kill_after_event, described_after, planned_after, v1::TaskStatus_Name(run.finished.status()).c_str(),
      absl::ToDoubleSeconds(run.wall_time));
}

}  // namespace
}  // namespace exs2d::integration
