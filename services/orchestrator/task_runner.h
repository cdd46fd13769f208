// Runs one task through the closed ExS2D loop (docs/architecture.md §1, §7):
//
//   [sim: CreateWorld + ResetWorld] → GetCellModel → Capture → DescribeScene → GenerateSubtasks
//   per round: ComputeLevels (ready set and grounding candidates) → GroundSubtask for every candidate in
//              parallel → PlanRound (actions + scene objects) → ExecuteRound (streamed) → Capture →
//              DescribeScene → verify
//   → [sim: EvaluateWorld + DeleteWorld] → finished
//
// The runner holds no perception, planning or robot logic, and no notion of what a round may hold: the
// coordinator says what to ground (ComputeLevelsResponse.grounding_candidate_ids, next round's in
// PlanRoundResponse.next_grounding_candidate_ids), derives the obstacles from the scene objects, predicts
// where a pipelined subtask ends and returns that place (Assignment.place_pose), and falls back to single
// actions itself. The runner sequences calls, checks each subtask on the new observation (the picked object
// must lie within `verify_tolerance_m` of the assignment's place_pose), retries a failed subtask up to a
// limit, drops a faulted arm and goes on with the other, asks for new subtasks when the scene no longer
// matches the plan (an object of a done subtask moved away, or the object of a pending one is gone), and
// emits an event for every step. A plan without a place_pose for a final leg is refused (INTERNAL naming the
// coordinator).
//
// Arm faults: an arm whose round ended FAULTED, or that ListArms reports faulted, is dropped (ArmDropped) and
// passed as excluded to every later PlanRound; the subtask it was doing, unless verified done anyway, is
// retried (SubtaskRetried naming the fault) without using up its retry budget, since the subtask itself did
// not fail. A plan that still assigns a dropped arm is refused (INTERNAL naming the coordinator).
//
// Relay legs (Assignment.relay): the arm carries the object only to relay_place_pose. Verification then
// checks the object lies there (else it is a failed attempt like any other); the subtask stays pending, with
// no SubtaskDone and no retry counted, and is grounded again on the next observation for its final leg. The
// relay is visible in RoundPlanned (the assignment) and RoundExecuted (the arm's subtask).
//
// Overlap: DescribeScene runs alongside the thumbnail. As soon as it returns, GroundSubtask starts for the
// subtasks expected next (the plan's next_grounding_candidate_ids; after an arm fault, or when a round could
// not be grounded or planned, the current candidates), on the same observation, and
// runs alongside verification, ComputeLevels and ListArms. A ready subtask whose call was started on the
// current observation (same subtask) reuses it; the others are grounded then, so nothing is grounded twice on
// one observation. (Starting the calls together with DescribeScene was tried: each then misses the grounding
// replica's scene cache and parses the frame again, which cost more than it overlapped.) Stage times stay
// wall time: "ground" counts only the wait in GroundActions.
//
// Observation ids: the frame is moved into the DescribeScene request, not copied. When the grounding service
// names it (DescribeSceneResponse.observation_id), GroundSubtask calls send that id instead of the 2.1 MB
// frame; a call refused with FAILED_PRECONDITION (the replica does not hold it) or INVALID_ARGUMENT (a server
// without ids) is repeated once with the frame.
//
// Dependency faults (docs/reliability.md): every unary call goes through Call(), which gives each attempt a
// fresh context (its own timeout or the task's deadline, whichever comes first), registers it so Cancel() and
// Interrupt() end it in flight, and retries UNAVAILABLE (a replica restarting, a connection reset; the round-
// robin grounding channel then tries another replica) with exponential backoff and jitter, beyond the
// channel's own few quick retries. A call still failing after LoopConfig::outage_limit of trying, or once the
// task has spent its retry_budget waiting, is a lasting outage: the task ends FAILED naming the dependency,
// with what was done recorded in its subtask outcomes and metrics. ExecuteRound is never repeated (the arms
// may have moved): a round whose stream breaks UNAVAILABLE is verified on the next observation like any
// other, and what did not get done is retried without using up its retry budget. A call that runs out the
// task's own deadline ends the task DEADLINE_EXCEEDED ("task deadline passed"), not UNAVAILABLE.
//
// Ending early: Cancel() (a client) ends the task CANCELLED, Interrupt() (the orchestrator shutting down)
// INTERRUPTED; both cancel the calls in flight at once, and the arms are then told to stop with deadlines of
// their own (retried within LoopConfig::stop_timeout). An interrupted task is not scored (EvaluateWorld is
// skipped) and its world is deleted, so the task ends within stop_timeout + cleanup_timeout of Interrupt().
//
// Thread-safety: Run() is called once, on the task's own thread; Cancel() and Interrupt() may be called from
// any thread.
#ifndef EXS2D_SERVICES_ORCHESTRATOR_TASK_RUNNER_H_
#define EXS2D_SERVICES_ORCHESTRATOR_TASK_RUNNER_H_

#include <atomic>
#include <cmath>
#include <functional>
#include <future>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/time.h"
#include "common/logging/log_context.h"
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
  // A kit piece placed into a hole must also lie turned like the hole, within this modulo the hole's shape
  // symmetry (SceneObject.yaw_symmetry_rad), as seen on camera; 15 deg is the sim evaluator's tolerance.
  double verify_yaw_tolerance_rad = 15.0 * M_PI / 180.0;
  double default_deadline_s = 900.0;
  absl::Duration capture_timeout = absl::Seconds(10);
  absl::Duration grounding_timeout = absl::Seconds(10);
  absl::Duration generate_timeout = absl::Seconds(60);
  absl::Duration plan_timeout = absl::Seconds(20);
  absl::Duration round_timeout = absl::Seconds(120);
  int grounding_parallelism = 8;
  // Start GroundSubtask for the subtasks expected to be ready next as soon as DescribeScene returns (see
  // above); false grounds only once the ready set is known.
  bool speculative_grounding = true;
  // Color encoding asked of Capture: JPEG or RAW_RGB8. Raw saves the gateway's encode and the decodes in
  // DescribeScene, every GroundSubtask and the thumbnail for ~0.9 MB more per message, but the classical
  // grounder's colour thresholds were tuned on JPEG frames (it misses a kit hole on raw frames, see README).
  exs2d::common::v1::ImageEncoding capture_color_encoding = exs2d::common::v1::IMAGE_ENCODING_RAW_RGB8;
  // Transient dependency failures (see above): the first wait, its cap (each wait doubles, +-20 % jitter),
  // how long one call keeps being retried before the outage counts as lasting, and the total a task may spend
  // waiting on retries.
  absl::Duration retry_initial_backoff = absl::Milliseconds(100);
  absl::Duration retry_max_backoff = absl::Seconds(2);
  absl::Duration outage_limit = absl::Seconds(20);
  absl::Duration retry_budget = absl::Seconds(60);
  // Ending a task early: Stop of the arms is tried for up to stop_timeout (each attempt at most 2 s); the
  // world's EvaluateWorld and DeleteWorld get cleanup_timeout each.
  absl::Duration stop_timeout = absl::Seconds(6);
  absl::Duration cleanup_timeout = absl::Seconds(3);
  // Send each round's scene and per-arm object ids to the arm gateway, so that its safety layer also checks
  // the arms and what they carry against the scene (loop.gateway_scene_check). The gateway applies the
  // coordinator's own rules for carried objects (common/robot/collision_types.h), so a planned round passes.
  bool gateway_scene_check = true;
};

class TaskRunner final {
 public:
  TaskRunner(Dependencies dependencies, LoopConfig config, EventLog* events, TaskStore* store, v1::Task task,
             bool simulated_cell);

  // Runs the task to its end and records the final status and each subtask's outcome. The returned status is
  // OK when the loop ran to a decision on the task's own terms: SUCCEEDED (every subtask done), PARTIAL (some
  // done, the others failed after their retries, blocked behind a failed one, or not reached within the
  // round limit) or FAILED (none done); the status message then names the first failure and its own reason.
  // Otherwise the error that ended it (UNAVAILABLE naming a dependency, CANCELLED, DEADLINE_EXCEEDED), which
  // is also the final status message; the task is then FAILED or CANCELLED whatever was done.
  absl::Status Run();

  // Asks the task to stop: the running round is cancelled (the gateway's watchdog stops the arms) and the
  // gateway is told to stop; the task ends CANCELLED with `reason`.
  void Cancel(const std::string& reason);
  // Asks the task to stop because the orchestrator is shutting down: as Cancel, but the task ends INTERRUPTED
  // (the proto's status for it) and is not scored.
  void Interrupt(const std::string& reason);

  const std::string& task_id() const { return task_.task_id(); }

 private:
  struct SubtaskProgress {
    uint32_t attempts = 0;
    uint32_t free_attempts = 0;  // Attempts cut short by an arm fault: not counted against the retry limit.
    bool done = false;
    bool failed = false;
    std::string reason;  // The last failed attempt's own reason.
    std::string arm;
    double place_x_m = 0.0;  // Where it was placed, for later scene checks.
    double place_y_m = 0.0;
  };

  struct GroundingOutcome {
    grpc::Status status;
    exs2d::grounding::v1::GroundSubtaskResponse response;
  };
  // A GroundSubtask call started on the current observation, before the ready set was known.
  struct SpeculativeGrounding {
    exs2d::common::v1::Subtask subtask;
    std::future<GroundingOutcome> outcome;
  };

  // What RunLoop's steps share within one round.
  struct RoundState {
    uint32_t number = 0;  // Rounds executed before this one; this round's number once Execute starts.
    std::vector<std::string> done_ids;
    std::vector<std::string> failed_ids;
    std::vector<std::string> ready;       // ComputeLevelsResponse.ready_subtask_ids.
    std::vector<std::string> candidates;  // ComputeLevelsResponse.grounding_candidate_ids.
    std::vector<std::string> deferred;    // Ready but not grounded this round: left out of its plan.
    std::vector<exs2d::coordination::v1::ActionWithObjects> actions;  // With the grounder's object ids.
    exs2d::arm::v1::ListArmsResponse arms;
    exs2d::coordination::v1::PlanRoundResponse plan;
    exs2d::arm::v1::RoundResult result;
    std::map<std::string, std::string> faulted;  // Arm -> reason, this round.
    // Why the round's result never came (its ExecuteRound stream broke UNAVAILABLE); empty when it did.
    std::string result_lost;
  };
  struct LoopLimits {
    uint32_t max_rounds = 0;
    uint32_t max_retries = 0;
    exs2d::coordination::v1::AllocationMode allocation = exs2d::coordination::v1::ALLOCATION_MODE_UNSPECIFIED;
  };
  struct ListArmsOutcome {
    grpc::Status status;
    exs2d::arm::v1::ListArmsResponse response;
  };

  // The loop: SetUp, then per round FindReady → Ground → SettleWithoutMotion → DropFaultedArms → Plan →
  // Execute → Verify → ReplanIfSceneChanged. A step that returns false ends the round early (the loop looks
  // again); every step emits its own events. Cancellation and the task deadline are checked at the start of
  // each round, before Plan and before Execute (and every dependency call returns the cancel reason once
  // cancelled).
  absl::Status RunLoop();
  // The round limit, the retry budget per subtask and the allocation mode: the task's options, else the
  // orchestrator's defaults (ResetWorld's max_rounds for a simulated episode); sequential execution is the
  // sequential allocation mode.
  LoopLimits Limits() const;
  // [sim: CreateWorld + ResetWorld] → TaskAccepted → GetCellModel → first observation → GenerateSubtasks.
  absl::Status SetUp();
  // ComputeLevels: the ready set and the grounding candidates for what is done and failed now.
  absl::Status FindReady(RoundState* round);
  std::future<ListArmsOutcome> StartListArms() const;
  // Grounds the candidates; each ready subtask that could not be grounded counts a failed attempt with its
  // own reason. False when none could (observed again).
  absl::StatusOr<bool> Ground(const LoopLimits& limits, RoundState* round);
  // Marks done every ready subtask whose object already lies at its place; true when any did.
  absl::StatusOr<bool> SettleWithoutMotion(const RoundState& round);
  // Drops the arms ListArms reports faulted; FAILED_PRECONDITION when none is left.
  absl::Status DropFaultedArms(const ListArmsOutcome& listed, RoundState* round);
  // PlanRound; a ready subtask the coordinator reports unplannable counts a failed attempt with its reason.
  // A call that fails as a whole charges the subtasks its PlanRoundFailure trailer names (every ready one
  // when it names none). False when no action was planned (attempts counted, observed again).
  absl::StatusOr<bool> Plan(const LoopLimits& limits, RoundState* round);
  // RoundPlanned → ExecuteRound → RoundExecuted; drops the arms that faulted. A round whose stream broke
  // UNAVAILABLE is not an error: its result is lost (RoundState::result_lost) and Verify finds what was done.
  absl::Status Execute(RoundState* round);
  // Observes again and checks each assignment's object at its place (or relay point). After a lost result,
  // what is not found done is retried without using up its retry budget.
  absl::Status Verify(const LoopLimits& limits, const RoundState& round);
  // New subtasks when a done subtask's object moved away or a pending one's object is gone.
  absl::Status ReplanIfSceneChanged();
  absl::Status Emit(v1::TaskEvent event);
  // TaskAccepted, once: after set-up (with the world and the episode's instruction), or, when set-up failed,
  // just before TaskFinished.
  absl::Status EmitAccepted();
  absl::Status CheckCancelled() const;
  // The task's error for a dependency's status: OK stays OK; the cancel reason once the task was cancelled;
  // DEADLINE_EXCEEDED once the task's deadline has passed; UNAVAILABLE naming `name` for a dependency that is
  // down or timed out; otherwise the dependency's own code, its message prefixed with `name`.
  absl::Status Dependency(const std::string& name, const grpc::Status& status) const;
  std::unique_ptr<grpc::ClientContext> Context(absl::Duration timeout) const;
  // One unary call to dependency `name` (see above): `call` makes the attempt on the context it is given.
  // Returns the last attempt's status (CANCELLED without calling once the task was cancelled).
  grpc::Status Call(const std::string& name, absl::Duration timeout,
                    const std::function<grpc::Status(grpc::ClientContext*)>& call) const;
  // Registers a context so Cancel() cancels it in flight; false (not registered) when already cancelled.
  bool Register(grpc::ClientContext* context) const;
  void Unregister(grpc::ClientContext* context) const;
  // Capture → DescribeScene (alongside the thumbnail) → start grounding the subtasks `speculate` → events.
  absl::Status Observe(uint32_t round, const std::vector<std::string>& speculate = {});
  absl::Status Generate(bool replanned);
  // The subtask of the plan with this id; null when there is none.
  const exs2d::common::v1::Subtask* FindSubtask(const std::string& id) const;
  std::future<GroundingOutcome> StartGrounding(const exs2d::common::v1::Subtask& subtask) const;
  // Grounds `candidates` (ComputeLevelsResponse.grounding_candidate_ids; `ready` among them) on the current
  // observation, reusing the speculative calls. A ready subtask that cannot be grounded goes into `failures`
  // with the grounder's own answer for it; a pipelining candidate that cannot is left out. The error is a
  // dependency failure only.
  absl::Status GroundActions(const std::vector<std::string>& ready,
                             const std::vector<std::string>& candidates,
                             std::vector<exs2d::coordination::v1::ActionWithObjects>* actions,
                             std::map<std::string, std::string>* failures);
  // Drops `arm` from allocation (once) and emits ArmDropped.
  absl::Status DropArm(const std::string& arm, const std::string& reason);
  // Sends the planned round with the scene it was planned on and, per arm, the objects its subtask picks and
  // places onto (from `actions`), so the arm gateway's safety layer checks the arms and what they carry
  // against the scene too.
  absl::Status ExecuteRound(const exs2d::coordination::v1::PlanRoundResponse& plan, uint32_t round,
                            const std::vector<exs2d::coordination::v1::ActionWithObjects>& actions,
                            exs2d::arm::v1::RoundResult* result);
  bool ObjectNear(const exs2d::common::v1::ObjectRef& ref, double x, double y) const;
  // The object of `ref`'s kind nearest (x, y) within the verify tolerance; nullptr when none.
  const exs2d::common::v1::SceneObject* NearestObject(const exs2d::common::v1::ObjectRef& ref, double x,
                                                      double y) const;
  bool ObjectPresent(const exs2d::common::v1::ObjectRef& ref) const;
  // Counts a failed attempt of a subtask and emits SubtaskRetried, or SubtaskFailed once the retries are used up.
  // Returns whether it will be retried.
  // An attempt cut short by an arm fault (`counts_toward_limit` false) is always retried.
  absl::StatusOr<bool> RecordFailedAttempt(const std::string& subtask_id, const std::string& reason,
                                           uint32_t max_retries, bool counts_toward_limit = true);
  // Whether subtask `s`'s object, not seen on this observation, is hidden at (x, y) by what a later subtask
  // of the plan put there: a subtask whose target is `s`'s object (the next block of a stack), or one that
  // comes after `s` in the precedence and has `s`'s target too (the lid on the bowl its roll went into),
  // whose own object lies within the verify tolerance of (x, y). The target itself lying there does not
  // count: a bowl is always at its own place, so "something is there" would credit an object the camera lost
  // (a lid that landed tilted reads as part of its bowl).
  bool HiddenByLaterSubtask(const exs2d::common::v1::Subtask& s, double x, double y) const;
  // Whether `later` has the subtask `earlier_id` among its predecessors, directly or through others.
  bool ComesAfter(const exs2d::common::v1::Subtask& later, const std::string& earlier_id) const;
  void StopArms(const std::string& reason);
  void AddStage(const std::string& stage, absl::Duration spent);
  // Each subtask of dag_ and where it ended (Task.subtask_outcomes); `pending_reason` for those not reached.
  std::vector<v1::SubtaskOutcome> SubtaskOutcomes(const std::string& pending_reason) const;
  // The final status and message of a loop that ran to its end (Run's status OK), from the outcomes.
  std::pair<v1::TaskStatus, std::string> Decide(const std::vector<v1::SubtaskOutcome>& outcomes) const;

  Dependencies deps_;
  LoopConfig config_;
  EventLog* events_;
  TaskStore* store_;
  v1::Task task_;
  bool simulated_cell_;
  absl::Time deadline_;
  double deadline_s_ = 0.0;
  bool accepted_emitted_ = false;

  // The task thread's log context (task_id, trace_id), re-applied on the threads its parallel calls run on.
  ScopedLogContext::Pairs log_context_;

  std::atomic<bool> cancelled_{false};
  std::atomic<bool> interrupted_{false};
  mutable absl::Mutex cancel_mutex_;
  std::string cancel_reason_ ABSL_GUARDED_BY(cancel_mutex_);
  // Every call in flight (Call() and ExecuteRound), cancelled by Cancel().
  mutable std::set<grpc::ClientContext*> in_flight_ ABSL_GUARDED_BY(cancel_mutex_);
  // Retries of transient dependency failures: how many, and the time spent waiting on them.
  mutable uint32_t dependency_retries_ ABSL_GUARDED_BY(cancel_mutex_) = 0;
  mutable absl::Duration retry_waited_ ABSL_GUARDED_BY(cancel_mutex_);

  // Loop state.
  std::string world_id_;
  exs2d::common::v1::Workspace workspace_;
  // The cell's end effector (GetCellModel: every arm's, one for all), sent with every GroundSubtask so the
  // grasp is made for that tool; unset when the gateway reports none.
  exs2d::common::v1::EndEffector end_effector_;
  // Shared with the GroundSubtask calls started on it, which copy it into their request only when the
  // grounding replica does not hold it under observation_id_.
  std::shared_ptr<const exs2d::common::v1::Observation> observation_;
  // DescribeSceneResponse.observation_id of observation_; empty when the grounding service gave none.
  std::string observation_id_;
  std::map<std::string, SpeculativeGrounding> speculative_;
  // Speculative calls nobody needed: left to finish in the background, joined before the next observation.
  std::vector<std::future<GroundingOutcome>> unused_groundings_;
  exs2d::common::v1::SceneDescription scene_;
  exs2d::common::v1::SubtaskDag dag_;
  std::map<std::string, SubtaskProgress> progress_;
  std::set<std::string> excluded_arms_;
  std::vector<exs2d::common::v1::ArmState> arm_states_;
  std::map<std::string, double> stage_seconds_;
  uint32_t replans_ = 0;
  // The first subtask given up on (time order) and why: the task's first real cause of failure.
  std::string first_failed_id_;
  // Set when the loop stopped on the round limit with subtasks still to do.
  std::optional<uint32_t> round_limit_reached_;
};

}  // namespace exs2d::orchestrator

#endif  // EXS2D_SERVICES_ORCHESTRATOR_TASK_RUNNER_H_
