// Orchestrator restarts keep every record (issue 7 item 9; docs/architecture.md §7).
//   - Graceful: a task runs to its end, the orchestrator gets SIGTERM (exits 0) and a new one starts on the
//     same SQLite file: GetTask, ListTasks and WatchTask(after 0) serve the same task, status and events, and
//     repeating the request's client_request_id attaches to that task instead of starting another.
//   - Crash: the orchestrator is SIGKILLed while a task is RUNNING (right after its first RoundPlanned); the
//     new one shows the task INTERRUPTED, still serves its events (now ending with TaskFinished(INTERRUPTED)
//     and the reason), and the arms of the task's world are not moving (the gateway's stream watchdog stopped
//     the round when the stream broke): their joints stay put.
//   - Shutdown during a stall (issue 17 points 3, 4): the coordinator is frozen (SIGSTOP) after the first
//     round, then the orchestrator gets SIGTERM: the call in flight is cancelled, the task ends INTERRUPTED
//     ("orchestrator shutting down") with its TaskFinished event delivered, and the process exits 0 within
//     its 10 s grace (compose allows 15 s, k8s 30 s), not after the stalled call's 20 s timeout.
// Each test starts its own stack: they kill processes.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "google/protobuf/util/message_differencer.h"
#include "tests/integration/service_stack.h"
#include "tests/integration/task_client.h"

namespace exs2d::integration {
namespace {

using ::google::protobuf::util::MessageDifferencer;
namespace v1 = ::exs2d::orchestrator::v1;
namespace arm = ::exs2d::arm::v1;

// The family whose demo task has the fewest rounds keeps this test short.
constexpr char kFamily[] = "symmetric-letters";

class RestartTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<std::unique_ptr<ServiceStack>> stack = ServiceStack::Start({});
    ASSERT_TRUE(stack.ok()) << stack.status();
    stack_ = std::move(*stack);
  }

  std::unique_ptr<ServiceStack> stack_;
};

const v1::Task* FindTask(const std::vector<v1::Task>& tasks, const std::string& id) {
  for (const v1::Task& task : tasks) {
    if (task.task_id() == id) return &task;
  }
  return nullptr;
}

TEST_F(RestartTest, GracefulRestartServesTheSameTaskStatusAndEvents) {
  v1::ExecuteTaskRequest request = SimTaskRequest(kFamily, 7, v1::EXECUTION_MODE_DUAL);
  request.set_client_request_id("integration-restart-graceful");
  const TaskRun run = ExecuteTask(stack_->orchestrator(), request, kSimTaskClientTimeout);
  ASSERT_TRUE(run.stream_status.ok()) << EventSummary(run) << stack_->LogTails();
  ASSERT_TRUE(run.has_finished) << EventSummary(run);
  absl::StatusOr<v1::Task> before = GetTask(stack_->orchestrator(), run.task_id);
  ASSERT_TRUE(before.ok()) << before.status();
  absl::StatusOr<std::vector<v1::Task>> listed_before =
      ListAllTasks(stack_->orchestrator(), v1::TASK_STATUS_UNSPECIFIED);
  ASSERT_TRUE(listed_before.ok()) << listed_before.status();

  absl::StatusOr<int> exit_status = stack_->TerminateOrchestrator();
  ASSERT_TRUE(exit_status.ok()) << exit_status.status();
  EXPECT_TRUE(WIFEXITED(*exit_status) && WEXITSTATUS(*exit_status) == 0)
      << "SIGTERM should shut down gracefully; wait status " << *exit_status << stack_->LogTails();
  ASSERT_TRUE(stack_->StartOrchestrator().ok()) << stack_->LogTails();

  // GetTask: the very same record.
  absl::StatusOr<v1::Task> after = GetTask(stack_->orchestrator(), run.task_id);
  ASSERT_TRUE(after.ok()) << after.status();
  EXPECT_TRUE(MessageDifferencer::Equals(*before, *after))
      << "before: " << before->ShortDebugString() << "\nafter: " << after->ShortDebugString();
  EXPECT_EQ(after->status(), run.finished.status());

  // ListTasks: the same tasks, the same records.
  absl::StatusOr<std::vector<v1::Task>> listed_after =
      ListAllTasks(stack_->orchestrator(), v1::TASK_STATUS_UNSPECIFIED);
  ASSERT_TRUE(listed_after.ok()) << listed_after.status();
  ASSERT_EQ(listed_after->size(), listed_before->size());
  const v1::Task* listed = FindTask(*listed_after, run.task_id);
  ASSERT_NE(listed, nullptr);
  EXPECT_TRUE(MessageDifferencer::Equals(*listed, *before));
  absl::StatusOr<std::vector<v1::Task>> by_status =
      ListAllTasks(stack_->orchestrator(), run.finished.status());
  ASSERT_TRUE(by_status.ok()) << by_status.status();
  EXPECT_NE(FindTask(*by_status, run.task_id), nullptr);

  // WatchTask(after 0): every event again, identical.
  const TaskRun watched = WatchTask(stack_->orchestrator(), run.task_id, 0, absl::Seconds(30));
  EXPECT_TRUE(watched.stream_status.ok()) << watched.stream_status.error_message();
  ASSERT_EQ(watched.events.size(), run.events.size()) << EventSummary(watched);
  for (size_t i = 0; i < run.events.size(); ++i) {
    EXPECT_TRUE(MessageDifferencer::Equals(watched.events[i], run.events[i]))
        << "event " << i + 1 << " differs:\nlive: " << run.events[i].ShortDebugString()
        << "\nreplayed: " << watched.events[i].ShortDebugString();
  }
  // Resuming part-way streams only the rest.
  const uint64_t resume_after = run.events.size() - 2;
  const TaskRun tail = WatchTask(stack_->orchestrator(), run.task_id, resume_after, absl::Seconds(30));
  ASSERT_EQ(tail.events.size(), 2u) << EventSummary(tail);
  EXPECT_EQ(tail.events.front().sequence(), resume_after + 1);

  // The same client_request_id attaches to the stored task: same id, same events, no new task.
  const TaskRun again = ExecuteTask(stack_->orchestrator(), request, absl::Seconds(30));
  EXPECT_TRUE(again.stream_status.ok()) << EventSummary(again);
  EXPECT_EQ(again.task_id, run.task_id);
  EXPECT_EQ(again.events.size(), run.events.size()) << EventSummary(again);
  absl::StatusOr<std::vector<v1::Task>> listed_last =
      ListAllTasks(stack_->orchestrator(), v1::TASK_STATUS_UNSPECIFIED);
  ASSERT_TRUE(listed_last.ok());
  EXPECT_EQ(listed_last->size(), listed_before->size()) << "a repeated client_request_id started a new task";
}

TEST_F(RestartTest, SigtermWhileADependencyStallsEndsTheTaskInterruptedWithinTheGrace) {
  std::thread terminator;
  absl::StatusOr<int> exit_status = absl::UnknownError("not terminated");
  absl::Duration shutdown_took;
  const TaskRun run = ExecuteTask(stack_->orchestrator(), SimTaskRequest(kFamily, 7, v1::EXECUTION_MODE_DUAL),
                                  kSimTaskClientTimeout, [&](const v1::TaskEvent& event) {
                                    if (terminator.joinable() || !event.has_round_executed()) return;
                                    stack_->SignalCoordinator(SIGSTOP);  // The next ComputeLevels stalls.
                                    terminator = std::thread([&] {
                                      absl::SleepFor(absl::Milliseconds(500));
                                      const absl::Time start = absl::Now();
                                      exit_status = stack_->TerminateOrchestrator();
                                      shutdown_took = absl::Now() - start;
                                    });
                                  });
  if (terminator.joinable()) terminator.join();
  stack_->SignalCoordinator(SIGCONT);
  ASSERT_TRUE(exit_status.ok()) << exit_status.status() << EventSummary(run) << stack_->LogTails();
  std::printf("[integration] SIGTERM during a stalled coordinator: exited after %.2f s\n",
              absl::ToDoubleSeconds(shutdown_took));
  EXPECT_TRUE(WIFEXITED(*exit_status) && WEXITSTATUS(*exit_status) == 0)
      << *exit_status << stack_->LogTails();
  EXPECT_LT(shutdown_took, absl::Seconds(15)) << "past compose's stop_grace_period" << stack_->LogTails();
  ASSERT_TRUE(run.has_finished) << EventSummary(run) << stack_->LogTails();
  EXPECT_EQ(run.finished.status(), v1::TASK_STATUS_INTERRUPTED) << EventSummary(run);
  EXPECT_NE(run.finished.status_message().find("orchestrator shutting down"), std::string::npos)
      << run.finished.status_message();

  ASSERT_TRUE(stack_->StartOrchestrator().ok()) << stack_->LogTails();
  absl::StatusOr<v1::Task> task = GetTask(stack_->orchestrator(), run.task_id);
  ASSERT_TRUE(task.ok()) << task.status();
  EXPECT_EQ(task->status(), v1::TASK_STATUS_INTERRUPTED) << task->ShortDebugString();
}

TEST_F(RestartTest, TaskRunningWhenTheOrchestratorIsKilledShowsInterrupted) {
  bool killed = false;
  const TaskRun run = ExecuteTask(stack_->orchestrator(), SimTaskRequest(kFamily, 7, v1::EXECUTION_MODE_DUAL),
                                  kSimTaskClientTimeout, [&](const v1::TaskEvent& event) {
                                    if (killed || !event.has_round_planned()) return;
                                    killed = true;
                                    stack_->KillOrchestrator();
                                  });
  ASSERT_TRUE(killed) << "no round was planned: " << EventSummary(run) << stack_->LogTails();
  EXPECT_EQ(run.stream_status.error_code(), grpc::StatusCode::UNAVAILABLE) << EventSummary(run);
  EXPECT_FALSE(run.has_finished) << EventSummary(run);
  ASSERT_FALSE(run.world_id.empty());

  ASSERT_TRUE(stack_->StartOrchestrator().ok()) << stack_->LogTails();
  absl::StatusOr<v1::Task> task = GetTask(stack_->orchestrator(), run.task_id);
  ASSERT_TRUE(task.ok()) << task.status();
  EXPECT_EQ(task->status(), v1::TASK_STATUS_INTERRUPTED) << task->ShortDebugString();
  EXPECT_FALSE(task->status_message().empty());
  EXPECT_EQ(task->world_id(), run.world_id);
  absl::StatusOr<std::vector<v1::Task>> interrupted =
      ListAllTasks(stack_->orchestrator(), v1::TASK_STATUS_INTERRUPTED);
  ASSERT_TRUE(interrupted.ok()) << interrupted.status();
  EXPECT_NE(FindTask(*interrupted, run.task_id), nullptr);

  // Its events are still served: at least those the client saw before the crash, identical.
  const TaskRun watched = WatchTask(stack_->orchestrator(), run.task_id, 0, absl::Seconds(30));
  EXPECT_TRUE(watched.stream_status.ok()) << watched.stream_status.error_message();
  ASSERT_GE(watched.events.size(), run.events.size()) << EventSummary(watched);
  for (size_t i = 0; i < run.events.size(); ++i) {
    EXPECT_TRUE(MessageDifferencer::Equals(watched.events[i], run.events[i])) << "event " << i + 1;
  }
  EXPECT_EQ(StreamViolations(watched), "");
  // The recovered log ends like every other: TaskFinished(INTERRUPTED) with the reason, so the watch ended on
  // it rather than on the task's status alone.
  ASSERT_TRUE(watched.has_finished) << EventSummary(watched);
  EXPECT_EQ(watched.finished.status(), v1::TASK_STATUS_INTERRUPTED);
  EXPECT_EQ(watched.finished.status_message(), task->status_message());
  EXPECT_EQ(watched.events.back().sequence(), task->last_sequence());
  std::printf("[integration] restart: interrupted task %s: %zu events before the kill, %zu stored; %s\n",
              run.task_id.c_str(), run.events.size(), watched.events.size(), EventSummary(watched).c_str());

  // The round in flight was stopped by the gateway when its stream broke. The sim's arm states carry no
  // motion flag between progress events, so "not moving" is read as: two ListArms of the world, 200 ms
  // apart, give the same joints. There is no event to wait on from here: the check is repeated, bounded.
  const absl::Time give_up = absl::Now() + absl::Seconds(10);
  auto joints_of = [&](grpc::Status* status) {
    grpc::ClientContext context;
    context.set_deadline(absl::ToChronoTime(absl::Now() + absl::Seconds(5)));
    arm::ListArmsRequest request;
    request.set_world_id(run.world_id);
    arm::ListArmsResponse arms;
    *status = stack_->arm_gateway()->ListArms(&context, request, &arms);
    std::vector<double> joints;
    for (const auto& state : arms.arms()) {
      joints.insert(joints.end(), state.joint_positions_rad().begin(), state.joint_positions_rad().end());
    }
    return joints;
  };
  grpc::Status listed;
  std::vector<double> previous = joints_of(&listed);
  bool still = false;
  while (listed.ok() && !still && absl::Now() < give_up) {
    absl::SleepFor(absl::Milliseconds(200));
    const std::vector<double> now = joints_of(&listed);
    still = listed.ok() && now == previous && !now.empty();
    previous = now;
  }
  if (listed.ok()) {
    EXPECT_TRUE(still) << "arms of world " << run.world_id << " still moving 10 s after the crash";
    std::printf("[integration] restart: world %s of the interrupted task still exists after the restart\n",
                run.world_id.c_str());
  } else {
    // The world may also have been freed by the new orchestrator: nothing can move in it then.
    EXPECT_EQ(listed.error_code(), grpc::StatusCode::NOT_FOUND) << listed.error_message();
  }
}

}  // namespace
}  // namespace exs2d::integration
