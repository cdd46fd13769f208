// Runs one task through the closed ExS2D loop (DESIGN §1, §7):
//
//   [sim: CreateWorld + ResetWorld] → GetCellModel → Capture → DescribeScene → GenerateSubtasks
//   per round: ComputeLevels (ready set) → GroundSubtask for every ready subtask (and pipelining candidates)
//              in parallel → PlanRound → ExecuteRound (streamed) → Capture → DescribeScene → verify
//   → [sim: EvaluateWorld + DeleteWorld] → finished
//
// The runner holds no perception, planning or robot logic: it sequences calls, checks each subtask on the new
// observation (the picked object must lie within `verify_tolerance_m` of the planned place), retries a failed
// subtask up to a limit, drops a faulted arm and goes on with the other, asks for new subtasks when the scene
// no longer matches the plan (an object of a done subtask moved away, or the object of a pending one is gone),
// and emits an event for every step.
//
// Every outgoing call has a deadline. A dependency that is down (UNAVAILABLE, DEADLINE_EXCEEDED) ends the task
// FAILED with the dependency named, after telling the arm gateway to stop.
//
// Thread-safety: Run() is called once, on the task's own thread; Cancel() may be called from any thread.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_TASK_RUNNER_H_
#define EXS2D_SERVICES_ORCHESTRATOR_TASK_RUNNER_H_

#include <atomic>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "exs2d/arm/v1/arm_gateway.grpc.pb.h"
#include "exs2d/coordination/v1/coordination.grpc.pb.h"
#include "exs2d/grounding/v1/grounding.grpc.pb.h"
#include "exs2d/orchestrator/v1/orchestrator.pb.h"
#include "exs2d/subtask/v1/subtask_generator.grpc.pb.h"
#include "services/orchestrator/event_log.h"

namespace exs2d::orchestrator {

// The services a task talks to. Stubs are shared by tasks (gRPC stubs are thread-safe).
struct Dependencies {
  exs2d::arm::v1::ArmGatewayService::StubInterface* arm_gateway = nullptr;
  exs2d::grounding::v1::GroundingService::StubInterface* grounding = nullptr;
  exs2d::subtask::v1::SubtaskService::StubInterface* subtask_generator = nullptr;
  exs2d::coordination::v1::CoordinationService::StubInterface* coordinator = nullptr;
  // Names used in error messages ("grounding (dns:///grounding:50052)").
  std::string arm_gateway_name = "arm_gateway";
  std::string grounding_name = "grounding";
  std::string subtask_generator_name = "subtask_generator";
  std::string coordinator_name = "coordinator";
};

struct LoopConfig {
  uint32_t default_max_rounds = 20;
  uint32_t default_max_retries_per_subtask = 2;
  uint32_t max_replans = 2;
  double verify_tolerance_m = 0.03;
  double default_deadline_s = 900.0;
  absl::Duration capture_timeout = absl::Seconds(10);
  absl::Duration grounding_timeout = absl::Seconds(10);
  absl::Duration generate_timeout = absl::Seconds(60);
  absl::Duration plan_timeout = absl::Seconds(20);
  absl::Duration round_timeout = absl::Seconds(120);
  int grounding_parallelism = 8;
};

class TaskRunner final {
 public:
  TaskRunner(Dependencies dependencies, LoopConfig config, EventLog* events, TaskStore* store, v1::Task task,
             bool simulated_cell);

  // Runs the task to its end and records the final status. The returned status is OK when the loop ran to a
  // decision (SUCCEEDED or FAILED on the task's own terms); otherwise the error that ended it (UNAVAILABLE
  // naming a dependency, CANCELLED, DEADLINE_EXCEEDED), which is also the final status message.
  absl::Status Run();

  // Asks the task to stop: the running round is cancelled (the gateway's watchdog stops the arms) and the
  // gateway is told to stop; the task ends CANCELLED with `reason`.
  void Cancel(const std::string& reason);

  const std::string& task_id() const { return task_.task_id(); }

 private:
  struct SubtaskProgress {
    uint32_t attempts = 0;
    bool done = false;
    bool failed = false;
    std::string arm;
    double place_x_m = 0.0;  // Where it was placed, for later scene checks.
    double place_y_m = 0.0;
  };

  absl::Status RunLoop();
  absl::Status Emit(v1::TaskEvent event);
  absl::Status CheckCancelled() const;
  absl::Status Dependency(const std::string& name, const grpc::Status& status) const;
  std::unique_ptr<grpc::ClientContext> Context(absl::Duration timeout) const;
  absl::Status Observe(uint32_t round);
  absl::Status Generate(bool replanned);
  absl::Status GroundActions(const std::vector<std::string>& ready,
                             std::vector<exs2d::common::v1::GroundedAction>* actions);
  absl::Status ExecuteRound(const exs2d::coordination::v1::PlanRoundResponse& plan, uint32_t round,
                            exs2d::arm::v1::RoundResult* result);
  bool ObjectNear(const exs2d::common::v1::ObjectRef& ref, double x, double y) const;
  bool ObjectPresent(const exs2d::common::v1::ObjectRef& ref) const;
  // Counts a failed attempt of a subtask and emits SubtaskRetried, or SubtaskFailed once the retries are used up.
  // Returns whether it will be retried.
  absl::StatusOr<bool> RecordFailedAttempt(const std::string& subtask_id, const std::string& reason,
                                           uint32_t max_retries);
  // Any object (zones aside) within the verify tolerance of (x, y).
  bool AnyObjectNear(double x, double y) const;
  void StopArms(const std::string& reason);
  void AddStage(const std::string& stage, absl::Duration spent);

  Dependencies deps_;
  LoopConfig config_;
  EventLog* events_;
  TaskStore* store_;
  v1::Task task_;
  bool simulated_cell_;
  absl::Time deadline_;

  std::atomic<bool> cancelled_{false};
  mutable absl::Mutex cancel_mutex_;
  std::string cancel_reason_ ABSL_GUARDED_BY(cancel_mutex_);
  grpc::ClientContext* active_round_ ABSL_GUARDED_BY(cancel_mutex_) = nullptr;

  // Loop state.
  std::string world_id_;
  exs2d::common::v1::Workspace workspace_;
  exs2d::common::v1::Observation observation_;
  exs2d::common::v1::SceneDescription scene_;
  exs2d::common::v1::SubtaskDag dag_;
  std::map<std::string, SubtaskProgress> progress_;
  std::set<std::string> excluded_arms_;
  std::vector<exs2d::common::v1::ArmState> arm_states_;
  std::map<std::string, double> stage_seconds_;
  uint32_t replans_ = 0;
};

}  // namespace exs2d::orchestrator

#endif  // EXS2D_SERVICES_ORCHESTRATOR_TASK_RUNNER_H_
