// Cancel mid-task stops the arms (issue 7 item 9). A dual task runs on the sim cell with a recording proxy
// between the orchestrator and the arm gateway (arm_gateway_proxy.h). After the first RoundPlanned event the
// client waits until that round is under way (the proxy holds it at its first progress event: the simulated
// arms are frozen mid-trajectory, as the simulation runs faster than real time), then calls CancelTask.
//
// What is checked:
//   - CancelTask answers with the task CANCELLED (the reason recorded), the stream ends with a TaskFinished
//     CANCELLED event, and no further round is planned;
//   - the orchestrator sent Stop for the task's world, the round in flight ended upstream (the gateway's
//     motion loop returned) before the world was deleted, and every arm that had a trajectory ended it
//     STOPPED, none COMPLETED;
//   - ListArms of the task's world, taken by the proxy just before DeleteWorld was forwarded (after that
//     round ended), shows no arm moving, every arm e-stopped (the Stop latch: no motion is accepted until
//     ResetFault) and the joints exactly where the stopped round's result left them;
//   - afterwards the world is gone (NOT_FOUND), and the default world's arms are not moving either.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "tests/integration/arm_gateway_proxy.h"
#include "tests/integration/service_stack.h"
#include "tests/integration/task_client.h"

namespace exs2d::integration {
namespace {

namespace v1 = ::exs2d::orchestrator::v1;
namespace arm = ::exs2d::arm::v1;

constexpr char kCancelReason[] = "integration test: cancel after the first planned round";

std::string ArmsText(const std::vector<exs2d::common::v1::ArmState>& arms) {
  std::string out;
  for (const auto& a : arms) {
    double max_speed = 0;
    for (double v : a.joint_velocities_rad_per_s()) max_speed = std::max(max_speed, std::abs(v));
    absl::StrAppend(&out, a.name(), a.moving() ? " MOVING" : " still",
                    absl::StrFormat(" (max |qdot| %.4f rad/s", max_speed),
                    a.fault().e_stopped() ? ", e-stopped" : "",
                    a.fault().faulted() ? absl::StrCat(", fault: ", a.fault().reason()) : "", "); ");
  }
  return out;
}

TEST(CancelTest, CancelAfterFirstPlannedRoundStopsTheArmsAndEndsCancelled) {
  ServiceStackOptions options;
  options.start_orchestrator = false;
  // Dense progress events: a held round blocks the gateway within a few simulated milliseconds.
  options.arm_gateway_env = {"EXS2D_ARM_GATEWAY_PROGRESS_PERIOD_S=0.001"};
  absl::StatusOr<std::unique_ptr<ServiceStack>> started = ServiceStack::Start(options);
  ASSERT_TRUE(started.ok()) << started.status();
  ServiceStack& stack = **started;
  absl::StatusOr<std::unique_ptr<ArmGatewayProxy>> proxy =
      ArmGatewayProxy::Start(stack.arm_gateway_address());
  ASSERT_TRUE(proxy.ok()) << proxy.status();
  (*proxy)->HoldRoundsAtFirstProgress(true);
  stack.set_orchestrator_arm_gateway_target((*proxy)->address());
  ASSERT_TRUE(stack.StartOrchestrator().ok()) << stack.LogTails();

  bool cancel_sent = false;
  grpc::Status cancel_status;
  v1::CancelTaskResponse cancelled;
  size_t events_at_cancel = 0;
  std::string held_world;
  std::vector<exs2d::common::v1::ArmState> arms_during_round;
  grpc::Status list_during_round;
  TaskRun run =
      ExecuteTask(stack.orchestrator(), SimTaskRequest("blocks-in-bowls", 7, v1::EXECUTION_MODE_DUAL),
                  kSimTaskClientTimeout, [&](const v1::TaskEvent& event) {
                    if (cancel_sent || !event.has_round_planned()) return;
                    cancel_sent = true;
                    events_at_cancel = event.sequence();
                    held_world = (*proxy)->WaitForHeldRound(absl::Seconds(30));
                    if (!held_world.empty()) {
                      // What the gateway itself reports for an arm in the middle of a round (informational).
                      grpc::ClientContext list_context;
                      list_context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(2)));
                      arm::ListArmsRequest list;
                      list.set_world_id(held_world);
                      arm::ListArmsResponse arms;
                      list_during_round = stack.arm_gateway()->ListArms(&list_context, list, &arms);
                      arms_during_round.assign(arms.arms().begin(), arms.arms().end());
                    }
                    grpc::ClientContext context;
                    context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(60)));
                    v1::CancelTaskRequest request;
                    request.set_task_id(event.task_id());
                    request.set_reason(kCancelReason);
                    cancel_status = stack.orchestrator()->CancelTask(&context, request, &cancelled);
                  });
  ASSERT_TRUE(cancel_sent) << "no round was planned: " << EventSummary(run) << stack.LogTails();
  EXPECT_EQ(held_world, run.world_id) << "the first round never reported progress" << stack.LogTails();

  // The task ended CANCELLED, as the answer, the stream and the store say.
  ASSERT_TRUE(cancel_status.ok()) << cancel_status.error_message() << stack.LogTails();
  EXPECT_EQ(cancelled.task().status(), v1::TASK_STATUS_CANCELLED) << cancelled.task().ShortDebugString();
  EXPECT_EQ(cancelled.task().status_message(), kCancelReason);
  EXPECT_TRUE(run.stream_status.ok()) << EventSummary(run);
  EXPECT_EQ(StreamViolations(run), "") << EventSummary(run);
  ASSERT_TRUE(run.has_finished) << EventSummary(run);
  EXPECT_EQ(run.finished.status(), v1::TASK_STATUS_CANCELLED) << EventSummary(run);
  EXPECT_EQ(CountEvents(run, v1::TaskEvent::kRoundPlanned), 1)
      << "a round was planned after the cancel: " << EventSummary(run);
  absl::StatusOr<v1::Task> stored = GetTask(stack.orchestrator(), run.task_id);
  ASSERT_TRUE(stored.ok()) << stored.status();
  EXPECT_EQ(stored->status(), v1::TASK_STATUS_CANCELLED);

  // The arms were stopped in the task's world before it was freed.
  ASSERT_FALSE(run.world_id.empty());
  ASSERT_TRUE((*proxy)->WaitForDeletion(run.world_id, absl::Seconds(30)))
      << "the orchestrator never deleted world " << run.world_id << stack.LogTails();
  const ProxiedWorld world = (*proxy)->World(run.world_id);
  EXPECT_GE(world.stop_calls, 1) << "the orchestrator did not send Stop for world " << run.world_id;
  EXPECT_EQ(world.rounds_started, 1);
  EXPECT_TRUE(world.rounds_ended_before_delete) << "the round was still running 30 s after DeleteWorld came";
  ASSERT_TRUE(world.snapshot_taken);
  ASSERT_TRUE(world.snapshot_status.ok()) << world.snapshot_status.error_message();
  ASSERT_FALSE(world.arms_before_delete.empty());
  // Not moving: no motion flag, the stop latch holds (the gateway refuses every motion until ResetFault), and
  // the joints are where the stopped round left them. The sim's world only advances inside a round, so equal
  // joints mean nothing moved between the round's end and the deletion.
  for (const exs2d::common::v1::ArmState& state : world.arms_before_delete) {
    EXPECT_FALSE(state.moving()) << "arm " << state.name() << " still moving before its world was deleted";
    EXPECT_TRUE(state.fault().e_stopped())
        << "arm " << state.name() << " not e-stopped after the cancel's Stop";
    for (const arm::RoundResult& result : world.round_results) {
      for (const arm::ArmRoundResult& r : result.arms()) {
        if (r.arm() != state.name() || r.final_state().joint_positions_rad_size() == 0) continue;
        ASSERT_EQ(r.final_state().joint_positions_rad_size(), state.joint_positions_rad_size());
        for (int j = 0; j < state.joint_positions_rad_size(); ++j) {
          EXPECT_NEAR(state.joint_positions_rad(j), r.final_state().joint_positions_rad(j), 1e-6)
              << "arm " << state.name() << " joint " << j << " moved after its round was stopped";
        }
      }
    }
  }
  std::string outcomes;
  for (size_t i = 0; i < world.round_results.size(); ++i) {
    absl::StrAppend(&outcomes, "round ", i + 1, " status ", world.round_statuses[i], ":");
    for (const arm::ArmRoundResult& r : world.round_results[i].arms()) {
      absl::StrAppend(&outcomes, " ", r.arm(), "=", arm::ArmOutcome_Name(r.outcome()),
                      r.reason().empty() ? "" : absl::StrCat(" (", r.reason(), ")"));
    }
    absl::StrAppend(&outcomes, "; ");
  }
  std::printf("[integration] cancel: cancelled at event %zu; stop calls %d; %s\n", events_at_cancel,
              world.stop_calls, outcomes.c_str());
  std::printf("[integration] cancel: arms in the held round's progress event: %s\n",
              ArmsText(world.arms_at_hold).c_str());
  std::printf("[integration] cancel: ListArms during the round: status %d %s; %s\n",
              list_during_round.error_code(), list_during_round.error_message().c_str(),
              ArmsText(arms_during_round).c_str());
  std::printf("[integration] cancel: arms after Stop: %s\n", ArmsText(world.arms_after_last_stop).c_str());
  std::printf("[integration] cancel: arms before DeleteWorld: %s\n",
              ArmsText(world.arms_before_delete).c_str());
  // The round was interrupted mid-motion, not left to finish.
  EXPECT_EQ(world.rounds_held, 1);
  ASSERT_EQ(world.round_results.size(), 1u);
  EXPECT_EQ(world.round_statuses.front(), grpc::StatusCode::OK) << outcomes;
  int stopped_arms = 0;
  for (const arm::ArmRoundResult& r : world.round_results.front().arms()) {
    EXPECT_NE(r.outcome(), arm::ARM_OUTCOME_COMPLETED)
        << "arm " << r.arm() << " finished its cancelled trajectory";
    stopped_arms += r.outcome() == arm::ARM_OUTCOME_STOPPED ? 1 : 0;
  }
  EXPECT_GE(stopped_arms, 1) << outcomes;

  // Afterwards: the world is gone, and nothing moves in the default world.
  {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
    arm::ListArmsRequest list;
    list.set_world_id(run.world_id);
    arm::ListArmsResponse arms;
    EXPECT_EQ(stack.arm_gateway()->ListArms(&context, list, &arms).error_code(), grpc::StatusCode::NOT_FOUND);
  }
  {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(10)));
    arm::ListArmsRequest list;
    arm::ListArmsResponse arms;
    ASSERT_TRUE(stack.arm_gateway()->ListArms(&context, list, &arms).ok());
    for (const exs2d::common::v1::ArmState& state : arms.arms()) {
      EXPECT_FALSE(state.moving()) << "default world arm " << state.name() << " moving";
    }
  }
}

}  // namespace
}  // namespace exs2d::integration
