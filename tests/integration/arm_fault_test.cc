// A faulted arm is dropped and the task goes on with the other (issue 7 item 3; docs/architecture.md §7), end to end: the sim
// gateway injects a fault (sim.fault_injection.arm = right, after_rounds = 1: the next round in which the right
// arm moves after the first completed round stops it partway, it drops what it holds, its per-arm result is
// FAULTED with "injected fault", and it stays faulted), and the real orchestrator, coordinator, grounding and
// subtask generator carry on. Checked on the public API only:
//   - a RoundExecuted shows the right arm FAULTED with the injected reason, then ArmDropped(right);
//   - no later RoundPlanned assigns the right arm, and it does nothing in any later round;
//   - the subtask it was doing is retried (SubtaskRetried naming the fault) and done later by the left arm;
//   - the task ends SUCCEEDED (every subtask done), the stream's invariants hold.
// The coordinator holds an excluded arm's joints fixed in every free-space plan (the orchestrator would refuse a
// round that moves it: "moves excluded arm").
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>

#include "absl/strings/str_cat.h"
#include "tests/integration/service_stack.h"
#include "tests/integration/task_client.h"
#include "tests/support/service_process.h"

namespace exs2d::integration {
namespace {

namespace v1 = ::exs2d::orchestrator::v1;
namespace arm = ::exs2d::arm::v1;

// An episode whose first round pairs both arms, whose right arm still has work in round 2, and whose work after
// the fault the left arm can finish. Not every episode can: a subtask only the right arm reaches, or an object
// the frozen right arm hides from the camera, leaves the task unfinished (seed 7, the demo episode, has such a
// subtask since the coordinator orders its rounds differently). Seeds 5 and 22 passed 4 runs of 4 each.
constexpr char kFamily[] = "blocks-in-bowls";
constexpr uint64_t kSeed = 5;

// "round 2: left COMPLETED s4, right FAULTED s3 (reason)" per executed round, for failure messages.
std::string RoundOutcomes(const TaskRun& run) {
  std::string out;
  for (const v1::TaskEvent& event : run.events) {
    if (!event.has_round_executed()) continue;
    absl::StrAppend(&out, "\nround ", event.round_executed().round(), ":");
    for (const v1::ArmRoundOutcome& outcome : event.round_executed().arms()) {
      absl::StrAppend(&out, " ", outcome.arm(), " ", arm::ArmOutcome_Name(outcome.outcome()), " ",
                      outcome.subtask_id(), outcome.reason().empty() ? "" : absl::StrCat(" (", outcome.reason(), ")"),
                      ";");
    }
  }
  return out;
}

TEST(ArmFaultTest, AFaultedArmIsDroppedAndTheTaskFinishesWithTheOther) {
  ServiceStackOptions options;
  options.arm_gateway_env = {"EXS2D_ARM_GATEWAY_SIM_FAULT_INJECTION_ARM=right",
                             "EXS2D_ARM_GATEWAY_SIM_FAULT_INJECTION_AFTER_ROUNDS=1"};
  absl::StatusOr<std::unique_ptr<ServiceStack>> started = ServiceStack::Start(options);
  ASSERT_TRUE(started.ok()) << started.status();
  ServiceStack& stack = **started;

  const TaskRun run = ExecuteTask(stack.orchestrator(), SimTaskRequest(kFamily, kSeed, v1::EXECUTION_MODE_DUAL),
                                  kSimTaskClientTimeout);
  EXPECT_TRUE(run.stream_status.ok()) << EventSummary(run) << stack.LogTails();
  EXPECT_EQ(StreamViolations(run), "");
  ASSERT_TRUE(run.has_finished) << EventSummary(run) << stack.LogTails();

  int fault_index = -1;
  std::string faulted_subtask;
  for (size_t i = 0; i < run.events.size() && fault_index < 0; ++i) {
    if (!run.events[i].has_round_executed()) continue;
    for (const v1::ArmRoundOutcome& outcome : run.events[i].round_executed().arms()) {
      if (outcome.outcome() != arm::ARM_OUTCOME_FAULTED) continue;
      EXPECT_EQ(outcome.arm(), "right") << run.events[i].ShortDebugString();
      EXPECT_NE(outcome.reason().find("injected fault"), std::string::npos) << outcome.reason();
      EXPECT_GE(run.events[i].round_executed().round(), 2u) << "the fault comes after one completed round";
      fault_index = static_cast<int>(i);
      faulted_subtask = outcome.subtask_id();
    }
  }
  ASSERT_GE(fault_index, 0) << "no round shows the right arm FAULTED: " << EventSummary(run) << RoundOutcomes(run)
                             << stack.LogTails();

  int dropped_index = -1;
  int retried_index = -1;
  int done_by_left_index = -1;
  bool replanned = false;
  int rounds_after = 0;
  for (size_t i = fault_index + 1; i < run.events.size(); ++i) {
    const v1::TaskEvent& event = run.events[i];
    if (event.has_arm_dropped()) {
      EXPECT_EQ(event.arm_dropped().arm(), "right");
      EXPECT_NE(event.arm_dropped().reason().find("injected fault"), std::string::npos)
          << event.arm_dropped().reason();
      if (dropped_index < 0) dropped_index = static_cast<int>(i);
    }
    if (event.has_subtask_retried() && event.subtask_retried().subtask_id() == faulted_subtask &&
        retried_index < 0) {
      EXPECT_NE(event.subtask_retried().reason().find("right"), std::string::npos)
          << event.subtask_retried().reason();
      retried_index = static_cast<int>(i);
    }
    // New subtasks (the dropped object may have landed where the plan no longer holds) renumber the ids.
    if (event.has_subtasks_generated()) replanned = true;
    if (event.has_subtask_done() && !replanned && event.subtask_done().subtask_id() == faulted_subtask) {
      EXPECT_EQ(event.subtask_done().arm(), "left");
      done_by_left_index = static_cast<int>(i);
    }
    if (event.has_round_planned()) {
      ++rounds_after;
      for (const auto& assignment : event.round_planned().assignments()) {
        EXPECT_NE(assignment.arm(), "right")
            << "round " << event.round_planned().round() << " assigns the faulted arm: " << event.ShortDebugString();
      }
    }
    if (event.has_round_executed()) {
      for (const v1::ArmRoundOutcome& outcome : event.round_executed().arms()) {
        if (outcome.arm() != "right") continue;
        EXPECT_TRUE(outcome.subtask_id().empty()) << "the right arm worked after it was dropped";
        EXPECT_NE(outcome.outcome(), arm::ARM_OUTCOME_COMPLETED);
      }
    }
  }
  EXPECT_GT(dropped_index, fault_index) << EventSummary(run);
  ASSERT_FALSE(faulted_subtask.empty()) << "the faulted arm was doing nothing";
  // Partway: the object was dropped before its place, so the subtask came back and the left arm did it (or,
  // after new subtasks, the task still finished with the left arm alone: checked below).
  EXPECT_GT(retried_index, dropped_index) << EventSummary(run);
  if (!replanned) {
    EXPECT_GT(done_by_left_index, retried_index) << EventSummary(run);
  }
  EXPECT_GE(rounds_after, 1);

  const v1::TaskMetrics& metrics = run.finished.metrics();
  EXPECT_TRUE(run.finished.status() == v1::TASK_STATUS_SUCCEEDED ||
              (metrics.subtasks_total() > 0 && metrics.subtasks_done() == metrics.subtasks_total()))
      << run.finished.ShortDebugString() << "\n" << EventSummary(run) << stack.LogTails();
  std::printf("[integration] arm fault: right arm faulted on subtask %s (event %d), %d rounds with the left arm "
              "alone; %s, %u/%u subtasks, reward %.2f, %.1f s\n",
              faulted_subtask.c_str(), fault_index + 1, rounds_after,
              v1::TaskStatus_Name(run.finished.status()).c_str(), metrics.subtasks_done(), metrics.subtasks_total(),
              metrics.reward(), absl::ToDoubleSeconds(run.wall_time));
}

}  // namespace
}  // namespace exs2d::integration
